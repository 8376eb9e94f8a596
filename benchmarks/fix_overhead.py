"""Cost of the rve fixes in an MD step, each against the identical run without it.

Scenes:
  cu        the 4631-atom fcc Cu cube (eam/alloy Cu_mishin1, 1202 frame atoms), NVE at 20 K
  granular  (and granular-loose, the packing before compression) a dense 3D packing of ~4000 Hertz-Mindlin spheres with Coulomb friction:
            a periodic RVE (rvelab.builders.granular, packing fraction 0.60) compressed
            by 3 % in every direction under P until it jams, then written out as the
            reference (frame re-referenced); NVE from a small velocity field
  granular-fixonly  the dense packing without interactions (pair_style zero) and
            with a small spin field, so the step is the integrator and the fix
            alone and the fix's own cost is measured without pair work around it

For each scene the runs without a fix and with rve/linear, rve/periodic and
rve/traction are separate LAMMPS instances in one process, run in turn and
repeated, so they see the same machine load. Two measures of the fix's cost
are printed: the ratio of CPU time per step (this process's CPU time, less
sensitive to other load than the wall clock) against the run without the
fix, and the fix's own time from LAMMPS's timer breakdown: 'Modify' (the
integrator plus the rve fix) per step minus 'Modify' per step of the run
without it (the integrator alone), as a fraction of the step with the fix.
The second is the cost of the fix; the first also contains any change of the
pair work (a free granular island slowly loses contacts, a held one does
not). Medians over the repeats.

    .venv/bin/python benchmarks/fix_overhead.py [--scene cu|granular|granular-loose|granular-fixonly|all]
                                                [--steps 500] [--repeats 3] [--workdir DIR]
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy: no spinning BLAS threads

import argparse  # noqa: E402
import json  # noqa: E402
import re  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from dataclasses import dataclass, field  # noqa: E402
from pathlib import Path  # noqa: E402
from types import SimpleNamespace  # noqa: E402

import numpy as np  # noqa: E402

import rvelab  # noqa: E402
from rvelab import LammpsRVE  # noqa: E402
from rvelab.builders.crystal import fcc_cube  # noqa: E402
from rvelab.lammps_rve import STYLES  # noqa: E402

CU_LATTICE = 3.615  # Å, the Cu_mishin1 equilibrium lattice constant
CU_MASS = 63.546  # g/mol
CONSTRAINTS = [None, "D", "P", "S"]  # None: the run without a fix


@dataclass
class Scene:
    """One benchmark scene: the RVE, its LammpsRVE settings and the MD set-up after them."""

    rve: object  # natoms and frame (tags, links), for the header line
    data: Path
    frame: Path
    units: str
    granular: bool
    interactions: list
    neighbor: float  # skin
    timestep: float
    after: list  # velocities, integrator: the same lines with and without a fix
    penalty: dict = field(default_factory=dict)  # constraint -> eps_f [eps_c]; default: the fix chooses


def cu_scene(work):
    rve = fcc_cube(10, CU_LATTICE, mass=CU_MASS)
    rve.write(work)
    # 5 eV/A^2 for D and P; S from its default (omega dt = 0.5)
    return Scene(rve, work / "rve.data", work / "rve.frame", "metal", False,
                 ["pair_style eam/alloy", "pair_coeff * * Cu_mishin1.eam.alloy Cu"], neighbor=1.0,
                 timestep=0.001, after=["velocity all create 20.0 4928 loop geom", "fix nve all nve"],
                 penalty={"D": [5.0], "P": [5.0]})


#: the contacts of the granular scenes (comm_modify vel yes: pair granular needs ghost velocities)
GRANULAR_CONTACT = ["comm_modify vel yes", "pair_style granular",
                    "pair_coeff * * hertz/material 1e5 0.3 0.3 tangential mindlin NULL 1.0 0.5 damping tsuji"]
GRANULAR_SKIN = 0.2


def granular_scene(work, dense=True, fixonly=False):
    from rvelab.builders.granular import granular_rve, periodic_packing

    if (work / "rve.data").exists():  # a packing left by an earlier run (--workdir)
        from rvelab.frame import Frame

        rve = SimpleNamespace(natoms=json.loads((work / "summary.json").read_text())["atoms"],
                              frame=Frame.read(work / "rve.frame"))
    else:
        rve = granular_rve(periodic_packing(4000, (0.8, 1.2), 0.60, dimension=3, seed=7), density=1.0)
        rve.write(work)
    if dense and not (work / "dense.data").exists():
        densify(work)
    interactions, spins = GRANULAR_CONTACT, []
    if fixonly:  # no contacts: pair_style zero; spins, so the frame orientations turn
        interactions = ["comm_modify vel yes", "pair_style zero 0.5", "pair_coeff * *"]
        spins = ["variable wx atom 1e-2*sin(1.1*x+0.3*y)",
                 "variable wy atom 1e-2*cos(0.9*y-0.4*z)",
                 "variable wz atom 1e-2*sin(0.7*z+0.2*x)",
                 "set group all omega v_wx v_wy v_wz"]
    after = spins + ["variable vx atom 1e-3*sin(3.1*x+1.7*y)",
                     "variable vy atom 1e-3*cos(2.3*y-1.1*z)",
                     "variable vz atom 1e-3*sin(1.3*z+0.7*x)",
                     "velocity all set v_vx v_vy v_vz",
                     "fix nve all nve/sphere"]
    name = "dense" if dense else "rve"
    return Scene(rve, work / f"{name}.data", work / f"{name}.frame", "lj", True, interactions,
                 neighbor=GRANULAR_SKIN, timestep=1e-3, after=after)


def densify(work):
    """Jam the packing: 3 % compression under P, damped to rest; dense.data + rve.frame re-referenced."""
    from rvelab.builders.surface import rereferenced
    from rvelab.frame import Frame

    with LammpsRVE("P", work / "rve.frame", data=work / "rve.data", units="lj", granular=True,
                   interactions=GRANULAR_CONTACT, timestep=1e-3, neighbor=GRANULAR_SKIN, penalty_energy=False,
                   where="fix_overhead: densify") as sim:
        sim.set_F(np.diag([0.97, 0.97, 0.97]))
        sim.command(["fix nve all nve/sphere", "fix damp all viscous 2.0"])
        sim.run(6000)
        sim.command(f"write_data {work / 'dense.data'} nocoeff")
        rereferenced(Frame.read(work / "rve.frame"), sim.positions()).write(work / "dense.frame")


def baseline_setup(scene):
    """LammpsRVE's set-up lines, in its order, without the constraint fix.

    The run without a fix is the baseline of every ratio, and LammpsRVE always
    creates its constraint, so this one instance is set up by hand; it must
    stay the same set-up as LammpsRVE's (rvelab/lammps_rve.py) but for the fix.
    """
    return [f"units {scene.units}", "dimension 3", f"atom_style {'sphere' if scene.granular else 'atomic'}",
            "atom_modify map array", "boundary s s s", f"read_data {scene.data}", *scene.interactions,
            f"timestep {float(scene.timestep)!r}", f"neighbor {float(scene.neighbor)!r} bin",
            "neigh_modify every 1 delay 0 check yes"]


def instance(work, scene, constraint):
    """(object to close, its LAMMPS instance, its log file) of one run, set up and through ``run 0``."""
    log = work / f"log_{STYLES[constraint].replace('/', '_') if constraint else 'nofix'}.lammps"
    tail = ["thermo 100", "run 0"]
    if constraint is None:
        lmp = rvelab.lammps_instance(log=str(log))
        lmp.commands_list(baseline_setup(scene) + scene.after + tail)
        return lmp, lmp, log
    # F = 1: the fix does all its work, and no remap changes the contacts the pair
    # style sees, so both runs do the same pair work
    sim = LammpsRVE(constraint, scene.frame, data=scene.data, units=scene.units, granular=scene.granular,
                    interactions=scene.interactions, timestep=scene.timestep, neighbor=scene.neighbor,
                    penalty=scene.penalty.get(constraint, ()), where=f"fix_overhead: {STYLES[constraint]}")
    # the timer breakdown is read from the log file; thermo asks for the fix's sigma_11 every 100 steps
    sim.command([f"log {log}", *scene.after, f"thermo_style custom step pe f_{sim.fix_id}[1]", *tail])
    return sim, sim.lmp, log


def timed_run(lmp, log, steps):
    """(steps per CPU second of this process, Modify seconds, loop seconds) of one run.

    The same raw ``run`` for every instance: LammpsRVE.run says ``post no``,
    which leaves out the timer breakdown read here from the log.
    """
    t0 = time.process_time()
    lmp.command(f"run {steps} pre no")
    rate = steps / (time.process_time() - t0)
    text = log.read_text()
    loop = float(re.findall(r"Loop time of ([0-9.eE+-]+)", text)[-1])
    modify = float(re.findall(r"^Modify\s*\|\s*([0-9.eE+-]+)", text, re.M)[-1])
    return rate, modify, loop


def bench(name, scene, steps, repeats, workdir):
    work = Path(workdir) / name.split("-")[0]  # granular and granular-loose share the packing
    work.mkdir(parents=True, exist_ok=True)
    scene = scene(work)
    rve = scene.rve
    print(f"\n{name}: {rve.natoms} atoms, {len(rve.frame.tags)} frame atoms, "
          f"{len(rve.frame.links)} links, {steps} steps x {repeats} repeats")
    runs = {c: instance(work, scene, c) for c in CONSTRAINTS}
    results = {c: [] for c in CONSTRAINTS}
    for _ in range(repeats):
        for c in CONSTRAINTS:
            _, lmp, log = runs[c]
            results[c].append(timed_run(lmp, log, steps))
            results[c].append(timed_run(lmp, log, steps))
    for owner, _, _ in runs.values():
        owner.close()
    print(f"{'fix':>13} {'steps/CPU s':>12} {'CPU ratio':>10} {'step us':>9} {'fix us':>8} "
          f"{'fix share of step':>18}")
    base = np.array(results[None])
    base_modify = np.median(base[:, 1]) / steps
    for c in CONSTRAINTS:
        r = np.array(results[c])
        step = np.median(r[:, 2]) / steps
        fix = np.median(r[:, 1]) / steps - base_modify
        ratio = np.median(base[:, 0] / r[:, 0])
        cost = "" if c is None else f"{1e6 * fix:8.1f} {fix / step:18.2%}"
        print(f"{STYLES[c] if c else 'none':>13} {np.median(r[:, 0]):12.1f} {ratio:10.3f} {1e6 * step:9.1f} "
              f"{cost}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", choices=["cu", "granular", "granular-loose", "granular-fixonly", "all"],
                        default="all")
    parser.add_argument("--steps", type=int, default=500)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--workdir", help="keep the RVEs here and reuse a granular packing found there")
    args = parser.parse_args()
    scenes = {"cu": cu_scene, "granular": granular_scene,
              "granular-loose": lambda work: granular_scene(work, dense=False),
              "granular-fixonly": lambda work: granular_scene(work, fixonly=True)}
    args.workdir = args.workdir or tempfile.mkdtemp()
    for name in (scenes if args.scene == "all" else [args.scene]):
        bench(name, scenes[name], args.steps, args.repeats, args.workdir or tempfile.mkdtemp())


if __name__ == "__main__":
    main()
