"""The contact tangent of a jammed FE² RVE against central differences, at rest and once contacts slide.

The square specimen's RVE (the thesis's law, jammed to its confining pressure)
scaled to ``--particles`` discs is relaxed at F = 1; its condensed contact
tangent (rvelab.fe2.tangent) is compared with central differences of P̄ over
±h in each component of F for growing h, with the number of contacts that
slide in the perturbed RVEs, and with the affine-only tangent (every grain
follows F, YADE's FEMxDEM) and the tangent without the remap term:

    .venv/bin/python benchmarks/fe2_tangent.py
"""

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def main():
    from rvelab.fe2 import microstructure, tangent
    from rvelab.fe2.comm import SerialComm
    from rvelab.fe2.farm import RVEFarm
    from rvelab.fe2.solver import micro_settings
    from rvelab.scene import load_scene
    from rvelab.scene_rve import build_rve
    from rvelab.scene_text import set_keys

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scene", default=str(HERE.parent / "inputs" / "scenes" / "thesis" / "6.3.1-square-1e4.toml"))
    ap.add_argument("--particles", type=int, default=60)
    ap.add_argument("--steps", type=float, nargs="+", default=[1e-6, 1e-5, 1e-4, 1e-3])
    ap.add_argument("--work", default=str(HERE / "results" / "fe2_tangent"))
    args = ap.parse_args()
    work = Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    path = work / "scene.toml"
    path.write_text(set_keys(Path(args.scene).read_text(), {"build.particles": args.particles}, args.scene))
    scene = load_scene(path)
    rve = build_rve(scene)
    micro = micro_settings(scene, float(np.mean(rve.radii)))
    ref = microstructure.jammed_reference(rve, micro, 0.0, work / "ref", jam_pressure=scene["micro"]["jam_pressure"])
    tight = replace(micro, tol=1e-14, max_steps=20000, chunk=200)
    rows = []
    for h in args.steps:
        farm = RVEFarm(ref.rve, 9, tight, work, SerialComm(), 9, prefix=f"h{h:g}")
        try:
            farm.set_F(np.tile(np.eye(3), (9, 1, 1)))
            farm.relax()
            C = farm.contact_tangents()[0]
            islands, eps = farm.contact_state(0)
            contacts, x = islands[0]
            no_remap = tangent.penalty_tangent(*tangent.stiffness(x, contacts, micro.law, remap=False), farm.links,
                                               farm.link_vectors, farm.volume, *eps)
            affine = tangent.affine_tangent(x, contacts, micro.law, farm.volume)
            farm.set_F(tangent.central_difference_F(h))
            farm.relax()
            P = farm.first_piola()
            after, _ = farm.contact_state(0)
            sliding = int(max(tangent.sliding(c, micro.law).sum() for c, _ in after[1:]))
        finally:
            farm.close()
        fd = tangent.central_difference(P, h)
        scale = np.abs(fd).max()
        rows.append((h, len(contacts.a), sliding, np.abs(C - fd).max() / scale, np.abs(no_remap - fd).max() / scale,
                     affine[0, 0] / fd[0, 0], affine[1, 1] / fd[1, 1], affine[3, 3] / fd[3, 3]))
    lines = [f"RVE of {ref.rve.natoms} discs (with the frame's copies), jammed to {scene['micro']['jam_pressure']:g}",
             "", "| h | contacts | sliding after ±h (most of 8) | tangent vs central differences | without the remap "
             "term | affine-only / central: 1111, 1212, 2222 |", "|---|---|---|---|---|---|"]
    for h, n, s, e, e2, a11, a12, a22 in rows:
        lines.append(f"| {h:g} | {n} | {s} | {e:.1e} | {e2:.2f} | {a11:.2f}, {a12:.2f}, {a22:.2f} |")
    print("\n".join(lines))


if __name__ == "__main__":
    sys.exit(main())
