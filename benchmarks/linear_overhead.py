"""Cost of fix rve/linear in an MD step: the 4631-atom fcc Cu cube (eam/alloy).

Runs NVE with and without the fix, alternating, in one process. Wall times
are noisy here, so the cost is also read from LAMMPS's own timer breakdown:
the growth of the 'Modify' section (fix nve, plus the fix) as a share of the
loop time. The crystal is cold (20 K) so that neither run rebuilds its
neighbor lists and both do the same pair work.

    .venv/bin/python benchmarks/linear_overhead.py [--steps 500] [--repeats 3]
"""

import argparse
import re
import tempfile
import time
from pathlib import Path

import rvelab
from rvelab.build import fcc_cube
from rvelab.demo import CU_LATTICE, CU_MASS


def instance(work, with_fix):
    log = work / f"log_{'fix' if with_fix else 'nofix'}.lammps"
    lmp = rvelab.lammps_instance(log=str(log))
    lmp.commands_string(f"""
        units metal
        atom_style atomic
        boundary s s s
        read_data {work / 'cu.data'}
        pair_style eam/alloy
        pair_coeff * * Cu_mishin1.eam.alloy Cu
        neighbor 1.0 bin
        velocity all create 20.0 4928 loop geom
        fix nve all nve
        timestep 0.001
        thermo 100
    """)
    if with_fix:
        lmp.command(f"fix D all rve/linear frame {work / 'cu.frame'} F 0.99 0 0.02 0 1 0 0 0 1 penalty 5.0")
        lmp.command("fix_modify D energy yes")
        lmp.command("thermo_style custom step pe f_D[1]")
    lmp.command("run 0")
    return lmp, log


def timed_run(lmp, log, steps):
    """(steps/s by wall clock, Modify seconds, loop seconds) of one run."""
    t0 = time.perf_counter()
    lmp.command(f"run {steps} pre no")
    rate = steps / (time.perf_counter() - t0)
    text = log.read_text()
    loop = float(re.findall(r"Loop time of ([0-9.eE+-]+)", text)[-1])
    modify = float(re.findall(r"^Modify\s*\|\s*([0-9.eE+-]+)", text, re.M)[-1])
    return rate, modify, loop


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=500)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp())
    rve = fcc_cube(10, CU_LATTICE)
    rve.write_data(work / "cu.data", mass=CU_MASS)
    rve.frame.write(work / "cu.frame")
    print(f"fcc Cu cube: {len(rve.positions)} atoms, {len(rve.frame.tags)} frame atoms, "
          f"{args.steps} steps x {args.repeats} repeats")
    runs = {False: instance(work, False), True: instance(work, True)}
    rows = []
    for _ in range(args.repeats):
        rows.append([timed_run(*runs[w], args.steps) for w in (False, True)])
    print(f"{'repeat':>6} {'no fix':>9} {'rve/linear':>11} {'wall ratio':>11} "
          f"{'Modify share':>13} {'Modify share':>13} {'fix cost':>9}")
    print(f"{'':>6} {'steps/s':>9} {'steps/s':>11} {'':>11} {'no fix':>13} {'with fix':>13} {'of step':>9}")
    for i, ((ra, ma, la), (rb, mb, lb)) in enumerate(rows):
        cost = mb / lb - ma / la
        print(f"{i + 1:>6} {ra:9.1f} {rb:11.1f} {ra / rb:11.3f} {ma / la:13.2%} {mb / lb:13.2%} {cost:9.2%}")


if __name__ == "__main__":
    main()
