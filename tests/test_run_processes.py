"""How a scene run uses the machine: OpenMP threads ([scene] threads), and a clear refusal under mpiexec.

* a 0 K scene with ``threads = 2`` (LAMMPS's /omp styles) relaxes to the same
  stresses as with one thread (to the minimizer's tolerance);
* ``mpiexec -n 2 rvelab run`` of a scene that is not FE² stops on every rank
  with one message instead of one rank waiting for the other.
"""

import os
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np

from rvelab.cli import main

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "inputs" / "scenes" / "cu-static-quick.toml"
MPIEXEC = Path(sys.executable).parent / "mpiexec"


def test_threads_give_the_same_static_stresses(tmp_path):
    text = SCENE.read_text()
    runs = {}
    for threads in (1, 2):
        scene = tmp_path / f"t{threads}.toml"
        scene.write_text(text.replace('timestep = 0.001', f'timestep = 0.001\nthreads = {threads}'))
        out = tmp_path / f"t{threads}.h5"
        assert main(["run", str(scene), "--out", str(out), "--no-plot"]) == 0
        with h5py.File(out, "r") as h5:
            runs[threads] = {c: h5[c]["sigma"][:] for c in ("D", "P", "S")}
    for c in ("D", "P"):  # S is path-dependent through its floppy free corners; D and P are unique minima
        scale = np.abs(runs[1][c]).max()
        np.testing.assert_allclose(runs[2][c], runs[1][c], rtol=0, atol=1e-5 * scale)


def test_mpiexec_of_a_single_rve_scene_stops_every_rank_with_one_message(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "LD_LIBRARY_PATH"}
    run = subprocess.run([str(MPIEXEC), "-n", "2", sys.executable, "-m", "rvelab", "run", str(SCENE),
                          "--out", str(tmp_path / "x.h5")], capture_output=True, text=True, timeout=120, env=env)
    assert run.returncode == 2
    assert run.stderr.count("runs its RVE in one process, but mpiexec started 2 ranks") == 2
    assert not (tmp_path / "x.h5").exists()
