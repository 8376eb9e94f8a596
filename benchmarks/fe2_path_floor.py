"""FE² coupling variants side by side against the quasi-static path floor (rvelab.fe2.path_floor).

Runs one FE² scene under several ``[coupling]`` variants (``--variant
NAME:KEY=VALUE,KEY=VALUE``; the default set compares today's quasi-newton
scheme with the contact-tangent preconditioner and per-RVE micro work), each
alone, one after the other, and prints per variant the totals over load steps
1.. (macro iterations, micro RVE-steps, the path floor, their ratio, wall
time) and the load at every load step, as a Markdown table (``--summary``):

    .venv/bin/python benchmarks/fe2_path_floor.py inputs/scenes/thesis/6.3.1-square-quick.toml \\
        --set coupling.strain_rate=3e-6
"""

import argparse
import time
import tomllib
from pathlib import Path

import h5py
import numpy as np

HERE = Path(__file__).resolve().parent
VARIANTS = [
    "elastic-uniform:coupling.preconditioner=\"elastic\",coupling.micro_work=\"uniform\"",
    "tangent-uniform:coupling.preconditioner=\"tangent\",coupling.micro_work=\"uniform\"",
    "elastic-per-rve:coupling.preconditioner=\"elastic\",coupling.micro_work=\"per-rve\",micro.rves_per_instance=1",
    "tangent-per-rve:coupling.preconditioner=\"tangent\",coupling.micro_work=\"per-rve\",micro.rves_per_instance=1",
]


def parse(pairs):
    out = {}
    for kv in pairs:
        if kv:
            key, value = kv.split("=", 1)
            out[key.strip()] = tomllib.loads(f"v = {value}")["v"]
    return out


def run_variant(scene_path, name, changes, results):
    from rvelab.fe2.solver import run_fe2
    from rvelab.scene import load_scene
    from rvelab.scene_text import set_keys

    text = Path(scene_path).read_text()
    path = Path(results) / f"{Path(scene_path).stem}-{name}.toml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(set_keys(text, {"scene.name": f"{Path(scene_path).stem}-{name}", **changes}, str(scene_path)))
    out = path.with_suffix(".h5")
    out.unlink(missing_ok=True)
    t0 = time.perf_counter()
    run_fe2(load_scene(path), out, progress=lambda *a, **k: None)
    wall = time.perf_counter() - t0
    with h5py.File(out, "r") as h5:
        g = h5["fe2"]
        return {"name": name, "iterations": g["macro_iterations"][1:], "micro": g["micro_steps"][1:],
                "path": g["path_floor"][1:], "load": g["load"][()], "converged": g["converged"][()], "wall": wall,
                "cap": h5.attrs["path_floor_cap"]}


def table(rows):
    lines = ["| variant | macro iterations | micro RVE-steps | path floor | micro / path floor | per step | "
             "wall s | all converged |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        ratio = r["micro"] / np.where(r["path"] > 0, r["path"], np.nan)
        lines.append(f"| {r['name']} | {int(r['iterations'].sum())} | {int(r['micro'].sum())} | "
                     f"{r['path'].sum():.0f} | {r['micro'].sum() / r['path'].sum():.2f} | "
                     f"{', '.join(f'{x:.2f}' for x in ratio)} | {r['wall']:.1f} | {bool(np.all(r['converged']))} |")
    lines += ["", "| variant | load per load step | relative to the first variant |", "|---|---|---|"]
    for r in rows:
        rel = np.abs(r["load"] - rows[0]["load"]) / np.abs(rows[0]["load"])
        lines.append(f"| {r['name']} | {', '.join(f'{x:.5g}' for x in r['load'])} | max {rel.max():.2e} |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene")
    ap.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE", help="for every variant")
    ap.add_argument("--variant", action="append", default=[], metavar="NAME:SECTION.KEY=VALUE,...")
    ap.add_argument("--results", default=str(HERE / "results" / "fe2_path_floor"))
    ap.add_argument("--summary", default=None, help="write the table to this Markdown file")
    args = ap.parse_args()
    common = parse(args.set)
    rows = []
    for spec in args.variant or VARIANTS:
        name, _, pairs = spec.partition(":")
        rows.append(run_variant(args.scene, name, {**common, **parse(pairs.split(","))}, args.results))
        print(f"{name}: done in {rows[-1]['wall']:.1f} s", flush=True)
    text = table(rows)
    print(text)
    if args.summary:
        Path(args.summary).write_text(text + "\n")


if __name__ == "__main__":
    main()
