"""Scene variants as text (rvelab.scene_text): values set in their own section, everything else kept."""

import tomllib

import pytest

from rvelab.errors import SetupError
from rvelab.scene_text import set_keys

TEXT = """# a scene
[scene]
name = "a"  # kept unless set
seed = 1

[macro]
tol = 1e-5  # the macro tolerance
load_steps = 20

[micro]
tol = 1e-4
"""


def test_a_key_is_set_in_its_own_section_and_every_other_line_is_kept():
    out = set_keys(TEXT, {"micro.tol": 1e-6, "macro.load_steps": 4, "scene.flag": True,
                          "macro.F": [1.0, 0.0, 0.0, 1.0], "coupling.scheme": "quasi-newton"})
    parsed = tomllib.loads(out)
    assert parsed["micro"]["tol"] == 1e-6 and parsed["macro"]["tol"] == 1e-5  # not the other section's tol
    assert parsed["macro"]["load_steps"] == 4 and parsed["macro"]["F"] == [1.0, 0.0, 0.0, 1.0]
    assert parsed["scene"] == {"name": "a", "seed": 1, "flag": True}
    assert parsed["coupling"] == {"scheme": "quasi-newton"}  # a missing section is added
    kept = [ln for ln in TEXT.splitlines() if "tol = 1e-4" not in ln and "load_steps" not in ln]
    assert all(ln in out.splitlines() for ln in kept)  # comments and untouched lines stay


def test_a_value_needs_section_and_key():
    with pytest.raises(SetupError, match="'section.key', got 'seed'"):
        set_keys(TEXT, {"seed": 2}, "scene.toml")
