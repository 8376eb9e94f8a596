"""``rvelab validate``: run the references, print their tables, write CSV and plots."""

import json
import pickle
import time
from pathlib import Path

from rvelab.validate import bounds, calculators, cauchy_born, elastic, granular_peer, runtime, shared_boundary
from rvelab.validate.materials import CU_MISHIN
from rvelab.validate.periodic_box import PeriodicBox
from rvelab.validate.report import Row, Table
from rvelab.validate.study import run_study

#: RVE sizes (unit cells per edge) of the quick (CI) and the full (benchmark) run
SIZES = {
    True: {"D": [3, 4, 5], "P": [3, 4, 5], "S": [3, 4]},
    False: {"D": [4, 5, 6, 7, 8, 10, 12], "P": [4, 5, 6, 7, 8, 10, 12], "S": [4, 5, 6, 7, 8, 10, 12]},
}


def run_validation(quick=True, out=None, log=print, sizes=None, study=None):
    """Run every reference; returns the list of :class:`~rvelab.validate.report.Table`.

    Parameters
    ----------
    quick : bool
        The CI set (small RVEs) or the full benchmark.
    out : path, optional
        Directory for ``<table>.csv``, ``summary.json`` and the plots.
    log : callable
        Where progress and tables go (default ``print``).
    sizes : dict, optional
        Override the RVE sizes per constraint.
    study : path, optional
        A ``study.pkl`` written by an earlier run (``out/study.pkl``): its relaxed
        RVE states are used instead of relaxing them again.
    """
    t_start = time.perf_counter()
    out = Path(out) if out else None
    if out:
        out.mkdir(parents=True, exist_ok=True)
    material = CU_MISHIN
    tables = []

    def done(table):
        tables.append(table)
        log(table.format())
        log("")
        if out:
            table.write_csv(out / f"{table.name}.csv")

    done(calculators.run())

    t0 = time.perf_counter()
    with PeriodicBox(material) as box:
        a0 = box.relax_lattice()
        box_c = elastic.periodic_constants(material, a0)
    lattice = Table("lattice", f"1b. Reference lattice of {material.name} (periodic box, box/relax)")
    lattice.add(Row.compare("fcc lattice constant a0 at zero pressure", a0, material.a0, 1e-3, "Å"))
    lattice.wall = time.perf_counter() - t0
    done(lattice)

    if study is None:
        sizes = sizes or SIZES[quick]
        log(f"crystal RVE study ({'quick' if quick else 'full'}): sizes {sizes}")
        study = run_study(material, a0, sizes, log=log)
        if out:
            with open(out / "study.pkl", "wb") as fh:
                pickle.dump(study, fh)
    else:
        with open(study, "rb") as fh:
            study = pickle.load(fh)
        sizes = {k: study.sizes(k) for k in study.results}
        log(f"crystal RVE study read back: sizes {sizes}")
    log(f"  study: {study.wall:.1f} s")
    log("")
    cb, errs = cauchy_born.run(study, quick)
    done(cb)
    done(shared_boundary.run(quick, log=None))
    el, consts = elastic.run(study, quick, box=box_c)
    done(el)
    bd, gaps = bounds.run(study)
    done(bd)
    peer, peer_cases = granular_peer.run(quick, log=log)
    done(peer)
    rt, _ = runtime.run(quick, log=log)
    done(rt)

    ok = all(t.passed for t in tables)
    total = time.perf_counter() - t_start
    log(f"validation {'passed' if ok else 'FAILED'}: {sum(len(t.rows) for t in tables)} rows, "
        f"{sum(not r.passed for t in tables for r in t.rows)} failed, {total:.1f} s")
    if out:
        summary = {"quick": quick, "passed": ok, "wall_s": total, "sizes": sizes, "a0": a0,
                   "tables": {t.name: {"passed": t.passed, "rows": len(t.rows), "wall_s": t.wall} for t in tables}}
        (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
        (out / "tables.md").write_text("\n\n".join(t.markdown() for t in tables) + "\n")
        from rvelab.validate.plots import plot_granular_peer, plot_size_errors

        plot_size_errors(errs, out / "cauchy_born_error_vs_n.png")
        plot_granular_peer(peer_cases[0], out / "granular_peer_path.png")
    return tables
