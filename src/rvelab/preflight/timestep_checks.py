"""The time step against the stiffest contact or bond, and given penalties against the time step.

A time step above the critical one of two of the smallest particles in
contact (granular) or of the fastest lattice vibration (atomistic) is refused
before the run, and so is a given penalty that is surely too stiff for it
(the fixes' stability guard refuses the rest). The formulas are
:mod:`rvelab.stability`'s.
"""

import math

import numpy as np

from rvelab.scene_rules import show
from rvelab.stability import relax_damping_note, relax_omega_dt

#: Hertz contacts are checked at this overlap, relative to the smallest radius (rvelab.stability's example)
HERTZ_OVERLAP = 0.02
#: an upper bound of the phonon frequencies of metals (Debye temperatures below 1500 K: < 31 THz), 1/ps
METAL_OMEGA_MAX = 2 * math.pi * 30.0
#: (force/length)/mass -> 1/time^2 of each unit style (metal: eV/A^2/amu in 1/ps^2; real: kcal/mol/A^2/(g/mol)
#: in 1/fs^2)
SPRING_UNITS = {"lj": 1.0, "metal": 9648.533, "real": 4.184e-4, "si": 1.0}


def check_scene_timestep(scene, plan, fail):
    """Refuse a time step above the critical one of the stiffest contact (granular) or bond (atomistic)."""
    dt = plan.timestep
    parts = plan.particle_data
    if scene.kind in ("granular", "fe2", "gravity"):
        if not (parts.m_min > 0 and parts.r_min > 0):
            plan.notes.append("time step not checked: no radii and masses in the data file")
            return
        crit, what = contact_critical_timestep(scene["contact"], parts.r_min, parts.m_min, parts.r_mean)
        key = "[contact] " + ("normal_stiffness, tangential_stiffness" if scene["contact"]["model"] == "hooke"
                              or scene["contact"]["normal_stiffness"] > 0 else "youngs_modulus")
    else:
        crit, what = bond_critical_timestep(scene["potential"], parts.m_min, plan.units)
        key = "[potential] coeffs" if scene["potential"]["style"] != "eam/alloy" else "[potential] file"
        if crit is None:
            plan.notes.append("time step not checked: no atom mass in the data file")
            return
    relax = _relax(scene)
    crit *= relax_omega_dt(relax) / 2.0
    plan.critical_timestep, plan.stiffest = crit, what + relax_damping_note(relax)
    if not dt < crit:
        fail(f"[scene] timestep = {show(scene['scene']['timestep'])} is above the largest stable time step "
             f"{crit:.3g} of {plan.stiffest}: explicit steps would blow up; use a timestep below {crit:.3g} "
             f"(or softer {key})")


def _relax(scene):
    """The scene's [relax] section, or None (its damping lowers the stable omega dt)."""
    return scene["relax"] if scene.kind == "granular" and scene.has("relax") else None


def contact_critical_timestep(contact, r_min, m_min, r_mean):
    """Largest stable velocity-Verlet step of two of the smallest particles in contact, and the mode.

    Normal and tangential springs (the tangential one with the particles'
    rotations: ``omega^2 = 3.5 k_t / m*``, solid spheres); Hertz contacts at
    an overlap of :data:`HERTZ_OVERLAP` of the smallest radius. A particle with
    more contacts is stiffer still, so a step above this one is surely unstable.
    """
    from rvelab.stability import critical_timestep, effective, effective_modulus, hertz_stiffness

    m_eff = effective(m_min, m_min)
    r_eff = effective(r_min, r_min)
    if contact["model"] == "ellipse":
        # the tangential spring with the grains' rotation: 1/m + a^2/I <= 5/m for an ellipse
        # (I = m (a^2 + b^2)/4, lever arm up to a); the normal law at 2 % overlap
        cp, kt = float(contact["normal_stiffness"]), float(contact["tangential_stiffness"])
        kn = cp if contact["measure"] == "depth" else cp * 2 * math.sqrt(2 * r_min * HERTZ_OVERLAP * r_min) / (4 * r_min)
        where = (f"an ellipse contact of the smallest grains (k_n = {kn:.4g}, k_t = {kt:g}, m* = {m_eff:.4g}, "
                 f"omega^2 = 5 k_t / m* with rotations)")
        return critical_timestep(max(kn, 5.0 * kt), m_eff), where
    if contact["model"] == "hooke":
        kn, kt = float(contact["normal_stiffness"]), float(contact["tangential_stiffness"])
        where = f"a hooke contact of the smallest particles (k_n = {kn:g}, k_t = {kt:g}, m* = {m_eff:.4g})"
    else:
        d = HERTZ_OVERLAP * r_min
        if contact["normal_stiffness"] > 0:  # the thesis's c_p, as models.contact_commands maps it
            e_eff = 0.75 * contact["normal_stiffness"] / math.sqrt(0.5 * r_mean)
            kn, kt = hertz_stiffness(d, e_eff, r_eff), float(contact["tangential_stiffness"])
        else:
            e, nu = float(contact["youngs_modulus"]), float(contact["poisson"])
            e_eff = effective_modulus(e, nu)
            g_eff = 1.0 / (2 * 2 * (2 - nu) * (1 + nu) / e)  # G* of two equal spheres, G = E / (2 (1 + nu))
            kn = hertz_stiffness(d, e_eff, r_eff)
            kt = 8 * g_eff * math.sqrt(r_eff * d)  # Mindlin
        where = (f"a Hertz contact of the smallest particles at an overlap of {HERTZ_OVERLAP:.0%} of their "
                 f"radius (k_n = {kn:.4g}, k_t = {kt:.4g}, m* = {m_eff:.4g})")
    k = max(kn, 3.5 * kt)
    return critical_timestep(k, m_eff), where


def bond_critical_timestep(potential, mass, units):
    """Largest stable step of the stiffest lattice vibration, and the mode (None if no mass is known).

    morse and lj/cut: the nearest-neighbour spring ``k`` at the potential's
    minimum, fastest lattice mode ``omega^2 <= 2 z / d k / m`` (fcc: 8 k/m,
    triangular: 6 k/m); eam/alloy (metal units): ``omega <=`` :data:`METAL_OMEGA_MAX`.
    """
    style = potential["style"]
    if style == "eam/alloy":
        return 2.0 / METAL_OMEGA_MAX, "the fastest lattice vibration of a metal (below 30 THz)"
    if not mass > 0:
        return None, ""
    c = [float(x) for x in potential["coeffs"]]
    if style == "morse":
        d0, alpha, _ = c
        k = 2 * d0 * alpha ** 2
    else:
        eps, sigma = c
        k = 36 * 2 ** (2 / 3) * eps / sigma ** 2  # V'' at r = 2^(1/6) sigma
    omega2 = 8 * k / mass * SPRING_UNITS.get(units, 1.0)
    return 2 / math.sqrt(omega2), (f"the fastest lattice vibration of the {style} crystal (bond stiffness "
                                   f"{k:.4g}, mass {mass:g}, omega^2 = 8 k/m)")


def check_scene_penalties(scene, plan, fail):
    """Refuse a given penalty that is surely too stiff for the time step (the fixes' guard refuses the rest).

    D: every frame atom's spring has ``omega^2 = eps_f / m``; P: a linked pair
    ``2 eps_f / m``. Even the heaviest particle is then unstable when
    ``eps_f >= L^2 m_max / (c dt^2)`` (c = 1, 2; L = 2, or less under Cundall's damping,
    :func:`rvelab.stability.relax_omega_dt`).
    """
    if not scene.has("constraints"):
        return
    m_max = plan.particle_data.m_max
    if not m_max > 0:
        return
    dt = plan.timestep
    relax = _relax(scene)
    top, damped = relax_omega_dt(relax), relax_damping_note(relax)
    if scene.kind == "atomistic":
        dt2 = dt ** 2 * SPRING_UNITS.get(plan.units, 1.0)
    else:
        dt2 = dt ** 2
    for c, factor in (("D", 1.0), ("P", 2.0)):
        pen = scene["constraints"][f"penalty_{c}"]
        if c in plan.constraints and pen:
            limit = top ** 2 * m_max / (factor * dt2)
            if not pen[0] < limit:
                fail(f"[constraints] penalty_{c} = {pen}: eps_f = {pen[0]:g} is too stiff for the time step "
                     f"{dt:g}{damped} even for the heaviest particle (mass {m_max:.4g}): omega*dt >= {top:.4g}; "
                     f"the largest stable eps_f is below {limit:.4g} (leave penalty_{c} out to have the fix "
                     f"choose one)")
    parts = plan.particle_data
    pen = scene["constraints"]["penalty_S"]
    if "S" in plan.constraints and pen and parts.frame_masses is not None and parts.frame.area is not None:
        # the traction mode of the fix's guard: the largest eigenvalue of sum_q A_q (x) A_q / m_q
        a = parts.frame.area
        lam = float(np.linalg.eigvalsh((a / parts.frame_masses[:, None]).T @ a).max())
        limit = top ** 2 / (lam * dt2) if lam > 0 else math.inf
        # an atomistic frame's area vectors are recomputed after the free relaxation: refuse with a margin
        sure = 1.1 * limit if scene.kind == "atomistic" else limit
        if not pen[0] < sure:
            fail(f"[constraints] penalty_S = {pen}: eps_f = {pen[0]:g} is too stiff for the time step {dt:g}"
                 f"{damped}: the traction mode of [build] frame (sum of A_q A_q / m_q) has omega*dt >= {top:.4g}; "
                 f"the largest stable eps_f is about {limit:.4g} (leave penalty_S out to have the fix choose one)")
