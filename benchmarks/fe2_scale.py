"""FE² at scale: micro steps against their floor, the cost of short micro batches, ranks.

Parts (``--parts``, all by default):

* ``setup``: one LAMMPS instance with ``--rves`` copies of the scene's jammed
  RVE under one periodic fix; the same number of steps as one long run, as
  runs of ``--batch`` steps with a full setup each (``pre yes``), as runs that
  continue the last one (``pre no``, what the FE² farm does), and as
  continued runs with a new F set through the library before each (the
  quasi-newton scheme's ramp), and that F path as equal-style variables in
  one long run. Prints wall time and its ratio to the long run.
* ``ranks``: the FE² scene (``--load-steps`` of it, ``--schemes``) run by
  ``rvelab run`` on 1 and on 2 MPI ranks (``mpiexec -n 2``), one after the
  other: wall time per load step, the speedup, and every rank's CPU time
  against the wall time (a rank that waits sleeps: its CPU time stays below).
* ``model``: the wall time of an FE² run on N ranks from what one rank
  measures (see :func:`predict`), printed for the thesis's biaxial test
  (48 load steps, 401 or 1 203 RVEs of 219 discs) on 1, 2, 64 and 1 024
  ranks. The inputs are options (defaults: the numbers in benchmarks/README.md).
* ``floor``: the FE² scene under each scheme (``--schemes``) with
  ``[coupling] measure_floor`` on: per load step the micro steps, the floor
  (the steps the RVEs need alone after the step's ΔF, :mod:`rvelab.fe2.floor`)
  and their ratio; then the load curves' largest difference from the nested
  scheme's stored curve (``--reference``) relative to its peak load.
* ``rate``: the quasi-newton scheme on the scene (``--load-steps`` of it) with
  30, 100, 300 and 1 000 micro steps per macro iteration and with the change
  of an RVE's F capped at 1e-5, 3e-6 and 1e-6 per micro step
  (``[coupling] strain_rate``): the load at the end, iterations, micro steps
  and floors. All cases converge to the same residual; a load that still
  depends on the case means the RVEs are strained too fast to answer
  quasi-statically.

    .venv/bin/python benchmarks/fe2_scale.py [--scene FILE] [--parts setup floor]
    .venv/bin/python benchmarks/fe2_scale.py --parts rate --scene inputs/scenes/thesis/6.3.1-square-1e4.toml \
        --load-steps 1 --set build.particles=60 --set macro.nx=3 --set macro.ny=3
"""

import argparse
import json
import tempfile
import time
from pathlib import Path

import h5py
import numpy as np

HERE = Path(__file__).resolve().parent
SCENES = HERE.parent / "inputs" / "scenes"


# -- setup cost of short runs -------------------------------------------------------------

def jammed(scene, work):
    from rvelab.fe2.microstructure import jammed_reference
    from rvelab.fe2.solver import micro_settings
    from rvelab.scene_rve import build_rve

    rve = build_rve(scene)
    micro = micro_settings(scene, float(np.mean(rve.radii)))
    return jammed_reference(rve, micro, scene["micro"]["jam_strain"], work / "reference"), micro


def time_batches(farm, steps, batch, mode, F0):
    """Wall time of ``steps`` steps of the farm's one instance run as ``mode``."""
    rve = next(iter(farm.instances.values()))
    farm.set_F(F0)
    rve.run(1)  # every mode starts from a set-up instance
    t0 = time.perf_counter()
    if mode == "one run":
        rve.run(steps, pre=False)
    elif mode == "F ramp, one run":  # the same F path as "new F, continued", by variables in one run
        f11, f22 = float(F0[0, 0, 0]), float(F0[0, 1, 1])
        rve.command([f"variable rvelab_f11 equal {f11!r}-1e-6*ceil((step-{rve.step}+1e-9)/{batch})",
                     f"fix_modify {rve.fix_id} F v_rvelab_f11 0 0 0 {f22!r} 0 0 0 1"])
        t0 = time.perf_counter()
        rve.run(steps)
        rve.command(f"fix_modify {rve.fix_id} F {f11!r} 0 0 0 {f22!r} 0 0 0 1")
    else:
        for j in range(steps // batch):
            if mode == "new F, continued":
                F = F0.copy()
                F[:, 0, 0] -= 1e-6 * (j + 1)  # the ramp's small increments
                farm.set_F(F)
            rve.run(batch, pre=(mode == "setup every run"))
    return time.perf_counter() - t0


def part_setup(scene, rves, steps, batch, repeats):
    from rvelab.fe2.comm import SerialComm
    from rvelab.fe2.farm import RVEFarm

    modes = ("one run", "setup every run", "continued", "F ramp, one run", "new F, continued")
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        ref, micro = jammed(scene, work)
        farm = RVEFarm(ref.rve, rves, micro, work, SerialComm(), rves, prefix="setup")
        try:
            F0 = np.broadcast_to(np.eye(3), (rves, 3, 3)).copy()
            F0[:, 0, 0] = F0[:, 1, 1] = 0.999
            times = {m: [] for m in modes}
            for _ in range(repeats):  # modes interleaved, so drifts of the machine hit all alike
                for m in modes:
                    times[m].append(time_batches(farm, steps, batch, m, F0))
        finally:
            farm.close()
    print(f"\n{rves} RVEs of {ref.rve.natoms} discs in one instance, {steps} steps, runs of {batch} steps, "
          f"best of {repeats}")
    print(f"{'mode':>20} {'wall s':>8} {'/ one run':>10}")
    base = min(times["one run"])
    for m in modes:
        print(f"{m:>20} {min(times[m]):>8.3f} {min(times[m]) / base:>10.3f}")
    return {m: min(t) for m, t in times.items()}


# -- micro steps against the floor ------------------------------------------------------

SETTINGS = []  # --set SECTION.KEY=VALUE, applied to every scene run


def variant(scene_path, scheme, directory, load_steps=None, refine=1, floor=False):
    """The scene as a file in ``directory`` with ``scheme``, the first ``load_steps`` of its path (same
    increments), every step split into ``refine``, the floor measured if ``floor``, and SETTINGS."""
    import tomllib

    from rvelab.scene import load_scene
    from rvelab.scene_text import set_keys

    scene = load_scene(scene_path)
    m, c = scene["macro"], scene["coupling"]
    values = {}
    steps, pressure_steps, displacement = m["load_steps"], m["pressure_steps"], m["displacement"]
    if load_steps and load_steps < steps:
        displacement *= load_steps / steps
        pressure_steps, steps = min(pressure_steps, load_steps), load_steps
    values.update({"macro.load_steps": steps * refine, "macro.pressure_steps": pressure_steps * refine,
                   "macro.displacement": displacement})
    if scheme != c["scheme"]:
        values["coupling.micro_steps"] = 0  # the scheme's default
    if scheme != "quasi-newton" and c["strain_rate"]:
        values["coupling.strain_rate"] = 0.0  # the rate cap is quasi-newton's
    values["coupling.scheme"] = scheme
    if floor:
        values["coupling.measure_floor"] = True
    for item in SETTINGS:
        key, value = item.split("=", 1)
        values[key] = tomllib.loads(f"v = {value}")["v"]
    path = Path(directory) / f"{scheme}.toml"
    path.write_text(set_keys(Path(scene_path).read_text(), values, str(scene_path)))
    return path


def run_scheme(scene_path, scheme, out, load_steps=None, refine=1):
    from rvelab.fe2.solver import run_fe2
    from rvelab.scene import load_scene

    scene = load_scene(variant(scene_path, scheme, Path(out).parent, load_steps, refine, floor=True))
    t0 = time.perf_counter()
    run_fe2(scene, out, progress=lambda *a: None)
    wall = time.perf_counter() - t0
    with h5py.File(out) as h5:
        g = h5["fe2"]
        return {k: g[k][()] for k in ("displacement", "load", "micro_steps", "floor_steps", "floor_ratio",
                                      "macro_iterations", "wall_time")}, wall


def part_floor(scene_path, schemes, reference, load_steps=None, refine=1):
    ref = json.loads(Path(reference).read_text()) if reference and Path(reference).exists() else None
    if ref is not None and ref["scene"] != Path(scene_path).name:
        ref = None  # the stored curve is another scene's
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        for scheme in schemes:
            results[scheme] = run_scheme(scene_path, scheme, Path(tmp) / f"{scheme}.h5", load_steps, refine)
    # compared at the reference's load steps (a reference on the scene's own steps: every refine-th)
    every = refine // ref.get("refine", 1) if ref is not None else 1
    print(f"\n{Path(scene_path).name}: micro steps (RVE-steps) per load step against the floor")
    print(f"{'step':>4} " + " ".join(f"{s + ' micro':>20} {'floor':>8} {'ratio':>6}" for s in schemes))
    n = min(len(r["load"]) for r, _ in results.values())
    for k in range(1, n):
        print(f"{k:>4} " + " ".join(f"{int(r['micro_steps'][k]):>20d} {int(r['floor_steps'][k]):>8d} "
                                    f"{r['floor_ratio'][k]:>6.2f}" for r, _ in results.values()))
    for scheme, (r, _) in results.items():  # at the scene's own load steps
        print(f"{scheme:>14} load: " + " ".join(f"{v:.1f}" for v in r["load"][::refine]))
    if ref is not None:
        print(f"{'nested':>14} load: " + " ".join(f"{v:.1f}" for v in ref["load"][::ref.get('refine', 1)]))
    print(f"\n{'scheme':>14} {'micro steps':>12} {'floor':>9} {'ratio':>6} {'max ratio':>9} {'wall s':>8} "
          f"{'max |dload|/peak':>16} {'up to the peak':>14}")
    for scheme, (r, wall) in results.items():
        micro, floor = int(r["micro_steps"][1:].sum()), int(r["floor_steps"][1:].sum())
        dev = dev_peak = float("nan")
        if ref is not None:
            load = r["load"][::every]
            nested = np.asarray(ref["load"])[:len(load)]
            peak = int(np.argmax(nested))
            diff = np.abs(load - nested) / np.abs(nested).max()
            dev, dev_peak = float(diff.max()), float(diff[:peak + 1].max())
        print(f"{scheme:>14} {micro:>12d} {floor:>9d} {micro / floor:>6.2f} {r['floor_ratio'][1:].max():>9.2f} "
              f"{float(np.sum(r['wall_time'])):>8.1f} {dev:>16.2e} {dev_peak:>14.2e}")
    return results


# -- how fast the RVEs are strained ---------------------------------------------------------

#: quasi-newton settings compared by --parts rate: micro steps per iteration, or a cap on the change
#: of an RVE's F per micro step (the iteration's micro steps then grow with its largest change)
RATE_CASES = [("micro_steps", 30), ("micro_steps", 100), ("micro_steps", 300), ("micro_steps", 1000),
              ("strain_rate", 1e-5), ("strain_rate", 3e-6), ("strain_rate", 1e-6)]


def part_rate(scene_path, load_steps, cases=RATE_CASES):
    """The quasi-newton scheme's load at the end of the path against the time the RVEs are given to
    follow each change of F: every case converges to |r| <= residual_tol |f_int|; if the load still
    depends on the case, the RVEs are strained too fast to answer quasi-statically."""
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for key, value in cases:
            SETTINGS.append(f"coupling.{key}={value}")
            try:
                r, wall = run_scheme(scene_path, "quasi-newton", Path(tmp) / f"{key}-{value}.h5", load_steps)
            finally:
                SETTINGS.pop()
            micro, floor = int(r["micro_steps"][1:].sum()), int(r["floor_steps"][1:].sum())
            rows.append((f"{key} = {value}", float(r["load"][-1]), int(r["macro_iterations"][1:].sum()), micro,
                         micro / floor, wall))
    print(f"\n{Path(scene_path).name}: the load against the RVEs' loading rate (quasi-newton)")
    print(f"{'case':>22} {'load':>11} {'iterations':>10} {'micro steps':>12} {'floors':>7} {'wall s':>8}")
    for case, load, its, micro, floors, wall in rows:
        print(f"{case:>22} {load:>11.4g} {its:>10d} {micro:>12d} {floors:>7.1f} {wall:>8.1f}")
    return rows


# -- 1 and 2 ranks ------------------------------------------------------------------------

def part_ranks(scene_path, schemes, load_steps):
    import os
    import subprocess
    import sys

    bin_dir = Path(sys.executable).parent
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PMI_", "OMPI_"))}
    with tempfile.TemporaryDirectory() as tmp:
        for scheme in schemes:
            path = variant(scene_path, scheme, tmp, load_steps)
            rows = {}
            for n in (1, 2):
                out = Path(tmp) / f"{scheme}-{n}.h5"
                cmd = [str(bin_dir / "rvelab"), "run", str(path), "--out", str(out), "--no-plot"]
                if n > 1:
                    cmd = [str(bin_dir / "mpiexec"), "-n", str(n)] + cmd
                t0 = time.perf_counter()
                subprocess.run(cmd, check=True, capture_output=True, env=env)
                total = time.perf_counter() - t0
                with h5py.File(out) as h5:
                    g = h5["fe2"]
                    rows[n] = (g["wall_time"][()], g["rank_cpu_time"][()], g["load"][()], total)
            print(f"\n{Path(scene_path).name}, {scheme}, {load_steps or 'all'} load steps: 1 against 2 ranks")
            print(f"{'step':>4} {'wall 1 rank':>11} {'wall 2 ranks':>12} {'speedup':>8} {'CPU/wall per rank (2)':>22}")
            w1, _, l1, t1 = rows[1]
            w2, c2, l2, t2 = rows[2]
            for k in range(len(w1)):
                print(f"{k:>4} {w1[k]:>11.2f} {w2[k]:>12.2f} {w1[k] / w2[k]:>8.2f} "
                      f"{' '.join(f'{c / w2[k]:.2f}' for c in c2[k]):>22}")
            print(f"load steps 1..: {w1[1:].sum():.1f} s against {w2[1:].sum():.1f} s, speedup "
                  f"{w1[1:].sum() / w2[1:].sum():.2f}; whole runs (with startup) {t1:.1f} s against {t2:.1f} s; "
                  f"same loads: {np.array_equal(l1, l2)}")


# -- a scaling model ---------------------------------------------------------------------

def predict(ranks, rves, load_steps, steps_per_rve, iterations, rate, per_instance, latency, bandwidth,
            runs_per_iteration=10, run_overhead=3e-4, macro_seconds=6e-3, values_per_rve=10):
    """Wall time (s) of an FE² run on ``ranks`` ranks.

    Per load step every RVE runs ``steps_per_rve`` micro steps (the floor times
    the scheme's ratio) in ``iterations`` macro iterations. Instances are the
    unit of work: a run on N ranks is given a multiple of N instances of at
    most ``per_instance`` RVEs, of balanced sizes (``rves_per_instance`` =
    ceil(RVEs / instances)); the busiest rank's RVEs run at ``rate`` RVE-steps
    per second. Every iteration gathers ``values_per_rve`` doubles per RVE (P and
    the kinetic energy) on every rank: a ring allgather costs
    log2(ranks) latencies plus the whole volume once through ``bandwidth``
    (bytes/s). Every rank also issues ``runs_per_iteration`` LAMMPS runs per
    instance and iteration at ``run_overhead`` s each, and repeats the macro
    update (``macro_seconds`` per iteration: assembly, solve; measured for the
    biaxial mesh, 6.3 ms with 1 200 points) -- the serial part.
    """
    instances = ranks * -(-rves // (ranks * per_instance))
    mine = instances // ranks  # instances of every rank
    busiest = mine * -(-rves // instances)
    compute = load_steps * steps_per_rve * min(busiest, rves) / rate
    serial = load_steps * iterations * (macro_seconds + runs_per_iteration * run_overhead * mine)
    if ranks == 1:
        return compute, serial, 0.0
    volume = rves * values_per_rve * 8.0
    comm = load_steps * iterations * (np.log2(ranks) * latency + volume / bandwidth)
    return compute, serial, comm


def part_model(args):
    print(f"\nmodel: {args.rate:.0f} RVE-steps/s per rank, {args.steps_per_rve} micro steps per RVE and load "
          f"step in {args.iterations} iterations, latency {args.latency * 1e6:.0f} us, "
          f"{args.bandwidth / 1e9:.1f} GB/s")
    print(f"{'RVEs':>6} {'per instance':>12} {'ranks':>6} {'compute s':>10} {'serial s':>9} {'comm s':>8} "
          f"{'wall h':>8} {'speedup':>8} {'efficiency':>10}")
    for rves in (401, 1203):
        base = None
        for ranks in (1, 2, 64, 1024):
            compute, serial, comm = predict(ranks, rves, 48, args.steps_per_rve, args.iterations, args.rate,
                                            args.per_instance, args.latency, args.bandwidth)
            instances = ranks * -(-rves // (ranks * args.per_instance))
            per = -(-rves // instances)
            wall = compute + serial + comm
            base = base or wall
            print(f"{rves:>6} {per:>12} {ranks:>6} {compute:>10.1f} {serial:>9.1f} {comm:>8.2f} {wall / 3600:>8.3f} "
                  f"{base / wall:>8.1f} {base / wall / ranks:>10.2f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default=str(SCENES / "fe2-square-quick.toml"))
    ap.add_argument("--parts", nargs="*", default=["setup", "floor", "model"],
                    choices=["setup", "floor", "rate", "ranks", "model"])
    ap.add_argument("--rves", type=int, default=16, help="setup: RVEs in the instance")
    ap.add_argument("--steps", type=int, default=2000, help="setup: steps timed per mode")
    ap.add_argument("--batch", type=int, default=10, help="setup: steps per short run")
    ap.add_argument("--repeats", type=int, default=3, help="setup: repetitions (the best is kept)")
    ap.add_argument("--setup-scene", default=str(SCENES / "fe2-square.toml"),
                    help="setup: the scene whose RVE is timed (default: the full-size square's 219 discs)")
    ap.add_argument("--schemes", nargs="*", default=["staggered", "quasi-newton"])
    ap.add_argument("--load-steps", type=int, help="floor: only the first load steps of the scene's path")
    ap.add_argument("--refine", type=int, default=1,
                    help="floor: the same path in this many times more load steps (curves compared at the "
                         "reference's steps)")
    ap.add_argument("--reference", default=str(HERE.parent / "tests" / "data" / "fe2-square-quick-nested.json"),
                    help="floor: the nested scheme's load curve (benchmarks/fe2_schemes.py --write-reference)")
    ap.add_argument("--rate", type=float, default=22000.0,
                    help="model: RVE-steps per second per rank (219-disc RVE; the setup part's long run)")
    ap.add_argument("--steps-per-rve", type=int, default=8900,
                    help="model: micro steps per RVE and load step (floor x the scheme's ratio; "
                         "default: quasi-newton's mean over fe2-square.toml's first 5 load steps)")
    ap.add_argument("--iterations", type=int, default=90, help="model: macro iterations per load step")
    ap.add_argument("--per-instance", type=int, default=16, help="model: RVEs per LAMMPS instance")
    ap.add_argument("--latency", type=float, default=5e-6, help="model: MPI latency per message (s)")
    ap.add_argument("--bandwidth", type=float, default=5e9, help="model: MPI bandwidth (bytes/s)")
    ap.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                    help="floor: change a scene key for every run (TOML value), e.g. coupling.anderson_depth=0")
    args = ap.parse_args()
    SETTINGS.extend(args.set)
    from rvelab.scene import load_scene

    if "setup" in args.parts:
        part_setup(load_scene(args.setup_scene), args.rves, args.steps, args.batch, args.repeats)
    if "floor" in args.parts:
        part_floor(args.scene, args.schemes, args.reference, args.load_steps, args.refine)
    if "rate" in args.parts:
        part_rate(args.scene, args.load_steps)
    if "ranks" in args.parts:
        part_ranks(args.scene, args.schemes, args.load_steps)
    if "model" in args.parts:
        part_model(args)


if __name__ == "__main__":
    main()
