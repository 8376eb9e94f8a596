"""How the biaxial test depends on its band trigger (thesis 6.3.2, issue: FE² at the thesis's scale).

The thesis lowers the friction "slightly" in the elements where the shear band
should form and gives neither the reduction nor the elements. This runs a
reduced `6.3.2-biaxial` (the thesis's law and RVE setup scaled to
``--particles`` discs, ``--nx`` x ``--ny`` squares halved into P1 triangles,
the full path: d = -2 in 40 load steps at the scene's loading rate) once
without a trigger and once for each reduced friction angle (``--angles``) in
the elements within ``--half-width`` of the scene's line (45 + 33/2 degrees
through the specimen's centre). Per case:

* the peak of the load and where it is, the load at the end over the peak;
* the largest mobilised friction angle phi_m and its axial strain (the thesis:
  about 33 degrees, shf03);
* where the strain localises at the end: the mean of the largest in-plane
  shear strain (from the Green-Lagrange strain of F) in the trigger's elements
  over the mean elsewhere (the same elements in every case, so the case
  without a trigger says where the band forms on its own), and the
  orientation of the tenth of the elements that shear most (the principal
  axis of their centroids, degrees to the horizontal; Coulomb's band for
  phi_m = 33 is at 61.5, i.e. 118.5 measured as the line rises to the left);
* iterations, micro steps and wall time.

Cost: load step 1 of the default case took 44 macro iterations and 27 s on
one core shared with two other jobs.

Each case is a result file in ``--results`` (default
benchmarks/results/fe2_band), resumed if it is there; the table is printed and
written as Markdown (``--summary``), the figure to ``--png`` (load-displacement,
phi_m and the sheared meshes). Each result file read also leaves a digest
(its load-step arrays and mesh, without RVE states and checkpoints: some
hundred kilobytes) in ``--digests`` (default benchmarks/summaries/fe2_band,
committed), and a case whose result file is gone is reported from its digest,
so ``--report`` rebuilds the table and figure on a machine that ran none of
the cases, and a new case can join those run elsewhere:

    .venv/bin/python benchmarks/fe2_band_trigger.py
    .venv/bin/python benchmarks/fe2_band_trigger.py --angles 29 27 24 --nx 4 --ny 8 --particles 60
"""

import argparse
import time
from pathlib import Path

import h5py
import numpy as np

HERE = Path(__file__).resolve().parent
SCENE = HERE.parent / "inputs" / "scenes" / "thesis" / "6.3.2-biaxial.toml"


def case_scene(directory, angle, args):
    """The reduced biaxial scene of one case as a file in ``directory``: ``angle`` None is no trigger."""
    import tomllib

    from rvelab.scene_text import set_keys

    text = SCENE.read_text()
    macro = tomllib.loads(text)["macro"]
    band, steps = macro["weak_band"], args.load_steps or macro["load_steps"]
    name = "none" if angle is None else f"{angle:g}"
    values = {"scene.name": f"6.3.2-biaxial-band-{name}", "build.particles": args.particles,
              "macro.nx": args.nx, "macro.ny": args.ny, "coupling.measure_floor": False,
              "macro.load_steps": steps, "macro.displacement": macro["displacement"] * steps / macro["load_steps"],
              "macro.weak_band": [] if angle is None else [*band[:3], args.half_width],
              "micro.weak_friction_angle": 0.0 if angle is None else float(angle),
              **{k: tomllib.loads(f"v = {v}")["v"] for k, v in (kv.split("=", 1) for kv in args.set)}}
    path = Path(directory) / f"band-{name}.toml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(set_keys(text, values, str(SCENE)))
    return path, band


def run_case(path, out):
    from rvelab.fe2.solver import run_fe2
    from rvelab.scene import load_scene

    t0 = time.perf_counter()
    run_fe2(load_scene(path), out, resume=out.exists(), progress=lambda *a: None)
    return time.perf_counter() - t0


def shear_strain(F):
    """The largest in-plane engineering shear strain of the Green-Lagrange strain of F (..., 3, 3)."""
    F = np.asarray(F)[..., :2, :2]
    E = 0.5 * (np.swapaxes(F, -1, -2) @ F - np.eye(2))
    return 2 * np.sqrt((0.5 * (E[..., 0, 0] - E[..., 1, 1])) ** 2 + E[..., 0, 1] ** 2)


def band_orientation(centroids, weight):
    """Degrees (0-180) to the horizontal of the principal axis of the centroids (n, 2), weighted."""
    c = centroids - np.average(centroids, axis=0, weights=weight)
    cov = (weight[:, None, None] * c[:, :, None] * c[:, None, :]).sum(axis=0)
    w, v = np.linalg.eigh(cov)
    axis = v[:, np.argmax(w)]
    return float(np.degrees(np.arctan2(axis[1], axis[0])) % 180)


def summarise(out, band, half_width):
    """The measures of one result file (see the module docstring)."""
    from rvelab.fe2.solver import near_band

    with h5py.File(out, "r") as h5:
        g = h5["fe2"]
        data = {k: g[k][()] for k in ("displacement", "load", "F", "d", "macro_iterations", "micro_steps",
                                      "wall_time", "axial_strain", "friction_angle", "converged")}
        verts, tris = h5["mesh/vertices"][()], h5["mesh/triangles"][()].astype(int)
        stopped = h5.attrs.get("stopped", "")
    per_element = len(data["F"][-1]) // len(tris)
    gamma = shear_strain(data["F"][-1]).reshape(len(tris), per_element).mean(axis=1)
    centroids = verts[tris].mean(axis=1)
    zone = near_band(centroids, [*band[:3], half_width])  # the same elements in every case
    top = gamma >= np.quantile(gamma, 0.9)
    k = int(np.argmax(data["load"]))
    j = int(np.argmax(data["friction_angle"]))
    return {"steps": len(data["load"]) - 1, "stopped": stopped, "converged": int(data["converged"][1:].sum()), "peak": float(data["load"][k]),
            "d_peak": float(-data["displacement"][k]), "end_over_peak": float(data["load"][-1] / data["load"][k]),
            "phi_m": float(data["friction_angle"][j]), "phi_strain": float(data["axial_strain"][j]),
            "zone_ratio": float(gamma[zone].mean() / gamma[~zone].mean()),
            "orientation": band_orientation(centroids[top], gamma[top]),
            "iterations": int(data["macro_iterations"][1:].sum()), "micro": int(data["micro_steps"][1:].sum()),
            "wall": float(data["wall_time"].sum()), "data": data, "verts": verts, "tris": tris, "gamma": gamma,
            "zone": zone}


def table(rows, args, band):
    lines = [f"Reduced 6.3.2-biaxial: {args.particles}-disc RVEs, {args.nx} x {args.ny} squares halved "
             f"({2 * args.nx * args.ny} P1 triangles and RVEs), {args.load_steps or 40} of the 40 load steps to "
             f"d = -2 (a case short of them is still to be resumed); trigger: the elements "
             f"within {args.half_width:g} of the line at {band[2]:g} deg through ({band[0]:g}, {band[1]:g}), "
             f"30 deg elsewhere.", "",
             "| trigger | load steps (converged) | peak load | d at the peak | end / peak | largest phi_m (deg) | at -ln(H/H0) "
             "| shear strain in the trigger's elements / elsewhere | band orientation (deg) | iterations "
             "| micro steps | wall (s) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, s in rows:
        steps = f"{s['steps']} ({s['converged']})" + (f" (stopped: {s['stopped']})" if s["stopped"] else "")
        lines.append(f"| {name} | {steps} | {s['peak']:.4g} | {s['d_peak']:.2f} | {s['end_over_peak']:.3f} "
                     f"| {s['phi_m']:.1f} | {s['phi_strain']:.3g} | {s['zone_ratio']:.2f} | {s['orientation']:.0f} "
                     f"| {s['iterations']} | {s['micro']} | {s['wall']:.0f} |")
    return "\n".join(lines)


def figure(rows, png):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(rows)
    fig = plt.figure(figsize=(3.2 * max(n, 3), 7.5))
    gs = fig.add_gridspec(2, max(n, 3), wspace=0.45)  # room for the phi_m panel's label
    ax_load, ax_phi = fig.add_subplot(gs[0, 0:2]), fig.add_subplot(gs[0, 2:])
    vmax = max(s["gamma"].max() for _, s in rows)
    for c, (name, s) in enumerate(rows):
        d = s["data"]
        ax_load.plot(-d["displacement"], d["load"], lw=1.2, label=name)
        ax_phi.plot(d["axial_strain"], d["friction_angle"], lw=1.2, label=name)
        ax = fig.add_subplot(gs[1, c])
        nv = len(s["verts"])
        u = d["d"][-1]
        x = s["verts"] + np.stack([u[0:2 * nv:2], u[1:2 * nv:2]], axis=1)
        tpc = ax.tripcolor(x[:, 0], x[:, 1], s["tris"], facecolors=s["gamma"], vmin=0, vmax=vmax, cmap="viridis")
        ax.triplot(x[:, 0], x[:, 1], s["tris"][s["zone"]], color="w", lw=0.5)
        ax.set_aspect("equal")
        ax.set_title(f"trigger {name}", fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.colorbar(tpc, ax=fig.axes[2:], shrink=0.8, label="largest shear strain at the end (white: trigger)")
    ax_load.set_xlabel("top displacement -d")
    ax_load.set_ylabel("load (per unit thickness)")
    ax_load.legend(frameon=False, fontsize=8)
    ax_phi.axhline(33, color="0.5", lw=0.8, ls=":")
    ax_phi.text(0.0, 33.3, "shf03: 33 deg", fontsize=8, color="0.4")
    ax_phi.set_xlabel(r"axial strain $-\ln(H/H_0)$")
    ax_phi.set_ylabel(r"mobilised friction angle $\phi_m$ [deg]")
    fig.suptitle("thesis 6.3.2 (Figs. 64-66): the reduced biaxial test against its band trigger", fontsize=11)
    fig.savefig(png, dpi=110, bbox_inches="tight")
    plt.close(fig)


def main():
    from rvelab.thesis.stored import write_digest

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--angles", type=float, nargs="*", default=[29.0, 27.0, 24.0],
                    help="friction angles (deg) of the trigger's elements; a case without a trigger runs first "
                         "(none given: that case alone)")
    ap.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                    help="a change of every case's scene (another coupling scheme, say: give it its own "
                         "--results, --digests, --summary and --png)")
    ap.add_argument("--no-baseline", action="store_true",
                    help="leave out the case without a trigger (e.g. when another process runs it)")
    ap.add_argument("--particles", type=int, default=60)
    ap.add_argument("--nx", type=int, default=4)
    ap.add_argument("--ny", type=int, default=8)
    ap.add_argument("--load-steps", type=int, default=0, help="the first n of the 40 (same increments)")
    ap.add_argument("--half-width", type=float, default=0.8, help="of the trigger's band (the scene's: 0.4)")
    ap.add_argument("--results", default=str(HERE / "results" / "fe2_band"))
    ap.add_argument("--digests", default=str(HERE / "summaries" / "fe2_band"),
                    help="the committed digests of the cases (written from the result files, read without them)")
    ap.add_argument("--png", default=str(HERE.parent / "doc" / "figures" / "fe2-band-trigger.png"))
    ap.add_argument("--summary", default=str(HERE / "summaries" / "fe2-band-trigger.md"))
    ap.add_argument("--report", action="store_true", help="only the table and figure of the result files there")
    args = ap.parse_args()

    results = Path(args.results)
    rows = []
    for angle in [*([] if args.no_baseline else [None]), *args.angles]:
        path, band = case_scene(results, angle, args)
        out = path.with_suffix(".h5")
        name = "none" if angle is None else f"{angle:g} deg"
        if not args.report:
            wall = run_case(path, out)  # a stop signal checkpoints the case; run again to resume it
            print(f"{name}: {wall:.0f} s this run", flush=True)
        digest = Path(args.digests) / out.name
        if out.exists():
            write_digest(out, digest)
        if digest.exists():
            rows.append((name, summarise(digest, band, args.half_width)))
    if not rows:
        raise SystemExit(f"no result files in {results} and no digests in {args.digests}: "
                         "run without --report first")
    text = table(rows, args, band)
    print("\n" + text)
    Path(args.summary).write_text(text + "\n")
    figure(rows, args.png)
    print(f"\nwrote {args.png} and {args.summary}")


if __name__ == "__main__":
    main()
