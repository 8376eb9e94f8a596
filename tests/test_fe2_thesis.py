"""FE² with the thesis's data (6.3): its contact law in the farm, the reference jammed to a pressure, the
weakened band of the biaxial test."""

from pathlib import Path

import h5py
import numpy as np
import pytest

from rvelab.errors import SetupError
from rvelab.scene import load_scene

THESIS = Path(__file__).resolve().parents[1] / "inputs" / "scenes" / "thesis"


def thesis_scene(tmp_path, name, edits=(), extra=None):
    """A thesis FE² scene with its RVE reduced to 60 discs and the given (old, new) text edits."""
    text = (THESIS / f"{name}.toml").read_text().replace('setup = "discs-219"', 'setup = "discs-219"\nparticles = 60')
    for old, new in edits:
        assert old in text, old
        text = text.replace(old, new)
    for section, lines in (extra or {}).items():
        text = text.replace(f"[{section}]\n", f"[{section}]\n{lines}\n")
    path = tmp_path / f"{name}-test.toml"
    path.write_text(text)
    return load_scene(path)


def patch_with_weak_band(tmp_path):
    """The biaxial scene's RVE and law on a 2 x 1 patch (4 P1 triangles) under a shear F; the two
    triangles of the left square are the weak band."""
    return thesis_scene(tmp_path, "6.3.2-biaxial", edits=[
        ('problem = "biaxial"', 'problem = "patch"\nF = [0.999, 0.01, 0.0, 0.999]\nmin_iterations = 3'),
        ("width = 5.6", "width = 2.0"), ("height = 12.55", "height = 2.0"), ("nx = 10", "nx = 2"),
        ("ny = 20", "ny = 1"), ("load_steps = 40", "load_steps = 1"), ("displacement = -2.0", "displacement = 0.0"),
        ("\npressure = 26666.666666666668  # sigma_3\n", "\npressure = 0.0\n"),
        ("weak_band = [5.6, 0.0, 118.25, 0.4]", "weak_band = [0.0, 0.0, 90.0, 1.0]"),
        ('scheme = "quasi-newton"\nmeasure_floor = true', 'scheme = "staggered"'),
        ("strain_rate = 3e-6", "strain_rate = 0.0")])  # the rate cap is quasi-newton's


def test_patch_under_the_thesis_law_gives_each_class_its_single_rve_stress(tmp_path):
    """Every sampling point of a class returns the stress of one RVE with that class's friction and the
    same history; the weak band's lower friction gives it a lower shear stress."""
    from rvelab.fe2.comm import SerialComm
    from rvelab.fe2.farm import RVEFarm
    from rvelab.fe2.microstructure import load
    from rvelab.fe2.scene import micro_steps
    from rvelab.fe2.solver import micro_settings, run_fe2

    scene = patch_with_weak_band(tmp_path)
    out = run_fe2(scene, tmp_path / "patch.h5", progress=lambda *a: None)
    with h5py.File(out) as h5:
        g = h5["fe2"]
        F, P, iterations = g["F"][-1], g["P"][-1], int(g["macro_iterations"][-1])
        weak = h5["mesh/weak"][:]
    assert weak.tolist() == [1, 1, 0, 0] or sorted(weak.tolist()) == [0, 0, 1, 1]  # the left square's two
    ref = load(out.with_suffix(".work"))
    assert ref.rve.semi_axes is not None  # discs written as ellipses: the thesis's law
    micro = micro_settings(scene, float(np.mean(ref.rve.radii)))
    single_P = {}
    for c in (0, 1):
        single = RVEFarm(ref.rve, 1, micro, tmp_path, SerialComm(), 1, prefix=f"single-{c}", classes=[c])
        try:
            single.set_F(np.eye(3)[None])
            single.relax()
            single.restart_blobs()
            single.set_F(F[:1])
            for _ in range(iterations):
                single.advance(micro_steps(scene))
            single_P[c] = single.first_piola()[0]
        finally:
            single.close()
    for k in range(len(P)):
        rel = np.abs(P[k] - single_P[weak[k]]).max() / np.abs(single_P[weak[k]]).max()
        assert rel < 1e-10, (k, weak[k], rel)
    tau = {c: single_P[c][0, 1] for c in (0, 1)}
    assert abs(tau[1]) < 0.99 * abs(tau[0]), tau  # 27 degrees of friction carry less shear than 30 (-3.6 %)


def test_the_reference_is_jammed_to_the_asked_pressure(tmp_path):
    from rvelab.fe2.microstructure import jammed_reference, mean_pressure
    from rvelab.fe2.solver import micro_settings
    from rvelab.scene_rve import build_rve

    scene = thesis_scene(tmp_path, "6.3.1-square-1e4")
    rve = build_rve(scene)
    micro = micro_settings(scene, float(np.mean(rve.radii)))
    ref = jammed_reference(rve, micro, 0.0, tmp_path / "ref", jam_pressure=1e4)
    assert abs(mean_pressure(ref.P0) / 1e4 - 1) < 0.02, mean_pressure(ref.P0)
    assert ref.rve.info["jam_pressure"] == 1e4 and 0 < ref.rve.info["jam_strain"] < 0.01
    stiffer = jammed_reference(rve, micro, 0.0, tmp_path / "ref2", jam_pressure=4e4)
    assert abs(mean_pressure(stiffer.P0) / 4e4 - 1) < 0.02
    assert stiffer.rve.info["jam_strain"] > ref.rve.info["jam_strain"]  # more pressure, more strain
    assert stiffer.tangent["1111"] > ref.tangent["1111"]  # and a stiffer packing


def test_weak_band_selects_the_elements_whose_centroid_is_near_its_line():
    from rvelab.fe2.mesh import MacroMesh
    from rvelab.fe2.problems import rectangle
    from rvelab.fe2.solver import weak_band_classes

    mesh = MacroMesh(rectangle(5.6, 12.55, 10, 20), "P2")
    band = [5.6, 0.0, 118.25, 0.4]
    classes = weak_band_classes(mesh, band)
    c = mesh.mesh.p[:, mesh.mesh.t].mean(axis=1)
    t = np.radians(band[2])
    d = np.array([5.6, 0.0])[:, None]
    normal = np.array([-np.sin(t), np.cos(t)])
    near = np.abs(normal @ (c - d)) <= band[3]
    assert np.array_equal(classes.reshape(-1, 3), np.repeat(near[:, None], 3, axis=1).astype(int))
    assert 15 < near.sum() < 60  # a band about one element wide across the quarter
    assert not weak_band_classes(mesh, []).any()


def test_instances_keep_the_classes_apart_and_balanced():
    from rvelab.fe2.farm import instance_groups

    classes = np.zeros(150, dtype=int)
    classes[[3, 4, 5, 40, 41, 99, 100, 101, 102]] = 1
    groups = instance_groups(150, 16, classes=classes)
    assert all(len(set(classes[g])) == 1 for g in groups)
    assert sorted(np.concatenate(groups).tolist()) == list(range(150))
    normal = [len(g) for g in groups if classes[g[0]] == 0]
    assert max(normal) - min(normal) <= 1 and max(normal) <= 16
    again = instance_groups(150, 16, [len(g) for g in groups], classes)  # a checkpoint's sizes
    assert all(np.array_equal(a, b) for a, b in zip(groups, again))
    with pytest.raises(SetupError, match="mix RVEs of different contact laws"):
        instance_groups(150, 16, [75, 75], classes)


@pytest.mark.parametrize("edit, message", [
    (('model = "ellipse"', 'model = "hooke"'), "the RVE's grains are round (setup 'discs-219'), whose law is "
                                               "'ellipse'"),
    (("weak_friction_angle = 27.0", "weak_friction_angle = 0.0"), "weak_band and [micro] weak_friction_angle "
                                                                  "go together"),
    (("weak_friction_angle = 27.0", "weak_friction_angle = 35.0"), "must be below the [contact] friction_angle"),
    (("118.25, 0.4]", "118.25, -1.0]"), "half_width must be > 0"),
    (("[5.6, 0.0, 118.25, 0.4]", "[5.6, 0.0, 118.25]"), "[x0, y0, angle_deg, half_width] (four numbers)"),
    (("jam_pressure = 26666.666666666668", "jam_pressure = -1.0"), "[micro] jam_pressure"),
])
def test_thesis_fe2_scene_errors_name_the_key(tmp_path, edit, message):
    text = (THESIS / "6.3.2-biaxial.toml").read_text().replace(*edit)
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(SetupError) as err:
        load_scene(path)
    assert message in str(err.value), str(err.value)


def test_an_empty_weak_band_is_no_band(tmp_path):
    """``weak_band = []`` is the default written out: no band, so no weak friction angle either."""
    text = (THESIS / "6.3.2-biaxial.toml").read_text()
    path = tmp_path / "none.toml"
    path.write_text(text.replace("weak_band = [5.6, 0.0, 118.25, 0.4]", "weak_band = []")
                    .replace("weak_friction_angle = 27.0", "weak_friction_angle = 0.0"))
    scene = load_scene(path)
    assert scene["macro"]["weak_band"] == [] and scene["micro"]["weak_friction_angle"] == 0.0
    path.write_text(text.replace("weak_band = [5.6, 0.0, 118.25, 0.4]", "weak_band = []"))
    with pytest.raises(SetupError, match="go together"):
        load_scene(path)


def test_a_dynamic_relaxation_load_step_ends_in_equilibrium(tmp_path):
    """The staggered scheme on the thesis's stiff RVEs: its kinetic-energy rule alone ended load step 1
    at a residual of 1.6e-3 of |f_int| here (15-85 % on the full square); every step must end at or below
    [macro] residual_tol, recomputed here from the stored stresses."""
    from rvelab.fe2.problems import make_problem
    from rvelab.fe2.solver import run_fe2

    scene = thesis_scene(tmp_path, "6.3.1-square-1e4", edits=[
        ("nx = 5", "nx = 2"), ("ny = 5", "ny = 2"), ('element = "P2"', 'element = "P1"'),
        ("load_steps = 20", "load_steps = 2"), ("displacement = -4.0", "displacement = -0.4"),
        ('scheme = "quasi-newton"\nmeasure_floor = true', 'scheme = "staggered"'),
        ("strain_rate = 3e-6", "strain_rate = 0.0")])  # the rate cap is quasi-newton's
    out = run_fe2(scene, tmp_path / "staggered.h5", progress=lambda *a: None)
    problem = make_problem(scene["macro"])
    free = np.setdiff1d(np.arange(problem.mesh.ndofs), problem.prescribed)
    with h5py.File(out) as h5:
        g = h5["fe2"]
        assert np.all(g["converged"][()] == 1)
        for k in (1, 2):
            fint = problem.mesh.internal_force(g["P"][k])
            r = problem.external(k) - fint
            assert np.linalg.norm(r[free]) <= scene["macro"]["residual_tol"] * np.linalg.norm(fint), k


def test_the_unjammed_row_counts_rves_by_their_place_in_the_element():
    """Two P2 triangles (three sampling points each) over three load steps: the stressless RVEs are
    counted at the load step with most of them and by their sampling point within the element."""
    from types import SimpleNamespace

    from rvelab.thesis.fe2_relations import fe2_unjammed

    P = np.ones((3, 6, 3, 3)) * 1e4
    P[1, [0, 3]] = 0.0  # load step 1: the first point of both elements
    P[2, [0, 4]] = 0.0  # load step 2: the first of one, the second of the other
    run = SimpleNamespace(data={"P": P}, mesh={"triangles": np.zeros((2, 3))})
    row, = fe2_unjammed([run])
    assert row.rvelab.startswith("at most 2 of 6 (load step 1); 2 load steps with any")
    assert row.rvelab.endswith("3 / 1 / 0 at sampling point 1 / 2 / 3 of their element")
    run.mesh = {"triangles": np.zeros((6, 3))}  # P1: one point per element, nothing to tell
    assert fe2_unjammed([run])[0].rvelab.endswith("2 load steps with any")
