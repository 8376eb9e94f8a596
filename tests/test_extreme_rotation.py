"""A rigid rotation of 180 degrees: no stress under P, S and D with 'rotate macro'.

Sphere atoms (frame orientations are part of D and P). The reference is the
relaxed free LJ cluster, so sigma(I) = 0. The frame is turned by R(theta)
about an oblique axis in 12 steps of 15 degrees, minimising after each, and in
one step of 180 degrees, where the polar rotation of F has trace -1 (the
quaternion's w = 0 branch). Pass: |sigma| < 1e-8 of the stress of a 1 %
compression throughout; the frame orientations follow (column 21 = 0 for D and
P); R(pi) U gives R sigma(U) R^T; and, as a contrast, D with 'rotate fixed'
(the thesis's frame orientation) is left a rotation of pi from its target.
"""

import numpy as np
import pytest

from rvelab.outputs import fix_vector
from systems import fcc_box_frame, lj_cube
from test_coupled_stress import LJ_FCC_A
from test_objectivity import FIXES, U, rotation

AXIS = [1.0, 2.0, 3.0]


def setup(lmp, tmp_path, kind, fix=None):
    lj_cube(lmp, cells=3, style="sphere")
    lmp.command("minimize 0 1e-12 10000 100000")
    fcc_box_frame(lmp, tmp_path / "rve.frame", LJ_FCC_A)
    lmp.command("fix C all " + (fix or FIXES[kind]).format(frame=tmp_path / "rve.frame"))
    lmp.commands_string("""
        fix_modify C energy yes
        min_modify dmax 0.02
        run 0 post no
    """)


def set_f(lmp, f):
    lmp.command("fix_modify C F " + " ".join(repr(float(v)) for v in np.asarray(f).ravel()))


def sigma(lmp):
    return fix_vector(lmp, "C")[:9].reshape(3, 3)


def scale_of_compression(lmp):
    set_f(lmp, U)
    lmp.command("minimize 0 1e-10 20000 200000")
    s = sigma(lmp)
    set_f(lmp, np.eye(3))
    lmp.command("minimize 0 1e-10 20000 200000")
    return s


@pytest.mark.parametrize("kind", ["D", "P", "S"])
def test_rotation_to_180_degrees_in_steps_gives_no_stress(lmp, tmp_path, kind):
    setup(lmp, tmp_path, kind)
    scale = np.abs(scale_of_compression(lmp)).max()
    for theta in np.radians(np.arange(15.0, 181.0, 15.0)):
        set_f(lmp, rotation(AXIS, theta))
        lmp.command("minimize 0 1e-10 20000 200000")  # the remap lands on the equilibrium already
        out = fix_vector(lmp, "C")
        assert np.abs(out[:9]).max() < 1e-8 * scale, f"theta = {np.degrees(theta)}"
        if kind != "S":
            assert out[20] < 1e-8  # frame orientations at the macro rotation
        assert lmp.get_natoms() == 172


@pytest.mark.parametrize("kind", ["D", "P", "S"])
def test_half_turn_in_one_step_rotates_the_stress(lmp, tmp_path, kind):
    setup(lmp, tmp_path, kind)
    set_f(lmp, U)
    lmp.command("minimize 0 1e-13 20000 200000")
    sigma_u = sigma(lmp)
    r = rotation(AXIS, np.pi)
    assert np.trace(r) == pytest.approx(-1.0)
    set_f(lmp, r @ U)  # remap: the relaxed stretched state turned by pi
    lmp.command("run 0 post no")
    scale = np.abs(sigma_u).max()
    assert np.abs(sigma(lmp) - r @ sigma_u @ r.T).max() < 1e-8 * scale
    if kind != "S":
        assert fix_vector(lmp, "C")[20] < 1e-8
    lmp.command("minimize 0 1e-10 20000 200000")  # still the equilibrium
    assert np.abs(sigma(lmp) - r @ sigma_u @ r.T).max() < 1e-6 * scale


def test_fixed_frame_orientation_is_not_objective(lmp, tmp_path):
    """Contrast: D with the thesis's fixed frame orientations sees the half turn as a frame rotation of pi."""
    setup(lmp, tmp_path, "D", fix="rve/linear frame {frame} penalty 500 rotate fixed")
    set_f(lmp, rotation(AXIS, np.pi))
    lmp.command("run 0 post no")
    out = fix_vector(lmp, "C")
    assert out[20] == pytest.approx(np.pi, abs=1e-8)
    assert out[21] > 1.0  # every frame sphere holds the rotational penalty energy 2 eps_c
