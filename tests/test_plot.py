"""Overview plots draw σ̄ against the F̄ component each segment of the load path drives."""

import h5py
import numpy as np
import pytest

from rvelab.driver import run_scene
from rvelab.loadpath import build_path
from rvelab.plot import Segment, overview_figure, path_segments, plot_result
from rvelab.results import ResultFile
from rvelab.scene import load_scene

SCENES = "inputs/scenes"


def with_reference(fs):
    return np.concatenate([np.eye(3)[None], fs])


def spans(segments):
    return [(s.start, s.stop, s.component, s.alongside) for s in segments]


def test_segments_of_the_shipped_load_paths():
    cs = {"path": "compression_shear", "compression": 0.1, "compression_steps": 10, "shear": 0.25,
          "shear_steps": 25, "shear_component": [1, 3]}
    assert spans(path_segments(with_reference(build_path(cs, 3)))) == [
        (0, 10, (0, 0), ()), (10, 35, (0, 2), ())]
    # 2D: biaxial compression drives F22 alongside F11
    cs2 = dict(cs, shear_component=[1, 2])
    assert spans(path_segments(with_reference(build_path(cs2, 2)))) == [
        (0, 10, (0, 0), ((1, 1),)), (10, 35, (0, 1), ())]
    tri = dict(cs, path="triaxial_shear")
    assert spans(path_segments(with_reference(build_path(tri, 3)))) == [
        (0, 10, (0, 0), ((1, 1), (2, 2))), (10, 35, (0, 2), ())]
    # sawtooth: loading and unloading of the shear are one segment of F12
    saw = {"path": "sawtooth", "compression": 0.02, "compression_steps": 2, "shear_component": [1, 2],
           "amplitude": 0.02, "cycles": 2, "steps_per_ramp": 3}
    assert spans(path_segments(with_reference(build_path(saw, 2)))) == [
        (0, 2, (0, 0), ((1, 1),)), (2, 14, (0, 1), ())]
    # a table: the component changing most per step (F11 to 1.25 while F22 goes to 0.975)
    table = build_path({"path": "table", "table": f"{SCENES}/al-lj-fracture-2d.F"}, 2)
    assert spans(path_segments(with_reference(table))) == [(0, 50, (0, 0), ())]


def test_segments_hold_steps_without_change_and_fall_back_to_load_step():
    f = np.repeat(np.eye(3)[None], 7, axis=0)
    f[1:, 0, 0] = [0.99, 0.98, 0.98, 0.98, 0.98, 0.98]
    f[4:, 1, 2] = [0.01, 0.02, 0.02]
    # a hold (steps 3, 7) stays in the segment around it
    assert spans(path_segments(f)) == [(0, 3, (0, 0), ()), (3, 6, (1, 2), ())]
    assert spans(path_segments(np.repeat(np.eye(3)[None], 4, axis=0))) == [(0, 3, None, ())]
    noisy = np.eye(3) + np.random.default_rng(0).normal(size=(20, 3, 3)) * 0.01
    (seg,) = path_segments(noisy)
    assert seg == Segment(0, 19, None) and seg.label() == "load step"
    np.testing.assert_array_equal(seg.x(noisy), np.arange(20))


def series(ax, gid):
    """(x, y, half length of the error bar or None) of the line with ``gid`` in ``ax``."""
    for cont in ax.containers:
        line = cont.lines[0]
        if line.get_gid() == gid:
            bars = cont.lines[2]
            half = None
            if cont.has_yerr and bars:
                half = np.array([0.5 * (s[1, 1] - s[0, 1]) for s in bars[0].get_segments()])
            return line.get_xdata(), line.get_ydata(), half
    raise AssertionError(f"no line {gid}")


def test_md_overview_plots_sigma_against_the_driven_F_with_error_bars(tmp_path):
    """Through the real pipeline: compression then shear give panels σ̄ vs F̄11 and σ̄ vs F̄13."""
    scene = load_scene(f"{SCENES}/cu-md-quick.toml")
    out = run_scene(scene, tmp_path / "md.h5", progress=lambda line: None)
    fig = overview_figure(out)
    comp, shear = fig.segment_axes
    assert spans(fig.segments) == [(0, 1, (0, 0), ()), (1, 2, (0, 2), ())]
    assert "F_{11}" in comp.get_xlabel() and "F_{13}" in shear.get_xlabel()
    assert comp.xaxis_inverted()  # compression drawn left to right
    with h5py.File(out) as h5:
        for g in "DPS":
            f, s, e = (h5[g][k][:] for k in ("F", "sigma", "sigma_err"))
            # panel, its load steps, the driven F component, the stress components drawn
            for ax, rows, (a, b), comps in ((comp, slice(0, 2), (0, 0), [(0, 0)]),
                                            (shear, slice(1, 3), (0, 2), [(0, 2), (0, 0)])):
                for i, j in comps:
                    x, y, half = series(ax, f"{g}:sigma{i + 1}{j + 1}")
                    # the x data are the stored F components of the segment, not step numbers
                    np.testing.assert_array_equal(x, f[rows, a, b])
                    np.testing.assert_allclose(y, s[rows, i, j] * 1e-4, rtol=1e-12)  # bar -> GPa
                    np.testing.assert_allclose(half, e[rows, i, j] * 1e-4, rtol=1e-9)
        # the energy panels stay against load step
        pe = fig.axes[len(fig.segment_axes)]
        assert pe.get_xlabel() == "load step"
        np.testing.assert_array_equal(pe.lines[0].get_xdata(), np.arange(3))
        np.testing.assert_allclose(pe.lines[0].get_ydata(), h5["D"]["potential_energy"][:])
    import matplotlib.pyplot as plt

    plt.close(fig)
    png = plot_result(out, tmp_path / "md.png")
    assert png.stat().st_size > 20_000


@pytest.mark.parametrize("rows", [{"D": 7, "P": 7, "S": 3}, {"D": 2, "P": 0, "S": 0}])
def test_overview_of_an_interrupted_run(tmp_path, rows):
    """Groups cut short (a run stopped between steps) are drawn up to their last step."""
    f = np.repeat(np.eye(3)[None], 7, axis=0)
    f[1:4, 0, 0] = [0.99, 0.98, 0.97]
    f[4:, 0, 0], f[4:, 0, 2] = 0.97, [0.01, 0.02, 0.03]
    out = tmp_path / "cut.h5"
    with ResultFile(out, {"constraints": list(rows), "stress_unit": "bar", "kind": "atomistic"}) as res:
        for g, n in rows.items():
            for k in range(n):
                res.append(g, {"F": f[k], "sigma": f[k] - np.eye(3), "potential_energy": -k,
                               "kinetic_energy": 1.0})
    fig = overview_figure(out)
    longest = max(rows.values())
    assert fig.segments[0].component == (0, 0)
    for seg, ax in zip(fig.segments, fig.segment_axes):
        for g, n in rows.items():
            if n > seg.start:
                x, y, _ = series(ax, f"{g}:sigma11")
                np.testing.assert_array_equal(x, f[seg.start:min(seg.stop, n - 1) + 1, seg.component[0],
                                                   seg.component[1]])
    assert fig.segments[-1].stop == longest - 1
    import matplotlib.pyplot as plt

    plt.close(fig)
