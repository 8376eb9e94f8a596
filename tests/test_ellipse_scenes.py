"""The thesis's ellipse scenes, quick variants: an RVE under D, P and S along load path 5.7
(bound order, orientation fabric, pictures), a heap that resumes after a kill, bad scenes refused."""

from pathlib import Path

import h5py
import numpy as np
import pytest

from rvelab.errors import SetupError
from rvelab.scene import validate
from test_atomic_results import consistent, run

SCENES = Path(__file__).resolve().parents[1] / "inputs" / "scenes" / "thesis"


@pytest.fixture(scope="module")
def quick_rve(tmp_path_factory):
    out = tmp_path_factory.mktemp("ellipses") / "quick.h5"
    code, stdout, stderr = run(SCENES / "ellipses-quick.toml", out)
    assert code == 0, stderr[-3000:]
    return out


def test_rve_stresses_keep_the_bound_order(quick_rve):
    """|sigma_11| of D >= P >= S at every loaded step (5.3.1: D upper, S lower bound)."""
    with h5py.File(quick_rve, "r") as h5:
        s = {c: np.abs(h5[c]["sigma"][1:, 0, 0]) for c in "DPS"}
    assert s["S"].min() > 0
    assert np.all(s["D"] >= s["P"]) and np.all(s["P"] >= s["S"])


def test_rve_records_orientation_fabric_and_configurations(quick_rve):
    with h5py.File(quick_rve, "r") as h5:
        g = h5["P"]
        rose = g["orientation_rose"][:]
        fabric = g["orientation_fabric"][:]
        n = g["configuration"]["00000"]["x"].shape[0]
        assert np.allclose(rose.sum(axis=1), n)  # every grain's long axis counted once
        assert np.allclose(np.trace(fabric, axis1=1, axis2=2), 1.0)
        last = sorted(g["configuration"])[-1]
        contacts = g["configuration"][last]["contacts"][:]
        assert len(contacts) > n and np.all(contacts[:, 2] >= 0.0)  # a loaded packing
        assert np.all(contacts[:, 0] < contacts[:, 1])  # each contact once, A the smaller tag
        z = g["coordination"][-1]
        assert z == pytest.approx(2 * len(contacts) / n, rel=1e-12)  # counted by the same records


def test_rve_pictures_are_written(quick_rve, tmp_path):
    from rvelab.plot import plot_result

    png = plot_result(quick_rve, tmp_path / "quick.png")
    grains, roses = tmp_path / "quick-grains.png", tmp_path / "quick-roses.png"
    assert png.stat().st_size > 10_000 and grains.stat().st_size > 30_000 and roses.stat().st_size > 30_000


def test_heap_resumes_after_a_kill_where_the_unbroken_run_ends(tmp_path):
    scene = SCENES / "ellipse-heap-quick.toml"
    whole, broken = tmp_path / "whole.h5", tmp_path / "broken.h5"
    assert run(scene, whole)[0] == 0
    code, _, _ = run(scene, broken, RVELAB_FAULT="before-rename:3")  # killed committing stage 1
    assert code != 0 and consistent(broken) == {"stages": 1}
    code, _, stderr = run(scene, broken, "--resume")
    assert code == 0, stderr[-3000:]
    with h5py.File(whole, "r") as a, h5py.File(broken, "r") as b:
        for name in ("time", "height", "slope_left", "slope_right"):
            np.testing.assert_allclose(b["stages"][name][:], a["stages"][name][:], rtol=1e-6)
        xa, xb = (h["stages"]["configuration"]["00002"]["x"][:] for h in (a, b))
        # read_restart orders the atoms anew: round-off, grown by friction over the spreading
        assert np.abs(xa - xb).max() < 1e-6 * np.abs(xa).max()
    with h5py.File(whole, "r") as h5:
        g = h5["stages"]
        assert g["height"][-1] < g["height"][0]  # the column has spread
        assert np.all(np.isfinite([g["slope_left"][-1], g["slope_right"][-1]]))


BASE = {
    "scene": {"name": "e", "kind": "granular", "timestep": 7.5e-3},
    "build": {"builder": "granular", "dimension": 2, "particles": 40, "radii": [10.0, 31.0],
              "aspect_ratio": [1.2, 3.1], "packing_fraction": 0.84},
    "contact": {"model": "ellipse", "normal_stiffness": 1e8, "tangential_stiffness": 1e8, "friction_angle": 20.0},
    "constraints": {"run": ["D"]},
    "load": {"path": "compression_shear", "compression": 0.001, "compression_steps": 1, "shear": 0.01,
             "shear_steps": 1},
    "relax": {"method": "thesis"},
}


def scene_with(**changes):
    s = {k: dict(v) for k, v in BASE.items()}
    for key, value in changes.items():
        section, name = key.split("__")
        if value is None:
            del s[section][name]
        else:
            s.setdefault(section, {})[name] = value
    return s


@pytest.mark.parametrize("changes,message", [
    ({"build__aspect_ratio": [0.8, 2.0]}, "aspect_ratio.*1 <= lo <= hi"),
    ({"build__dimension": 3}, "aspect_ratio makes elliptical grains, which are 2D only"),
    ({"contact__model": "hooke"}, "its grains are ellipses, which take model"),
    ({"build__aspect_ratio": None}, "model ellipse needs elliptical grains"),
    ({"relax__method": "cundall"}, "does not turn the ellipses' quaternions"),
    ({"contact__measure": "volume"}, "measure"),
])
def test_bad_ellipse_scenes_are_refused(changes, message):
    with pytest.raises(SetupError, match=message):
        validate(scene_with(**changes))


def test_bad_incline_grain_is_refused():
    s = {"scene": {"name": "i", "kind": "gravity", "timestep": 0.01},
         "contact": dict(BASE["contact"]),
         "gravity": {"experiment": "incline", "semi_axes": [10.0, 20.0]}}
    with pytest.raises(SetupError, match=r"semi_axes must be \[a, b\] with a >= b > 0"):
        validate(s)
