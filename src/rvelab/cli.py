"""Command line: ``rvelab info``, ``rvelab demo``, ``rvelab validate``."""

import argparse
import importlib.metadata as md
import sys

import rvelab


def cmd_info(args):
    from rvelab.engine import lammps_instance
    from rvelab.plugin import build_info, plugin_path

    lmp = lammps_instance()
    styles = sorted(s for s in lmp.available_styles("fix") if s.startswith("rve/"))
    info = build_info()
    print(f"rvelab        {rvelab.__version__}")
    print(f"LAMMPS        {lmp.version()} (wheel lammps {md.version('lammps')}; "
          f"plugin built for {info['lammps_version_num']})")
    print(f"MPI           mpich {md.version('mpich')}, {lmp.extract_setting('world_size')} rank(s)")
    print(f"plugin        {plugin_path()}")
    print(f"fix styles    {' '.join(styles)}")
    lmp.close()
    return 0


def cmd_demo(args):
    from rvelab.demo import run_demo

    run_demo(out=args.out, plot=not args.no_plot)
    return 0


def cmd_validate(args):
    from rvelab.validate import run_validation

    tables = run_validation(quick=args.quick, out=args.out)
    return 0 if all(t.passed for t in tables) else 1


def main(argv=None):
    parser = argparse.ArgumentParser(prog="rvelab", description=rvelab.__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("info", help="versions, plugin path and fix styles").set_defaults(func=cmd_info)
    demo = sub.add_parser("demo", help="run the default scene (Cu crystal RVE under D)")
    demo.add_argument("--out", default="results/demo.h5", help="HDF5 result file")
    demo.add_argument("--no-plot", action="store_true", help="skip the PNG plot")
    demo.set_defaults(func=cmd_demo)
    val = sub.add_parser("validate", help="compare with independent references; print tables, write CSV and plots")
    val.add_argument("--quick", action="store_true", help="the small CI set (about a minute) instead of the full benchmark")
    val.add_argument("--out", default="results/validation", help="directory for CSV tables, summary and plots")
    val.set_defaults(func=cmd_validate)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
