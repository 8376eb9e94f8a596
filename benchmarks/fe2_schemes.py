"""Cost of the FE² coupling schemes on the reduced square specimen (fe2-square-quick.toml).

The thesis relaxes every RVE fully at every macro relaxation step (``nested``);
the ``staggered`` scheme advances the RVEs a few steps per macro step, so both
scales relax together. Both run the same scene (same packing, same load
steps, same tolerances) in one process, one after the other; printed are the
total micro steps (RVE-steps), macro iterations and wall time of each, and the
largest difference of their load-displacement curves relative to the peak
load. ``--seeds`` also runs the staggered scheme for other packing seeds and
prints their peak loads (the seed-to-seed spread is the tolerance of the peak
pinned in tests/test_fe2.py).

    .venv/bin/python benchmarks/fe2_schemes.py [--scene FILE] [--out DIR] [--seeds 3 4]
"""

import argparse
import tempfile
from pathlib import Path

import h5py
import numpy as np

from rvelab.fe2.solver import run_fe2, summary
from rvelab.scene import load_scene

HERE = Path(__file__).resolve().parent


def run(scene_path, out, scheme=None, seed=None, micro_steps=None, refine=1):
    scene = load_scene(scene_path)
    scene["macro"]["load_steps"] *= refine  # the same path in smaller increments
    scene["macro"]["pressure_steps"] *= refine
    if scheme:
        scene["coupling"]["scheme"] = scheme
    if micro_steps:
        scene["coupling"]["micro_steps"] = micro_steps
    if seed is not None:
        scene["scene"]["seed"] = seed
    run_fe2(scene, out, progress=lambda *a: None)
    with h5py.File(out) as h5:
        g = h5["fe2"]
        curve = (g["displacement"][()], g["load"][()])
    return summary(out), curve


def write_reference(scene_path, path, refine=1):
    """The nested scheme's load-displacement curve, stored for tests/test_fe2.py (which need not run
    it), with the staggered scheme's micro steps on the same path."""
    import json

    with tempfile.TemporaryDirectory() as tmp:
        s, (d, load) = run(scene_path, Path(tmp) / "nested.h5", "nested", refine=refine)
        staggered, _ = run(scene_path, Path(tmp) / "staggered.h5", "staggered", refine=refine)
    path.write_text(json.dumps({"scene": Path(scene_path).name, "scheme": "nested", "refine": refine,
                                "micro_steps": s["micro_steps"], "staggered_micro_steps": staggered["micro_steps"],
                                "displacement": d.tolist(),
                                "load": load.tolist()}, indent=1) + "\n")
    print(f"{path}: {len(d)} load steps, {s['micro_steps']} micro steps, {s['wall_time']:.1f} s")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default=str(HERE.parent / "inputs" / "scenes" / "fe2-square-quick.toml"))
    ap.add_argument("--out", help="keep the result files here (default: a temporary directory)")
    ap.add_argument("--seeds", type=int, nargs="*", default=[], help="packing seeds for the peak-load spread")
    ap.add_argument("--micro-steps", type=int, nargs="*", default=[10], help="staggered micro steps per macro step")
    ap.add_argument("--write-reference", metavar="JSON",
                    help="only run the nested scheme and store its load curve here (the CI reference)")
    ap.add_argument("--refine", type=int, default=1,
                    help="with --write-reference: the scene's path in this many times more load steps")
    args = ap.parse_args()
    if args.write_reference:
        write_reference(args.scene, Path(args.write_reference), args.refine)
        return
    out = Path(args.out or tempfile.mkdtemp(prefix="fe2_schemes_"))
    out.mkdir(parents=True, exist_ok=True)

    rows = [("nested", None)] + [("staggered", n) for n in args.micro_steps]
    results = {}
    for scheme, n in rows:
        name = scheme if n is None else f"{scheme}-{n}"
        results[name] = run(args.scene, out / f"{name}.h5", scheme, micro_steps=n)
    ref_s, (d_ref, load_ref) = results["nested"]
    peak = np.abs(load_ref).max()
    print(f"{'scheme':>14} {'micro steps':>12} {'macro it':>9} {'wall s':>8} {'micro ratio':>11} "
          f"{'time ratio':>10} {'max |dload|/peak':>16} {'peak':>9}")
    for name, (s, (d, load)) in results.items():
        dev = np.abs(load - load_ref).max() / peak
        print(f"{name:>14} {s['micro_steps']:>12d} {s['macro_iterations']:>9d} {s['wall_time']:>8.1f} "
              f"{ref_s['micro_steps'] / s['micro_steps']:>11.1f} {ref_s['wall_time'] / s['wall_time']:>10.1f} "
              f"{dev:>16.2e} {load.max():>9.2f}")
    for seed in args.seeds:
        s, (d, load) = run(args.scene, out / f"seed-{seed}.h5", seed=seed)
        i = int(np.argmax(load))
        print(f"seed {seed}: peak load {load[i]:.2f} at top displacement {d[i]:.3f} "
              f"(final {load[-1]:.2f}), {s['micro_steps']} micro steps")


if __name__ == "__main__":
    main()
