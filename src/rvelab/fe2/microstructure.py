"""The reference RVE of an FE² run: built, jammed and probed once, copied to every sampling point.

A builder packing is at zero pressure, below jamming; a macro problem would
first have to squeeze every RVE until its contacts carry load. So the packing
is compressed isotropically by ``jam_strain`` (or by the strain that gives it
the mean pressure ``jam_pressure``) under the periodic constraint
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

from rvelab.errors import RVEError
from rvelab.fe2.comm import SerialComm
from rvelab.fe2.farm import RVEFarm

PROBE = 1e-3


@dataclass
class Reference:
    rve: object  # rvelab.builders.rve.RVE, jammed, F = 1
    modulus: float  # largest secant modulus of the probes
    P0: np.ndarray  # (3, 3) first Piola-Kirchhoff stress of the relaxed reference
    tangent: dict = None  # probed secant moduli dP_ij/dF_kl: "1111", "2211" (uniaxial), "1212", "2112" (shear)


def _jammed(rve, micro, strain, work, prefix="jam"):
    """``rve`` compressed isotropically by ``strain``, relaxed, and made the reference (F = 1) of a new RVE."""
    from rvelab.builders.surface import rereferenced

    farm = RVEFarm(rve, 1, micro, work, SerialComm(), 1, prefix=prefix)
    try:
        farm.set_F(np.diag([1 - strain, 1 - strain, 1.0])[None])
        farm.relax()
        x = farm.positions([0])[0]
    finally:
        farm.close()
    pos = np.zeros((rve.natoms, 3))
    pos[:, :2] = x
    cell = None if rve.cell is None else np.asarray(rve.cell) @ np.diag([1 - strain, 1 - strain, 1.0])
    return replace(rve, positions=pos, frame=rereferenced(copy.deepcopy(rve.frame), pos), cell=cell,
                   info=dict(rve.info, jam_strain=strain))


def mean_pressure(P):
    """-(P11 + P22) / 2 of a (3, 3) stress: compression positive."""
    return -0.5 * (P[0, 0] + P[1, 1])


def _relaxed_pressure(jammed, micro, work, prefix):
    """The mean pressure of ``jammed`` relaxed at F = 1, as the probes' unprobed RVE is (P0)."""
    farm = RVEFarm(jammed, 1, micro, work, SerialComm(), 1, prefix=prefix)
    try:
        farm.relax()
        return mean_pressure(farm.first_piola()[0])
    finally:
        farm.close()


def jammed_to_pressure(rve, micro, pressure, work, rtol=0.01, max_jams=16):
    """``rve`` jammed by the isotropic strain that gives its reference the mean pressure ``pressure``
    (:func:`mean_pressure` of P0, relative ``rtol``): the strain grows fourfold from 1e-4 until the pressure
    is bracketed, then secants in the bracket (past its jamming point a packing's pressure grows about
    linearly with the strain)."""
    lo, hi, p_lo, p_hi = 0.0, None, 0.0, None
    strain = 1e-4
    for n in range(max_jams):
        jammed = _jammed(rve, micro, strain, work, prefix=f"jam-search-{n}")
        p = _relaxed_pressure(jammed, micro, work, prefix=f"jam-pressure-{n}")
        if abs(p - pressure) <= rtol * pressure:
            return jammed
        if p < pressure:
            lo, p_lo = strain, p
        else:
            hi, p_hi = strain, p
        if hi is None:
            strain *= 4.0
        else:  # secant in the bracket, kept inside it
            t = (pressure - p_lo) / (p_hi - p_lo) if p_hi > p_lo else 0.5
            strain = lo + min(max(t, 0.05), 0.95) * (hi - lo)
        if strain >= 0.5:
            break
    raise RVEError(f"fe2 reference: no jam strain below 0.5 gives the RVE the mean pressure {pressure:.6g} "
                   f"within {rtol:.0%} in {max_jams} jams (last: strain {strain:.4g}, pressure {p:.6g}); lower "
                   f"[micro] jam_pressure or give jam_strain instead")


def jammed_reference(rve, micro, jam_strain, work, jam_pressure=0.0):
    """Jam ``rve`` (one RVE, 2D discs or ellipses) and probe it; serial, on the calling process. With
    ``jam_pressure`` > 0 the jam strain is the one that gives P0 that mean pressure (:func:`jammed_to_pressure`)."""
    work = Path(work)
    work.mkdir(parents=True, exist_ok=True)
    if jam_pressure > 0:
        jammed = jammed_to_pressure(rve, micro, jam_pressure, work)
    else:
        jammed = _jammed(rve, micro, jam_strain, work)
    jammed.info["jam_pressure"] = jam_pressure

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
