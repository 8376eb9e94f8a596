"""Perfect-lattice properties of an embedded-atom form by lattice sums (no tables, no LAMMPS).

For a Bravais lattice (fcc in 3D, triangular in 2D) every atom sees the same
neighbour shells, so the energy per atom under a homogeneous stretch s of the
lattice is

    e(s) = 1/2 sum_R phi(s |R|) + F(sum_R rho(s |R|)),

and with Green's strain E, d|R|/dE_ij = R_i R_j / |R|, the elastic constants at
zero stress are the Born sums (no internal relaxation: every site is a centre
of inversion)

    C_ijkl = 1/Omega [ sum_R (phi''/2 + F' rho'' - (phi'/2 + F' rho')/r) R_i R_j R_k R_l / r^2
                       + F'' (sum_R rho' R_i R_j / r)(sum_R rho' R_k R_l / r) ].

``cutoff=None`` sums to ``FULL_RANGE`` nearest-neighbour distances and adds the
continuum tail of the power laws beyond it: Sutton & Chen's parameters are for
the untruncated sums, so that is where their fit holds (a0 = a).
"""

from dataclasses import dataclass

import numpy as np

from rvelab.errors import ConvergenceError
from rvelab.potentials.forms import SuttonChen

FULL_RANGE = 30.0  # nearest-neighbour distances summed before the continuum tail


def fcc_shells(a, cutoff):
    """(radii, counts) of the fcc lattice with cubic lattice constant ``a`` within ``cutoff``."""
    vectors = fcc_vectors(a, cutoff)
    radii, counts = np.unique(np.round(np.linalg.norm(vectors, axis=1), 10), return_counts=True)
    return radii, counts


def fcc_vectors(a, cutoff):
    """(K, 3) lattice vectors R != 0 of fcc with lattice constant ``a``, |R| < cutoff."""
    n = int(np.ceil(2 * cutoff / a)) + 1
    i = np.arange(-n, n + 1)
    g = np.stack(np.meshgrid(i, i, i, indexing="ij"), -1).reshape(-1, 3)
    g = g[(g.sum(axis=1) % 2) == 0]  # fcc: integer points of the half-cube grid with even sum
    R = 0.5 * a * g
    r = np.linalg.norm(R, axis=1)
    return R[(r > 0) & (r < cutoff)]


def triangular_vectors(spacing, cutoff):
    """(K, 2) vectors R != 0 of the triangular lattice with nearest-neighbour ``spacing``, |R| < cutoff."""
    n = int(np.ceil(2 * cutoff / spacing)) + 1
    i = np.arange(-n, n + 1)
    g = np.stack(np.meshgrid(i, i, indexing="ij"), -1).reshape(-1, 2)
    R = spacing * (g[:, :1] * np.array([1.0, 0.0]) + g[:, 1:] * np.array([0.5, np.sqrt(3.0) / 2]))
    r = np.linalg.norm(R, axis=1)
    return R[(r > 0) & (r < cutoff)]


LATTICES = {
    # name: (vectors(length, cutoff), atomic volume(length), nearest-neighbour distance / length)
    "fcc": (fcc_vectors, lambda a: a ** 3 / 4, 1 / np.sqrt(2.0)),
    "triangular": (triangular_vectors, lambda d: np.sqrt(3.0) / 2 * d * d, 1.0),
}


@dataclass
class LatticeProperties:
    """Zero-pressure properties of a perfect lattice of one form at one cutoff.

    ``length``: cubic lattice constant (fcc) or nearest-neighbour spacing
    (triangular), Å; ``energy``: eV per atom (minus the cohesive energy);
    ``moduli``: C11, C12, C44 in eV/Å^3 (fcc) or eV/Å^2 (triangular, per area);
    ``bulk``: (C11 + 2 C12) / 3 (fcc) or (C11 + C12) / 2 (triangular).
    """

    lattice: str
    cutoff: float
    length: float
    energy: float
    moduli: tuple
    bulk: float


class LatticeSum:
    """Energy, stress and Born elastic constants of ``form`` on a perfect lattice."""

    def __init__(self, form, lattice="fcc", cutoff=None):
        if lattice not in LATTICES:
            raise ValueError(f"LatticeSum: lattice must be one of {', '.join(LATTICES)}, got {lattice!r}")
        self.form, self.lattice, self.cutoff = form, lattice, cutoff
        self.vectors_of, self.volume_of, self.nn_ratio = LATTICES[lattice]
        self._power_law = isinstance(form, SuttonChen)  # a power-law tail beyond FULL_RANGE

    def _vectors(self, length):
        reach = FULL_RANGE * length * self.nn_ratio if self.cutoff is None else self.cutoff
        return self.vectors_of(length, reach), reach

    def _tail(self, length, reach, d):
        """Continuum sum beyond ``reach`` of (phi, rho) power laws and their stretch derivatives."""
        if self.cutoff is not None or not self._power_law:
            return 0.0, 0.0  # a finite cutoff, or exponentials negligible at FULL_RANGE
        dim = 3 if self.lattice == "fcc" else 2
        sphere = 4 * np.pi if dim == 3 else 2 * np.pi
        n_density = 1.0 / self.volume_of(length)

        def tail(k, coeff):  # sum_{r > R} coeff (a/r)^k, and its d-th derivative in s at s = 1
            base = sphere * n_density * coeff * self.form.a ** k * reach ** (dim - k) / (k - dim)
            return base * np.prod([(-k - j) for j in range(d)]) if d else base
        return tail(self.form.n, self.form.epsilon), tail(self.form.m, 1.0)

    def stretch_energy(self, length):
        """(e, de/ds, d2e/ds2) per atom at lattice ``length``, s the uniform stretch (s = 1)."""
        R, reach = self._vectors(length)
        r = np.linalg.norm(R, axis=1)
        f = self.form
        phi = [0.5 * np.sum(f.pair(r, d) * r ** d) + self._tail(length, reach, d)[0] * 0.5 for d in range(3)]
        rho = [np.sum(f.density(r, d) * r ** d) + self._tail(length, reach, d)[1] for d in range(3)]
        e = phi[0] + f.embedding(rho[0])
        de = phi[1] + f.embedding(rho[0], 1) * rho[1]
        d2e = phi[2] + f.embedding(rho[0], 1) * rho[2] + f.embedding(rho[0], 2) * rho[1] ** 2
        return float(e), float(de), float(d2e)

    def equilibrium(self, guess=None, tol=1e-13):
        """Zero-pressure lattice length (Newton on de/ds = 0), Å."""
        length = float(guess if guess is not None else self.form.lattice[1])
        for _ in range(100):
            _, de, d2e = self.stretch_energy(length)
            if not d2e > 0:  # also NaN: the stretch left the density range
                raise ConvergenceError(f"LatticeSum {self.form.name} {self.lattice}: no minimum near "
                                       f"{length:.6g} Å (d2e/ds2 = {d2e:.3g})")
            step = de / d2e
            length *= 1.0 - step
            if abs(step) < tol:
                return length
        raise ConvergenceError(f"LatticeSum {self.form.name} {self.lattice}: Newton did not converge "
                               f"(last step {step:.3g})")

    def moduli(self, length):
        """(C11, C12, C44) at ``length`` by the Born sums (module docstring)."""
        if self.cutoff is None and self._power_law:
            raise ValueError("LatticeSum.moduli: full-range moduli need a finite cutoff "
                             "(use a large one; the tail is not carried for the fourth-order sums)")
        R, _ = self._vectors(length)
        r = np.linalg.norm(R, axis=1)
        f = self.form
        rho = np.sum(f.density(r))
        Fp, Fpp = f.embedding(rho, 1), f.embedding(rho, 2)
        w = (0.5 * f.pair(r, 2) + Fp * f.density(r, 2)
             - (0.5 * f.pair(r, 1) + Fp * f.density(r, 1)) / r) / r ** 2
        g = f.density(r, 1) / r

        def c(i, j, k, l):
            return (np.sum(w * R[:, i] * R[:, j] * R[:, k] * R[:, l])
                    + Fpp * np.sum(g * R[:, i] * R[:, j]) * np.sum(g * R[:, k] * R[:, l]))
        omega = self.volume_of(length)
        return tuple(float(c(*idx) / omega) for idx in ((0, 0, 0, 0), (0, 0, 1, 1), (0, 1, 0, 1)))

    def properties(self, guess=None):
        """:class:`LatticeProperties` at the zero-pressure length."""
        length = self.equilibrium(guess)
        moduli = (float("nan"),) * 3 if self.cutoff is None and self._power_law else self.moduli(length)
        c11, c12, _ = moduli
        bulk = (c11 + 2 * c12) / 3 if self.lattice == "fcc" else (c11 + c12) / 2
        return LatticeProperties(self.lattice, self.cutoff, length, self.stretch_energy(length)[0], moduli, bulk)
