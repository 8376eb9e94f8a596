"""remap yes maps every RVE atom affinely when F changes between runs; rotations stay objective."""

import numpy as np
import pytest

from rvelab.outputs import fix_vector
from systems import lj_cube, positions_by_tag, surface_frame


def rotation(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def fstr(f):
    return " ".join(repr(float(v)) for v in np.asarray(f).ravel())


def test_remap_maps_all_atoms_affinely(lmp, tmp_path):
    lj_cube(lmp, cells=2)
    frame, x0 = surface_frame(lmp, tmp_path / "rve.frame")
    origin = np.array(frame.rves[0].origin)
    lmp.command(f"fix D all rve/linear frame {tmp_path / 'rve.frame'} penalty 10")
    f1 = np.array([[0.95, 0.1, 0.0], [0.0, 1.02, 0.0], [0.03, 0.0, 0.99]])
    f2 = np.array([[0.9, 0.2, 0.0], [0.0, 1.05, 0.01], [0.03, 0.0, 0.98]])
    for f in (f1, f2):  # the second change maps from f1 to f2, not from the reference
        lmp.command(f"fix_modify D F {fstr(f)}")
        lmp.command("run 0 post no")
        _, x = positions_by_tag(lmp)
        np.testing.assert_allclose(x, origin + (x0 - origin) @ f.T, rtol=0, atol=1e-12)
        assert fix_vector(lmp, "D")[19] < 1e-12  # frame residual: at F X exactly


def test_remap_no_leaves_atoms(lmp, tmp_path):
    lj_cube(lmp, cells=2)
    frame, x0 = surface_frame(lmp, tmp_path / "rve.frame")
    origin = np.array(frame.rves[0].origin)
    f = np.diag([0.9, 1.0, 1.0])
    lmp.command(f"fix D all rve/linear frame {tmp_path / 'rve.frame'} F {fstr(f)} penalty 10 remap no")
    lmp.command("run 0 post no")
    _, x = positions_by_tag(lmp)
    np.testing.assert_array_equal(x, x0)
    expected = np.abs((x0[frame.tags - 1] - origin)[:, 0] * 0.1).max()
    assert fix_vector(lmp, "D")[19] == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("rotate,objective", [("macro", True), ("fixed", False)])
def test_rigid_rotation_under_macro_rotation_gives_zero_stress(lmp, tmp_path, rotate, objective):
    """F = R about a skew axis: with 'rotate macro' the frame stays stress- and torque-free."""
    lj_cube(lmp, cells=2, style="sphere")
    lmp.command("minimize 0 1e-12 10000 100000")
    surface_frame(lmp, tmp_path / "rve.frame")
    lmp.command(f"fix D all rve/linear frame {tmp_path / 'rve.frame'} penalty 50 5 rotate {rotate}")
    lmp.command("run 0 post no")
    lmp.command("fix_modify D F 1 0 0 0 1 0 0 0 1")
    r = rotation([1, 2, 3], np.pi / 2)
    lmp.command(f"fix_modify D F {fstr(r)}")
    lmp.command("run 0 post no")
    out = fix_vector(lmp, "D")
    assert np.abs(out[:9]).max() < 1e-10
    if objective:
        assert out[20] < 1e-7  # frame orientations turned with the map, at their target
        assert np.abs(lmp.numpy.extract_atom("torque")).max() < 1e-9
    else:
        assert out[20] == pytest.approx(np.pi / 2, rel=1e-9)  # held at identity
