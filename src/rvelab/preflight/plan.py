"""What a scene's run would do: the :class:`Plan`, the RVE it names, its load path and the FE² plan.

The RVE from a thesis setup, a builder or ``[build] data`` + ``frame``
(:mod:`rvelab.preflight.data_files`) with what the time-step checks need of
its particles (:class:`ParticleData`); the load path with its per-step
stretch limit; an FE² scene's sampling points, ramp and cost.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from rvelab.errors import StabilityError
from rvelab.preflight.data_files import data_files_summary
from rvelab.preflight.estimate import GRANULAR_STEP, RUN_OVERHEAD, build_seconds, memory_bytes
from rvelab.preflight.limits import MAX_HOURS


@dataclass
class Plan:
    """What a scene's run would do and what it costs: the result of :func:`rvelab.check.preflight`.

    Times in seconds on one core, memory in bytes; all rough bounds.
    """

    kind: str
    scene_path: str
    dimension: int
    units: str
    timestep: float
    constraints: list
    rve: str  # where the RVE comes from
    particles: int  # in one RVE (estimated unless read from a data file)
    particles_exact: bool
    load_steps: int  # per constraint (F = 1 included)
    path: str = ""  # the load path in words
    stretch: tuple = (1.0, 1.0)  # smallest and largest principal stretch of one load step
    steps_per_load_step: int = 0  # time steps (or force evaluations) per load step, a bound
    relaxation: str = ""
    critical_timestep: float = math.inf
    stiffest: str = ""  # the mode that sets critical_timestep
    build_seconds: float = 0.0
    seconds: float = 0.0
    memory: float = 0.0
    memory_limit: float = 0.0
    hours_limit: float = MAX_HOURS
    ranks: int = 1
    particle_data: object = None  # ParticleData
    notes: list = field(default_factory=list)
    #: errors the run meets before LAMMPS starts (a missing potential file); rvelab check reports them
    deferred: list = field(default_factory=list)


@dataclass
class ParticleData:
    """What the time-step and penalty checks need of the particles: radii and masses, or the atom mass."""

    r_min: float = 0.0
    r_mean: float = 0.0
    m_min: float = 0.0
    m_max: float = 0.0
    number_density: float = 0.0  # atoms per volume (area in 2D), atomistic
    frame: object = None  # the rvelab.frame.Frame of a data + frame scene
    frame_masses: object = None  # (M,) masses of its frame atoms, if the data file gives them


def rve_plan(scene, fail):
    """The :class:`Plan` of ``scene``'s RVE: where it comes from, its particles and what the checks need of them."""
    from rvelab.builders.thesis import CRYSTAL, GRANULAR

    b, sc = scene["build"], scene["scene"]
    parts = ParticleData()
    exact = False
    if b["setup"] in GRANULAR:
        setup = GRANULAR[b["setup"]]
        pk = setup["packing"]
        dim, n = pk["dimension"], setup["thesis"]["atoms"]
        granular_particles(parts, pk["radii"], b["density"], ellipses=pk.get("grains") in ("ellipses", "round"))
        source = f"setup {b['setup']} (thesis {setup['section']}: {setup['description']})"
        if b["particles"]:  # the setup at another size
            n = rve_particles(b["particles"], dim, setup["rve"]["shape"])
            source += f" at {b['particles']} grains in the periodic cell"
    elif b["setup"] in CRYSTAL:
        setup = CRYSTAL[b["setup"]]
        if b["particles"]:
            fail(f"[build] particles resizes a granular setup; {b['setup']!r} is a crystal setup (its size is "
                 f"the thesis's)")
        dim = 3 if setup["builder"] == "fcc_cube" else 2
        n = setup["thesis"]["atoms"]
        a = b["lattice_constant"] or setup["args"]["a"]
        parts.m_min = parts.m_max = b["mass"]
        parts.number_density = 4 / a ** 3 if dim == 3 else 2 / (math.sqrt(3) * a ** 2)
        source = f"setup {b['setup']} (thesis {setup['section']}: {setup['description']})"
    elif b["builder"] == "granular":
        dim, n_cell = b["dimension"], b["particles"]
        n = rve_particles(n_cell, dim, b["shape"])
        granular_particles(parts, b["radii"], b["density"], ellipses=bool(b["aspect_ratio"]))
        _check_cell(b, fail)
        grains = "ellipses" if b["aspect_ratio"] else "discs" if dim == 2 else "spheres"
        source = f"builder granular: {n_cell} {grains} in the periodic cell"
    elif b["builder"] == "fcc_cube":
        dim, c = 3, b["cells"]
        n = 4 * c ** 3 + 6 * c ** 2 + 3 * c + 1
        parts.m_min = parts.m_max = b["mass"]
        parts.number_density = 4 / b["lattice_constant"] ** 3
        source = f"builder fcc_cube: {c}^3 unit cells"
    else:
        dim, n, source = data_files_summary(scene, parts, fail)
        exact = True
    plan = Plan(kind=scene.kind, scene_path=str(scene.path), dimension=dim, units=sc["units"],
                timestep=float(sc["timestep"]),
                constraints=list(scene["constraints"]["run"]) if scene.has("constraints") else ["P"],
                rve=source, particles=int(n), particles_exact=exact, load_steps=0, particle_data=parts)
    if scene.has("load"):
        i, j = scene["load"]["shear_component"]
        if max(i, j) > dim and scene["load"]["path"] in ("compression_shear", "sawtooth"):
            fail(f"[load] shear_component must be two different axes 1..{dim} (the RVE is {dim}D), "
                 f"got {scene['load']['shear_component']}")
    return plan


def rve_particles(n, dimension, shape="cell"):
    """Estimated particles of an RVE cut from a periodic packing of ``n``: ``n + 1.3 d n^((d-1)/d)``.

    The frame particles of the - faces are copied to the + faces, edges and
    corners (measured: 100 -> 184 and 3 000 -> 3 674 spheres, 80 -> 100 and
    3 000 -> 3 112 discs); a circular RVE has fewer than ``n``.
    """
    if shape == "circle":
        return int(n)
    d = dimension
    return int(math.ceil(n + 1.3 * d * n ** ((d - 1) / d)))


def granular_particles(parts, radii, density, ellipses=False):
    """Radii and the mass bounds of grains of this radius range into ``parts`` (the time-step checks)."""
    r_min, r_max = (float(r) for r in radii)
    parts.r_min, parts.r_mean = r_min, 0.5 * (r_min + r_max)
    if ellipses:  # mass density x pi a b; the lightest at least pi r_min^2, the heaviest at most pi r_max^2
        parts.m_min, parts.m_max = density * math.pi * r_min ** 2, density * math.pi * r_max ** 2
        return
    parts.m_min = density * 4 / 3 * math.pi * r_min ** 3  # discs too: LAMMPS spheres in a 2D run
    parts.m_max = density * 4 / 3 * math.pi * r_max ** 3


def _check_cell(b, fail):
    """The builder's periodic cell must be at least two largest diameters wide (expected radii)."""
    d, n, phi = b["dimension"], b["particles"], b["packing_fraction"]
    r_min, r_max = b["radii"]
    a = r_min / r_max
    moment = (1 - a ** (d + 1)) / ((d + 1) * (1 - a)) if a < 1 else 1.0  # E[(r / r_max)^d], uniform radii
    volume = n * moment * (math.pi if d == 2 else 4 / 3 * math.pi)
    edge = (volume / phi) ** (1 / d)
    if edge < 0.95 * 4.0:
        need = math.ceil(4.0 ** d * phi / (moment * (math.pi if d == 2 else 4 / 3 * math.pi)))
        fail(f"[build] particles = {n}: the periodic cell of {n} particles at packing fraction {phi:g} "
             f"would be about {edge / 2:.2g} largest diameters wide; it must be at least 2 "
             f"(use about {need} particles or more)")


# -- the load path ---------------------------------------------------------------------------------
def path_plan(scene, plan, fail):
    """Build the load path and hold each step to the stretch limit; its stretches and its words into ``plan``."""
    from rvelab.loadpath import check_increments, path_from_rest

    load = scene["load"]
    path = path_from_rest(load, plan.dimension, scene.path, scene.resolve)
    plan.stretch = check_increments(path, load, scene.path, scene.resolve)
    plan.path = _describe_path(load, path, plan.dimension)


def _describe_path(load, path, dim):
    kind = load["path"]
    last = path[-1]
    if kind == "table":
        return f"table {load['table']}: {plural(len(path) - 1, 'row')}"
    if kind == "proportional":
        changed = [f"F{a + 1}{b + 1} = {last[a, b]:.4g}" for a in range(3) for b in range(3)
                   if last[a, b] != (a == b)]
        return f"proportional: {plural(load['steps'], 'step')} to {', '.join(changed) or 'F = 1'}, all at once"
    if kind == "triaxial_shear":
        i, j = (0, 2) if dim == 3 else (0, 1)
    else:
        i, j = (c - 1 for c in load["shear_component"])
    comp = f"{plural(load['compression_steps'], 'compression step')} to F11 = {last[0, 0]:.4g}"
    if kind == "sawtooth":
        return (f"sawtooth: {comp}, then {plural(load['cycles'], 'shear cycle')} 0 -> {load['amplitude']:g} "
                f"-> 0 of F{i + 1}{j + 1}, {plural(load['steps_per_ramp'], 'step')} each way")
    return (f"{kind}: {comp}, then {plural(load['shear_steps'], 'shear step')} to F{i + 1}{j + 1} = "
            f"{last[i, j]:.4g}")


def plural(n, word):
    """``1 load step``, ``3 load steps``."""
    return f"{n} {word}{'' if n == 1 else 's'}"


# -- FE² -------------------------------------------------------------------------------------------
def fe2_plan(scene, plan, fail):
    """An FE² scene's load steps, RVE steps, ramp (each increment within the stretch limit) and cost into ``plan``."""
    from rvelab.engine import launcher_rank_size

    m, mi, c = scene["macro"], scene["micro"], scene["coupling"]
    points = 2 * m["nx"] * m["ny"] * (1 if m["element"] == "P1" else 3)
    plan.load_steps = m["load_steps"] + 1
    plan.ranks = launcher_rank_size()[1]
    if c["scheme"] == "nested":
        # fix rve/relax at a constant alpha: E_kin ~ exp(-alpha t), twice that to tol
        relax = 2 * math.log(1 / mi["tol"]) / (mi["alpha"] * plan.timestep) if mi["alpha"] > 0 else mi["max_steps"]
        micro = int(min(mi["max_steps"], mi["chunk"] * math.ceil(relax / mi["chunk"])))
    else:
        micro = c["micro_steps"]
    plan.steps_per_load_step = m["max_iterations"] * micro
    # F ramped from 1 over the load steps: each increment within the stretch limit (past 10^5 load steps
    # every increment is within it unless F is, and the run-time limit refuses such a run anyway)
    if m["problem"] == "patch" and m["load_steps"] <= 100_000:
        from rvelab.stability import check_deformation

        f = np.eye(3)
        f[:2, :2] = np.reshape(m["F"], (2, 2))
        ramp = [np.eye(3) + k / m["load_steps"] * (f - np.eye(3)) for k in range(m["load_steps"] + 1)]
        for k in range(1, len(ramp)):
            try:
                check_deformation(ramp[k] @ np.linalg.inv(ramp[k - 1]),
                                  where=f"[macro] F = {m['F']}, load step {k}")
            except StabilityError as err:
                fail(f"{err}: raise [macro] load_steps ({m['load_steps']})")
    instances = math.ceil(points / mi["rves_per_instance"])
    total_particles = points * plan.particles
    plan.path = (f"{m['problem']} on {2 * m['nx'] * m['ny']} {m['element']} triangles ({points} sampling "
                 f"points, one RVE each), {plural(m['load_steps'], 'load step')}")
    plan.relaxation = (f"{c['scheme']} coupling: at most {m['max_iterations']} macro iterations per load "
                       f"step, {micro} RVE steps each")
    runs = m["max_iterations"] * instances * (1 if c["scheme"] == "staggered" else math.ceil(micro / mi["chunk"]))
    per_load_step = (plan.steps_per_load_step * total_particles * GRANULAR_STEP["hooke"] + runs * RUN_OVERHEAD)
    jam = mi["max_steps"] * plan.particles * GRANULAR_STEP["hooke"]
    plan.seconds = (plan.load_steps * per_load_step + jam) / plan.ranks
    plan.build_seconds = build_seconds(scene)
    plan.memory = memory_bytes(total_particles, 0, plan.load_steps, instances)
