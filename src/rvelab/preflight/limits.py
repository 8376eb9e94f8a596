"""The memory and run-time limits of a run, and the refusals of a run estimated above them.

``[scene] max_memory_gb`` (default half of this machine's memory, or of its
container's limit) and ``[scene] max_hours`` (default :data:`MAX_HOURS`); the
messages name the keys that set the size and say how to proceed.
"""

import math
import os
from pathlib import Path

from rvelab.durations import rough as clock
from rvelab.preflight.estimate import MEMORY_PER_LOAD_STEP

#: the default run-time limit, hours ([scene] max_hours)
MAX_HOURS = 24.0


def machine_memory():
    """Bytes of memory of this machine, or of its container's limit if lower (0 if unknown)."""
    try:
        total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        total = 0
    for limit in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            value = int(Path(limit).read_text().strip())  # read and closed
        except (OSError, ValueError):  # absent, or "max"
            continue
        if 0 < value < (total or value + 1):
            total = value
    return total


def _limits(scene, plan):
    sc = scene["scene"]
    total = machine_memory()
    if sc["max_memory_gb"] is None:
        plan.memory_limit = 0.5 * total if total else math.inf
        how = (f"half of this machine's {total / 1e9:.1f} GB" if total else "unknown machine memory")
    else:
        plan.memory_limit = float(sc["max_memory_gb"]) * 1e9
        how = "[scene] max_memory_gb"
    plan.hours_limit = float(sc["max_hours"])
    return how


def _path_keys(load):
    kind = load["path"]
    if kind == "table":
        return f"[load] table {load['table']}"
    if kind == "sawtooth":
        return (f"[load] compression_steps = {load['compression_steps']}, cycles = {load['cycles']}, "
                f"steps_per_ramp = {load['steps_per_ramp']}")
    return f"[load] compression_steps = {load['compression_steps']}, shear_steps = {load['shear_steps']}"


def _size_keys(scene):
    b = scene["build"]
    if scene.kind == "fe2":
        m = scene["macro"]
        return f"[build] particles and [macro] nx = {m['nx']}, ny = {m['ny']}, element = {m['element']!r}"
    if b["builder"] == "granular":
        return f"[build] particles = {b['particles']}"
    if b["builder"] == "fcc_cube":
        return f"[build] cells = {b['cells']}"
    if b["setup"]:
        return f"[build] setup = {b['setup']!r}"
    return f"[build] data {b['data']}"


def check_limits(scene, plan, fail):
    """Set the limits of ``plan`` and refuse a run whose estimated memory or run time is above them."""
    how = _limits(scene, plan)
    steps_memory = plan.load_steps * MEMORY_PER_LOAD_STEP
    if plan.memory > plan.memory_limit and steps_memory > 0.5 * plan.memory:
        keys = "[macro] load_steps" if scene.kind == "fe2" else _path_keys(scene["load"])
        fail(f"{keys}: {plan.load_steps - 1} load steps need an estimated "
             f"{plan.memory / 1e9:.3g} GB of memory, more than the limit {plan.memory_limit / 1e9:.3g} GB "
             f"({how}); use fewer load steps, or raise [scene] max_memory_gb")
    if plan.memory > plan.memory_limit:
        fail(f"{_size_keys(scene)}: the run needs an estimated {plan.memory / 1e9:.3g} GB of memory "
             f"({plan.particles} particles per RVE{'' if scene.kind != 'fe2' else ' at every sampling point'}), "
             f"more than the limit {plan.memory_limit / 1e9:.3g} GB ({how}); make it smaller, or raise "
             f"[scene] max_memory_gb to run it anyway")
    hours = (plan.seconds + plan.build_seconds) / 3600
    if hours > plan.hours_limit:
        fail(f"the run would take an estimated {clock(3600 * hours)} on {cores(plan)} (a rough bound: "
             f"{_cost_words(scene, plan)}), more than the limit [scene] max_hours = {plan.hours_limit:g}; "
             f"make it smaller, or raise [scene] max_hours to run it anyway")


def cores(plan):
    """``one core`` or ``N MPI ranks``: what the run time is estimated on."""
    return "one core" if plan.ranks == 1 else f"{plan.ranks} MPI ranks"


def _cost_words(scene, plan):
    if scene.kind == "fe2":
        return (f"{plan.load_steps} load steps x {plan.steps_per_load_step} RVE steps x {plan.particles} "
                f"particles x the sampling points")
    return (f"{len(plan.constraints)} constraints x {plan.load_steps} load steps x "
            f"{plan.steps_per_load_step} steps x {plan.particles} particles"
            + (f" + {clock(plan.build_seconds)} to build the RVE" if plan.build_seconds else ""))
