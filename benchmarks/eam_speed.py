"""Cost of an EAM step in LAMMPS: eam/alloy, eam/alloy/opt and eam/alloy/omp, and a scene on 1 and 2 threads.

All measured in one run, in turn, on the Sutton-Chen Cu table at the thesis's
cutoff 2.1 a (rvelab.potentials):

1. a 10^3-cell fcc box (4000 atoms, 600 K, NVE), 500 steps after 50 of warm-up:
   microseconds per atom step of ``eam/alloy``, ``eam/alloy/opt`` (what scenes
   use) and ``eam/alloy/omp`` on 2 threads;
2. ``sc-4631-Cu`` reduced to D and S, 2 load steps of 200 + 200 steps and 200
   equilibration steps, run with ``[scene] threads = 1`` and ``= 2``: wall time.

Run it with nothing else on the cores: ``python benchmarks/eam_speed.py``.
"""

import re
import tempfile
import time
from importlib.resources import files
from pathlib import Path

from rvelab.engine import commands, lammps_instance
from rvelab.potentials.tables import analytic_table


def per_atom_step(style, threads, steps=500):
    path, _ = analytic_table("sutton-chen", "Cu")
    lmp = lammps_instance(threads=threads)
    commands(lmp, f"""
        units metal
        lattice fcc 3.61
        region b block 0 10 0 10 0 10
        create_box 1 b
        create_atoms 1 box
        mass 1 63.546
        pair_style {style}
        pair_coeff * * {path} Cu
        neighbor 0.3 bin
        neigh_modify every 1 delay 0 check yes
        velocity all create 600 1
        fix 1 all nve
        timestep 0.0002
        run 50
    """, where="eam speed")
    t = time.perf_counter()
    lmp.command(f"run {steps}")
    dt = time.perf_counter() - t
    n = lmp.get_natoms()
    lmp.close()
    return dt / steps / n * 1e6


def scene_seconds(threads, work):
    from rvelab.cli import main

    text = (files("rvelab") / "scenes" / "thesis" / "sc-4631-Cu.toml").read_text()
    for old, new in ((r'(?m)^run = .*$', 'run = ["D", "S"]'), (r"(?m)^steps = .*$", "steps = 2"),
                     (r"(?m)^equilibration = .*$", "equilibration = 200"), (r"(?m)^relax_steps = .*$",
                     "relax_steps = 200"), (r"(?m)^average_steps = .*$", "average_steps = 200"),
                     (r"(?m)^seed = 1$", f"seed = 1\nthreads = {threads}")):
        text = re.sub(old, new, text, count=1)
    scene = Path(work) / f"timing-{threads}.toml"
    scene.write_text(text)
    t = time.perf_counter()
    assert main(["run", str(scene), "--out", str(Path(work) / f"t{threads}.h5"), "--no-plot"]) == 0
    return time.perf_counter() - t


def main():
    rows = [(style, threads, per_atom_step(style, threads))
            for style, threads in (("eam/alloy", 1), ("eam/alloy/opt", 1), ("eam/alloy", 2))]
    base = rows[0][2]
    print("| style | threads | µs per atom step | speed-up over eam/alloy |\n|---|---|---|---|")
    for style, threads, us in rows:
        name = style + ("/omp" if threads > 1 else "")
        print(f"| {name} | {threads} | {us:.2f} | {base / us:.2f} |")
    with tempfile.TemporaryDirectory() as work:
        one, two = scene_seconds(1, work), scene_seconds(2, work)
    print(f"\nsc-4631-Cu (D, S; 2 load steps): 1 thread {one:.1f} s, 2 threads {two:.1f} s, ratio {one / two:.2f}")


if __name__ == "__main__":
    main()
