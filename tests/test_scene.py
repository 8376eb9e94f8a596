"""Scene files: strict schema, clear errors naming the file, the section and the key."""

import pytest

from rvelab.errors import SetupError
from rvelab.scene import load_scene

SCENES = "inputs/scenes"


def write(tmp_path, text, name="bad.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def quick(**replace):
    text = open(f"{SCENES}/granular-3d-quick.toml").read()
    for old, new in replace.items():
        assert old in text
        text = text.replace(old, new)
    return text


def test_every_shipped_scene_is_valid():
    import glob

    paths = sorted(glob.glob(f"{SCENES}/*.toml"))
    assert len(paths) >= 3
    for path in paths:
        scene = load_scene(path)
        assert scene.kind in ("granular", "atomistic", "fe2")


def test_unknown_key_names_the_key_the_section_and_the_file(tmp_path):
    path = write(tmp_path, quick(**{"tol = 1e-4": "tol = 1e-4\ntolerance = 3"}))
    with pytest.raises(SetupError, match=r"scene .*bad.toml: unknown key 'tolerance' in \[relax\]; allowed: method"):
        load_scene(path)


def test_unknown_section_and_sections_of_the_other_kind(tmp_path):
    with pytest.raises(SetupError, match=r"unknown section \[thermostat\]"):
        load_scene(write(tmp_path, quick() + "\n[thermostat]\nx = 1\n"))
    with pytest.raises(SetupError, match=r"section \[md\] does not apply to a granular scene"):
        load_scene(write(tmp_path, quick() + "\n[md]\ntemperature = 300.0\n"))


def test_wrong_type_and_value(tmp_path):
    with pytest.raises(SetupError, match=r"\[relax\] tol must be an integer or a number, got 'small'"):
        load_scene(write(tmp_path, quick(**{"tol = 1e-4": 'tol = "small"'})))
    with pytest.raises(SetupError, match=r"\[constraints\] run must list distinct constraints among D, P, S"):
        load_scene(write(tmp_path, quick(**{'run = ["D", "P", "S"]': 'run = ["D", "X"]'})))


def test_periodic_constraint_on_a_circular_frame_is_refused(tmp_path):
    text = quick(**{"packing_fraction = 0.60": 'packing_fraction = 0.60\nshape = "circle"'})
    with pytest.raises(SetupError, match=r"P needs a periodic frame, but \[build\] shape is 'circle'"):
        load_scene(write(tmp_path, text))


def test_missing_potential_file_names_where_it_looked(tmp_path):
    from rvelab.models import potential_commands

    text = open(f"{SCENES}/cu-static-quick.toml").read().replace("Cu_mishin1.eam.alloy", "Cu_nope.eam.alloy")
    scene = load_scene(write(tmp_path, text))
    with pytest.raises(SetupError, match=r"\[potential\] file Cu_nope.eam.alloy not found \(looked in"):
        potential_commands(scene["potential"], scene.path)


def test_atomistic_scene_needs_md_or_static(tmp_path):
    text = open(f"{SCENES}/cu-static-quick.toml").read().replace("[static]", "[output]").replace(
        "ftol = 1e-8\nmax_iterations = 3000", "dump_every = 0")
    with pytest.raises(SetupError, match=r"exactly one of \[md\] .* or \[static\]"):
        load_scene(write(tmp_path, text))


def test_values_out_of_range_name_the_key_the_value_and_what_is_allowed(tmp_path):
    cases = [({"chunk = 50": "chunk = 0"}, r"\[relax\] chunk must be an integer >= 1, got 0"),
             ({"alpha_bar = 2000.0": "alpha_bar = 0.0"}, r"\[relax\] alpha_bar .* must be > 0, got 0\.0"),
             ({"compression = 0.06": "compression = 1.5"}, r"\[load\] compression .* must be in \[0, 1\), got 1\.5"),
             ({"timestep = 2e-3": "timestep = nan"}, r"\[scene\] timestep must be a finite number, got nan"),
             ({'units = "lj"': 'units = "metal"'}, r"\[scene\] units: a granular scene uses lj units")]
    for edit, message in cases:
        with pytest.raises(SetupError, match=message):
            load_scene(write(tmp_path, quick(**edit)))


def test_a_loaded_scene_carries_the_plan_of_its_run():
    scene = load_scene(f"{SCENES}/granular-3d-quick.toml")
    plan = scene.plan
    assert plan.load_steps == 7 and plan.constraints == ["D", "P", "S"] and plan.dimension == 3
    assert 100 < plan.particles < 250 and not plan.particles_exact
    assert 0 < plan.seconds < 3600 and 0 < plan.memory < plan.memory_limit
    assert plan.timestep < plan.critical_timestep


def test_a_flag_refuses_what_is_not_true_or_false(tmp_path):
    """The boolean keys' rule refuses 1 and "yes" (TOML's own booleans only), whichever check sees them
    first; a scene with inertia = 1 is refused naming the key and what it may hold."""
    from rvelab.fe2.scene import FE2_RULES
    from rvelab.scene import RULES
    from rvelab.scene_rules import check_value

    def fail(message):
        raise SetupError(message)

    for rule, where in ((RULES["constraints"]["inertia"], ("constraints", "inertia")),
                        (FE2_RULES["coupling"]["measure_floor"], ("coupling", "measure_floor")),
                        (RULES["potential"]["surface_density"], ("potential", "surface_density"))):
        for bad in (1, 0, "yes"):
            with pytest.raises(SetupError, match=rf"\[{where[0]}\] {where[1]}.* must be true or false, got"):
                check_value(rule, *where, bad, fail)
        for good in (True, False):
            check_value(rule, *where, good, fail)
    text = quick(**{"[constraints]\n": "[constraints]\ninertia = 1\n"})
    with pytest.raises(SetupError, match=r"\[constraints\] inertia.*true or false, got 1"):
        load_scene(write(tmp_path, text))
