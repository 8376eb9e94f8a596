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


def test_count_steps_without_building_the_path(tmp_path):
    from rvelab.loadpath import count_steps

    assert count_steps(load(path="compression_shear", compression_steps=10 ** 12, shear_steps=3)) == 10 ** 12 + 3
    assert count_steps(load(path="sawtooth", compression_steps=2, cycles=3, steps_per_ramp=4)) == 2 + 3 * 8
    t = tmp_path / "f.txt"
    t.write_text("# F\n1 0 0 0 1 0 0 0 1\n\n0.99 0 0 0 1 0 0 0 1\n")
    assert count_steps(load(path="table", table=str(t))) == 2


def test_table_files_that_are_not_tables_name_the_line(tmp_path):
    t = tmp_path / "f.txt"
    for content, message in [(b"\x00\x01\xff", "not a text file"),
                             ("1 0 0 0 1 0 0 0 1\n1 0 0\n", "line 2: needs 9 numbers per line"),
                             ("1 0 0 0 1 0 0 0 one\n", "line 1: 'one' is not a number"),
                             ("inf 0 0 0 1 0 0 0 1\n", "line 1: F must be finite"),
                             ("# only a comment\n", "no rows")]:
        t.write_bytes(content) if isinstance(content, bytes) else t.write_text(content)
        with pytest.raises(SetupError, match=message):
            build_path(load(path="table", table=str(t)), 3)
    with pytest.raises(SetupError, match="cannot read it"):
        build_path(load(path="table", table=str(tmp_path / "nope.txt")), 3)


def test_increments_beyond_the_stretch_limit_name_the_step_and_the_keys():
    from rvelab.loadpath import check_increments

    ld = load(path="compression_shear", compression=0.02, compression_steps=2, shear=0.04, shear_steps=2)
    path = np.concatenate([np.eye(3)[None], build_path(ld, 3)])
    lo, hi = check_increments(path, ld)
    assert 0.98 < lo < 1 < hi < 1.03
    ld = load(path="compression_shear", compression=0.02, compression_steps=2, shear=1e6, shear_steps=2)
    path = np.concatenate([np.eye(3)[None], build_path(ld, 3)])
    with pytest.raises(SetupError, match=r"load step 3 \(the increment from step 2\).*raise shear_steps"):
        check_increments(path, ld)


def test_proportional_ramps_every_component_together():
    """Thesis 10.1.1: F13 to 0.25 with F_ii = 1 - 0.10 in 50 steps, all at once."""
    final = [0.9, 0, 0.25, 0, 0.9, 0, 0, 0, 0.9]
    p = build_path(load(path="proportional", final=final, steps=50), 3)
    assert p.shape == (50, 3, 3)
    np.testing.assert_allclose(p[-1], np.reshape(final, (3, 3)), atol=1e-15)
    np.testing.assert_allclose(p[9], np.eye(3) + 0.2 * (np.reshape(final, (3, 3)) - np.eye(3)), atol=1e-15)
    inc = np.diff(p, axis=0)
    np.testing.assert_allclose(inc, np.broadcast_to(inc[0], inc.shape), atol=1e-15)  # equal increments
    from rvelab.loadpath import count_steps

    assert count_steps(load(path="proportional", final=final, steps=50)) == 50


def test_proportional_errors_name_the_keys():
    with pytest.raises(SetupError, match=r"proportional: in 2D final's F13, F23, F31, F32 must be 0"):
        build_path(load(path="proportional", final=[1.1, 0, 0.1, 0, 1, 0, 0, 0, 1], steps=5), 2)
    with pytest.raises(SetupError, match=r"proportional: det F must stay > 0 along the path, got -0\.2 at "
                                         r"load step 3"):
        build_path(load(path="proportional", final=[-1, 0, 0, 0, 1, 0, 0, 0, 1], steps=5), 3)
    with pytest.raises(SetupError, match=r"final must be 9 finite numbers"):
        build_path(load(path="proportional", final=[1, 0, 0], steps=5), 3)
