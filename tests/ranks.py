"""Runs of a test script under mpiexec, and the comparison of their recorded rows."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

MPIEXEC = Path(sys.executable).parent / "mpiexec"


def mpi_rows(script, n, args, out, timeout=600):
    """Run ``python script *args`` on ``n`` MPI ranks; the rows it wrote to ``out`` (JSON)."""
    env = {k: v for k, v in os.environ.items() if k != "LD_LIBRARY_PATH"}
    run = subprocess.run([str(MPIEXEC), "-n", str(n), sys.executable, str(script), *map(str, args)],
                         capture_output=True, text=True, timeout=timeout, env=env)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    data = json.loads(Path(out).read_text())
    assert data["ranks"] == n
    return data["rows"]


def assert_same_rows(rows_a, rows_b, tol, min_scale):
    """Each row's step, stress (to tol of its largest entry, which must exceed min_scale: a
    loaded RVE), volume to energy outputs and total energy (to tol, relative) agree."""
    for a, b in zip(rows_a, rows_b, strict=True):
        assert a["step"] == b["step"]
        va, vb = np.array(a["rve"]), np.array(b["rve"])
        scale = np.abs(va[:9]).max()
        assert scale > min_scale  # a loaded, moving RVE, not a trivial zero
        np.testing.assert_allclose(vb[:9], va[:9], rtol=0, atol=tol * scale)  # sigma
        np.testing.assert_allclose(vb[18:], va[18:], rtol=tol, atol=1e-14)  # volume .. energy
        assert abs(a["etotal"] - b["etotal"]) <= tol * abs(a["etotal"])
