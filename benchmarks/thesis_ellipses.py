"""The thesis's ellipse examples at full size: run (or resume) them, then summarise against the thesis.

Scenes (``inputs/scenes/thesis/``): ``ellipse-incline`` (5.2.1), ``ellipse-heap``
(5.2.2), ``ellipses-256`` (5.3.1) and its disc variant ``discs-256``. Raw
results go to ``--workdir`` (default ``benchmarks/results/thesis-ellipses``,
not committed); each scene resumes where an earlier run of this script
stopped. The summary (``benchmarks/summaries/thesis-ellipses.json``) and the
figures (``doc/figures/``) are what ``doc/ellipses.md`` reports.

    python benchmarks/thesis_ellipses.py [--only NAME ...] [--workdir DIR]

Run it alone on the machine: the run times in the summary are wall times.
"""

import argparse
import json
import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "inputs" / "scenes" / "thesis"
#: the scenes whose pictures of grains and roses go into doc/figures (the others: the stress overview)
PICTURES = ("ellipses-256", "discs-256", "ellipses-305-circle", "ellipses-187-wavy", "discs-187-wavy")
NAMES = ("ellipse-incline", "ellipse-heap", "ellipses-256", "discs-256", "ellipses-256-sawtooth",
         "ellipses-305-circle", "ellipses-161-circle", "ellipses-187-wavy", "discs-187-wavy")
FIGURES = ROOT / "doc" / "figures"
SUMMARY = ROOT / "benchmarks" / "summaries" / "thesis-ellipses.json"


def run(name, workdir):
    out = workdir / f"{name}.h5"
    rvelab = Path(sys.executable).parent / "rvelab"
    args = [str(rvelab), "run", str(SCENES / f"{name}.toml"), "--out", str(out)]
    if out.exists():
        args.append("--resume")
    subprocess.run(args, check=True)
    return out


def constraints(h5):
    return [c for c in "DPS" if c in h5]


def bound_order(h5):
    """Fraction of load steps with |sigma_11|, |sigma_22| and |sigma_12| ordered D >= P >= S
    (over the constraints the scene ran)."""
    groups = constraints(h5)
    s = {c: np.abs(h5[c]["sigma"][1:]) for c in groups}
    ok = {}
    for name, (i, j) in (("sigma11", (0, 0)), ("sigma22", (1, 1)), ("sigma12", (0, 1))):
        v = [s[c][:, i, j] for c in groups]
        ok[name] = float(np.mean(np.all([a >= b for a, b in zip(v, v[1:])], axis=0)))
    return ok


def summarise_rve(h5):
    out = {"bound_order_fraction": bound_order(h5), "constraints": {}}
    for c in constraints(h5):
        g = h5[c]
        f, sigma = g["F"][:], g["sigma"][:]
        shear = f[:, 0, 1]
        k_half = int(np.argmin(np.abs(shear - 0.5 * shear.max())))  # half the largest shear
        k_comp = int(np.argmax(shear > 0)) - 1
        out["constraints"][c] = {
            "sigma_end_of_compression": {"11": float(sigma[k_comp, 0, 0]), "22": float(sigma[k_comp, 1, 1])},
            "F12_half": float(shear[k_half]),
            "sigma_at_F12_half": {"11": float(sigma[k_half, 0, 0]), "22": float(sigma[k_half, 1, 1]),
                                 "12": float(sigma[k_half, 0, 1]), "21": float(sigma[k_half, 1, 0])},
            "sigma_at_end": {"11": float(sigma[-1, 0, 0]), "22": float(sigma[-1, 1, 1]),
                               "12": float(sigma[-1, 0, 1]), "21": float(sigma[-1, 1, 0])},
            "coordination_end": float(g["coordination"][-1]),
            "relax_steps_mean": float(np.mean(g["relax_steps"][:])),
            "converged_fraction": float(np.mean(g["converged"][:])),
            "wall_seconds": float(np.sum(g["wall_time"][:])),
            "load_steps": int(len(f)),
        }
    return out


def summarise(name, out):
    with h5py.File(out, "r") as h5:
        if name == "ellipse-incline":
            g = h5["stages"]
            return {"angle_to_plane_deg": float(g["angle_to_plane"][-1]),
                    "ellipse_speed": float(g["speed"][-1][0]),
                    "ellipse_creep_per_1e4_steps_over_b": float(g["creep_per_1e4_steps"][-1]),
                    "ellipse_travel": float(g["travel"][-1][0]), "disc_travel": float(g["travel"][-1][1]),
                    "disc_speed": float(g["speed"][-1][1]), "time": float(g["time"][-1]),
                    "thesis": "comes to rest; principal axis not parallel to the plane; a disc rolls away"}
        if name == "ellipse-heap":
            g = h5["stages"]
            return {"times": g["time"][:].tolist(), "slope_left_deg": g["slope_left"][:].tolist(),
                    "slope_right_deg": g["slope_right"][:].tolist(), "height": g["height"][:].tolist(),
                    "kinetic_energy": g["kinetic_energy"][:].tolist(),
                    "thesis": "final static state at t = 750 with a slope angle of 30 degrees"}
        summary = summarise_rve(h5)
        if name.endswith("sawtooth"):  # 5.3.2: stresses left when the first cycle's shear is undone
            for c in constraints(h5):
                f12 = h5[c]["F"][:, 0, 1]
                peak = int(np.argmax(f12))
                back = peak + int(np.argmax(f12[peak:] <= 1e-12))
                sig = h5[c]["sigma"][back]
                summary["constraints"][c]["after_first_cycle"] = {
                    "step": back, "12": float(sig[0, 1]), "21": float(sig[1, 0]), "22": float(sig[1, 1]),
                    "peak_12": float(h5[c]["sigma"][peak][0, 1])}
        work = out.with_suffix(".work") / "summary.json"
        if work.exists():
            rve = json.loads(work.read_text())
            summary["rve"] = {k: rve.get(k) for k in ("atoms", "frame", "links", "volume", "packing_fraction",
                                                     "void_ratio", "semi_axes", "aspect_ratio", "radii", "thesis")}
        return summary


def figures(name, out):
    from rvelab.cli import _plot

    png = Path(_plot(out))
    FIGURES.mkdir(exist_ok=True)
    extra = [png.with_name(png.stem + "-grains.png"), png.with_name(png.stem + "-roses.png")] if name in PICTURES else []
    for source in [png] + extra:
        if source.exists():
            shutil.copy(source, FIGURES / source.name)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--only", nargs="*", choices=NAMES, default=list(NAMES))
    ap.add_argument("--workdir", type=Path, default=ROOT / "benchmarks" / "results" / "thesis-ellipses")
    args = ap.parse_args()
    args.workdir.mkdir(parents=True, exist_ok=True)
    summary = json.loads(SUMMARY.read_text()) if SUMMARY.exists() else {}
    for name in args.only:
        out = run(name, args.workdir)
        summary[name] = summarise(name, out)
        figures(name, out)
        SUMMARY.parent.mkdir(exist_ok=True)
        SUMMARY.write_text(json.dumps(summary, indent=1) + "\n")
        print(json.dumps({name: summary[name]}, indent=1)[:3000])


if __name__ == "__main__":
    main()
