"""The LAMMPS side of the calculator comparison: one ASE configuration, evaluated by LAMMPS.

The configuration goes into LAMMPS as it is (same Cartesian frame, cell rows as
LAMMPS's a, b, c, so the cell must be lower triangular: a along x, b in the xy
plane). Periodic configurations get ``boundary p p p``, clusters ``f f f`` in
the vacuum box of the ASE cell. Nothing is converted by ASE: energies, forces
and the virial come from LAMMPS's own pair style through ``rvelab.lammps_instance``.
"""

from dataclasses import dataclass

import numpy as np

from rvelab.engine import commands, lammps_instance
from rvelab.errors import SetupError
from rvelab.outputs import stress_from_pressure


@dataclass
class Evaluation:
    """Energy (eV), forces (N, 3) in eV/Å and virial sum r (x) f (3, 3) in eV of one configuration."""

    energy: float
    forces: np.ndarray
    virial: np.ndarray
    volume: float  # Å^3, of the cell


def lammps_cell_words(cell):
    """``xlo xhi ylo yhi zlo zhi xy xz yz`` of a lower-triangular cell (rows a, b, c)."""
    c = np.asarray(cell, dtype=float)
    if abs(c[0, 1]) + abs(c[0, 2]) + abs(c[1, 2]) > 1e-12 * np.abs(c).max():
        raise SetupError("lammps_cell_words: the cell must be lower triangular (a along x, b in the xy "
                         f"plane) to enter LAMMPS unrotated, got rows {c.tolist()}")
    return [0.0, c[0, 0], 0.0, c[1, 1], 0.0, c[2, 2], c[1, 0], c[2, 0], c[2, 1]]


def evaluate(positions, cell, periodic, masses, pair_commands, types=None):
    """Evaluate one configuration with a LAMMPS pair style.

    Parameters
    ----------
    positions : (N, 3) float array
        Å, Cartesian, inside ``cell``.
    cell : (3, 3) float array
        Rows a, b, c (lower triangular), Å.
    periodic : bool
        Periodic in all three directions, or a cluster in a fixed box.
    masses : float
        Atom mass (one type), g/mol.
    pair_commands : str
        ``pair_style``/``pair_coeff`` lines (metal units).
    types : (N,) int array, optional
        Atom types 1..T (default all 1); every type gets the same mass.

    Returns
    -------
    Evaluation
    """
    x = np.asarray(positions, dtype=float)
    types = np.ones(len(x), dtype=int) if types is None else np.asarray(types, dtype=int)
    ntypes = int(types.max())
    words = " ".join(repr(float(w)) for w in lammps_cell_words(cell))
    lmp = lammps_instance()
    try:
        commands(lmp, f"""
            units metal
            atom_style atomic
            atom_modify map array
            boundary {'p p p' if periodic else 'f f f'}
            region cell prism {words} units box
            create_box {ntypes} cell
        """, where="calculator comparison")
        n = len(x)
        lmp.create_atoms(n, list(range(1, n + 1)), [int(t) for t in types], x.ravel().tolist())
        commands(lmp, f"""
            mass * {float(masses)!r}
            {pair_commands}
            compute W all pressure NULL virial
            thermo_style custom step pe vol c_W[1]
            run 0 post no
        """, where="calculator comparison")
        if lmp.get_natoms() != n:
            raise SetupError(f"calculator comparison: LAMMPS kept {lmp.get_natoms()} of {n} atoms")
        ids = lmp.numpy.extract_atom("id")[:n]
        f = lmp.numpy.extract_atom("f")[:n][np.argsort(ids)].copy()
        vol = float(lmp.get_thermo("vol"))
        p6 = [lmp.extract_compute("W", 0, 1)[i] for i in range(6)]
        virial = -stress_from_pressure(lmp, p6) * vol
        return Evaluation(float(lmp.get_thermo("pe")), f, virial, vol)
    finally:
        lmp.close()
