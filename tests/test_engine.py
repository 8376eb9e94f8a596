"""lammps_instance(): OpenMP threads and the default command-line switches."""

import numpy as np
import pytest

import rvelab
from rvelab.errors import SetupError
from rvelab.outputs import fix_vector
from systems import lj_cube, surface_frame


def loaded_cube(lmp, tmp_path):
    lj_cube(lmp, cells=2)
    surface_frame(lmp, tmp_path / "rve.frame")
    lmp.command(f"fix D all rve/linear frame {tmp_path / 'rve.frame'} F 0.97 0.02 0 0 1 0 0 0 1 penalty 30 remap no")
    lmp.command("run 0")
    return fix_vector(lmp, "D")


def test_openmp_threads_are_used_and_change_nothing(tmp_path):
    log = tmp_path / "omp.log"
    lmp = rvelab.lammps_instance(threads=2, log=str(log))
    threaded = loaded_cube(lmp, tmp_path)
    lmp.close()
    text = log.read_text()
    assert "1 MPI tasks x 2 OpenMP threads" in text
    assert "pair lj/cut/omp" in text  # the /omp styles are in use
    lmp = rvelab.lammps_instance()
    serial = loaded_cube(lmp, tmp_path)
    lmp.close()
    assert np.abs(serial[:9]).max() > 1e-3
    np.testing.assert_allclose(threaded, serial, rtol=1e-12, atol=1e-14)


def test_bad_thread_count():
    with pytest.raises(SetupError, match=r"threads must be >= 1, got 0"):
        rvelab.lammps_instance(threads=0)


def test_import_rvelab_is_light():
    import subprocess
    import sys

    code = "import rvelab, sys; print('lammps' in sys.modules, 'h5py' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]
