"""Cost of driving K RVEs from Python: setting K F's and reading K stresses vs one `run 1`.

K copies of an fcc LJ cube (2^3 cells, 63 atoms) as islands in one box under
one rve fix. Each macro step sets a new F for every RVE and advances one MD
step; the time of ``set_F`` + ``output_array`` (one call each) is compared
with the time of ``run 1`` for the same K RVEs, side by side in one process.
The naive route (K ``fix_modify`` commands, 22 K ``extract_fix`` calls) is
timed too for comparison.

    .venv/bin/python benchmarks/many_rves.py [--rves 1000] [--steps 5] [--style rve/periodic]
"""

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from rvelab import LammpsRVE
from rvelab.builders.crystal import fcc_cube
from rvelab.builders.islands import islands
from rvelab.lammps_rve import STYLES
from rvelab.library import output_array, set_F
from rvelab.outputs import NOUT, RVEOutputs

LJ_A = (4 / 0.9) ** (1 / 3)
CONSTRAINT = {style: c for c, style in STYLES.items()}  # rve/periodic -> P, ...


def setup(work, k, style):
    rve = islands(fcc_cube(2, LJ_A), k, gap=3.5)
    rve.write_data(work / "many.data")
    rve.frame.write(work / "many.frame")
    sim = LammpsRVE(CONSTRAINT[style], work / "many.frame", data=work / "many.data", units="lj",
                    interactions=["pair_style lj/cut 2.5", "pair_coeff 1 1 1.0 1.0"], neighbor=0.3,
                    penalty=[40.0], penalty_energy=False, where=f"many_rves: {k} RVEs under {style}")
    sim.command(["fix nve all nve", "run 0 post no"])
    return sim, rve


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rves", type=int, default=1000)
    parser.add_argument("--steps", type=int, default=5)
    parser.add_argument("--style", default="rve/periodic", choices=list(CONSTRAINT))
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp())
    sim, rve = setup(work, args.rves, args.style)
    lmp, fix = sim.lmp, sim.fix_id
    k = args.rves
    print(f"{k} RVEs x {rve.natoms // k} atoms = {rve.natoms} atoms, {len(rve.frame.tags)} frame "
          f"atoms, {args.style}")
    rng = np.random.default_rng(1)
    rows = []
    for step in range(args.steps):
        f = np.eye(3) + 0.002 * (step + 1) * rng.uniform(-1, 1, size=(k, 3, 3))
        # the one-call library functions themselves are what is timed (sim.set_F and
        # sim.outputs() wrap them with LammpsRVE's bookkeeping)
        t0 = time.perf_counter()
        set_F(lmp, fix, f)
        t1 = time.perf_counter()
        sim.run(1)
        t2 = time.perf_counter()
        out = output_array(lmp, fix)
        t3 = time.perf_counter()
        assert out.shape == (k, NOUT) and np.all(np.isfinite(out))
        rows.append((t1 - t0, t2 - t1, t3 - t2))
    # the naive route, once: one fix_modify command per RVE and one extract_fix call per
    # output entry, raw on the instance, since that per-element access is what is compared
    f = np.eye(3) + 0.001 * rng.uniform(-1, 1, size=(k, 3, 3))
    t0 = time.perf_counter()
    for i in range(k):
        lmp.command(f"fix_modify {fix} F {i + 1} " + " ".join(repr(float(v)) for v in f[i].ravel()))
    t1 = time.perf_counter()
    sim.run(1)
    t2 = time.perf_counter()
    naive = np.array([[lmp.extract_fix(fix, 0, 2, i, j) for j in range(NOUT)] for i in range(k)])
    t3 = time.perf_counter()
    naive, ref = RVEOutputs.from_array(naive), sim.outputs()
    assert all(np.allclose(getattr(naive, name), getattr(ref, name))
               for name in ("sigma", "P", "volume", "residual", "rotation", "energy"))
    sim.close()

    print(f"{'step':>4} {'set_F ms':>9} {'run 1 ms':>9} {'outputs ms':>11} {'(set+out)/run':>14}")
    for i, (ts, tr, to) in enumerate(rows):
        print(f"{i + 1:>4} {1e3 * ts:9.3f} {1e3 * tr:9.2f} {1e3 * to:11.3f} {(ts + to) / tr:14.2%}")
    ts, tr, to = np.median(np.array(rows), axis=0)
    print(f"median: set_F + output_array = {(ts + to) / tr:.2%} of run 1")
    print(f"naive route: {k} fix_modify {1e3 * (t1 - t0):.1f} ms, {22 * k} extract_fix "
          f"{1e3 * (t3 - t2):.1f} ms = {(t1 - t0 + t3 - t2) / (t2 - t1):.0%} of run 1 "
          f"({(t1 - t0 + t3 - t2) / (ts + to):.0f}x the library calls)")


if __name__ == "__main__":
    main()
