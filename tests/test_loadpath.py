"""Load paths: the thesis's increments of F."""

import numpy as np
import pytest

from rvelab.errors import SetupError
from rvelab.loadpath import build_path
from rvelab.scene import SCHEMA


def load(**kw):
    d = {k: v for k, (t, v) in SCHEMA["load"].items()}
    d.update(kw)
    return d


def test_thesis_5_9_triaxial_then_simple_shear():
    fs = build_path(load(path="triaxial_shear", compression=0.02, compression_steps=10,
                         shear=1.0, shear_steps=100), 3)
    assert fs.shape == (110, 3, 3)
    np.testing.assert_allclose(fs[9], 0.98 * np.eye(3), atol=1e-15)  # lambda_0 = 10
    np.testing.assert_allclose(np.diag(fs[-1]), [0.98] * 3)
    assert fs[-1][0, 2] == pytest.approx(1.0) and fs[10][0, 2] == pytest.approx(0.01)


def test_thesis_5_7_biaxial_compression_then_shear_in_2d():
    fs = build_path(load(path="compression_shear", compression=0.005, compression_steps=5,
                         shear=0.5, shear_steps=5, shear_component=[1, 2]), 2)
    np.testing.assert_allclose(np.diag(fs[4]), [0.995, 0.995, 1.0])
    assert fs[-1][0, 1] == pytest.approx(0.5) and np.all(fs[:, 2, :2] == 0) and np.all(fs[:, 2, 2] == 1)


def test_sawtooth_goes_up_and_back_down_every_cycle():
    fs = build_path(load(path="sawtooth", compression=0.01, compression_steps=1, amplitude=0.5,
                         cycles=2, steps_per_ramp=4), 2)
    g = fs[1:, 0, 1]
    assert g.max() == pytest.approx(0.5)
    np.testing.assert_allclose(g[:8], [0.125, 0.25, 0.375, 0.5, 0.375, 0.25, 0.125, 0.0], atol=1e-15)
    np.testing.assert_allclose(g[8:], g[:8], atol=1e-15)
    assert np.sum(np.isclose(g, 0.5)) == 2 and np.sum(np.isclose(g, 0.0)) == 2


def test_table_rows_and_its_errors(tmp_path):
    t = tmp_path / "f.txt"
    t.write_text("# F11 .. F33\n1 0 0 0 1 0 0 0 1\n0.99 0.01 0 0 1 0 0 0 1\n")
    fs = build_path(load(path="table", table=str(t)), 2)
    assert fs.shape == (2, 3, 3) and fs[1][0, 1] == 0.01
    t.write_text("1 0 0 0 1 0 0 0 -1\n")
    with pytest.raises(SetupError, match="row 1: det F must be > 0"):
        build_path(load(path="table", table=str(t)), 3)
    t.write_text("1 0 0.1 0 1 0 0 0 1\n")
    with pytest.raises(SetupError, match="in 2D F13, F23, F31, F32 must be 0"):
        build_path(load(path="table", table=str(t)), 2)
