"""Objectivity: a rigid rotation F = R gives no stress, and F = R U gives R sigma(U) R^T.

Sphere atoms, so the frame orientations (D 'rotate macro', P rotation
periodicity) are part of the check.
"""

import numpy as np
import pytest

from rvelab.outputs import fix_vector
from systems import fcc_box_frame, lj_cube
from test_coupled_stress import LJ_FCC_A

FIXES = {
    "D": "rve/linear frame {frame} penalty 500 rotate macro",
    "P": "rve/periodic frame {frame} penalty 500",
    "S": "rve/traction frame {frame} penalty 500",
}
U = np.array([[0.99, 0.004, 0.0], [0.004, 1.0, -0.002], [0.0, -0.002, 1.003]])  # 1 % compression


def rotation(axis, angle):
    k = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * kx + (1 - np.cos(angle)) * kx @ kx


R = rotation([1.0, 2.0, 3.0], np.pi / 2)


def set_f(lmp, f):
    lmp.command("fix_modify C F " + " ".join(repr(float(v)) for v in f.ravel()))


def sigma(lmp):
    return fix_vector(lmp, "C")[:9].reshape(3, 3)


@pytest.mark.parametrize("kind", ["D", "P", "S"])
def test_rotation_gives_no_stress_and_rotated_stretch_rotates_stress(lmp, tmp_path, kind):
    lj_cube(lmp, cells=3, style="sphere")
    lmp.command("minimize 0 1e-12 10000 100000")
    fcc_box_frame(lmp, tmp_path / "rve.frame", LJ_FCC_A)
    lmp.command("fix C all " + FIXES[kind].format(frame=tmp_path / "rve.frame"))
    lmp.command("run 0 post no")

    set_f(lmp, R)  # remap: the relaxed reference turned rigidly by R
    lmp.command("run 0 post no")
    sigma_r = sigma(lmp)
    rot = fix_vector(lmp, "C")[20]

    set_f(lmp, U)
    lmp.commands_string("""
        min_modify dmax 0.02
        minimize 0 1e-13 20000 200000
    """)
    sigma_u = sigma(lmp)
    assert sigma_u[0, 0] < 0

    set_f(lmp, R @ U)  # the relaxed stretched state turned rigidly by R
    lmp.command("run 0 post no")
    sigma_ru = sigma(lmp)

    scale = np.abs(sigma_u).max()
    assert np.abs(sigma_r).max() < 1e-8 * scale
    assert np.abs(sigma_ru - R @ sigma_u @ R.T).max() < 1e-8 * scale
    if kind != "S":  # the frame orientations followed the rotation: no rotation from the target
        assert rot < 1e-8
