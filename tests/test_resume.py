"""A run killed with SIGTERM leaves a valid file, and --resume ends where the whole run ends."""

import os
import signal
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np

SCENE = "inputs/scenes/granular-3d-quick.toml"
RVELAB = Path(sys.executable).parent / "rvelab"


def run(args, **kw):
    env = {k: v for k, v in os.environ.items() if k != "LD_LIBRARY_PATH"}
    return subprocess.Popen([str(RVELAB), "run", SCENE, "--no-plot", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env, **kw)


def test_sigterm_then_resume_gives_the_uninterrupted_result(tmp_path):
    whole = run(["--out", str(tmp_path / "whole.h5")])
    assert whole.wait(timeout=600) == 0, whole.stderr.read()

    part = run(["--out", str(tmp_path / "part.h5")])
    for line in part.stdout:  # stop it in the middle of P, between LAMMPS commands
        if line.startswith("[P] load step 2/"):
            part.send_signal(signal.SIGTERM)
            break
    assert part.wait(timeout=600) == 130
    assert "continue with --resume" in part.stderr.read()
    with h5py.File(tmp_path / "part.h5") as h5:  # a valid file with what was completed
        assert h5["D/F"].shape[0] == 7
        assert 3 <= h5["P/F"].shape[0] < 7
        assert "S" not in h5

    resumed = run(["--out", str(tmp_path / "part.h5"), "--resume"])
    assert resumed.wait(timeout=600) == 0, resumed.stderr.read()
    with h5py.File(tmp_path / "whole.h5") as a, h5py.File(tmp_path / "part.h5") as b:
        for c in "DPS":
            sa, sb = a[c]["sigma"][:], b[c]["sigma"][:]
            assert sa.shape == sb.shape == (7, 3, 3)
            for k in a[c]:  # bit for bit
                if k != "wall_time" and isinstance(a[c][k], h5py.Dataset):
                    np.testing.assert_array_equal(b[c][k][()], a[c][k][()], err_msg=f"{c}/{k}")
            # contact losses are counted against the steps before the restart too
            np.testing.assert_array_equal(b[c]["frame_lost_contacts"][:], a[c]["frame_lost_contacts"][:])
            np.testing.assert_array_equal(b[c]["frame_contacts"][:], a[c]["frame_contacts"][:])
