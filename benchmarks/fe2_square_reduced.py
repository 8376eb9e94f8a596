"""The square specimen of thesis 6.3.1 at a tenth of its cost, to the end of its path.

`6.3.1-square-1e4` (150 RVEs of 218 discs) takes 5.1 h on two cores to its
load step 10, and its load step 11 does not converge (doc/fe2.md). This runs
the same scene with the RVE setup scaled to ``--particles`` discs and the
mesh to ``--nx`` x ``--ny`` squares halved into P2 triangles (three sampling
points each, as in the thesis), the full path (d = -4.0 in 20 load steps at
the scene's rate cap), so that what stops the full run can be seen, and a
remedy measured, within an hour or two. ``--set SECTION.KEY=VALUE`` changes the
scene (a remedy to try); the case's name then carries the changes. With
``--branch`` such a case does not start anew: it continues the case without
changes from that result file's last checkpoint (inside a load step where it
stopped there), its scene replaced by the changed one (the old one kept in the
file's ``scene_history``), so a remedy is measured on the step that stalls.

Per load step: the top displacement, the load, macro iterations, micro steps,
|r|/|f_int| at the step's end, whether it converged, the RVEs that carry no
stress (their count at each of the three sampling points of their element)
and the wall time; a step in progress shows the iteration and residual of
its last in-step checkpoint. The table is printed and written as Markdown
(``--summary``); the result file (``--results``) resumes, and a digest of it
(its load-step arrays, without RVE states and checkpoints) to ``--digests``
(committed), from which ``--report`` works where the result file is gone:

    .venv/bin/python benchmarks/fe2_square_reduced.py
    .venv/bin/mpiexec -n 2 .venv/bin/python benchmarks/fe2_square_reduced.py   # on both cores
    .venv/bin/python benchmarks/fe2_square_reduced.py --report
"""

import argparse
import json
import os
import time
from pathlib import Path

import h5py
import numpy as np

HERE = Path(__file__).resolve().parent
SCENE = HERE.parent / "inputs" / "scenes" / "thesis" / "6.3.1-square-1e4.toml"


def case_scene(directory, args):
    """The reduced scene as a file in ``directory``, and its name."""
    import tomllib

    from rvelab.scene_text import set_keys

    changes = dict(kv.split("=", 1) for kv in args.set)
    name = "6.3.1-square-1e4-reduced" + "".join(f"-{k.split('.')[-1]}-{v.strip(chr(34))}" for k, v in changes.items())
    values = {"scene.name": name, "build.particles": args.particles, "macro.nx": args.nx, "macro.ny": args.ny,
              "coupling.measure_floor": False, **{k: tomllib.loads(f"v = {v}")["v"] for k, v in changes.items()}}
    path = Path(directory) / f"{name}.toml"
    path.parent.mkdir(parents=True, exist_ok=True)
    part = path.with_name(f"{path.name}.{os.getpid()}")  # whole or not at all: every MPI rank writes it
    part.write_text(set_keys(SCENE.read_text(), values, str(SCENE)))
    os.replace(part, path)
    return path, name


def stressless(P, per_element):
    """Per load step, the RVEs without stress counted at each sampling point of their element."""
    from rvelab.thesis.fe2_relations import stressless_rves

    free = stressless_rves(P)  # the thesis report's criterion
    return np.stack([free[:, q::per_element].sum(axis=1) for q in range(per_element)], axis=1)


def table(path, name):
    with h5py.File(path, "r") as h5:
        g = h5["fe2"]
        data = {k: g[k][()] for k in ("displacement", "load", "macro_iterations", "micro_steps", "kinetic_ratio",
                                      "converged", "wall_time", "P")}
        per_element = len(data["P"][0]) // len(h5["mesh/triangles"])
        running = json.loads(h5.attrs["in_step"]) if h5.attrs.get("in_step") else None
        stopped = h5.attrs.get("stopped", "")
    free = stressless(data["P"], per_element)
    lines = [f"`{name}`: {len(data['P'][0])} RVEs ({per_element} per element), "
             f"load steps 0-{len(data['load']) - 1} done" + (f"; stopped: {stopped}" if stopped else ""), "",
             "| load step | top displacement | load | macro iterations | micro steps | \\|r\\|/\\|f_int\\| "
             "| converged | stressless RVEs (at sampling point 1 / 2 / 3) | wall s |",
             "|---|---|---|---|---|---|---|---|---|"]
    for k in range(len(data["load"])):
        lines.append(f"| {k} | {abs(data['displacement'][k]):.2f} | {data['load'][k]:.4g} "
                     f"| {data['macro_iterations'][k]:.0f} | {data['micro_steps'][k]:.0f} "
                     f"| {data['kinetic_ratio'][k]:.2g} | {'yes' if data['converged'][k] else 'no'} "
                     f"| {free[k].sum()} ({' / '.join(str(c) for c in free[k])}) | {data['wall_time'][k]:.0f} |")
    if running is not None:
        lines.append(f"| {int(running['step'])} (in progress) | | | {int(running['iteration'])} "
                     f"| {int(running['micro'])} | {float(running['ratio']):.2g} | | | {float(running['wall']):.0f} |")
    return "\n".join(lines)


def branch(base, out, text):
    """``out``: a copy of the result file ``base`` (and its work folder) whose scene is ``text``."""
    import shutil

    from rvelab.resume_check import scene_hash

    if not base.exists():
        raise SystemExit(f"--branch: no result file {base} of the case without changes to continue")
    shutil.copy2(base, out)
    shutil.copytree(base.with_suffix(".work"), out.with_suffix(".work"))
    with h5py.File(out, "r+") as h5:
        history = json.loads(h5.attrs.get("scene_history", "[]"))
        history.append({"scene": h5.attrs["scene"], "scene_sha256": h5.attrs["scene_sha256"], "branched_from": base.name})
        h5.attrs.update({"scene": text, "scene_sha256": scene_hash(text), "scene_history": json.dumps(history)})


def main():
    from rvelab.thesis.stored import write_digest

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--particles", type=int, default=60)
    ap.add_argument("--nx", type=int, default=3)
    ap.add_argument("--ny", type=int, default=3)
    ap.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                    help="a change of the scene (a remedy to measure)")
    ap.add_argument("--branch", action="store_true",
                    help="continue the case without changes from its last checkpoint under the --set changes")
    ap.add_argument("--results", default=str(HERE / "results" / "fe2_square_reduced"))
    ap.add_argument("--summary", default=str(HERE / "summaries" / "fe2-square-reduced.md"))
    ap.add_argument("--digests", default=str(HERE / "summaries" / "fe2_square_reduced"))
    ap.add_argument("--report", action="store_true", help="only the table of the result file or its digest")
    args = ap.parse_args()

    path, name = case_scene(args.results, args)
    out = path.with_suffix(".h5")
    if args.branch and not out.exists():
        branch(case_scene(args.results, argparse.Namespace(**{**vars(args), "set": []}))[0].with_suffix(".h5"),
               out, path.read_text())
    if not args.report:
        from rvelab.fe2.solver import run_fe2
        from rvelab.scene import load_scene

        from rvelab.fe2.comm import world

        t0 = time.perf_counter()
        try:
            run_fe2(load_scene(path), out, resume=out.exists())
        finally:  # a stop signal checkpoints the step: run again to resume it
            print(f"{name}: {time.perf_counter() - t0:.0f} s this run", flush=True)
        if world().rank != 0:  # under mpiexec: rank 0 writes the digest and the table
            return
    digest = Path(args.digests) / out.name
    if out.exists():
        with h5py.File(out, "r") as h5:  # the digest leaves the checkpoints out: keep where the step is
            step = h5.get("checkpoint/in_step")
            running = {k: float(step.attrs[k]) for k in ("step", "iteration", "micro", "ratio", "wall")} if step else {}
        write_digest(out, digest, in_step=json.dumps(running) if running else "")
    if not digest.exists():
        raise SystemExit(f"no result file {out} and no digest {digest}: run without --report first")
    text = table(digest, name)
    print("\n" + text)
    Path(args.summary).write_text(text + "\n")


if __name__ == "__main__":
    main()
