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
from pathlib import Path  # noqa: E402
from types import SimpleNamespace  # noqa: E402

import numpy as np  # noqa: E402

import rvelab  # noqa: E402
from rvelab.builders.crystal import fcc_cube
from rvelab.demo import CU_LATTICE, CU_MASS

STYLES = [None, "rve/linear", "rve/periodic", "rve/traction"]


def cu_scene(work):
    rve = fcc_cube(10, CU_LATTICE, mass=CU_MASS)
    rve.write(work)
    setup = f"""
        units metal
        atom_style atomic
        boundary s s s
        read_data {work / 'rve.data'}
        pair_style eam/alloy
        pair_coeff * * Cu_mishin1.eam.alloy Cu
        neighbor 1.0 bin
        velocity all create 20.0 4928 loop geom
        fix nve all nve
        timestep 0.001
    """
    # 5 eV/A^2 for D and P; S from its default (omega dt = 0.5)
    return rve, setup, {"rve/linear": "penalty 5.0", "rve/periodic": "penalty 5.0", "rve/traction": ""}, "rve.frame"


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
    head = GRANULAR_HEAD.format(data=work / ('dense.data' if dense else 'rve.data'))
    if fixonly:  # no contacts: pair_style zero; spins, so the frame orientations turn
        head = head.replace("pair_style granular", "pair_style zero 0.5").replace(
            "pair_coeff * * hertz/material 1e5 0.3 0.3 tangential mindlin NULL 1.0 0.5 damping tsuji",
            "pair_coeff * *") + """
        variable wx atom 1e-2*sin(1.1*x+0.3*y)
        variable wy atom 1e-2*cos(0.9*y-0.4*z)
        variable wz atom 1e-2*sin(0.7*z+0.2*x)
        set group all omega v_wx v_wy v_wz
"""
    setup = f"""
        {head}
        variable vx atom 1e-3*sin(3.1*x+1.7*y)
        variable vy atom 1e-3*cos(2.3*y-1.1*z)
        variable vz atom 1e-3*sin(1.3*z+0.7*x)
        velocity all set v_vx v_vy v_vz
        fix nve all nve/sphere
        timestep 1e-3
    """
    return rve, setup, {s: "" for s in STYLES[1:]}, "dense.frame" if dense else "rve.frame"


GRANULAR_HEAD = """
        units lj
        atom_style sphere
        atom_modify map array
        boundary s s s
        comm_modify vel yes
        read_data {data}
        pair_style granular
        pair_coeff * * hertz/material 1e5 0.3 0.3 tangential mindlin NULL 1.0 0.5 damping tsuji
        neighbor 0.2 bin
"""


def densify(work):
    """Jam the packing: 3 % compression under P, damped to rest; dense.data + rve.frame re-referenced."""
    from rvelab.builders.surface import rereferenced
    from rvelab.frame import Frame

    lmp = rvelab.lammps_instance()
    lmp.commands_string(GRANULAR_HEAD.format(data=work / "rve.data") + f"""
        timestep 1e-3
        fix P all rve/periodic frame {work / 'rve.frame'} F 0.97 0 0 0 0.97 0 0 0 0.97
        fix nve all nve/sphere
        fix damp all viscous 2.0
        run 6000
        write_data {work / 'dense.data'} nocoeff
    """)
    n = lmp.get_natoms()
    x = np.ctypeslib.as_array(lmp.gather_atoms("x", 1, 3), shape=(3 * n,)).reshape(n, 3)
    rereferenced(Frame.read(work / "rve.frame"), x).write(work / "dense.frame")
    lmp.close()


def instance(work, setup, style, args, frame):
    log = work / f"log_{style.replace('/', '_') if style else 'nofix'}.lammps"
    lmp = rvelab.lammps_instance(log=str(log))
    lmp.commands_string(setup)
    if style:
        # F = 1: the fix does all its work, and no remap changes the contacts the pair
        # style sees, so both runs do the same pair work
        lmp.command(f"fix C all {style} frame {work / frame} {args}")
        lmp.command("fix_modify C energy yes")
        lmp.command("thermo_style custom step pe f_C[1]")
    lmp.command("thermo 100")
    lmp.command("run 0")
    return lmp, log


def timed_run(lmp, log, steps):
    """(steps per CPU second of this process, Modify seconds, loop seconds) of one run."""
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
    rve, setup, penalty, frame = scene(work)
    print(f"\n{name}: {rve.natoms} atoms, {len(rve.frame.tags)} frame atoms, "
          f"{len(rve.frame.links)} links, {steps} steps x {repeats} repeats")
    runs = {s: instance(work, setup, s, penalty.get(s, ""), frame) for s in STYLES}
    results = {s: [] for s in STYLES}
    for _ in range(repeats):
        for s in STYLES:
            results[s].append(timed_run(*runs[s], steps))
            results[s].append(timed_run(*runs[s], steps))
    for lmp, _ in runs.values():
        lmp.close()
    print(f"{'fix':>13} {'steps/CPU s':>12} {'CPU ratio':>10} {'step us':>9} {'fix us':>8} "
          f"{'fix share of step':>18}")
    base = np.array(results[None])
    base_modify = np.median(base[:, 1]) / steps
    for s in STYLES:
        r = np.array(results[s])
        step = np.median(r[:, 2]) / steps
        fix = np.median(r[:, 1]) / steps - base_modify
        ratio = np.median(base[:, 0] / r[:, 0])
        cost = "" if s is None else f"{1e6 * fix:8.1f} {fix / step:18.2%}"
        print(f"{s or 'none':>13} {np.median(r[:, 0]):12.1f} {ratio:10.3f} {1e6 * step:9.1f} {cost}")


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
