"""Command line: ``rvelab info``, ``rvelab demo``, ``rvelab build granular|crystal|setups``,
``rvelab check``, ``rvelab run``, ``rvelab plot``, ``rvelab export``, ``rvelab validate``,
``rvelab thesis list|run|report``.

``run`` and ``demo`` hand a scene to the runner of its kind (:data:`rvelab.runners.RUNNERS`),
``plot`` a result file to the plot of its kind (:data:`rvelab.runners.PLOTS`).
"""

import argparse
import contextlib
import importlib.metadata as md
import signal
import sys
from importlib.resources import files

import rvelab
from rvelab.runners import DEFAULT_PLOT, PLOTS, RUNNERS, function as _function

ALLOW_CHANGES = ("with --resume: accept a scene changed in what cannot alter completed steps "
                 "([output] keys, load steps appended at the end, the penalty of a constraint not yet run, "
                 "another rvelab version)")


def default_scene(quick=False):
    """The packaged default scene (``rvelab/scenes/default.toml``, or its quick variant)."""
    return files("rvelab") / "scenes" / ("default-quick.toml" if quick else "default.toml")


def cmd_info(args):
    from rvelab.engine import lammps_instance
    from rvelab.plugin import build_info, plugin_path

    lmp = lammps_instance()
    styles = sorted(s for s in lmp.available_styles("fix") if s.startswith("rve/"))
    others = {kind: sorted(s for s in lmp.available_styles(kind) if s.startswith("rve/")) for kind in ("pair", "compute")}
    info = build_info()
    print(f"rvelab        {rvelab.__version__}")
    print(f"LAMMPS        {lmp.version()} (wheel lammps {md.version('lammps')}; "
          f"plugin built for {info['lammps_version_num']})")
    print(f"MPI           mpich {md.version('mpich')}, {lmp.extract_setting('world_size')} rank(s)")
    print(f"plugin        {plugin_path()}")
    print(f"fix styles    {' '.join(styles)}")
    print(f"pair styles   {' '.join(others['pair'])}")
    print(f"compute styles {' '.join(others['compute'])}")
    lmp.close()
    return 0


def cmd_demo(args):
    return _run(str(default_scene(args.quick)), args.out, resume=args.resume, plot=not args.no_plot,
                allow_changes=args.allow_changes)


def _report(rve, out):
    from rvelab.builders.thesis import counts_table

    s = rve.write(out)
    print(f"wrote {out}/rve.data, rve.frame, summary.json: {s['atoms']} atoms, {s['frame']} frame atoms, "
          f"{s['links']} links, {s['facets']} facets, |V| = {s['volume']:.6g}")
    rows = counts_table(rve)
    if rows:
        print(f"{'':18}{'built':>10}{'thesis':>10}")
        for key, built, thesis in rows:
            print(f"{key:18}{built!s:>10}{thesis!s:>10}")
    return 0


def _failed(exc):
    print(f"rvelab build: error: {exc}", file=sys.stderr)
    return 2


def cmd_build_granular(args):
    from rvelab.build import granular_rve, granular_setup, periodic_packing
    from rvelab.errors import SetupError

    try:
        if args.setup:
            over = {} if args.compress_steps is None else {"compress_steps": args.compress_steps}
            rve = granular_setup(args.setup, seed=args.seed, **over)
        else:
            missing = [o for o, v in (("--n", args.n), ("--radii", args.radii),
                                      ("--packing-fraction", args.packing_fraction)) if v is None]
            if missing:
                raise SetupError(f"granular: give --setup NAME or all of --n, --radii, --packing-fraction "
                                 f"(missing {', '.join(missing)})")
            packing = periodic_packing(args.n, args.radii, args.packing_fraction, dimension=args.dimension,
                                       seed=args.seed, aspect=args.aspect, skew=args.skew,
                                       compress_steps=args.compress_steps or 20000)
            rve = granular_rve(packing, shape=args.shape, wave=args.wave, circle_radius=args.circle_radius,
                               density=args.density)
    except SetupError as exc:
        return _failed(exc)
    return _report(rve, args.out)


def cmd_build_crystal(args):
    from rvelab.build import crystal_setup, fcc_cube, triangular_lattice
    from rvelab.errors import SetupError

    try:
        if args.setup:
            rve = crystal_setup(args.setup)
        elif args.lattice == "fcc":
            if args.cells is None or args.a is None:
                raise SetupError("crystal: --lattice fcc needs --cells N and --a A")
            rve = fcc_cube(args.cells, args.a, void_radius=args.void_radius, thickness=args.thickness,
                           mass=args.mass)
        elif args.lattice == "triangular":
            if args.nx is None or args.ny is None or args.a is None:
                raise SetupError("crystal: --lattice triangular needs --nx, --ny and --a")
            rve = triangular_lattice(args.nx, args.ny, args.a, vacancies=args.vacancy or (),
                                     interstitials=args.interstitial or (), void=args.void,
                                     thickness=args.thickness, mass=args.mass)
        else:
            raise SetupError("crystal: give --setup NAME or --lattice fcc|triangular")
    except SetupError as exc:
        return _failed(exc)
    return _report(rve, args.out)


def cmd_build_setups(args):
    from rvelab.build import CRYSTAL, GRANULAR

    for kind, table in (("granular", GRANULAR), ("crystal", CRYSTAL)):
        for name, setup in table.items():
            counts = ", ".join(f"{k} {v}" for k, v in setup["thesis"].items())
            print(f"{kind:9} {name:22} thesis {setup['section']}: {setup['description']} ({counts})")
    return 0


def add_build_parser(sub):
    build = sub.add_parser("build", help="build an RVE: data file, frame file and summary.json")
    kinds = build.add_subparsers(dest="kind", required=True)
    g = kinds.add_parser("granular", help="periodic disc/sphere packing made by LAMMPS, cut into an RVE")
    g.add_argument("--setup", help="a thesis-like setup (see 'rvelab build setups')")
    g.add_argument("--dimension", type=int, default=3, choices=(2, 3))
    g.add_argument("--n", type=int, help="particles in the periodic cell")
    g.add_argument("--radii", type=float, nargs=2, metavar=("RMIN", "RMAX"))
    g.add_argument("--packing-fraction", type=float)
    g.add_argument("--seed", type=int, default=1)
    g.add_argument("--shape", default="cell", choices=("cell", "circle"))
    g.add_argument("--wave", type=float, nargs="+", help="curved sides: one amplitude per direction")
    g.add_argument("--skew", type=float, nargs="+", help="cell tilt fractions: xy (2D) or xy xz yz (3D)")
    g.add_argument("--aspect", type=float, nargs="+", help="relative edge lengths of the cell")
    g.add_argument("--circle-radius", type=float)
    g.add_argument("--compress-steps", type=int)
    g.add_argument("--density", type=float, default=1.0)
    g.add_argument("--out", required=True, help="output directory")
    g.set_defaults(func=cmd_build_granular)
    c = kinds.add_parser("crystal", help="fcc cube or 2D triangular lattice with a surface frame")
    c.add_argument("--setup", help="a thesis setup (see 'rvelab build setups')")
    c.add_argument("--lattice", choices=("fcc", "triangular"))
    c.add_argument("--cells", type=int, help="fcc: unit cells per edge")
    c.add_argument("--a", type=float, help="fcc lattice constant or triangular nearest-neighbour distance")
    c.add_argument("--void-radius", type=float, help="fcc: remove atoms within this distance of the centre")
    c.add_argument("--nx", type=int)
    c.add_argument("--ny", type=int)
    c.add_argument("--vacancy", type=float, nargs=2, action="append", metavar=("X", "Y"))
    c.add_argument("--interstitial", type=float, nargs=2, action="append", metavar=("X", "Y"))
    c.add_argument("--void", type=float, nargs=4, metavar=("CX", "CY", "AX", "AY"), help="elliptical void")
    c.add_argument("--thickness", type=float, default=0.0, help="frame layer width (0: one atomic layer)")
    c.add_argument("--mass", type=float, default=1.0)
    c.add_argument("--out", required=True, help="output directory")
    c.set_defaults(func=cmd_build_crystal)
    kinds.add_parser("setups", help="list the thesis-like setups").set_defaults(func=cmd_build_setups)


def _show_rvelab_warnings():
    """Print every rvelab warning as 'rvelab: warning: ...' on stderr (others as Python does)."""
    import warnings

    from rvelab.errors import RVEWarning

    default = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None):
        if issubclass(category, RVEWarning):
            print(f"rvelab: warning: {message}", file=sys.stderr, flush=True)
        else:
            default(message, category, filename, lineno, file, line)

    warnings.simplefilter("always", RVEWarning)
    warnings.showwarning = show


def cmd_check(args):
    """Every check of a scene and the estimate of its run, without computing anything."""
    from rvelab.check import report
    from rvelab.scene import load_scene

    print("\n".join(report(load_scene(args.scene))))
    return 0


def cmd_run(args):
    return _run(args.scene, args.out, resume=args.resume, plot=not args.no_plot, allow_changes=args.allow_changes)


def _run(scene_file, out, resume, plot, allow_changes=False):
    """Run a scene file with the runner of its kind; plot and name the result (on MPI rank 0)."""
    import warnings

    from rvelab.engine import launcher_rank_size
    from rvelab.errors import SetupError
    from rvelab.lifecycle import Interrupted
    from rvelab.scene import load_scene

    scene = load_scene(scene_file)
    out = out or f"results/{scene.name}.h5"
    runner = _function(RUNNERS[scene.kind])
    rank, size = launcher_rank_size()
    if size > 1 and scene.kind != "fe2":  # every rank says so and stops: none waits for the others
        raise SetupError(f"rvelab run: scene {scene.path} ({scene.kind}) runs its RVE in one process, but "
                         f"mpiexec started {size} ranks; run it without mpiexec and use [scene] threads for "
                         "OpenMP (FE² scenes split their RVEs over MPI ranks)")
    rank0 = rank == 0
    try:
        with warnings.catch_warnings():
            _show_rvelab_warnings()
            runner(scene, out, resume=resume, allow_changes=allow_changes,
                   progress=lambda line: print(line, flush=True))
    except Interrupted as err:
        print(f"rvelab: {err}", file=sys.stderr)
        return 130
    if rank0:
        with _signals_end_the_extras(out):
            if plot:
                print(f"plot: {_plot(out)}")
            if plot and scene.kind == "fe2":  # the macro mesh for ParaView
                from rvelab.fe2.export import write_xdmf

                print(f"xdmf: {write_xdmf(out)}")
        print(f"results: {out}", flush=True)
    return 0


#: the signals that stop a run, and after it only its plot and export
AFTER_RUN_SIGNALS = (signal.SIGTERM, signal.SIGINT)


class _AfterTheRun(Exception):
    """A SIGTERM or Ctrl-C once the result file is complete."""


@contextlib.contextmanager
def _signals_end_the_extras(out):
    """After the run the result is complete: a SIGTERM or Ctrl-C stops the plot and export (exit 0, saying
    so), and is ignored after them; :func:`main` gives an in-process caller its handlers back."""
    def stop(signum, frame):
        raise _AfterTheRun()

    for sig in AFTER_RUN_SIGNALS:
        signal.signal(sig, stop)
    try:
        yield
    except _AfterTheRun:
        print(f"rvelab: stopped after the run: the plot and export are left out; the results in {out} are "
              f"complete", file=sys.stderr)
    finally:  # from here on the command only says where the results are and returns
        for sig in AFTER_RUN_SIGNALS:
            signal.signal(sig, signal.SIG_IGN)


def _plot(result, png=None):
    """The overview of a result file: an FE² run or a scene's D/P/S groups."""
    import h5py

    with h5py.File(result, "r") as h5:
        kind = h5.attrs.get("kind", "")
    return _function(PLOTS.get(kind, DEFAULT_PLOT))(result, png)


def cmd_plot(args):
    print(_plot(args.result, args.out))
    return 0


def cmd_export(args):
    from rvelab.fe2.export import write_xdmf

    print(write_xdmf(args.result, args.out))
    return 0


def cmd_validate(args):
    from rvelab.validate import run_validation

    tables = run_validation(quick=args.quick, out=args.out)
    return 0 if all(t.passed for t in tables) else 1


def main(argv=None):
    parser = argparse.ArgumentParser(prog="rvelab", description=rvelab.__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("info", help="versions, plugin path and fix styles").set_defaults(func=cmd_info)
    demo = sub.add_parser("demo", help="run the default scene: a 3D frictional packing under D, P and S")
    demo.add_argument("--quick", action="store_true", help="its quick variant (100 spheres, 4 load steps)")
    demo.add_argument("--out", help="HDF5 result file (default results/<scene name>.h5)")
    demo.add_argument("--resume", action="store_true", help="continue from the last completed load step")
    demo.add_argument("--allow-changes", action="store_true", help=ALLOW_CHANGES)
    demo.add_argument("--no-plot", action="store_true", help="skip the PNG overview")
    demo.set_defaults(func=cmd_demo)
    add_build_parser(sub)
    run = sub.add_parser("run", help="run a scene (TOML) into an HDF5 result file")
    run.add_argument("scene", help="scene file, e.g. inputs/scenes/granular-3d.toml")
    run.add_argument("--out", help="HDF5 result file (default results/<scene name>.h5)")
    run.add_argument("--resume", action="store_true", help="continue from the last completed load step")
    run.add_argument("--allow-changes", action="store_true", help=ALLOW_CHANGES)
    run.add_argument("--no-plot", action="store_true", help="skip the PNG overview")
    run.set_defaults(func=cmd_run)
    check = sub.add_parser("check", help="check a scene and estimate its run (memory, time) without running it")
    check.add_argument("scene", help="scene file, e.g. inputs/scenes/granular-3d-quick.toml")
    check.set_defaults(func=cmd_check)
    plot = sub.add_parser("plot", help="plot a result file")
    plot.add_argument("result", help="HDF5 result file of 'rvelab run'")
    plot.add_argument("--out", help="PNG file (default: next to the result)")
    plot.set_defaults(func=cmd_plot)
    export = sub.add_parser("export", help="an FE² result file as an XDMF time series for ParaView (meshio)")
    export.add_argument("result", help="HDF5 result file of an FE² run")
    export.add_argument("--out", help="XDMF file (default: <result>-macro.xdmf; its data in the .h5 of that name)")
    export.set_defaults(func=cmd_export)
    val = sub.add_parser("validate", help="compare with independent references; print tables, write CSV and plots")
    val.add_argument("--quick", action="store_true", help="the small CI set (about a minute) instead of the full benchmark")
    val.add_argument("--out", default="results/validation", help="directory for CSV tables, summary and plots")
    val.set_defaults(func=cmd_validate)
    from rvelab.thesis.commands import add_parser as add_thesis_parser

    add_thesis_parser(sub)
    args = parser.parse_args(argv)
    handlers = {sig: signal.getsignal(sig) for sig in AFTER_RUN_SIGNALS}
    try:
        return args.func(args)
    except rvelab.SetupError as err:
        print(f"rvelab: {err}", file=sys.stderr)
        return 2
    except rvelab.RVEError as err:  # a run that cannot go on; its completed steps are on disk
        print(f"rvelab: {err}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:  # before a run began (a run says what it kept itself)
        print(f"rvelab {args.command}: interrupted", file=sys.stderr)
        return 130
    finally:
        if argv is not None:  # called in-process: the caller's handlers back (the rvelab process just exits)
            for sig, handler in handlers.items():
                signal.signal(sig, handler)


if __name__ == "__main__":
    sys.exit(main())
