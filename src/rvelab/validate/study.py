"""The crystal RVE study behind references 2-4: one relaxed RVE per constraint and size.

For every constraint (D, P, S) and size n the RVE of :mod:`rvelab.validate.crystal_rve`
is relaxed at F = I (its reference state, kept) and then at each load case,
each reached from the relaxed reference along the straight path from I. The
load cases are the Cauchy-Born deformations (:data:`LOAD_CASES`) and the small
strains of the elastic constants (:data:`ELASTIC_STRAINS`).
"""

import time
from dataclasses import dataclass, field

import numpy as np

from rvelab.validate.crystal_rve import CrystalRVE


def rotation(axis, angle):
    """Rotation matrix about ``axis`` by ``angle`` (radians)."""
    k = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * kx + (1 - np.cos(angle)) * kx @ kx


def _shear(g):
    f = np.eye(3)
    f[0, 1] = g
    return f


#: Cauchy-Born deformations of reference 2
LOAD_CASES = {
    "uniaxial 1%": np.diag([1.01, 1.0, 1.0]),
    "shear 5%": _shear(0.05),
    "shear 10%": _shear(0.10),
    "rotated stretch": rotation([1.0, 1.0, 1.0], np.pi / 6) @ np.diag([1.01, 0.995, 1.0]),
}

STRAIN = 1e-4
#: Small strains of reference 3: uniaxial e11 and symmetric shear e12 = e21 = gamma/2, both signs
ELASTIC_STRAINS = {
    "e11+": np.diag([1 + STRAIN, 1.0, 1.0]),
    "e11-": np.diag([1 - STRAIN, 1.0, 1.0]),
    "g12+": np.eye(3) + 0.5 * STRAIN * (np.outer([1, 0, 0], [0, 1, 0]) + np.outer([0, 1, 0], [1, 0, 0])),
    "g12-": np.eye(3) - 0.5 * STRAIN * (np.outer([1, 0, 0], [0, 1, 0]) + np.outer([0, 1, 0], [1, 0, 0])),
}


@dataclass
class SizeResult:
    """Relaxed records of one RVE (one constraint, one size) by load-case name ("I" = reference)."""

    kind: str
    n: int
    natoms: int
    records: dict = field(default_factory=dict)
    wall: float = 0.0

    def unconverged(self, cases=None):
        """Names of the load cases (of ``cases``, default all) whose minimization stopped above ftol."""
        names = self.records if cases is None else cases
        return [k for k in names if not self.records[k].converged]


@dataclass
class CrystalStudy:
    """All :class:`SizeResult` of a study: ``results[kind][n]``."""

    material: object
    a0: float
    results: dict = field(default_factory=dict)

    def sizes(self, kind):
        return sorted(self.results.get(kind, {}))

    def get(self, kind, n):
        return self.results[kind][n]

    @property
    def wall(self):
        return sum(r.wall for by_n in self.results.values() for r in by_n.values())


def run_study(material, a0, sizes, cases=None, log=None, enforce="penalty", counted_once=False):
    """Relax every RVE of ``sizes`` (``{kind: [n, ...]}``) at F = I and at every case.

    Parameters
    ----------
    material : EAMMaterial
    a0 : float
        Lattice constant of the reference lattice, Å (the periodic crystal's equilibrium).
    sizes : dict
        Sizes per constraint, e.g. ``{"D": [3, 4, 5], "P": [3, 4, 5], "S": [4, 5]}``.
    cases : dict, optional
        Load cases by name (default :data:`LOAD_CASES` and :data:`ELASTIC_STRAINS`).
    log : callable, optional
        Called with one line of progress per RVE.
    enforce, counted_once :
        How the constraints are imposed and which pairs count (:class:`CrystalRVE`).
    """
    cases = dict(LOAD_CASES, **ELASTIC_STRAINS) if cases is None else cases
    study = CrystalStudy(material, a0)
    for kind, ns in sizes.items():
        for n in ns:
            t0 = time.perf_counter()
            with CrystalRVE(n, kind, material=material, a=a0, enforce=enforce, counted_once=counted_once) as rve:
                res = SizeResult(kind, n, rve.natoms)
                res.records["I"] = rve.relax(np.eye(3), strict=False)
                for name, F in cases.items():
                    res.records[name] = rve.relax(F, strict=False)
            res.wall = time.perf_counter() - t0
            study.results.setdefault(kind, {})[n] = res
            if log:
                its = sum(r.iterations for r in res.records.values())
                bad = [k for k, r in res.records.items() if not r.converged]
                log(f"  {kind} n = {n:2d}: {res.natoms:5d} atoms, {its:6d} CG iterations, {res.wall:6.1f} s"
                    + (f"; NOT converged: {', '.join(bad)}" if bad else ""))
    return study
