"""The quasi-static path floor of an FE² load step: every RVE strained once along its own path.

With ``cap`` the largest change of an RVE's F per micro step that keeps the
granular RVE quasi-static, an RVE whose F moves by ΔF between the converged
states that begin and end a load step needs at least max_ij |ΔF_ij| / cap
micro steps; the path floor of the load step is their sum over the RVEs.
The FE² micro steps of the step over that floor (``path_floor_ratio``) say
how often the macro iteration spends the slow micro work it cannot avoid.

The cap is the run's ``[coupling] strain_rate``; a run without one is
measured against the cap an inertial number I = γ̇ d̄ √(ρ/p) of 10⁻³ gives
for the reference RVE: cap = I Δt √(p/ρ) / d̄, with d̄ the mean grain
diameter, ρ the grains' density and p the reference RVE's mean pressure (the
jamming pressure). It is one number per run, so an RVE that has lost all its
stress does not make it zero. Load step 0 (ΔF = 0) has a floor of 0.

Unlike the relaxation floor (:mod:`rvelab.fe2.floor`, ``measure_floor``),
this costs no micro work: it is read off the F the run already has.
"""

from dataclasses import dataclass

import numpy as np

#: the inertial number of the cap of a run without [coupling] strain_rate
INERTIAL_NUMBER = 1e-3


@dataclass(frozen=True)
class PathCap:
    """The largest change of an RVE's F per micro step the path floor allows, and where it comes from."""

    cap: float  # per micro step; nan when it cannot be known (a reference RVE without pressure)
    source: str  # one line: "[coupling] strain_rate" or the inertial number and the data it used


def path_cap(strain_rate, timestep, mean_diameter, density, pressure):
    """The :class:`PathCap` of a run: ``strain_rate`` if > 0, else the cap of I = 10⁻³ (module doc)."""
    if strain_rate > 0:
        return PathCap(float(strain_rate), "[coupling] strain_rate")
    if not (pressure > 0 and density > 0 and mean_diameter > 0):
        return PathCap(float("nan"), f"none: the reference RVE's mean pressure is {pressure:.6g} (an inertial "
                                     f"number needs p > 0) and the scene has no [coupling] strain_rate")
    cap = INERTIAL_NUMBER * float(timestep) * np.sqrt(pressure / density) / mean_diameter
    return PathCap(float(cap), f"inertial number {INERTIAL_NUMBER:g} of the reference RVE: mean grain diameter "
                               f"{mean_diameter:.6g}, grain density {density:.6g}, mean pressure {pressure:.6g}, "
                               f"time step {timestep:.6g}")


def rve_path_floor(F_start, F_end, cap):
    """max_ij |ΔF_ij| / ``cap`` of every RVE (npoints,), for F (npoints, 3, 3) at the step's two ends."""
    change = np.abs(np.asarray(F_end, dtype=float) - np.asarray(F_start, dtype=float))
    return change.reshape(len(change), -1).max(axis=1) / cap
