"""Every check a scene gets before a run, and an estimate of what the run costs (``rvelab check SCENE``).

The entry points, all without LAMMPS, without building an RVE and without
the optional extras:

* :func:`preflight` (called by :func:`rvelab.scene.load_scene`): the files a
  scene names (data, frame, load table, potential), the load path with its
  per-step stretch limit, the time step against the stiffest contact or bond,
  and the size and run-time estimate with its refusal above
  ``[scene] max_memory_gb`` (default half of this machine's memory) and
  ``[scene] max_hours`` (default 24);
* :func:`describe`: what ``rvelab check`` prints (:func:`report`: for a loaded scene).

The parts live in :mod:`rvelab.preflight` (the plan, the data files, the
time-step checks, the estimate and the limits); the value rules of the scene
keys in :mod:`rvelab.scene_rules`.
"""

import math

from rvelab.errors import SetupError
from rvelab.preflight.estimate import atomistic_cost, granular_cost
from rvelab.durations import rough as clock
from rvelab.preflight.limits import check_limits, cores
from rvelab.preflight.plan import Plan, fe2_plan, path_plan, rve_plan
from rvelab.preflight.timestep_checks import check_scene_penalties, check_scene_timestep

__all__ = ["preflight", "describe", "report", "Plan"]


def preflight(scene):
    """Every check of ``scene`` that needs its files or an estimate; returns its :class:`Plan`.

    Raises :class:`SetupError` naming the file, the section, the key, the value
    and what is allowed: a missing or unreadable data, frame, table or potential
    file; a load step beyond the stretch limit; a time step above the critical
    one of the stiffest contact or bond; a run whose estimated memory or run
    time is above the limits (``[scene] max_memory_gb``, ``[scene] max_hours``).
    Runs no LAMMPS and builds nothing.
    """
    fail = _failer(scene.path)
    if scene.kind == "gravity":
        from rvelab.preflight.gravity_plan import gravity_plan

        return gravity_plan(scene, fail)
    plan = rve_plan(scene, fail)
    check_scene_timestep(scene, plan, fail)
    check_scene_penalties(scene, plan, fail)
    if scene.kind == "fe2":
        fe2_plan(scene, plan, fail)
    else:
        from rvelab.loadpath import count_steps

        plan.load_steps = count_steps(scene["load"], scene.path, scene.resolve) + 1
        if scene.kind == "atomistic":
            atomistic_cost(scene, plan, fail)
        else:
            granular_cost(scene, plan)
    check_limits(scene, plan, fail)  # before a huge load path is built
    if scene.kind != "fe2":
        path_plan(scene, plan, fail)
    return plan


def _failer(path):
    def fail(msg):
        raise SetupError(f"scene {path}: {msg}")
    return fail


# == rvelab check ==================================================================================
def describe(scene, plan):
    """The lines ``rvelab check`` prints: what the run would do and its estimate."""
    cons = ", ".join(plan.constraints)
    n = f"{plan.particles}" if plan.particles_exact else f"about {plan.particles}"
    lines = [f"scene {scene.path}: ok",
             f"  kind         {plan.kind}, {plan.dimension}D, {plan.units} units, time step {plan.timestep:g}"]
    if math.isfinite(plan.critical_timestep):
        lines.append(f"  stability    largest stable time step {plan.critical_timestep:.3g} "
                     f"({plan.timestep / plan.critical_timestep:.2g} of it): {plan.stiffest}")
    lines.append(f"  RVE          {plan.rve}; {n} particles per RVE")
    if scene.kind == "fe2":
        lines.append(f"  macro        {plan.path}")
        lines.append(f"  constraint   P at every sampling point, on {cores(plan)}")
    elif scene.kind == "gravity":
        lines.append(f"  experiment   {scene['gravity']['experiment']}: {plan.path} ({plan.load_steps} stages)")
    else:
        lines.append(f"  constraints  {cons} (one after the other, one result group each)")
        lo, hi = plan.stretch
        lines.append(f"  load path    {plan.path}; {plan.load_steps} load steps per constraint (F = 1 "
                     f"included); principal stretches per step within {lo:.4g} .. {hi:.4g} (limit 0.5 .. 2)")
    lines.append(f"  relaxation   {plan.relaxation}")
    build = f", {clock(plan.build_seconds)} of it building the RVE" if plan.build_seconds else ""
    lines.append(f"  estimate     memory {plan.memory / 1e9:.2g} GB (limit {plan.memory_limit / 1e9:.3g} GB), "
                 f"run time {clock(plan.seconds + plan.build_seconds)} on {cores(plan)}{build} "
                 f"(limit {plan.hours_limit:g} h); a rough bound")
    lines += [f"  note         {note}" for note in plan.notes]
    return lines


def report(scene):
    """What ``rvelab check`` prints for a loaded scene (:func:`rvelab.scene.load_scene` ran every check).

    Also checks that what its run needs is installed (FE²: scikit-fem).
    """
    if scene.plan.deferred:
        raise SetupError(scene.plan.deferred[0])
    if scene.kind == "fe2":
        from rvelab.extras import require

        require("skfem", "FE² (scikit-fem)", "fe2")
    return describe(scene, scene.plan)
