"""K RVEs as islands in one fix: per-RVE F from the deck and from numpy, per-RVE outputs."""

import numpy as np
import pytest

from rvelab.errors import SetupError
from rvelab.library import output_array, rve_count, set_F
from rvelab.outputs import NOUT
from systems import fcc_box_frame, lj_islands
from test_coupled_stress import LJ_FCC_A

STYLES = {"D": "rve/linear", "P": "rve/periodic", "S": "rve/traction"}
OFFSETS = [(0, 0, 0), (6, 0, 0), (0, 6, 1)]
F_K = np.array([
    [[0.98, 0.01, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    [[1.0, 0.0, 0.0], [0.03, 1.01, 0.0], [0.0, 0.0, 0.99]],
    [[1.01, 0.0, 0.02], [0.0, 0.97, 0.0], [0.0, 0.01, 1.0]],
])


def run_islands(lmp, tmp_path, kind, offsets, fs, name):
    """Islands at offsets under fs (one F each), NVE from rest for 150 steps; (K, NOUT) outputs."""
    ranges = lj_islands(lmp, offsets)
    fcc_box_frame(lmp, tmp_path / f"{name}.frame", LJ_FCC_A, tag_ranges=ranges)
    lmp.command(f"fix C all {STYLES[kind]} frame {tmp_path / f'{name}.frame'} penalty 40 inertia yes")
    set_F(lmp, "C", fs)
    lmp.commands_string("""
        fix I all nve
        run 150 post no
    """)
    return output_array(lmp, "C")


@pytest.mark.parametrize("kind", ["D", "P", "S"])
def test_three_rves_in_one_fix_equal_three_separate_runs(lmp_factory, tmp_path, kind):
    together = run_islands(lmp_factory(), tmp_path, kind, OFFSETS, F_K, "all")
    assert together.shape == (3, NOUT)
    for k in range(3):
        alone = run_islands(lmp_factory(), tmp_path, kind, OFFSETS[k : k + 1], F_K[k : k + 1], f"rve{k}")
        sigma, sigma_alone = together[k, :9], alone[0, :9]
        assert np.abs(sigma - sigma_alone).max() < 1e-8 * np.abs(sigma_alone).max()
        assert together[k, 18] == pytest.approx(alone[0, 18], rel=1e-10)
    # the three stresses differ: each RVE follows its own F
    assert np.abs(together[0, :9] - together[1, :9]).max() > 0.05 * np.abs(together[0, :9]).max()


def test_fix_modify_per_rve_and_numpy_agree_with_extract_fix(lmp, tmp_path):
    ranges = lj_islands(lmp, OFFSETS)
    fcc_box_frame(lmp, tmp_path / "rve.frame", LJ_FCC_A, tag_ranges=ranges)
    lmp.command(f"fix C all rve/periodic frame {tmp_path / 'rve.frame'} penalty 40")
    assert rve_count(lmp, "C") == 3
    lmp.command("fix_modify C F 2 " + " ".join(repr(float(v)) for v in F_K[1].ravel()))
    lmp.command("run 0 post no")
    out = output_array(lmp, "C")
    array = np.array([[lmp.extract_fix("C", 0, 2, k, j) for j in range(NOUT)] for k in range(3)])
    np.testing.assert_array_equal(out, array)
    vol0 = [out[0, 18], out[2, 18]]
    assert out[1, 18] / out[0, 18] == pytest.approx(np.linalg.det(F_K[1]), rel=1e-12)
    # one F for all RVEs from the second on
    set_F(lmp, "C", F_K[2], first=1)
    lmp.command("run 0 post no")
    out = output_array(lmp, "C")
    assert out[0, 18] == vol0[0]
    assert out[1, 18] / vol0[0] == pytest.approx(np.linalg.det(F_K[2]), rel=1e-12)


def test_library_refuses_bad_input_by_name(lmp, tmp_path):
    ranges = lj_islands(lmp, OFFSETS)
    fcc_box_frame(lmp, tmp_path / "rve.frame", LJ_FCC_A, tag_ranges=ranges)
    lmp.command(f"fix C all rve/linear frame {tmp_path / 'rve.frame'} penalty 40")
    lmp.command("fix N all nve")
    bad = F_K.copy()
    bad[2] = np.diag([1.0, 1.0, -1.0])
    with pytest.raises(SetupError, match=r"det F of RVE 3 must be > 0, got -1"):
        set_F(lmp, "C", bad)
    with pytest.raises(SetupError, match=r"shape \(3, 3\) or \(n, 3, 3\)"):
        set_F(lmp, "C", np.eye(2))
    with pytest.raises(SetupError, match=r"RVEs 3..4 requested, the fix has RVEs 1..3"):
        set_F(lmp, "C", F_K[:2], first=2)
    with pytest.raises(SetupError, match="no fix with ID 'nope'"):
        output_array(lmp, "nope")
    with pytest.raises(SetupError, match="fix 'N' is nve, not an rve fix"):
        rve_count(lmp, "N")
    # nothing was changed by the refused calls
    lmp.command("run 0 post no")
    vol = output_array(lmp, "C")[:, 18]
    np.testing.assert_allclose(vol, vol[0], rtol=1e-12)


@pytest.mark.parametrize("kind", ["D", "P", "S"])
def test_outputs_before_the_first_run_are_zeros_with_the_reference_volume(lmp, tmp_path, kind):
    ranges = lj_islands(lmp, OFFSETS[:2])
    frame, _ = fcc_box_frame(lmp, tmp_path / "rve.frame", LJ_FCC_A, tag_ranges=ranges)
    lmp.command(f"fix C all {STYLES[kind]} frame {tmp_path / 'rve.frame'} penalty 40")
    out = output_array(lmp, "C")
    assert np.all(out[:, :18] == 0.0) and np.all(out[:, 19:] == 0.0)
    np.testing.assert_array_equal(out[:, 18], [r.volume for r in frame.rves])
    assert lmp.extract_fix("C", 0, 0) == 0.0
    lmp.command("run 0 post no")  # and a run afterwards evaluates as usual
    assert output_array(lmp, "C")[0, 18] > 0
