"""Cost per particle-step of pair rve/ellipse against discs of equal count, side by side.

Two dense frictional 2D packings of N grains at solid fraction 0.84, each in
its periodic box, relaxed first, then compressed by 1 % and timed over STEPS
steps of fix rve/relax (the scenes' integrator) in turn, REPEAT times:

* ellipses: ``ellipse_packing`` (principal radii 10-31, aspect ratio
  1.2-3.1, the thesis's heap), ``pair_style rve/ellipse`` with Box 5's law;
* discs: ``periodic_packing`` with radii of the same spread (10-31),
  ``pair_style granular`` hooke + linear_history (tangential spring and Coulomb
  limit), the same stiffnesses and friction.

Run alone on the machine (nothing else on the cores):
``python benchmarks/ellipse_cost.py [--n 1000] [--steps 2000] [--repeat 3]``.
Prints a table and writes ``benchmarks/results/ellipse_cost.json``.
"""

import argparse
import json
import time
from pathlib import Path

import numpy as np

from rvelab.builders.ellipses import ellipse_packing
from rvelab.builders.granular import periodic_packing
from rvelab.builders.rve import RVE
from rvelab.builders.write import write_data
from rvelab.engine import commands, lammps_instance
from rvelab.particle_kinds import read_data_commands

OUT = Path(__file__).resolve().parent / "results"
LAW = dict(cp=1e8, ct=1e8, friction=20.0, h=1e4, alpha_c=0.01, density=1000.0, dt=7.5e-3)


def ellipse_instance(n, work):
    p = ellipse_packing(n, (10.0, 31.0), (1.2, 3.1), 0.84, seed=5)
    rve = RVE(positions=p.positions, dimension=2, frame=None, radii=p.radii, density=LAW["density"],
              semi_axes=p.semi_axes, orientations=p.orientations)
    data = work / "ellipses.data"
    write_data(rve, data, box=((0.0, p.cell[0, 0]), (0.0, p.cell[1, 1])))
    head, read = read_data_commands("ellipse", data)
    lmp = lammps_instance()
    commands(lmp, ["units lj", "dimension 2"] + head + ["boundary p p p"] + read + [
        "pair_style rve/ellipse",
        f"pair_coeff * * {LAW['cp']} {LAW['ct']} {LAW['friction']} {LAW['h']} {LAW['alpha_c']} measure area"])
    return lmp, p


def disc_instance(n, work):
    p = periodic_packing(n, (10.0, 31.0), 0.84, dimension=2, seed=5)
    rve = RVE(positions=p.positions, dimension=2, frame=None, radii=p.radii, density=LAW["density"])
    data = work / "discs.data"
    write_data(rve, data, box=((p.lo[0], p.lo[0] + p.cell[0, 0]), (p.lo[1], p.lo[1] + p.cell[1, 1])))
    lmp = lammps_instance()
    mu = np.tan(np.radians(LAW["friction"]))
    commands(lmp, ["units lj", "dimension 2", "atom_style sphere", "atom_modify map array", "boundary p p p",
                   f"read_data {data}", "pair_style granular",
                   f"pair_coeff * * hooke {LAW['cp']} 0.5 tangential linear_history {LAW['ct']} 0.5 {mu}"])
    return lmp, p


def prepare(lmp):
    commands(lmp, ["comm_modify vel yes", "neighbor 1.0 bin", "neigh_modify every 1 delay 0 check yes",
                   f"timestep {LAW['dt']}", "fix relax all rve/relax alpha 0.5", "fix plane all enforce2d",
                   "change_box all x scale 0.99 y scale 0.99 remap", "run 500 post no"])


def timed(lmp, steps):
    t = time.perf_counter()
    lmp.command(f"run {steps} post no")
    return time.perf_counter() - t


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        built = {"ellipses": ellipse_instance(args.n, work), "discs": disc_instance(args.n, work)}
    times = {k: [] for k in built}
    for lmp, _ in built.values():
        prepare(lmp)
    for _ in range(args.repeat):  # alternately, so drifts of the machine hit both
        for name, (lmp, _) in built.items():
            times[name].append(timed(lmp, args.steps))
    rows = {}
    for name, (lmp, p) in built.items():
        n = lmp.get_natoms()
        best = min(times[name])
        neigh = lmp.get_thermo("atoms")  # noqa: F841 (kept for the thermo setup)
        rows[name] = {"particles": int(n), "steps": args.steps, "seconds": times[name],
                      "us_per_particle_step": 1e6 * best / (n * args.steps)}
        lmp.close()
    ratio = rows["ellipses"]["us_per_particle_step"] / rows["discs"]["us_per_particle_step"]
    print(f"{'grains':10} {'N':>6} {'us/particle-step (best of ' + str(args.repeat) + ')':>34}")
    for name, r in rows.items():
        print(f"{name:10} {r['particles']:6d} {r['us_per_particle_step']:34.3f}")
    print(f"ellipses / discs: {ratio:.2f}")
    OUT.mkdir(exist_ok=True)
    (OUT / "ellipse_cost.json").write_text(json.dumps({"rows": rows, "ratio": ratio, "law": LAW}, indent=1))


if __name__ == "__main__":
    main()
