"""Bad fix arguments give messages that name the fix, the value and what is allowed."""

import pytest

from rvelab.engine import commands
from rvelab.errors import SetupError
from systems import lj_cube, surface_frame


@pytest.fixture
def cube(lmp, tmp_path):
    lj_cube(lmp, cells=1)
    surface_frame(lmp, tmp_path / "rve.frame")
    return lmp, tmp_path / "rve.frame"


def test_unknown_keyword(cube):
    lmp, frame = cube
    with pytest.raises(SetupError, match=r"Fix D \(rve/linear\): unknown keyword 'stiffness'; allowed: frame, F, penalty"):
        commands(lmp, f"fix D all rve/linear frame {frame} stiffness 3")


def test_missing_frame_file(cube, tmp_path):
    lmp, _ = cube
    with pytest.raises(SetupError, match=r"Fix D \(rve/linear\): cannot open frame file '.*nowhere.frame'"):
        commands(lmp, f"fix D all rve/linear frame {tmp_path / 'nowhere.frame'}")


def test_frame_keyword_required(cube):
    lmp, _ = cube
    with pytest.raises(SetupError, match=r"the keyword 'frame FILE' is required"):
        commands(lmp, "fix D all rve/linear penalty 1.0 remap no")


def test_det_F_not_positive(cube):
    lmp, frame = cube
    with pytest.raises(SetupError, match=r"Fix D \(rve/linear\): det F must be > 0, got -1"):
        commands(lmp, f"fix D all rve/linear frame {frame} F -1 0 0 0 1 0 0 0 1")


def test_det_F_not_positive_from_variable(cube):
    lmp, frame = cube
    commands(lmp, f"variable s equal 0.0\nfix D all rve/linear frame {frame} F v_s 0 0 0 1 0 0 0 1")
    with pytest.raises(SetupError, match=r"det F must be > 0, got 0"):
        commands(lmp, "run 0")


def test_wrong_number_of_F_entries(cube):
    lmp, frame = cube
    with pytest.raises(SetupError, match=r"keyword F needs 9 values .* got 8"):
        commands(lmp, f"fix D all rve/linear frame {frame} F 1 0 0 0 1 0 0 0")
    with pytest.raises(SetupError, match=r"but F33 is 'penalty'"):
        commands(lmp, f"fix D all rve/linear frame {frame} F 1 0 0 0 1 0 0 0 penalty 4")


def test_bad_penalty_and_rotate(cube):
    lmp, frame = cube
    with pytest.raises(SetupError, match=r"penalty eps_f must be > 0, got -2"):
        commands(lmp, f"fix D all rve/linear frame {frame} penalty -2")
    with pytest.raises(SetupError, match=r"rotate must be fixed, macro or free, got 'spin'"):
        commands(lmp, f"fix D all rve/linear frame {frame} rotate spin")


def test_rotation_needs_sphere_atoms(cube):
    lmp, frame = cube
    commands(lmp, f"fix D all rve/linear frame {frame} rotate fixed")
    with pytest.raises(SetupError, match=r"rotation constraint needs an atom style with omega and torque"):
        commands(lmp, "run 0")


def test_missing_variable(cube):
    lmp, frame = cube
    commands(lmp, f"fix D all rve/linear frame {frame} F v_nothere 0 0 0 1 0 0 0 1")
    with pytest.raises(SetupError, match=r"variable nothere for F11 does not exist"):
        commands(lmp, "run 0")


def test_2d_out_of_plane_F_refused(lmp, tmp_path):
    from systems import lj_triangular

    lj_triangular(lmp, nx=3, ny=3)
    surface_frame(lmp, tmp_path / "rve.frame")
    with pytest.raises(SetupError, match=r"in 2D F13 must be 0"):
        commands(lmp, f"fix D all rve/linear frame {tmp_path / 'rve.frame'} F 1 0 0.1 0 1 0 0 0 1")
