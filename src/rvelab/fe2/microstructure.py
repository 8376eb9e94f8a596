"""The reference RVE of an FE² run: built, jammed and probed once, copied to every sampling point.

A builder packing is at zero pressure, below jamming; a macro problem would
first have to squeeze every RVE until its contacts carry load. So the packing
is compressed isotropically by ``jam_strain`` under the periodic constraint
and relaxed to rest, and that jammed state (with its residual pressure, which
is divergence-free and so in equilibrium in the macro interior) becomes the
reference F = 1 (frame re-referenced). Two small probes of it (uniaxial and
shear, 1e-3) give the largest secant modulus |dP| / |dF|, the first estimate
of the macro stability limit, and the moduli of the quasi-Newton scheme's
elastic preconditioner.
"""

import copy
import pickle
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from rvelab.fe2.comm import SerialComm
from rvelab.fe2.farm import RVEFarm

PROBE = 1e-3


@dataclass
class Reference:
    rve: object  # rvelab.builders.rve.RVE, jammed, F = 1
    modulus: float  # largest secant modulus of the probes
    P0: np.ndarray  # (3, 3) first Piola-Kirchhoff stress of the relaxed reference
    tangent: dict = None  # probed secant moduli dP_ij/dF_kl: "1111", "2211" (uniaxial), "1212", "2112" (shear)


def jammed_reference(rve, micro, jam_strain, work):
    """Jam ``rve`` (one RVE, 2D discs) and probe it; serial, on the calling process."""
    from rvelab.builders.surface import rereferenced

    work = Path(work)
    work.mkdir(parents=True, exist_ok=True)
    farm = RVEFarm(rve, 1, micro, work, SerialComm(), 1, prefix="jam")
    try:
        farm.set_F(np.diag([1 - jam_strain, 1 - jam_strain, 1.0])[None])
        farm.relax()
        x = farm.positions([0])[0]
    finally:
        farm.close()
    pos = np.zeros((rve.natoms, 3))
    pos[:, :2] = x
    cell = None if rve.cell is None else np.asarray(rve.cell) @ np.diag([1 - jam_strain, 1 - jam_strain, 1.0])
    info = dict(rve.info, jam_strain=jam_strain)
    jammed = replace(rve, positions=pos, frame=rereferenced(copy.deepcopy(rve.frame), pos), cell=cell,
                     info=info)

    farm = RVEFarm(jammed, 3, micro, work, SerialComm(), 3, prefix="probe")
    try:
        F = np.stack([np.eye(3)] * 3)
        F[1, 0, 0] += PROBE
        F[2, 0, 1] += PROBE
        farm.set_F(F)
        farm.relax()
        P = farm.first_piola()
    finally:
        farm.close()
    dP = np.linalg.norm((P[1:] - P[0]).reshape(2, -1), axis=1)
    tangent = {"1111": (P[1, 0, 0] - P[0, 0, 0]) / PROBE, "2211": (P[1, 1, 1] - P[0, 1, 1]) / PROBE,
               "1212": (P[2, 0, 1] - P[0, 0, 1]) / PROBE, "2112": (P[2, 1, 0] - P[0, 1, 0]) / PROBE}
    return Reference(rve=jammed, modulus=float(dP.max() / PROBE), P0=P[0],
                     tangent={k: float(v) for k, v in tangent.items()})


def save(ref, work):
    """Keep the reference for a resumed run (exact: positions and frame as pickled arrays)."""
    with open(Path(work) / "reference.pickle", "wb") as f:
        pickle.dump(ref, f)


def load(work):
    """The reference saved by :func:`save`."""
    with open(Path(work) / "reference.pickle", "rb") as f:
        return pickle.load(f)
