"""The plan of a ``gravity`` scene (:mod:`rvelab.gravity`): its grains, stages, time step and cost."""

import math

from rvelab.preflight.estimate import GRANULAR_STEP, build_seconds, memory_bytes
from rvelab.preflight.limits import check_limits
from rvelab.preflight.plan import ParticleData, Plan, granular_particles
from rvelab.preflight.timestep_checks import check_scene_timestep


def gravity_plan(scene, fail):
    """The :class:`Plan` of a gravity scene, with the time step checked and the run estimated."""
    g, sc, b = scene["gravity"], scene["scene"], scene["build"]
    dt = float(sc["timestep"])
    parts = ParticleData()
    if g["experiment"] == "incline":
        a, b_minor = (float(v) for v in g["semi_axes"])
        n, steps, stages = 2, g["steps"] + g["creep_steps"], 2
        parts.r_min = parts.r_mean = b_minor
        parts.m_min = parts.m_max = float(b["density"]) * math.pi * a * b_minor  # the disc has the same area
        source = f"one ellipse (semi-axes {a:g}, {b_minor:g}) and a disc of its area on a {g['slope']:g} degree plane"
        what = f"drop for {g['steps']} steps, then {g['creep_steps']} at rest"
    else:
        n = int(b["particles"])
        granular_particles(parts, b["radii"], b["density"], ellipses=True)
        steps = g["wall_steps"] + int(round(float(g["times"][-1]) / dt))
        stages = 1 + len(g["times"])
        source = f"{n} ellipses in a column between walls on a plate"
        what = (f"{g['wall_steps']} steps between the walls, then stages at t = "
                f"{', '.join(f'{float(t):g}' for t in g['times'])} after they went")
    plan = Plan(kind=scene.kind, scene_path=str(scene.path), dimension=2, units=sc["units"], timestep=dt,
                constraints=[], rve=source, particles=n, particles_exact=True, load_steps=stages,
                particle_data=parts, path=what)
    check_scene_timestep(scene, plan, fail)
    plan.steps_per_load_step = steps
    plan.relaxation = f"{steps} time steps with the global damping alpha_g = {g['alpha_g']:g} (fix rve/relax)"
    plan.seconds = steps * n * GRANULAR_STEP["ellipse"]
    plan.build_seconds = build_seconds(scene) if g["experiment"] == "heap" else 0.0
    plan.memory = memory_bytes(n, 0, stages)
    check_limits(scene, plan, fail)
    return plan
