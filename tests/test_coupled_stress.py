"""The stress of rve/periodic and rve/traction against LAMMPS's own virial, static and dynamic."""

import numpy as np
import pytest

from rvelab.outputs import fix_vector
from systems import fcc_box_frame, lj_cube
from test_linear_stress import F_COMPRESS_SHEAR, pair_virial

LJ_FCC_A = (4 / 0.9) ** (1 / 3)  # lattice constant of lj_cube's fcc 0.9
STYLES = {"P": "rve/periodic", "S": "rve/traction"}


def fix_on_relaxed_cube(lmp, tmp_path, kind, f, extra=""):
    lj_cube(lmp, cells=3)
    lmp.command("minimize 0 1e-12 10000 100000")  # reference: the relaxed free cluster
    frame, _ = fcc_box_frame(lmp, tmp_path / "rve.frame", LJ_FCC_A)
    fstr = " ".join(repr(float(v)) for v in f.ravel())
    lmp.command(f"fix C all {STYLES[kind]} frame {tmp_path / 'rve.frame'} F {fstr} {extra}")
    lmp.command("fix_modify C energy yes")
    return frame


@pytest.mark.parametrize("kind", ["P", "S"])
def test_static_stress_equals_minus_virial(lmp, tmp_path, kind):
    frame = fix_on_relaxed_cube(lmp, tmp_path, kind, F_COMPRESS_SHEAR)
    lmp.commands_string("""
        min_modify dmax 0.05
        minimize 0 1e-13 20000 200000
    """)
    out = fix_vector(lmp, "C")
    sigma, vol = out[:9].reshape(3, 3), out[18]
    reference = -pair_virial(lmp) / vol
    assert np.abs(sigma - reference.T).max() / np.abs(reference).max() < 1e-8
    assert sigma[0, 0] < 0 and sigma[0, 0] < sigma[1, 1]
    if kind == "P":
        assert vol == pytest.approx(np.linalg.det(F_COMPRESS_SHEAR) * frame.rves[0].volume, rel=1e-14)
    else:  # the volume enclosed by the relaxed frame surface, not det F |V|
        assert vol == pytest.approx(np.linalg.det(F_COMPRESS_SHEAR) * frame.rves[0].volume, rel=1e-2)


@pytest.mark.parametrize("kind", ["P", "S"])
def test_dynamic_stress_with_inertia_equals_minus_virial(lmp, tmp_path, kind):
    """Mid-run, sigma = (sum a (x) x - sum m xdd (x) x)/|v| is minus the pair virial over |v|."""
    frame = fix_on_relaxed_cube(lmp, tmp_path, kind, F_COMPRESS_SHEAR, "inertia yes")
    lmp.commands_string("""
        velocity all create 0.2 4928 mom yes rot yes
        fix I all nve
        compute W all pressure NULL virial
        thermo_style custom step pe c_W[1]
        thermo 37
        run 37 post no
    """)
    out = fix_vector(lmp, "C")
    sigma, vol = out[:9].reshape(3, 3), out[18]
    p = np.array([lmp.extract_compute("W", 0, 1)[i] for i in range(6)])
    boxlo, boxhi = np.array(lmp.extract_box()[0]), np.array(lmp.extract_box()[1])
    w = p * np.prod(boxhi - boxlo) / lmp.extract_global("nktv2p")
    xx, yy, zz, xy, xz, yz = w
    reference = -np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]) / vol
    assert np.abs(sigma - reference.T).max() / np.abs(reference).max() < 1e-8
    # the inertia term matters: the support forces alone miss the stress by far more
    f = lmp.numpy.extract_atom("f")[: lmp.get_natoms()]
    x = lmp.numpy.extract_atom("x")[: lmp.get_natoms()] - np.array(frame.rves[0].origin)
    support_only = sigma + f.T @ x / vol
    assert np.abs(support_only - reference.T).max() / np.abs(reference).max() > 1e-3


def test_traction_volume_equals_det_F_V_when_the_frame_is_affine(lmp, tmp_path):
    """remap maps every atom affinely, so the frame surface encloses exactly det F |V|."""
    frame = fix_on_relaxed_cube(lmp, tmp_path, "S", np.eye(3))
    lmp.command("run 0 post no")
    assert fix_vector(lmp, "C")[18] == pytest.approx(frame.rves[0].volume, rel=1e-13)
    for f in (F_COMPRESS_SHEAR, np.array([[1.1, 0.3, 0.0], [-0.2, 0.8, 0.1], [0.05, 0.0, 1.3]])):
        lmp.command("fix_modify C F " + " ".join(repr(float(v)) for v in f.ravel()))
        lmp.command("run 0 post no")
        assert fix_vector(lmp, "C")[18] == pytest.approx(np.linalg.det(f) * frame.rves[0].volume, rel=1e-12)
