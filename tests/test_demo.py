"""The default scene runs and writes a self-describing HDF5 file and a plot."""

import h5py
import numpy as np

from rvelab.demo import load_path, run_demo


def test_demo_writes_results_and_plot(tmp_path):
    out = run_demo(out=tmp_path / "demo.h5", plot=True)
    path = load_path()
    with h5py.File(out) as h5:
        assert h5.attrs["units"] == "metal" and h5.attrs["stress_unit"] == "bar"
        d = h5["D"]
        np.testing.assert_allclose(d["F"][:], np.array(path))
        sigma, volume = d["sigma"][:], d["volume"][:]
    assert sigma.shape == (len(path), 3, 3)
    assert np.abs(sigma[0]).max() * 1e-4 < 1e-3  # the relaxed reference carries no stress (GPa)
    assert sigma[4, 0, 0] < 0
    # compression lowers sigma11 by about C11 * strain (Cu: C11 = 170 GPa) per increment
    dsig = np.diff(sigma[:5, 0, 0]) * 1e-4  # GPa per 0.5% compression
    assert np.all(dsig < -0.5) and np.all(dsig > -2.0)
    # shear loads sigma12 positive and monotonically
    assert np.all(np.diff(sigma[4:, 0, 1]) > 0)
    np.testing.assert_allclose(volume, [np.linalg.det(f) * (4 * 3.615) ** 3 for f in path], rtol=1e-12)
    assert out.with_suffix(".png").stat().st_size > 10_000


def test_demo_records_relaxation_steps(tmp_path):
    out = run_demo(out=tmp_path / "demo.h5", plot=False)
    with h5py.File(out) as h5:
        steps = h5["D/relax_steps"][:]
    assert np.all(steps >= 1) and np.all(steps < 2000)
