"""Explicit-integration stability of stiff contacts, and deformations too extreme to drive.

Velocity Verlet is stable for a linear mode only if ``omega dt < 2``, and under
Cundall's local damping only if ``omega dt < 2 / sqrt(1 + cundall)``
(:func:`stable_omega_dt`). The rve fixes check their own penalty modes
(``rve_fix_common.rst``); this module does the same for Hertzian contacts,
whose stiffness grows with the overlap, and checks a prescribed F before it is
handed to a fix.

When to use what
----------------
* :func:`check_deformation` refuses an F that no RVE can be driven to in one
  affine step; the scene checks hold every load-path increment to it
  (:func:`rvelab.loadpath.check_increments`), and
  :class:`rvelab.validate.crystal_rve.CrystalRVE` calls it before every
  relaxation; a driver of its own should too.
* The Hertz functions choose the time step of a granular scene: the scene
  checks (:mod:`rvelab.check`) refuse ``[scene] timestep`` above the critical
  step of a Hertz contact of the smallest particles at an overlap of 2 % of
  their radius, a quasi-static bound (impacts and larger overlaps are known
  only while the packing runs; the fixes' stability guard covers only their
  penalty modes). For a hand-written deck use :func:`check_timestep` with :func:`hertz_stiffness` at
  the largest overlap you expect for a quasi-static packing, and
  :func:`check_hertz_timestep` (or :func:`hertz_critical_timestep`) with the
  largest relative speed for impacts; take ``E*``, ``R*`` and ``m*`` of the
  smallest particles (:func:`effective_modulus`, :func:`effective`). For
  ``pair_style granular`` ``hertz k_n`` (force ``k_n sqrt(R* d) d``) use
  ``E* = 0.75 k_n``. ``tests/test_extreme_hertz.py`` checks the formulas
  against LAMMPS's own ``hertz/material`` contact and shows a pressed contact
  blowing up within a few dozen steps at 1.1 times the critical step.

Example: the default scene (E = 1e4, nu = 0.3, smallest radius 0.8, density
1, ``lj`` units) at an overlap of 2 % of the smallest radius::

    E = effective_modulus(1e4, 0.3)                      # 5494.5
    R = effective(0.8, 0.8)                              # 0.4
    m = effective(4 / 3 * math.pi * 0.8 ** 3, 4 / 3 * math.pi * 0.8 ** 3)
    check_timestep(2e-3, hertz_stiffness(0.016, E, R), m)   # omega dt = 0.057: far below 2

Hertz (normal, no damping), with effective modulus ``E*``, radius ``R*`` and
mass ``m*``:

* force ``f = (4/3) E* sqrt(R*) d^(3/2)``, tangent stiffness ``k = 2 E* sqrt(R* d)``;
* impact at speed ``v``: largest overlap ``d_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5)``,
  contact time ``t_c = 2.9432 d_max / v`` (Johnson, *Contact Mechanics*, 11.2);
* at ``d_max`` the contact is stiffest, ``omega_max^2 = k(d_max)/m* = (15/8) v^2/d_max^2``,
  so ``dt_crit = 2/omega_max = 1.4606 d_max / v = 0.4963 t_c``: an explicit step
  longer than about half the contact time is unstable at the peak of the impact.
"""

import math

import numpy as np

from rvelab.errors import StabilityError

#: t_c = HERTZ_TIME * d_max / v: 2 int_0^1 dx / sqrt(1 - x^(5/2))
HERTZ_TIME = 2.0 * math.sqrt(math.pi) * math.gamma(0.4) / (2.5 * math.gamma(0.9))


def effective_modulus(E1, nu1, E2=None, nu2=None):
    """``E* = 1 / ((1 - nu1^2)/E1 + (1 - nu2^2)/E2)`` (same material if E2 is None)."""
    E2 = E1 if E2 is None else E2
    nu2 = nu1 if nu2 is None else nu2
    return 1.0 / ((1.0 - nu1 ** 2) / E1 + (1.0 - nu2 ** 2) / E2)


def effective(a, b):
    """``a b / (a + b)`` (effective radius or mass; ``b = inf`` for a wall or a fixed particle)."""
    return a if math.isinf(b) else a * b / (a + b)


def hertz_force(overlap, E_eff, R_eff):
    """Normal Hertz force at ``overlap`` (force units)."""
    return 4.0 / 3.0 * E_eff * math.sqrt(R_eff) * overlap ** 1.5


def hertz_stiffness(overlap, E_eff, R_eff):
    """Tangent normal stiffness ``df/dd = 2 E* sqrt(R* d)`` at ``overlap``."""
    return 2.0 * E_eff * math.sqrt(R_eff * overlap)


def hertz_max_overlap(speed, E_eff, R_eff, m_eff):
    """Largest overlap of an undamped head-on impact at relative ``speed``."""
    return (15.0 * m_eff * speed ** 2 / (16.0 * E_eff * math.sqrt(R_eff))) ** 0.4


def hertz_contact_time(speed, E_eff, R_eff, m_eff):
    """Duration of an undamped Hertzian impact at relative ``speed``."""
    return HERTZ_TIME * hertz_max_overlap(speed, E_eff, R_eff, m_eff) / speed


def stable_omega_dt(cundall=0.0):
    """The largest stable ``omega dt`` of a linear mode under velocity Verlet with Cundall's local
    damping (``fix damping/cundall``, coefficient ``cundall``; 0: none): ``2 / sqrt(1 + cundall)``.

    The damping force ``-cundall |f| sign(v)`` adds ``cundall f`` to the restoring force while a
    particle moves away from rest, so over that half of the cycle the mode is ``1 + cundall`` times
    stiffer, and its growing solution sets the limit: 1.534 at the default 0.7
    (tests/test_stability_guard.py: a spring at 0.99 and 1.01 of it). The thesis's integrator
    (``fix rve/relax``, damping implicit) keeps 2.
    """
    return 2.0 / math.sqrt(1.0 + cundall)


def relax_omega_dt(relax):
    """:func:`stable_omega_dt` of a scene's ``[relax]`` section (a dict; None: no relaxation, 2)."""
    if relax and relax.get("method") == "cundall":
        return stable_omega_dt(float(relax["cundall"]))
    return 2.0


def relax_damping_note(relax):
    """How a ``[relax]`` section lowers the stable ``omega dt``, for messages ('' if it does not)."""
    if relax and relax.get("method") == "cundall":
        return (f" under [relax] method = \"cundall\" (cundall = {float(relax['cundall']):g}: stable only for "
                f"omega dt < {relax_omega_dt(relax):.4g} = 2 / sqrt(1 + cundall))")
    return ""


def critical_timestep(stiffness, mass):
    """Largest stable velocity-Verlet step ``2 sqrt(m/k)`` of a linear spring."""
    return 2.0 * math.sqrt(mass / stiffness)


def hertz_critical_timestep(speed, E_eff, R_eff, m_eff):
    """``2/omega`` at the stiffest moment of an impact at ``speed`` (= 0.4963 x contact time)."""
    d = hertz_max_overlap(speed, E_eff, R_eff, m_eff)
    return critical_timestep(hertz_stiffness(d, E_eff, R_eff), m_eff)


def check_timestep(dt, stiffness, mass, what="contact", margin=1.0):
    """Raise :class:`StabilityError` if ``omega dt >= 2 margin`` for ``omega^2 = stiffness/mass``.

    Returns ``omega dt`` otherwise. The message names the mode, ``omega dt`` and
    the largest stable time step.
    """
    omega_dt = math.sqrt(stiffness / mass) * dt
    if not omega_dt < 2.0 * margin:
        raise StabilityError(
            f"{what}: time step {dt:.6g} is unstable: omega*dt = {omega_dt:.4g} >= {2.0 * margin:g} "
            f"(stiffness {stiffness:.6g}, mass {mass:.6g}); the largest stable time step is "
            f"{margin * critical_timestep(stiffness, mass):.6g}")
    return omega_dt


def check_hertz_timestep(dt, speed, E_eff, R_eff, m_eff, margin=1.0):
    """:func:`check_timestep` at the stiffest moment of a Hertzian impact at ``speed``."""
    d = hertz_max_overlap(speed, E_eff, R_eff, m_eff)
    t_c = hertz_contact_time(speed, E_eff, R_eff, m_eff)
    return check_timestep(dt, hertz_stiffness(d, E_eff, R_eff), m_eff,
                          f"Hertz contact at impact speed {speed:.6g} (contact time {t_c:.6g}, largest "
                          f"overlap {d:.6g})", margin)


def check_deformation(F, min_stretch=0.5, max_stretch=2.0, where="F"):
    """Refuse a deformation gradient that no RVE can be driven to in one step.

    The rve fixes refuse only det F <= 0 and det F below their min_det
    (default 0.01). A smaller principal stretch than
    ``min_stretch`` (default 0.5) or a larger one than ``max_stretch`` (2) maps
    nearest neighbours inside each other's cores or out of each other's
    cutoff in one affine remap: interaction energies are then enormous or
    zero, and the relaxation from such a state says nothing. Drive such
    deformations in increments instead.

    Returns the principal stretches (ascending); raises :class:`StabilityError` naming
    det F, the offending stretch and its direction.
    """
    F = np.asarray(F, dtype=float)
    if F.shape != (3, 3) or not np.all(np.isfinite(F)):
        raise StabilityError(f"{where}: F must be a finite 3 x 3 matrix, got {F.tolist()}")
    det = float(np.linalg.det(F))
    if not det > 0:
        raise StabilityError(f"{where}: det F must be > 0, got {det:.6g}")
    u, s, vt = np.linalg.svd(F)
    lo, hi = s.min(), s.max()
    if lo < min_stretch or hi > max_stretch:
        k = int(np.argmin(s)) if lo < min_stretch else int(np.argmax(s))
        word = "smallest" if lo < min_stretch else "largest"
        limit = min_stretch if lo < min_stretch else max_stretch
        raise StabilityError(
            f"{where}: det F = {det:.6g}; the {word} principal stretch {s[k]:.6g} (reference direction "
            f"{np.round(vt[k], 4).tolist()}) is beyond the limit {limit:g}: one affine step would put "
            f"neighbours {'inside each other' if lo < min_stretch else 'out of range'}; "
            "apply it in increments")
    return np.sort(s)
