"""Read the outputs of an rve fix into numpy (the one place that knows the indices).

The fix's global vector (RVE 1) and global array (one row per RVE) hold,
0-based: 0-8 Cauchy stress sigma (row-major), 9-17 first Piola-Kirchhoff
stress P, 18 current volume |v|, 19 largest position residual, 20 largest
frame rotation angle (rad), 21 penalty energy. Stresses are force/area in
LAMMPS units; :func:`to_pressure_units` converts them.
"""

from dataclasses import dataclass

import numpy as np

OSIGMA, OPK1, OVOL, ORESID, OROT, OENERGY, NOUT = 0, 9, 18, 19, 20, 21, 22


@dataclass
class RVEOutputs:
    """Homogenized outputs of one RVE (LAMMPS force/area, volume, energy units)."""

    sigma: np.ndarray  # (3, 3) Cauchy stress, tension positive
    P: np.ndarray  # (3, 3) first Piola-Kirchhoff stress
    volume: float  # current volume |v| (area in 2D)
    residual: float  # largest constraint position residual
    rotation: float  # largest frame rotation angle from its target, rad
    energy: float  # penalty energy

    @classmethod
    def from_row(cls, row):
        row = np.asarray(row, dtype=float)
        return cls(
            sigma=row[OSIGMA : OSIGMA + 9].reshape(3, 3),
            P=row[OPK1 : OPK1 + 9].reshape(3, 3),
            volume=float(row[OVOL]),
            residual=float(row[ORESID]),
            rotation=float(row[OROT]),
            energy=float(row[OENERGY]),
        )


def fix_vector(lmp, fix_id, n=NOUT):
    """The first ``n`` entries of a fix's global vector."""
    from lammps import LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR

    return np.array([lmp.extract_fix(fix_id, LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR, i) for i in range(n)])


def rve_outputs(lmp, fix_id, rve=0):
    """:class:`RVEOutputs` of RVE ``rve`` (0-based) of fix ``fix_id``, read in one library call."""
    from rvelab.library import output_array

    return RVEOutputs.from_row(output_array(lmp, fix_id)[rve])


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
