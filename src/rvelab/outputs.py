"""The outputs of an rve fix: the one place that knows their columns.

The fix's global vector (RVE 1) and global array (one row per RVE) hold,
0-based: 0-8 Cauchy stress sigma (row-major), 9-17 first Piola-Kirchhoff
stress P, 18 current volume |v|, 19 largest position residual, 20 largest
frame rotation angle (rad), 21 penalty energy, 22-30 the multiplier Lambda of
S (row-major; its support forces are a_q = Lambda A_q; zero under D and P).
Under ``enforce exact`` the penalty energy is zero and the residual round-off.
Stresses are force/area in
LAMMPS units; :func:`to_pressure_units` converts them. Everything else reads
them by name (:class:`RVEOutputs`, :data:`COLUMNS`); the library calls that
fetch them are in :mod:`rvelab.library`.
"""

from dataclasses import dataclass

import numpy as np

OSIGMA, OPK1, OVOL, ORESID, OROT, OENERGY, OLAMBDA, NOUT = 0, 9, 18, 19, 20, 21, 22, 31


#: the named outputs and their columns: (first column, shape of one RVE's value)
COLUMNS = {
    "sigma": (OSIGMA, (3, 3)),
    "P": (OPK1, (3, 3)),
    "volume": (OVOL, ()),
    "residual": (ORESID, ()),
    "rotation": (OROT, ()),
    "penalty_energy": (OENERGY, ()),
    "multiplier": (OLAMBDA, (3, 3)),
}


@dataclass
class RVEOutputs:
    """Homogenized outputs of one RVE, or of K RVEs with a leading axis K.

    Units are LAMMPS's: stresses force/area (multiply by ``nktv2p`` for the
    unit style's pressure unit, :meth:`in_pressure_units`), volume, energy.
    """

    sigma: np.ndarray  # (3, 3) or (K, 3, 3) Cauchy stress, tension positive
    P: np.ndarray  # (3, 3) or (K, 3, 3) first Piola-Kirchhoff stress
    volume: float  # current volume |v| (area in 2D); (K,) for K RVEs
    residual: float  # largest constraint position residual
    rotation: float  # largest frame rotation angle from its target, rad
    energy: float  # penalty energy
    multiplier: np.ndarray = None  # (3, 3) or (K, 3, 3) Lambda of S (a_q = Lambda A_q), zero for D and P

    @classmethod
    def from_row(cls, row):
        """The outputs of one RVE from one row of the fix's array (or its global vector)."""
        return cls.from_array(np.asarray(row, dtype=float)[None, :NOUT], single=True)

    @classmethod
    def from_array(cls, rows, single=False):
        """The outputs of K RVEs from the fix's (K, 31) array; ``single``: drop the axis K (K = 1)."""
        rows = np.asarray(rows, dtype=float)
        k = rows.shape[0]
        named = {}
        for name, (first, shape) in COLUMNS.items():
            size = int(np.prod(shape, dtype=int))
            value = rows[:, first:first + size].reshape((k,) + shape)
            named[name] = (value[0] if shape else float(value[0])) if single else value
        named["energy"] = named.pop("penalty_energy")
        return cls(**named)

    def in_pressure_units(self, nktv2p):
        """The same outputs with sigma and P in the unit style's pressure unit (bar for metal)."""
        from dataclasses import replace

        return replace(self, sigma=self.sigma * nktv2p, P=self.P * nktv2p)


def fix_vector(lmp, fix_id, n=NOUT):
    """The first ``n`` entries of a fix's global vector."""
    from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR

    return np.array([lmp.extract_fix(fix_id, LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR, i) for i in range(n)])


def to_pressure_units(lmp, stress):
    """Convert force/area to the unit style's pressure unit (bar for metal, atm for real)."""
    return np.asarray(stress) * lmp.extract_global("nktv2p")


def stress_from_pressure(lmp, p6):
    """Cauchy stress (3, 3), tension positive, force/area, from a LAMMPS pressure tensor.

    ``p6`` is the 6-vector (xx, yy, zz, xy, xz, yz) of ``compute pressure`` in the
    unit style's pressure units (bar for metal); the stress is ``-p / nktv2p``.
    Multiply by the volume for the virial sum of r (x) f (energy units, with the
    opposite sign).
    """
    xx, yy, zz, xy, xz, yz = np.asarray(p6, dtype=float)[:6]
    return -np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]) / lmp.extract_global("nktv2p")
