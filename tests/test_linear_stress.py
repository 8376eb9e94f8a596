"""The homogenized stress of rve/linear against LAMMPS's own virial of the same configuration."""

import numpy as np
import pytest

from rvelab.outputs import fix_vector
from systems import lj_cube, lj_triangular, surface_frame

F_COMPRESS_SHEAR = np.array([[0.97, 0.02, 0.0], [0.0, 1.0, 0.01], [0.0, 0.0, 1.0]])


def pair_virial(lmp):
    """LAMMPS's virial W = sum x (x) f of the pair forces (energy units), from compute pressure."""
    lmp.command("compute W all pressure NULL virial")
    lmp.command("run 0 post no")
    p = np.array([lmp.extract_compute("W", 0, 1)[i] for i in range(6)])
    lmp.command("uncompute W")
    dim = lmp.extract_setting("dimension")
    boxlo, boxhi = np.array(lmp.extract_box()[0]), np.array(lmp.extract_box()[1])
    vol = np.prod((boxhi - boxlo)[:dim])
    w = p * vol / lmp.extract_global("nktv2p")
    xx, yy, zz, xy, xz, yz = w
    return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])


def relaxed_under_D(lmp, tmp_path, f, rotate="free"):
    lmp.command("minimize 0 1e-12 10000 100000")  # reference: the relaxed free cluster
    surface_frame(lmp, tmp_path / "rve.frame")
    fstr = " ".join(repr(float(v)) for v in f.ravel())
    lmp.commands_string(f"""
        fix D all rve/linear frame {tmp_path / 'rve.frame'} F {fstr} penalty 200 rotate {rotate}
        fix_modify D energy yes
        min_modify dmax 0.05
        minimize 0 1e-13 20000 200000
    """)
    return fix_vector(lmp, "D")


def test_stress_equals_minus_virial_3d(lmp, tmp_path):
    lj_cube(lmp, cells=3)
    out = relaxed_under_D(lmp, tmp_path, F_COMPRESS_SHEAR)
    sigma, vol = out[:9].reshape(3, 3), out[18]
    assert vol == pytest.approx(np.linalg.det(F_COMPRESS_SHEAR) * 100.0, rel=0.2)
    reference = -pair_virial(lmp) / vol
    # support forces are not central: compare the full tensor, sigma_ij = sum a_i x_j
    assert np.abs(sigma - reference.T).max() / np.abs(reference).max() < 1e-8
    assert sigma[0, 0] < 0 and sigma[0, 0] < sigma[1, 1]


def test_stress_equals_minus_virial_2d_spheres(lmp, tmp_path):
    f = np.array([[0.98, 0.03, 0.0], [0.01, 1.0, 0.0], [0.0, 0.0, 1.0]])
    lj_triangular(lmp, style="sphere")
    out = relaxed_under_D(lmp, tmp_path, f, rotate="fixed")
    sigma, vol = out[:9].reshape(3, 3), out[18]
    reference = -pair_virial(lmp) / vol
    assert np.abs(sigma - reference.T).max() / np.abs(reference).max() < 1e-8
    assert sigma[0, 0] < 0
    assert sigma[2, 2] == 0.0 and np.all(sigma[:2, 2] == 0.0)


def test_volume_and_first_piola_kirchhoff(lmp, tmp_path):
    lj_cube(lmp, cells=2)
    frame, _ = surface_frame(lmp, tmp_path / "rve.frame")
    f = F_COMPRESS_SHEAR
    fstr = " ".join(repr(float(v)) for v in f.ravel())
    lmp.command(f"fix D all rve/linear frame {tmp_path / 'rve.frame'} F {fstr} penalty 50")
    lmp.command("run 0 post no")
    out = fix_vector(lmp, "D")
    sigma, pk1 = out[:9].reshape(3, 3), out[9:18].reshape(3, 3)
    j = np.linalg.det(f)
    assert out[18] == pytest.approx(j * frame.rves[0].volume, rel=1e-14)
    np.testing.assert_allclose(pk1, j * sigma @ np.linalg.inv(f).T, rtol=1e-12, atol=1e-14)
