"""What exact enforcement and counting interactions once buy, side by side with the penalty.

Parts (doc/exact_constraints.md; numbers in benchmarks/README.md and doc/validation.md):

nn        nearest-neighbour Morse fcc (table 2b) under D and P, n = 4, 6, 8: sigma / sigma_CB - 1
          with the penalty (today: 1/(2n) plus the penalty's error), exact, exact + counted once.
peer      the granular P-RVE against the packing's periodic box (table 5), 150 spheres (seeds 1-3)
          and 1000: the raw fix stress against the box along the compression-shear path, without
          any post-processing weight: penalty, exact, exact + counted once.
eam       Cu (Mishin EAM) Cauchy-Born error of exact D and P against n, with and without the
          rule: what remains of the O(1/n) bias when the shared faces no longer count twice.
granular  error against run time of the granular RVE (100 spheres, compression then shear, Cundall
          damping to E_kin/E_kin,max <= 1e-8) under D and P: penalties at omega dt = 0.5 against
          exact at growing time steps; the reference is exact at 1e-10.
runtime   table 6's penalty study (fcc Cu 3^3 cells, damped relaxation to F11 = 1.01) beside the
          same relaxations under exact enforcement at growing time steps: the largest stable
          time step and the wall time to a 1e-3 stress error, errors against exact CG.
minimize  0 K CG iterations after F11 = 1.01 of the n = 6 Cu RVE (Mishin) under D and P,
          penalty (1e4 eV/Å^2) and exact.
study     the validation's crystal study (sizes of rvelab validate; --full: the benchmark
          sizes) with the penalty and exact: wall time, and the D >= P >= S energy bounds,
          under exact with no penalty allowance.

    .venv/bin/python benchmarks/exact_constraints.py --out benchmarks/results/exact [--parts nn peer ...]

One process, one thread. Time with nothing else on the cores.
"""

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np

from rvelab.validate import bounds, granular_peer, runtime
from rvelab.validate.crystal_rve import CrystalRVE
from rvelab.validate.materials import AL_MORSE_NN, CU_MISHIN
from rvelab.validate.references import cauchy_born_stress
from rvelab.validate.study import LOAD_CASES, run_study

VARIANTS = (("penalty", False), ("exact", False), ("exact", True))


def label(enforce, once):
    return f"{enforce}{' + counted once' if once else ''}"


def cauchy_born_errors(material, ns, kinds, variants, cases=("uniaxial 1%", "shear 5%")):
    """Stress change sigma(F) - sigma(I) over Cauchy-Born's, - 1 (largest component of sigma_CB), per
    kind, n, variant and case (the island's surface stress at F = I taken out, as in table 2)."""
    rows = []
    for kind in kinds:
        for n in ns:
            for enforce, once in variants:
                t0 = time.perf_counter()
                with CrystalRVE(n, kind, material=material, enforce=enforce, counted_once=once) as rve:
                    r0 = rve.relax(np.eye(3))
                    s0, ref0 = r0.sigma, cauchy_born_stress(material, r0.F_frame)
                    for case in cases:
                        rec = rve.relax(LOAD_CASES[case])
                        ref = cauchy_born_stress(material, rec.F_frame) - ref0
                        c = np.unravel_index(np.abs(ref).argmax(), ref.shape)
                        ds = rec.sigma - s0
                        rows.append({"kind": kind, "n": n, "variant": label(enforce, once), "case": case,
                                     "ratio_minus_1": float(ds[c] / ref[c] - 1.0),
                                     "error": float(np.abs(ds - ref).max() / np.abs(ref).max()),
                                     "iterations": rec.iterations})
                rows[-1]["wall"] = time.perf_counter() - t0
                print(f"  {kind} n={n} {label(enforce, once)}: " + ", ".join(
                    f"{r['case']} {r['ratio_minus_1']:+.3e}" for r in rows[-len(cases):]), flush=True)
    return rows


def part_nn(out):
    rows = cauchy_born_errors(AL_MORSE_NN, (4, 6, 8), ("D", "P"), VARIANTS)
    lines = ["| constraint | n | 1/(2n) | " + " | ".join(label(*v) for v in VARIANTS) + " |",
             "|---|---|---|" + "---|" * len(VARIANTS)]
    for kind in ("D", "P"):
        for n in (4, 6, 8):
            cells = []
            for v in VARIANTS:
                r = [x for x in rows if x["kind"] == kind and x["n"] == n and x["variant"] == label(*v)]
                cells.append(" / ".join(f"{x['ratio_minus_1']:+.7f}" for x in r))
            lines.append(f"| {kind} | {n} | {0.5 / n:.7f} | " + " | ".join(cells) + " |")
    return rows, "sigma / sigma_CB - 1, uniaxial 1 % / shear 5 %\n\n" + "\n".join(lines)


def part_eam(out):
    rows = cauchy_born_errors(CU_MISHIN, (4, 6, 8), ("D", "P"), VARIANTS[1:])
    lines = ["| constraint | n | " + " | ".join(label(*v) for v in VARIANTS[1:]) + " |",
             "|---|---|" + "---|" * 2]
    for kind in ("D", "P"):
        for n in (4, 6, 8):
            cells = []
            for v in VARIANTS[1:]:
                r = [x for x in rows if x["kind"] == kind and x["n"] == n and x["variant"] == label(*v)]
                cells.append(" / ".join(f"{x['ratio_minus_1']:+.3f}" for x in r))
            lines.append(f"| {kind} | {n} | " + " | ".join(cells) + " |")
    return rows, ("Cu EAM: (sigma(F) - sigma(I)) / sigma_CB - 1, uniaxial 1 % / shear 5 %\n\n" + "\n".join(lines))


def part_peer(out):
    cases = [(150, 1), (150, 2), (150, 3), (1000, 1)]
    rows, lines = [], ["| spheres | seed | variant | raw pressure / box - 1, per load step | worst component / "
                       "path scale | P-RVE wall [s] | box wall [s] |", "|---|---|---|---|---|---|---|"]
    for n, seed in cases:
        with tempfile.TemporaryDirectory(prefix=f"rvelab-peer-{n}-") as tmp:
            work = Path(tmp)
            packing, rve, _ = granular_peer.build_case(n, seed, work)
            box = granular_peer.box_side(granular_peer.load_scene_text(n, seed, work), packing, work)
            pb, scale = granular_peer.pressure(box["box_sigma"]), float(np.abs(box["box_sigma"]).max())
            for enforce, once in VARIANTS:
                scene = granular_peer.load_scene_text(n, seed, work, enforce, "on" if once else "off")
                r = granular_peer.rve_side(scene, packing, rve, work)
                rel = granular_peer.pressure(r["rve_sigma"])[1:] / pb[1:] - 1.0
                worst = float(np.abs(r["rve_sigma"] - box["box_sigma"]).max() / scale)
                rows.append({"n": n, "seed": seed, "variant": label(enforce, once), "pressure_rel": rel.tolist(),
                             "worst": worst, "rve_s": r["rve_s"], "box_s": box["box_s"],
                             "steps": r["rve_steps"].tolist()})
                lines.append(f"| {n} | {seed} | {label(enforce, once)} | "
                             + " ".join(f"{v:+.3f}" for v in rel) + f" | {worst:.3f} | {r['rve_s']:.1f} | "
                             f"{box['box_s']:.1f} |")
                print("  " + lines[-1], flush=True)
    return rows, "\n".join(lines)


def part_runtime(out):
    kinds = ("D", "P", "S")
    pen = runtime.penalties(kinds=kinds, factors=(1 / 4, 1.0, 4.0, 16.0, 64.0, 256.0), edge=False, log=print)
    ex = runtime.exact_relaxations(kinds=kinds, timesteps=(0.002, 0.004, 0.006, 0.008, 0.010), log=print)
    lines = ["| constraint | enforcement | dt [fs] | dt_max [fs] | stress error | wall [s] | steps |",
             "|---|---|---|---|---|---|---|"]
    summary = {}
    for kind in kinds:
        d_ref = ex[kind]["reference"]["change"]
        p, e = pen[kind], ex[kind]
        perr = [float(np.abs(np.asarray(c) - d_ref).max() / np.abs(d_ref).max()) for c in p["change"]]
        for f, dt, dtm, err, wall, steps in zip(p["factor"], p["dt"], p["dt_max"], perr, p["wall"], p["steps"]):
            lines.append(f"| {kind} | penalty {f:g} x | {dt * 1e3:.3g} | {dtm * 1e3:.3g} | {err:.2e} | {wall:.2f} "
                         f"| {steps} |")
        for dt, err, wall, steps, ok in zip(e["dt"], e["error"], e["wall"], e["steps"], e["converged"]):
            lines.append(f"| {kind} | exact | {dt * 1e3:.3g} | - | {err:.2e}{'' if ok else ' (not converged)'} "
                         f"| {wall:.2f} | {steps} |")
        ok_p = [w for w, err in zip(p["wall"], perr) if err <= 1e-3]
        ok_e = [w for w, err, c in zip(e["wall"], e["error"], e["converged"]) if err <= 1e-3 and c]
        stable = [dt for dt, c in zip(e["dt"], e["converged"]) if c]
        summary[kind] = {"cheapest_penalty_1e-3_s": min(ok_p) if ok_p else None,
                         "cheapest_exact_1e-3_s": min(ok_e) if ok_e else None,
                         "largest_converged_exact_dt_ps": max(stable) if stable else None,
                         "penalty_errors_vs_exact_cg": perr}
    lines.append("")
    for kind, s in summary.items():
        a, b = s["cheapest_penalty_1e-3_s"], s["cheapest_exact_1e-3_s"]
        ratio = f"{a / b:.2f}x" if a and b else "n/a"
        lines.append(f"{kind}: wall to a 1e-3 error: penalty {a if a is None else f'{a:.2f} s'}, exact "
                     f"{b if b is None else f'{b:.2f} s'} ({ratio}); largest converged exact dt "
                     f"{s['largest_converged_exact_dt_ps'] * 1e3:g} fs")
    return {"penalty": pen, "exact": ex, "summary": summary}, "\n".join(lines)


def part_granular(out):
    # a relaxation tolerance tight enough that the relaxation's own error (1e-2 at 1e-6 for P) is below 1e-3
    res = runtime.granular_enforcement(factors=(1.0, 4.0, 16.0, 64.0, 256.0), tol=1e-8, log=print)
    lines = ["| constraint | enforcement | dt | stress error along the path | wall [s] | relaxation steps |",
             "|---|---|---|---|---|---|"]
    summary = {}
    for kind, r in res.items():
        p, e = r["penalty"], r["exact"]
        for f, dt, err, wall, steps, ok in zip(p["factor"], p["dt"], p["error"], p["wall"], p["steps"],
                                               p["converged"]):
            lines.append(f"| {kind} | penalty {f:g} x | {dt:.3g} | {err:.2e}{'' if ok else ' (not converged)'} "
                         f"| {wall:.1f} | {steps} |")
        for dt, err, wall, steps, ok in zip(e["dt"], e["error"], e["wall"], e["steps"], e["converged"]):
            lines.append(f"| {kind} | exact | {dt:.3g} | {err:.2e}{'' if ok else ' (not converged)'} | {wall:.1f} "
                         f"| {steps} |")
        ok_p = [w for w, err, c in zip(p["wall"], p["error"], p["converged"]) if err <= 1e-3 and c]
        ok_e = [w for w, err, c in zip(e["wall"], e["error"], e["converged"]) if err <= 1e-3 and c]
        summary[kind] = {"cheapest_penalty_1e-3_s": min(ok_p) if ok_p else None,
                         "cheapest_exact_1e-3_s": min(ok_e) if ok_e else None}
        lines.append(f"| {kind} | reference (exact, tol 1e-10) | 0.002 | - | {r['reference']['wall']:.1f} | "
                     f"{r['reference']['steps']} |")
    lines.append("")
    for kind, s in summary.items():
        lines.append(f"{kind}: wall to a 1e-3 error along the path: penalty {s['cheapest_penalty_1e-3_s']}, "
                     f"exact {s['cheapest_exact_1e-3_s']} s")
    res["summary"] = summary
    return res, "\n".join(lines)


def part_minimize(out):
    rows, lines = [], ["| constraint | enforcement | iterations at F = 1 | iterations after F11 = 1.01 | "
                       "wall [s] | converged |", "|---|---|---|---|---|---|"]
    for kind in ("D", "P"):
        for enforce in ("penalty", "exact"):
            t0 = time.perf_counter()
            with CrystalRVE(6, kind, material=CU_MISHIN, enforce=enforce, penalty=1e4 if enforce == "penalty" else None,
                            ftol=1e-9, maxiter=20000) as rve:
                r0 = rve.relax(np.eye(3), strict=False)
                r1 = rve.relax(np.diag([1.01, 1.0, 1.0]), strict=False)
            wall = time.perf_counter() - t0
            rows.append({"kind": kind, "enforce": enforce, "iterations": [r0.iterations, r1.iterations],
                         "wall": wall, "converged": [r0.converged, r1.converged]})
            lines.append(f"| {kind} | {enforce} | {r0.iterations} | {r1.iterations} | {wall:.2f} | "
                         f"{r0.converged and r1.converged} |")
            print("  " + lines[-1], flush=True)
    return rows, "\n".join(lines)


def part_study(out, full=False):
    from rvelab.validate.periodic_box import PeriodicBox
    from rvelab.validate.runner import SIZES

    with PeriodicBox(CU_MISHIN) as box:
        a0 = box.relax_lattice()
    sizes = SIZES[not full]
    res, lines = {}, []
    for enforce in ("penalty", "exact"):
        t0 = time.perf_counter()
        study = run_study(CU_MISHIN, a0, sizes, log=print, enforce=enforce)
        wall = time.perf_counter() - t0
        table, gaps = bounds.run(study)
        res[enforce] = {"wall": wall, "bounds_passed": table.passed,
                        "iterations": {k: {n: sum(r.iterations for r in study.get(k, n).records.values())
                                           for n in study.sizes(k)} for k in "DPS"},
                        "gaps": {f"{a}-{b}": v for (a, b), v in gaps.items()}}
        lines.append(f"{enforce}: study {wall:.1f} s, bounds table passed {table.passed}")
        lines.append(table.format())
    lines.append(f"study wall time penalty / exact: {res['penalty']['wall'] / res['exact']['wall']:.2f}")
    return res, "\n".join(lines)


PARTS = {"nn": part_nn, "peer": part_peer, "eam": part_eam, "granular": part_granular, "runtime": part_runtime,
         "minimize": part_minimize, "study": part_study}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="benchmarks/results/exact", help="directory for exact.json and tables.md")
    ap.add_argument("--parts", nargs="+", default=list(PARTS), choices=list(PARTS))
    ap.add_argument("--full", action="store_true", help="study: the benchmark sizes (n up to 12)")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    results, tables = {}, []
    for name in args.parts:
        t0 = time.perf_counter()
        print(f"== {name}", flush=True)
        data, table = PARTS[name](out, args.full) if name == "study" else PARTS[name](out)
        results[name] = data
        tables.append(f"## {name} ({time.perf_counter() - t0:.0f} s)\n\n{table}\n")
        print(tables[-1], flush=True)
        (out / f"{name}.json").write_text(json.dumps(data, indent=1, default=_plain) + "\n")
    (out / "tables.md").write_text("\n".join(tables))


def _plain(v):
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, (np.floating, np.integer, np.bool_)):
        return v.item()
    raise TypeError(type(v))


if __name__ == "__main__":
    main()
