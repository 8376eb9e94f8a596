"""The run-time and memory estimate of a scene's run, and the measured costs it rests on.

The estimate is a rough bound, not a prediction: particle counts (an RVE
has about ``n + 1.3 d n^((d-1)/d)`` particles for ``n`` in the packing's cell,
the frame copies included), load steps, relaxation steps per load step (the
thesis schedule: twice the step at which its damping has grown by
``1/sqrt(tol)``, below ``max_steps``; Cundall damping: ``max_steps``; MD: the
given steps; 0 K: ``2 max_iterations`` force evaluations; FE²: every load step
to ``max_iterations``) times a per-particle-step cost. The costs were measured
on the machine this was written on (2-core AMD EPYC, LAMMPS 22 Jul 2025, one
process shared with other jobs at about half a core; ``doc/scenes.md``);
measured runs took between a quarter and a half of the estimate.
"""

import math

from rvelab.errors import SetupError

# -- measured costs (seconds on one core of the 2-core AMD EPYC this was written on, LAMMPS 22 Jul 2025,
#    shared with other jobs: about half a core per process; a free core is about twice as fast) -------------
#: s per particle and time step of a granular relaxation (pair granular, fix rve/relax, chunks of 50):
#: 27 000 spheres (hertz/material, mindlin) 6.6e-7, 4 096: 9.0e-7; 25 600 discs (hooke) 3.5e-7, 4 096: 4.5e-7
#: ellipses (pair rve/ellipse, 256 grains in a periodic packing, 30 000 steps): 9e-7
GRANULAR_STEP = {"hertz": 7e-7, "hooke": 4e-7, "ellipse": 1e-6}
#: s per LAMMPS ``run`` command (setup of the run: 0.9 ms measured on 216 spheres)
RUN_OVERHEAD = 1e-3
#: s per particle and step of the packing builder (pair lepton/sphere: 300 spheres, 20 000 compression
#: steps: 15 s; 3 000 spheres, 2 000 steps: 61 s), and its steps: 1.25 compress_steps + up to 10 000 FIRE
BUILD_STEP, BUILD_STEPS = 2e-6, 1.25 * 20000 + 10000
#: s per neighbour pair and step of an atomistic MD or minimiser step (fcc, metal units: eam/alloy Cu
#: 32 000 atoms, 35 pairs per atom, 2.7e-6 s per atom-step; morse 9 A, 101 pairs, 7.0e-6; lj/cut 7.6 A,
#: 52 pairs, 2.5e-6), plus PER_ATOM for the integrator, thermostat and constraint
PAIR_STEP = {"eam/alloy": 9e-8, "morse": 7e-8, "lj/cut": 5e-8}
PER_ATOM_STEP = 2e-7
#: memory: a run's Python and LAMMPS (peak RSS of granular-2d-quick: 140 MB), per particle (LAMMPS with
#: contact history: 0.75 kB measured at 27 000 spheres, eam 0.65 kB; times about 3 for the builder's and
#: the driver's copies), per neighbour pair, per load step (F, the result rows) and per FE² LAMMPS instance
MEMORY_BASE, MEMORY_PER_PARTICLE, MEMORY_PER_PAIR = 0.3e9, 2e3, 16.0
MEMORY_PER_LOAD_STEP, MEMORY_PER_INSTANCE = 1e3, 20e6


def relax_steps(relax, timestep):
    """Time steps of one granular relaxation, a rough bound (see the module docstring)."""
    chunk, max_steps = relax["chunk"], relax["max_steps"]
    if relax["method"] == "thesis":
        # overdamped, E_kin ~ 1/alpha^2: it falls by tol once alpha has grown by 1/sqrt(tol), from
        # where the damping starts to act within a chunk (a small alpha_g0, as Box 6's 0.01, does
        # not: the 256-ellipse RVE needed about 1550 steps per load step, this gives 4700)
        alpha_ref = max(relax["alpha_g0"], 1.0 / (chunk * timestep))
        grow = alpha_ref / math.sqrt(relax["tol"]) - relax["alpha_g0"]
        freeze = relax["n_r0"] + math.sqrt(max(grow, 0.0) * relax["alpha_bar"])
        steps = 2 * freeze
    else:
        steps = max_steps
    return int(min(max_steps, chunk * math.ceil(steps / chunk)))


def granular_cost(scene, plan):
    """The relaxation steps per load step, run time, build time and memory of a granular scene into ``plan``."""
    relax = scene["relax"]
    steps = relax_steps(relax, plan.timestep)
    plan.steps_per_load_step = steps
    plan.relaxation = (f"{relax['method']} damping, at most about {steps} time steps per load step "
                       f"(max_steps {relax['max_steps']}, checked every {relax['chunk']})")
    cost = GRANULAR_STEP[scene["contact"]["model"]]
    per_load_step = steps * plan.particles * cost + math.ceil(steps / relax["chunk"]) * RUN_OVERHEAD
    plan.seconds = len(plan.constraints) * plan.load_steps * per_load_step
    plan.build_seconds = build_seconds(scene)
    plan.memory = memory_bytes(plan.particles, 0, plan.load_steps)


def build_seconds(scene):
    """Seconds to build the scene's RVE with the packing builder (0 for a data file or a crystal)."""
    b = scene["build"]
    if b["data"]:
        return 0.0
    from rvelab.builders.thesis import GRANULAR

    if b["setup"] in GRANULAR:
        n = b["particles"] or GRANULAR[b["setup"]]["packing"]["n"]
    elif b["builder"] == "granular":
        n = b["particles"]
    else:
        return 0.0
    return n * BUILD_STEPS * BUILD_STEP


def memory_bytes(particles, pairs_per_particle, load_steps, instances=1):
    """Estimated bytes of a run: its base, the particles and their neighbour pairs, load steps, LAMMPS instances."""
    return (MEMORY_BASE + particles * (MEMORY_PER_PARTICLE + pairs_per_particle * MEMORY_PER_PAIR)
            + load_steps * MEMORY_PER_LOAD_STEP + (instances - 1) * MEMORY_PER_INSTANCE)


def _pairs_per_atom(scene, plan, fail):
    """Neighbour pairs per atom (half list) within the cutoff plus the skin (0.3) at the lattice density."""
    p = scene["potential"]
    if p["style"] == "eam/alloy":
        cutoff = _eam_cutoff(p, plan.scene_path, fail)
    else:
        cutoff = p["cutoff"]
    rc = cutoff + 0.3
    density = plan.particle_data.number_density
    if not density > 0:
        density = 4 / 3.615 ** 3  # a data file: as fcc Cu
    region = 4 / 3 * math.pi * rc ** 3 if plan.dimension == 3 else math.pi * rc ** 2
    return 0.5 * region * density


def _eam_cutoff(potential, scene_path, fail):
    """The cutoff of an eam/alloy (setfl) file, from its fifth line; checks the file and its elements."""
    from rvelab.models import potential_commands

    line = potential_commands(potential, scene_path)[1]  # finds the file (or says where it looked)
    path = line.split()[3]
    try:
        with open(path, "rb") as fh:
            head = [next(fh).decode("utf-8", "replace") for _ in range(5)]
        elements = head[3].split()[1:]
        cutoff = float(head[4].split()[4])
    except (OSError, StopIteration, IndexError, ValueError):
        fail(f"[potential] file {path}: not an eam/alloy (setfl) file: its fourth line must list the "
             f"elements and its fifth 'Nrho drho Nr dr cutoff'")
    missing = [e for e in potential["elements"] if e not in elements]
    if missing:
        fail(f"[potential] elements {potential['elements']}: {', '.join(missing)} not in {path} "
             f"(it has {', '.join(elements)})")
    return cutoff


def atomistic_cost(scene, plan, fail):
    """The steps per load step, run time and memory of an atomistic scene into ``plan``.

    An error of its potential file goes into ``plan.deferred`` (the run stops at it before LAMMPS starts).
    """
    from rvelab.models import potential_commands

    try:
        potential_commands(scene["potential"], scene.path)  # the file exists, coeffs and cutoff are complete
    except SetupError as err:  # the run stops at the same message before it starts LAMMPS
        plan.deferred.append(str(err))
    if plan.deferred:  # the cost of a Cu eam/alloy file instead
        pairs = _pairs_per_atom({"potential": dict(scene["potential"], style="lj/cut", cutoff=5.5)}, plan, fail)
    else:
        pairs = _pairs_per_atom(scene, plan, fail)
    per_step = plan.particles * (PAIR_STEP[scene["potential"]["style"]] * pairs + PER_ATOM_STEP)
    free = 5000  # the free relaxation of the reference: minimize 0 ftol 5000 50000 (lammps_rve)
    if scene.has("md"):
        md = scene["md"]
        steps = md["relax_steps"] + md["average_steps"]
        runs = 1 + md["average_steps"] // md["sample_every"]
        plan.relaxation = (f"MD at {md['temperature']:g} ({md['thermostat']}): {md['equilibration']} "
                           f"equilibration steps, then {md['relax_steps']} + {md['average_steps']} per load step")
        total = (free + md["equilibration"]) * per_step + plan.load_steps * (steps * per_step
                                                                              + runs * RUN_OVERHEAD)
    else:
        st = scene["static"]
        steps = 2 * st["max_iterations"]  # force evaluations, a bound for most minimisations
        plan.relaxation = f"minimisation, at most {st['max_iterations']} iterations per load step"
        total = free * per_step + plan.load_steps * steps * per_step
    plan.steps_per_load_step = steps
    plan.seconds = len(plan.constraints) * total
    plan.memory = memory_bytes(plan.particles, pairs, plan.load_steps)
