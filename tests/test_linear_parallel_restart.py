"""rve/linear gives the same trajectory outputs on 1 and 2 MPI ranks and across a restart."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

import linear_md
import rvelab

HERE = Path(__file__).resolve().parent
MPIEXEC = Path(sys.executable).parent / "mpiexec"


def run_ranks(n, tmp_path):
    out = tmp_path / f"ranks{n}.json"
    work = tmp_path / f"work{n}"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k != "LD_LIBRARY_PATH"}
    run = subprocess.run([str(MPIEXEC), "-n", str(n), sys.executable, str(HERE / "linear_md.py"),
                          str(out), str(work)], capture_output=True, text=True, timeout=600, env=env)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    data = json.loads(out.read_text())
    assert data["ranks"] == n
    return data["rows"]


def assert_same(rows_a, rows_b, tol):
    for a, b in zip(rows_a, rows_b, strict=True):
        assert a["step"] == b["step"]
        va, vb = np.array(a["rve"]), np.array(b["rve"])
        scale = np.abs(va[:9]).max()
        assert scale > 0.01  # a loaded, moving RVE, not a trivial zero
        np.testing.assert_allclose(vb[:9], va[:9], rtol=0, atol=tol * scale)  # sigma
        np.testing.assert_allclose(vb[18:], va[18:], rtol=tol, atol=1e-14)  # volume .. energy
        assert abs(a["etotal"] - b["etotal"]) < tol * abs(a["etotal"])


def test_one_and_two_ranks_agree(tmp_path):
    one = run_ranks(1, tmp_path)
    two = run_ranks(2, tmp_path)
    assert_same(one, two, 1e-9)


def test_restart_split_equals_unsplit_run(tmp_path):
    lmp = rvelab.lammps_instance()
    linear_md.setup(lmp, tmp_path)
    whole = linear_md.run_chunks(lmp, linear_md.NCHUNK)
    lmp.close()

    lmp = rvelab.lammps_instance()
    frame = linear_md.setup(lmp, tmp_path)
    first = linear_md.run_chunks(lmp, 2)
    lmp.command(f"write_restart {tmp_path / 'split.restart'}")
    lmp.close()

    lmp = rvelab.lammps_instance()
    lmp.command(f"read_restart {tmp_path / 'split.restart'}")
    linear_md.fixes(lmp, frame)
    second = linear_md.run_chunks(lmp, 2)
    lmp.close()
    assert_same(whole, first + second, 1e-10)
