"""Error against run time, per constraint D, P, S: what accuracy a given wall time buys.

Three studies (``rvelab.validate.runtime`` has the code, ``rvelab validate
--quick`` runs a small part of each as its table 6):

md       fcc Cu RVE (3^3 cells, 172 atoms, EAM) at F11 = 1.01 and 300 K (Langevin,
         dynamic stress, default penalty): RMS error of the time-averaged stress
         over non-overlapping windows against a reference 10x the longest window,
         with the block-averaging error bar the windows report, and wall time.
relax    granular RVE (100 spheres, Hertz-Mindlin, friction 25 deg; compression 6 %
         then shear F12 = 0.06 in 6 load steps, through the scene driver): stress
         error along the path against the relaxation tolerance E_kin/E_kin,max <= tol
         and the wall time, for the thesis's damping schedule (Box 9 values and the
         shipped scenes' slower growth) and for Cundall damping; the reference of
         each damping is its own run at tol 1e-10.
penalty  fcc Cu RVE (3^3 cells) relaxed at 0 K by damped dynamics (fix rve/relax):
         constraint residual and error of sigma(1.01) - sigma(I) against the
         penalty (factors of the default, omega dt = 0.5 at 2 fs), the largest
         stable time step the fixes' stability guard reports for each penalty, the
         time step used and the wall time; the reference is conjugate gradients at
         4096 x the default. Then the cheapest run that reaches a given accuracy.

Prints markdown tables, writes PNG plots and the numbers (JSON) to --out:

    .venv/bin/python benchmarks/error_vs_runtime.py --out results/runtime [--parts md relax penalty]

One process, one thread; all runs of one study are timed in the same process.
"""

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np

from rvelab.validate import plots, runtime


def md_table(md):
    lines = ["| constraint | window [steps] | window [ps] | windows | wall per window [s] | RMS error [GPa] "
             "| error bar [GPa] | bar / error |", "|---|---|---|---|---|---|---|---|"]
    for kind, r in md.items():
        for w, n, wall, e, p in zip(r["windows"], r["count"], r["wall"], r["rms"], r["predicted"]):
            lines.append(f"| {kind} | {w} | {w * r['timestep_ps']:g} | {n} | {wall:.3f} | {e:.3f} | {p:.3f} "
                         f"| {p / e:.2f} |")
    lines.append("")
    for kind, r in md.items():
        ref = ", ".join(f"{v:.2f}" for v in np.diag(r["reference"]))
        lines.append(f"{kind}: reference sigma_11, 22, 33 = {ref} GPa "
                     f"(+- {', '.join(f'{v:.3f}' for v in np.diag(r['reference_err']))}) over "
                     f"{r['reference_steps']} steps; {r['us_per_step']:.0f} us per sampled step; stationary "
                     f"{r['stationary']}; frame volume change windows -> reference {100 * r['volume_change']:+.2f} %")
    return "\n".join(lines)


def relax_table(relax):
    lines = ["| constraint | damping | tol | relaxation steps | wall [s] | all converged | stress error |",
             "|---|---|---|---|---|---|---|"]
    refs = {}
    for (kind, name), r in relax.items():
        ref = r["reference"]
        scale = np.abs(ref["sigma"]).max()
        for tol, steps, wall, conv, e in zip(r["tol"], r["steps"], r["wall"], r["converged"], r["error"]):
            lines.append(f"| {kind} | {name} | {tol:g} | {steps} | {wall:.2f} | {conv} | {e:.2e} |")
        lines.append(f"| {kind} | {name} | reference {ref['tol']:g} | {ref['steps']} | {ref['wall']:.2f} | "
                     f"{ref['converged']} | (path scale {scale:.3g}) |")
        refs.setdefault(kind, {})[name] = ref["sigma"]
    lines.append("")
    for kind, by in refs.items():
        names = list(by)
        for name in names[:-1]:
            a, b = by[name], by[names[-1]]
            lines.append(f"{kind}: reference of '{name}' vs reference of '{names[-1]}': "
                         f"{runtime.path_error(a, b, max(np.abs(a).max(), np.abs(b).max())):.2e} "
                         "(largest difference over the path / the larger path scale)")
    return "\n".join(lines)


TARGETS = (1e-2, 1e-3, 1e-4)


def penalty_table(pen):
    lines = ["| constraint | eps / default | eps_f | largest stable dt [fs] | residual | stress error "
             "| dt [fs] (omega dt <= 0.5) | steps | wall [s] | dt [fs] (0.9 dt_max) | steps | wall [s] |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for kind, r in pen.items():
        for i, f in enumerate(r["factor"]):
            lines.append(f"| {kind} | {f:g} | {r['eps'][i]:.4g} | {1000 * r['dt_max'][i]:.4g} | "
                         f"{r['residual'][i]:.2e} | {r['error'][i]:.2e} | {1000 * r['dt'][i]:.4g} | {r['steps'][i]} | "
                         f"{r['wall'][i]:.2f} | {1000 * r['dt_edge'][i]:.4g} | {r['steps_edge'][i]} | "
                         f"{r['wall_edge'][i]:.2f} |")
    lines += ["", "Cheapest run (fewest time steps; wall time of that run) that reaches a target error of "
              "sigma(F) - sigma(I):", "", "| constraint | target error | cheapest run | steps | wall [s] |",
              "|---|---|---|---|---|"]
    for kind, r in pen.items():
        runs = [(r["steps"][i], r["wall"][i], r["error"][i], f"eps = {f:g} x default, dt {1000 * r['dt'][i]:.3g} fs")
                for i, f in enumerate(r["factor"])]
        runs += [(r["steps_edge"][i], r["wall_edge"][i], r["error_edge"][i],
                  f"eps = {f:g} x default, dt {1000 * r['dt_edge'][i]:.3g} fs") for i, f in enumerate(r["factor"])]
        for target in TARGETS:
            ok = sorted(x for x in runs if x[2] <= target)
            best = ok[0] if ok else None
            lines.append(f"| {kind} | {target:g} | {best[3] if best else 'none of the runs'} | "
                         f"{best[0] if best else '-'} | {f'{best[1]:.2f}' if best else '-'} |")
    return "\n".join(lines)


def _jsonable(x):
    if isinstance(x, dict):
        return {(" / ".join(k) if isinstance(k, tuple) else str(k)): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, (np.floating, np.integer, np.bool_)):
        return x.item()
    return x


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="results/runtime", help="directory for PNG plots and runtime.json")
    ap.add_argument("--parts", nargs="+", default=["md", "relax", "penalty"], choices=["md", "relax", "penalty"])
    ap.add_argument("--kinds", nargs="+", default=["D", "P", "S"], choices=["D", "P", "S"])
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="rvelab-runtime-") as tmp:
        run(args, out, Path(tmp))


def run(args, out, work):
    data = {}
    if "md" in args.parts:
        t0 = time.perf_counter()
        md = runtime.md_windows(kinds=args.kinds, windows=(100, 200, 500, 1000, 2000), equilibration=5000,
                                workdir=work / "md", log=print)
        print(f"\n### MD: time-averaged stress against window ({time.perf_counter() - t0:.0f} s)\n")
        print(md_table(md), flush=True)
        plots.plot_md_windows(md, out / "md_error_vs_window.png")
        data["md"] = md
    if "relax" in args.parts:
        t0 = time.perf_counter()
        relax = runtime.relaxation_tolerances(kinds=args.kinds, tolerances=(1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7),
                                              reference_tol=1e-10, max_steps=50000, workdir=work / "relax",
                                              log=print)
        print(f"\n### Granular: stress error against relaxation tolerance ({time.perf_counter() - t0:.0f} s)\n")
        print(relax_table(relax), flush=True)
        plots.plot_relaxation(relax, out / "granular_error_vs_tolerance.png")
        data["relax"] = {k: {kk: vv for kk, vv in v.items() if kk != "reference"} for k, v in relax.items()}
    if "penalty" in args.parts:
        t0 = time.perf_counter()
        pen = runtime.penalties(kinds=args.kinds, workdir=work / "penalty", log=print)
        print(f"\n### Penalty: residual, stress error, stable time step and wall time "
              f"({time.perf_counter() - t0:.0f} s)\n")
        print(penalty_table(pen), flush=True)
        plots.plot_penalty(pen, out / "penalty_error_vs_eps.png")
        data["penalty"] = pen
    (out / "runtime.json").write_text(json.dumps(_jsonable(data), indent=1) + "\n")
    print(f"\nwrote {out}")


if __name__ == "__main__":
    main()
