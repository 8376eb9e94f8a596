"""Extreme case: frame particles of a granular RVE under S lose all contacts in tension.

A 100-sphere packing (Hertz-Mindlin, friction 25 degrees) is compressed by 3 %
under S and then pulled to 2 % tension. A cohesionless packing carries no
tension: the frame particles come off it. The driver must count them after
every load step, store the counts in the result file, warn with the scene,
constraint, load step and count, and keep the stress finite.
"""

import re

import h5py
import numpy as np
import pytest

from rvelab.contacts import FrameContacts
from rvelab.driver import run_scene
from rvelab.load_steps import check_finite
from rvelab.errors import ContactLossWarning, RVEError
from rvelab.frame import Frame, RVEInfo
from rvelab.scene import load_scene

SCENE = """
[scene]
name = "s-tension"
kind = "granular"
units = "lj"
timestep = 2e-3
seed = 7

[build]
data = "{rve}/rve.data"
frame = "{rve}/rve.frame"

[contact]
model = "hertz"
youngs_modulus = 1e4
poisson = 0.3
friction_angle = 25.0
normal_damping = 0.5
tangential_damping = 1.0

[constraints]
run = ["S"]

[load]
path = "table"
table = "tension.F"

[relax]
method = "thesis"
tol = 1e-4
max_steps = 10000
chunk = 50
alpha_g0 = 2.0
n_r0 = 100
alpha_bar = 2000.0
"""

#: 3 % compression, then 2 % tension
PATH = [np.diag([0.97, 1.0, 1.0]), np.diag([1.02, 1.0, 1.0])]


@pytest.fixture(scope="module")
def rve_dir(tmp_path_factory):
    """The packing of tests/test_bounds_granular.py (100 spheres at 0.60), built once."""
    from rvelab.build import granular_rve, periodic_packing

    out = tmp_path_factory.mktemp("rve")
    granular_rve(periodic_packing(100, (0.8, 1.2), 0.60, dimension=3, seed=7)).write(out)
    return out


def tension_scene(tmp_path, rve_dir):
    (tmp_path / "tension.F").write_text("".join(" ".join(repr(float(v)) for v in f.ravel()) + "\n"
                                                for f in PATH))
    (tmp_path / "s-tension.toml").write_text(SCENE.replace("{rve}", str(rve_dir)))
    return load_scene(tmp_path / "s-tension.toml")


def test_S_in_tension_detects_and_reports_frame_particles_without_contacts(tmp_path, rve_dir):
    scene = tension_scene(tmp_path, rve_dir)
    with pytest.warns(ContactLossWarning) as caught:
        out = run_scene(scene, tmp_path / "t.h5", progress=lambda line: None)
    with h5py.File(out) as h5:
        g = h5["S"]
        without, lost = g["frame_without_contacts"][:], g["frame_lost_contacts"][:]
        per_atom = g["frame_contacts"][:]
        sigma, pk1 = g["sigma"][:], g["P"][:]
    m = per_atom.shape[1]
    # compressed, the frame holds the packing; in tension most of its particles come off
    assert per_atom[1].mean() > 2 and without[1] < 0.1 * m
    assert lost[2] > 0.5 * m and without[2] >= lost[2]
    # the counts are those of the stored per-particle contacts (one particle per frame atom under S)
    np.testing.assert_array_equal(without, (per_atom == 0).sum(axis=1))
    # the stress stays finite (and near zero: a cohesionless packing carries no tension)
    assert np.all(np.isfinite(sigma)) and np.all(np.isfinite(pk1))
    assert abs(sigma[2, 0, 0]) < 0.01 * abs(sigma[1, 0, 0])
    # a warning when the losses start (then only when they double), naming the scene, constraint, step and count
    texts = [str(w.message) for w in caught if issubclass(w.category, ContactLossWarning)]
    last = [t for t in texts if "load step 2:" in t]
    assert len(last) == 1
    assert "scene s-tension" in last[0] and "constraint S" in last[0]
    assert re.search(rf"\b{int(lost[2])} of {m} frame particles lost all contacts", last[0])


def test_the_command_line_prints_the_warning(tmp_path, rve_dir, capsys):
    from rvelab.cli import main

    tension_scene(tmp_path, rve_dir)
    assert main(["run", str(tmp_path / "s-tension.toml"), "--out", str(tmp_path / "c.h5"), "--no-plot"]) == 0
    captured = capsys.readouterr()
    assert re.search(r"rvelab: warning: scene s-tension, constraint S, load step 2: \d+ of \d+ frame "
                     r"particles lost all contacts", captured.err)
    assert "lost all contacts" in captured.out  # and the progress line says so


def test_linked_copies_are_one_particle_under_P_and_resume_keeps_the_history():
    # frame atoms 1..4; 1 and 3 are copies of one particle (linked), 2 and 4 stand alone
    frame = Frame(3, [RVEInfo(1.0, (0.0, 0.0, 0.0), (1, 4))], [1, 2, 3, 4], links=[[1, 3]])
    p = FrameContacts(frame, "P")
    assert p.particles == 3
    assert p.update([2, 1, 0, 0]) == (1, 0)  # atom 3 has none but its copy does; atom 4 never had any
    assert p.update([0, 1, 0, 0]) == (2, 1)  # now the linked particle lost all contacts
    d = FrameContacts(frame, "D")  # under D every frame atom is its own particle
    assert d.particles == 4 and d.update([2, 1, 0, 0]) == (2, 0)
    resumed = FrameContacts(frame, "P", history=[[2, 1, 0, 0]])
    assert resumed.update([0, 1, 0, 0]) == (2, 1)


def test_a_non_finite_stress_stops_the_run_with_the_step_named():
    record = {"sigma": np.full((3, 3), np.nan), "P": np.zeros((3, 3)), "frame_without_contacts": 7,
              "frame_lost_contacts": 5}
    with pytest.raises(RVEError, match=r"scene x, constraint S, load step 3: the homogenized stress \(sigma\) "
                                       r"is not finite; 7 frame particles have no contact \(5 lost"):
        check_finite(record, "scene x, constraint S, load step 3")
    check_finite({"sigma": np.zeros((3, 3)), "P": np.zeros((3, 3))}, "fine")
