"""Analytic embedded-atom forms of the thesis (§8.4): Sutton–Chen and Huang et al.'s EAM.

Both are of the form the LAMMPS ``eam/alloy`` style evaluates,

    E = sum_{i<j} phi(r_ij) + sum_i F(rho_i),    rho_i = sum_{j != i} rho(r_ij),

so rvelab tabulates them as setfl files (:mod:`rvelab.potentials.setfl`) and
checks the tables against these closed forms (:mod:`rvelab.potentials.direct`).
Each form gives phi, rho, F and their first and second derivatives (the second
ones for the analytic elastic constants of :mod:`rvelab.potentials.lattice`).
Units: Å, eV, g/mol.

* Sutton–Chen (8.23–8.26): phi = eps (a/r)^n, rho = (a/r)^m, F = -c eps sqrt(rho).
  The thesis writes U_i = eps [1/2 sum_j phi_ij - c sqrt(rho_i)], i.e. the same
  energy with the pair sum over i<j.
* Huang, Zhang, Sue & Wang (8.16–8.17): rho = xi exp(-beta (r - r*)),
  F = -A sqrt(rho / xi), phi = 2 B exp(-beta (r - r*) / 2) - C [1 + alpha (r - r*)]
  exp(-alpha (r - r*)). (8.15) writes U_i = sum_j phi_ij + F_i without the 1/2 of
  (8.13); rvelab counts each pair once, as (8.13) and Daw & Baskes do. The printed
  units of alpha and beta (Å) are Å^-1.
"""

from dataclasses import dataclass

import numpy as np

from rvelab.errors import SetupError


def _power_law(a, k, r, d):
    """(a/r)^k or its d-th derivative in r (d = 0, 1, 2)."""
    r = np.asarray(r, dtype=float)
    base = (a / r) ** k
    if d == 0:
        return base
    return -k * base / r if d == 1 else k * (k + 1) * base / (r * r)


def _square_root(x, d):
    """sqrt(x) or its d-th derivative (d = 0, 1, 2)."""
    x = np.asarray(x, dtype=float)
    if d == 0:
        return np.sqrt(x)
    return 0.5 / np.sqrt(x) if d == 1 else -0.25 * x ** -1.5


@dataclass(frozen=True)
class SuttonChen:
    """Sutton & Chen's Finnis–Sinclair potential for one fcc metal (thesis 8.23–8.26, Table 3).

    Parameters
    ----------
    symbol : str
        Element symbol (the setfl file's element name).
    m, n : int
        Density and repulsion exponents.
    epsilon : float
        Energy scale, eV.
    c : float
        Dimensionless embedding strength.
    a : float
        Lattice constant, Å (Sutton & Chen fit c so that the full-range fcc
        lattice is in equilibrium at a).
    mass : float
        g/mol. ``number``: atomic number.
    """

    symbol: str
    m: int
    n: int
    epsilon: float
    c: float
    a: float
    mass: float
    number: int

    name = "sutton-chen"

    @property
    def lattice(self):
        """(lattice type, lattice constant) for the setfl header."""
        return "fcc", self.a

    @property
    def nearest_neighbour(self):
        """Nearest-neighbour distance of the reference fcc lattice, Å."""
        return self.a / np.sqrt(2.0)

    def default_cutoff(self):
        """r_c = 2.1 a, the thesis's choice (§10.1.1)."""
        return 2.1 * self.a

    def pair(self, r, d=0):
        """phi(r) (d = 0) or its d-th derivative (d = 1, 2), eV / Å^d."""
        return self.epsilon * _power_law(self.a, self.n, r, d)

    def density(self, r, d=0):
        """rho(r) = (a/r)^m (d = 0) or its d-th derivative."""
        return _power_law(self.a, self.m, r, d)

    def embedding(self, rho, d=0):
        """F(rho) = -c eps sqrt(rho) (d = 0) or its d-th derivative, eV."""
        return -self.c * self.epsilon * _square_root(rho, d)


@dataclass(frozen=True)
class HuangEAM:
    """The analytic EAM of Huang, Zhang, Sue & Wang used by the thesis (8.16–8.20).

    Parameters
    ----------
    symbol : str
        Element symbol.
    A, B, C : float
        eV.
    alpha, beta : float
        Å^-1.
    xi : float
        Dimensionless density scale.
    r_star : float
        Bond length parameter r*, Å.
    mass : float
        g/mol. ``number``: atomic number. ``label``: which parameter set.
    """

    symbol: str
    A: float
    B: float
    C: float
    alpha: float
    beta: float
    xi: float
    r_star: float
    mass: float
    number: int
    label: str

    name = "huang-eam"

    @property
    def lattice(self):
        """(lattice type, lattice constant) for the setfl header (r* as printed)."""
        return "fcc", self.r_star

    @property
    def nearest_neighbour(self):
        """r*, the bond length the parameters are built around, Å."""
        return self.r_star

    def default_cutoff(self):
        """r_c = 2.5 r*, the thesis's choice (§10.2.1)."""
        return 2.5 * self.r_star

    def pair(self, r, d=0):
        """phi(r) (d = 0) or its d-th derivative (d = 1, 2), eV / Å^d."""
        x = np.asarray(r, dtype=float) - self.r_star
        B, C, a, b = self.B, self.C, self.alpha, self.beta
        e_b, e_a = np.exp(-0.5 * b * x), np.exp(-a * x)
        if d == 0:
            return 2 * B * e_b - C * (1 + a * x) * e_a
        if d == 1:
            return -B * b * e_b + C * a * a * x * e_a
        return 0.5 * B * b * b * e_b + C * a * a * (1 - a * x) * e_a

    def density(self, r, d=0):
        """rho(r) = xi exp(-beta (r - r*)) (d = 0) or its d-th derivative."""
        x = np.asarray(r, dtype=float) - self.r_star
        return self.xi * (-self.beta) ** d * np.exp(-self.beta * x)

    def embedding(self, rho, d=0):
        """F(rho) = -A sqrt(rho / xi) (d = 0) or its d-th derivative, eV."""
        return -self.A * _square_root(np.asarray(rho, dtype=float) / self.xi, d) / self.xi ** d


#: Table 3 of the thesis (Sutton & Chen 1990). Au's epsilon is Sutton & Chen's
#: 1.2793e-2 eV; the thesis prints 1.2793e-1, which gives a cohesive energy ten
#: times too large (doc/potentials.md).
SUTTON_CHEN = {
    "Al": SuttonChen("Al", 6, 7, 3.3147e-2, 16.399, 4.05, 26.9815385, 13),
    "Au": SuttonChen("Au", 8, 10, 1.2793e-2, 34.408, 4.08, 196.966569, 79),
    "Pb": SuttonChen("Pb", 7, 10, 5.5765e-3, 45.778, 4.95, 207.2, 82),
    "Ag": SuttonChen("Ag", 6, 12, 2.5415e-3, 144.41, 4.09, 107.8682, 47),
    "Cu": SuttonChen("Cu", 6, 9, 1.2382e-2, 39.432, 3.61, 63.546, 29),
}

#: The thesis's Al parameter sets of Huang et al.'s form: 3D (§8.4.1, Fig. 74)
#: and the 2D set of §10.2.1 (only A and r* differ).
HUANG_EAM = {
    "Al-3d": HuangEAM("Al", 0.763905, 0.075016, 0.159472, 1.767488, 2.017519, 0.147690, 4.05,
                      26.9815385, 13, "Al-3d"),
    "Al-2d": HuangEAM("Al", 0.320307, 0.075016, 0.159472, 1.767488, 2.017519, 0.147690, 3.365875,
                      26.9815385, 13, "Al-2d"),
}

#: analytic form name -> {parameter set name: form}
FORMS = {SuttonChen.name: SUTTON_CHEN, HuangEAM.name: HUANG_EAM}


def analytic_form(name, parameters, where="potential"):
    """The form ``name`` ("sutton-chen" or "huang-eam") with parameter set ``parameters``.

    ``parameters`` is a metal of Table 3 for Sutton–Chen ("Al", "Au", "Pb", "Ag",
    "Cu") and "Al-2d" or "Al-3d" for Huang et al.'s EAM. Raises SetupError naming
    ``where``, the offending value and what is allowed.
    """
    if name not in FORMS:
        raise SetupError(f"{where}: unknown analytic potential {name!r}; allowed: {', '.join(FORMS)}")
    sets = FORMS[name]
    if parameters not in sets:
        raise SetupError(f"{where}: {name} has no parameters for {parameters!r}; allowed: "
                         f"{', '.join(sets)}")
    return sets[parameters]
