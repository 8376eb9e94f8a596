"""``rvelab thesis list|run|report``: the thesis's examples of chapters 5 and 10 in one command each."""

import sys
from pathlib import Path

from rvelab.thesis.examples import EXAMPLES, example
from rvelab.thesis.relations import QUICK_CHECKS
from rvelab.thesis.report import failed_checks, tables, write_report
from rvelab.thesis.runs import DEFAULT_RESULTS, run, status


def _selected(name, quick, equilibrium=False):
    chosen = list(EXAMPLES) if name == "all" else [example(name)]
    if equilibrium and name == "all":  # the variant is for the examples Cundall's damping can relax
        chosen = [e for e in chosen if e.name.startswith("spheres-")]
    return [e for e in chosen if e.quick] if quick else chosen


def cmd_list(args):
    print(f"{'example':24}{'section':9}{'figures':28}{'full run':>12}  status ({args.results})")
    for e in EXAMPLES:
        minutes = f"{e.minutes:.0f} min" if e.minutes else "-"
        quick = "" if e.quick else " (no quick variant)"
        if args.quick and not e.quick:
            continue
        print(f"{e.name:24}{e.section:9}{e.figures:28}{minutes:>12}  {status(e, args.results, args.quick)}{quick}")
    return 0


def cmd_run(args):
    from rvelab.errors import RVEError, SetupError

    results, stopped = Path(args.results), []
    for e in _selected(args.example, args.quick, args.equilibrium):
        for seed in args.seeds or [None]:
            try:
                out = run(e, results, quick=args.quick, seed=seed, equilibrium=args.equilibrium,
                          progress=(lambda line: None) if args.quiet else print)
            except (SetupError, RVEError) as err:  # its completed steps stay on disk; the others go on
                stopped.append(f"{e.name}{'' if seed is None else f' seed {seed}'}: {err}")
                print(f"rvelab thesis: stopped {stopped[-1]}", file=sys.stderr)
                continue
            print(f"{e.name}: {out}")
    if stopped:
        print(f"rvelab thesis: {len(stopped)} run(s) stopped (above); the others ran", file=sys.stderr)
        return 1
    if not args.quick or args.equilibrium:
        return 0
    rows, compared, _, _ = tables(results, quick=True, examples=_selected(args.example, True))
    bad = failed_checks(rows, compared, QUICK_CHECKS)
    for name, table in list(rows.items()) + [("between examples", compared)]:
        for row in table:
            mark = {True: "ok  ", False: "FAIL", None: "    "}[row.holds]
            print(f"{mark} {name}: {row.quantity}: {row.rvelab} (thesis: {row.thesis})")
    if bad:
        print(f"rvelab thesis: {len(bad)} relation(s) the quick variants must show do not hold: "
              + "; ".join(f"{n}: {r.quantity}" for n, r in bad))
        return 1
    return 0


def cmd_report(args):
    from rvelab.thesis.stored import DEFAULT_STORE, Store

    intro = Path(args.intro).read_text() if args.intro else ""
    where = args.store or (None if args.quick else DEFAULT_STORE)
    store = Store(where) if where and where != "none" else None
    doc, rows, compared = write_report(args.results, args.doc, args.figures, quick=args.quick, intro=intro,
                                       store=store)
    print(f"wrote {doc} ({sum(len(t) for t in rows.values()) + len(compared)} rows, "
          f"{len(rows)} examples with results)")
    return 0


def add_parser(sub):
    t = sub.add_parser("thesis", help="the thesis's examples of chapters 5 and 10: list, run, report")
    kinds = t.add_subparsers(dest="action", required=True)
    ls = kinds.add_parser("list", help="every example with its section, figures, run time and status")
    ls.add_argument("--results", default=str(DEFAULT_RESULTS), help="directory of the result files")
    ls.add_argument("--quick", action="store_true", help="the quick variants' status")
    ls.set_defaults(func=cmd_list)
    r = kinds.add_parser("run", help="run (or resume) an example or all; --quick: the CI variants, checked")
    r.add_argument("example", help="an example of 'rvelab thesis list' or all")
    r.add_argument("--quick", action="store_true", help="the quick variants, then check their relations")
    r.add_argument("--seeds", type=int, nargs="+", help="other seeds (default: the scene's own)")
    r.add_argument("--equilibrium", action="store_true",
                   help="under the equilibrium criterion (Cundall's damping, unbalanced-force ratio <= 1e-3) "
                        "instead of the thesis's, to compare with it (sphere examples)")
    r.add_argument("--results", default=str(DEFAULT_RESULTS), help="directory of the result files")
    r.add_argument("--quiet", action="store_true", help="no progress lines")
    r.set_defaults(func=cmd_run)
    rep = kinds.add_parser("report", help="doc/thesis.md and its figures from the result files")
    rep.add_argument("--results", default=str(DEFAULT_RESULTS))
    rep.add_argument("--doc", default="doc/thesis.md")
    rep.add_argument("--figures", default="doc/figures")
    rep.add_argument("--intro", help="Markdown file to put before the examples")
    rep.add_argument("--quick", action="store_true", help="report the quick variants' results")
    rep.add_argument("--store", help="directory of the kept sections, digests and relations between examples "
                                     "(default benchmarks/summaries/thesis; none with --quick; 'none': keep nothing)")
    rep.set_defaults(func=cmd_report)
