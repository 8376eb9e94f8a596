"""ASE references: the Cauchy-Born stress of a deformed periodic fcc cell.

ASE is imported inside the functions (the ``ase`` extra). Stresses are 3 x 3
Cauchy stresses in eV/Å^3, tension positive (ASE's sign convention is the same).
"""

import numpy as np

from rvelab.extras import require


def fcc_cell(element, a, F=None, repeat=1):
    """Cubic fcc cell (4 atoms x repeat^3) deformed by F: cell rows and positions mapped by F."""
    bulk = require("ase.build", "validation against ASE", "ase").bulk

    atoms = bulk(element, "fcc", a=float(a), cubic=True).repeat(int(repeat))
    if F is not None:
        atoms.set_cell(atoms.cell.array @ np.asarray(F, dtype=float).T, scale_atoms=True)
    return atoms


def cauchy_born_stress(material, F, a=None):
    """ASE's stress of the perfect periodic fcc cell of ``material`` deformed by ``F``.

    Every atom of fcc is a centre of inversion, so the relaxed internal
    coordinates are the affine ones and this is the Cauchy-Born stress.

    Parameters
    ----------
    material : EAMMaterial or MorseMaterial
    F : (3, 3) array
    a : float, optional
        Lattice constant of the reference cell, Å (default ``material.a0``).
    """
    atoms = fcc_cell(material.element, material.a0 if a is None else a, F)
    atoms.calc = material.calculator()
    return atoms.get_stress(voigt=False).copy()
