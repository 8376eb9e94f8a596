"""Reference 1: LAMMPS pair styles against ASE's calculators on the same configurations.

Two configurations per potential: a periodic 3 x 3 x 3 fcc supercell strained
by an upper-triangular F (so its cell stays lower triangular for LAMMPS) with
the atoms displaced from their sites, and the same atoms as a cluster in a
vacuum box. Energies, forces (largest component difference over the largest
component) and the virial sum r (x) f (largest component difference over the
largest component; for the periodic cell this is -stress x volume) must agree
to 1e-8 relative.

* ``eam/alloy`` Cu_mishin1 against ``ase.calculators.eam.EAM`` reading the same
  file. The codes interpolate the tables differently (LAMMPS: cubic Hermite
  with 4th-order finite-difference slopes; ASE: scipy's cubic interpolating
  spline); on this table (10001 points) the difference is ~1e-10.
* ``morse`` (Girifalco-Weizer Al) against ``ase.calculators.morse.MorsePotential``.
  LAMMPS's morse is cut off sharply and unshifted; ASE multiplies by a smooth
  quintic between rcut1 and rcut2. With rcut1 r0 = r_c - 0.01 Å and rcut2 r0 = r_c
  inside a gap of the pair-distance spectrum (checked: no pair distance within
  ``WINDOW_MARGIN`` of [rcut1 r0, r_c]) both sums run over the same pairs with
  weight 1, i.e. the cutoff is treated identically.
* ASE's default smooth Morse (rcut1 = 1.9, rcut2 = 2.7 r0, pairs inside the
  smoothing shell) against LAMMPS ``pair_style lepton`` given the same
  expression, smoothing polynomial included.
"""

import time

import numpy as np

from rvelab.extras import require
from rvelab.validate.lammps_atoms import evaluate
from rvelab.validate.materials import AL_MORSE_GW, CU_MISHIN
from rvelab.validate.report import Row, Table

TOL = 1e-8
WINDOW_MARGIN = 0.02  # Å, no pair distance may come closer than this to the smoothing shell

F_PERIODIC = np.array([[1.01, 0.02, 0.0], [0.0, 0.99, 0.01], [0.0, 0.0, 1.0]])  # upper triangular
F_MORSE = np.array([[1.01, 0.005, 0.0], [0.0, 0.995, 0.004], [0.0, 0.0, 1.0]])


def configurations(element, a, F, rattle, seed):
    """(name, ase.Atoms) of the periodic supercell and of the same atoms as a cluster."""
    from rvelab.validate.references import fcc_cell

    periodic = fcc_cell(element, a, repeat=3)
    rng = np.random.default_rng(seed)
    periodic.positions += rng.uniform(-rattle, rattle, size=periodic.positions.shape)
    periodic.set_cell(periodic.cell.array @ F.T, scale_atoms=True)
    periodic.wrap()
    cluster = periodic.copy()
    cluster.pbc = False
    x = cluster.positions
    size = np.ptp(x, axis=0).max() + 20.0
    cluster.set_cell(np.eye(3) * size)
    cluster.positions = x - x.min(axis=0) + 10.0
    return [("periodic", periodic), ("cluster", cluster)]


def _ase_evaluation(atoms, calc):
    atoms = atoms.copy()
    atoms.calc = calc
    e = atoms.get_potential_energy()
    f = atoms.get_forces().copy()
    virial = -atoms.get_stress(voigt=False) * atoms.get_volume()
    return e, f, virial


def _rows(table, label, lammps, ase):
    e, f, w = ase
    table.add(Row.compare(f"{label}: energy", lammps.energy, e, TOL, "eV"))
    table.add(Row.normwise(f"{label}: forces", lammps.forces, f, TOL, "eV/Å",
                           "largest component difference / largest component"))
    table.add(Row.normwise(f"{label}: virial sum r(x)f", lammps.virial, w, TOL, "eV",
                           "periodic: -stress x volume"))


def pair_distances_margin(atoms, lo, hi):
    """Smallest distance (Å) of any pair distance to the interval [lo, hi] (0 if one lies inside)."""
    neighbor_list = require("ase.neighborlist", "validation against ASE", "ase").neighbor_list

    d = neighbor_list("d", atoms, hi + 1.0)
    inside = (d >= lo) & (d <= hi)
    if inside.any():
        return 0.0
    return float(min(np.abs(d - lo).min(), np.abs(d - hi).min()))


def run():
    """Table of reference 1.

    The quick and the full run compute the same rows (a few seconds: four
    108-atom configurations), so there is no ``quick`` switch.
    """
    MorsePotential = require("ase.calculators.morse", "validation against ASE", "ase").MorsePotential

    t0 = time.perf_counter()
    table = Table("calculators", "1. LAMMPS pair styles vs ASE calculators (same configurations)")
    cu = CU_MISHIN
    calc = cu.calculator()
    for name, atoms in configurations(cu.element, cu.a0, F_PERIODIC, 0.05, 11):
        lmp = evaluate(atoms.positions, atoms.cell.array, name == "periodic", cu.mass, cu.pair_commands())
        _rows(table, f"eam/alloy Cu_mishin1, {name} ({len(atoms)} atoms)", lmp, _ase_evaluation(atoms, calc))

    al = AL_MORSE_GW
    rc, sharp = al.cutoff, al.calculator()
    smooth = MorsePotential(epsilon=al.D, r0=al.r0, rho0=al.alpha * al.r0)  # ASE defaults 1.9, 2.7
    r1, r2 = 1.9 * al.r0, 2.7 * al.r0
    lepton = (f"{al.D!r}*(exp(-2*{al.alpha!r}*(r-{al.r0!r}))-2*exp(-{al.alpha!r}*(r-{al.r0!r})))"
              f"*select(step({r1!r}-r),1,6*s^5-15*s^4+10*s^3);s=({r2!r}-r)/({r2!r}-{r1!r})")
    margins = []
    for name, atoms in configurations(al.element, al.a0, F_MORSE, 0.02, 12):
        margin = pair_distances_margin(atoms, rc - al.window, rc)
        margins.append(margin)
        lmp = evaluate(atoms.positions, atoms.cell.array, name == "periodic", al.mass, al.pair_commands())
        _rows(table, f"morse Al (GW), r_c = {rc / al.a0:.3g} a, {name}", lmp, _ase_evaluation(atoms, sharp))
        lmp = evaluate(atoms.positions, atoms.cell.array, name == "periodic", al.mass,
                       f"pair_style lepton {r2!r}\npair_coeff * * \"{lepton}\"")
        _rows(table, f"morse Al (GW), ASE smooth cutoff 1.9-2.7 r0 vs lepton, {name}", lmp,
              _ase_evaluation(atoms, smooth))
    table.add(Row.at_least("morse: pair distances away from ASE's smoothing shell", min(margins),
                           WINDOW_MARGIN, unit="Å",
                           note=f"shell [{rc - al.window:.4f}, {rc:.4f}] Å; LAMMPS cutoff {rc:.4f} Å"))
    table.notes.append("EAM: ASE interpolates the table with scipy splines, LAMMPS with its own cubic; "
                       "the agreement measures both the summation and that difference.")
    table.notes.append(f"Morse: LAMMPS 'morse' is unshifted with a sharp cutoff r_c = {rc:.4f} Å; ASE's smooth "
                       f"shell is put at [r_c - {al.window} Å, r_c], where no pair distance lies.")
    table.wall = time.perf_counter() - t0
    return table
