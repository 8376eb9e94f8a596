"""Materials of the validation: potentials, their parameters and published values.

All in LAMMPS ``metal`` units (Å, eV, g/mol, ps, bar); stresses inside
:mod:`rvelab.validate` are eV/Å^3 (``EV_A3_GPA`` converts). Each crystal
material gives its LAMMPS pair commands and the matching ASE calculator
(ASE is imported only there).
"""

import os
from dataclasses import dataclass
from functools import lru_cache

from rvelab.extras import require

#: 1 eV/Å^3 in GPa
EV_A3_GPA = 160.21766208


@lru_cache(maxsize=4)
def _eam(file):
    EAM = require("ase.calculators.eam", "validation against ASE", "ase").EAM

    from rvelab.engine import potentials_dir

    return EAM(potential=os.path.join(potentials_dir(), file))


@dataclass(frozen=True)
class EAMMaterial:
    """A tabulated ``eam/alloy`` potential from the lammps wheel's potential files."""

    name: str
    element: str
    file: str  # in rvelab.engine.potentials_dir()
    mass: float  # g/mol, as in the file
    a0: float  # published fcc lattice constant, Å
    c11: float  # published elastic constants, GPa
    c12: float
    c44: float

    def pair_commands(self):
        """LAMMPS pair_style/pair_coeff lines (the file is found through LAMMPS_POTENTIALS)."""
        return f"pair_style eam/alloy\npair_coeff * * {self.file} {self.element}"

    def calculator(self):
        """ASE's EAM calculator reading the same file."""
        return _eam(self.file)


#: Mishin et al., PRB 63, 224106 (2001), Cu EAM1: a0, C11, C12, C44 of the paper
CU_MISHIN = EAMMaterial("Cu (Mishin 2001)", "Cu", "Cu_mishin1.eam.alloy", 63.55, 3.615, 169.9, 122.6, 76.2)


@dataclass(frozen=True)
class MorseMaterial:
    """Morse pair potential ``D [exp(-2 alpha (r - r0)) - 2 exp(-alpha (r - r0))]`` (thesis 8.11).

    ``cutoff`` is sharp and unshifted (LAMMPS ``morse``); the ASE calculator puts
    its smoothing shell into ``[cutoff - window, cutoff]``, which is exact when no
    pair distance lies in that shell (:mod:`rvelab.validate.calculators` checks it).
    """

    name: str
    element: str
    D: float  # eV
    alpha: float  # 1/Å
    r0: float  # Å
    mass: float  # g/mol
    a0: float  # lattice constant of the test crystals, Å
    cutoff: float  # Å
    window: float = 0.01  # Å

    def pair_commands(self):
        return f"pair_style morse {self.cutoff!r}\npair_coeff * * {self.D!r} {self.alpha!r} {self.r0!r}"

    def calculator(self):
        MorsePotential = require("ase.calculators.morse", "validation against ASE", "ase").MorsePotential

        return MorsePotential(epsilon=self.D, r0=self.r0, rho0=self.alpha * self.r0,
                              rcut1=(self.cutoff - self.window) / self.r0, rcut2=self.cutoff / self.r0)


#: Girifalco & Weizer (1959) Al, thesis Table 1, on the Al lattice (4.05 Å), cut off between
#: the 2a and 2.121a neighbour shells
AL_MORSE_GW = MorseMaterial("Al (Girifalco-Weizer 1959)", "Al", 0.270300, 1.1646, 3.2530, 26.98, 4.05,
                            2.06 * 4.05)

#: The same Morse bond with nearest neighbours only, on the lattice where they sit at r0
#: (a0 = sqrt(2) r0, cutoff between the first and second shells): the affine state under D is
#: an equilibrium and the shared-boundary bias is pure bond counting
AL_MORSE_NN = MorseMaterial("Al Morse bond, nearest neighbours", "Al", 0.270300, 1.1646, 3.2530, 26.98,
                            2.0 ** 0.5 * 3.2530, 1.2 * 3.2530)


@dataclass(frozen=True)
class LJMaterial:
    """Lennard-Jones 12-6 (thesis 8.8) with a plain cutoff."""

    name: str
    epsilon: float  # eV
    sigma: float  # Å
    mass: float  # g/mol
    cutoff: float  # in units of sigma

    def pair_commands(self):
        return (f"pair_style lj/cut {self.cutoff * self.sigma!r}\n"
                f"pair_coeff * * {self.epsilon!r} {self.sigma!r}")


#: The thesis's 2D fracture study (10.2.4): Al-like LJ, r_c = 2.5 sigma
AL_LJ_2D = LJMaterial("Al-like LJ (thesis 10.2.4)", 0.25, 3.03511, 27.0, 2.5)
