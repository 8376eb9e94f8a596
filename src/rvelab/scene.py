"""Scenes: TOML files that say what to build, how it interacts, which constraints
to run, along which load path, and how each load step is relaxed or sampled.

The schema is in ``doc/scenes.md``. Every section and key is checked against
it: an unknown key, a wrong type or a value out of range is a
:class:`~rvelab.errors.SetupError` that names the file, the section and the key.
A scene lists only what it needs: a granular scene has ``[contact]`` and
``[relax]``, an atomistic one ``[potential]`` and either ``[md]`` or
``[static]``.
"""

import tomllib
from dataclasses import dataclass
from pathlib import Path

from rvelab.errors import SetupError
from rvelab.fe2.scene import FE2_SCHEMA, FE2_SECTIONS
from rvelab.fe2.scene import check as check_fe2
from rvelab.schema import REQUIRED

# section -> key -> (type or tuple of types, default or REQUIRED)
SCHEMA = {
    "scene": {
        "name": (str, REQUIRED),
        "kind": (str, REQUIRED),  # granular | atomistic
        "description": (str, ""),
        "units": (str, "lj"),
        "timestep": ((int, float), REQUIRED),
        "seed": (int, 1),
    },
    "build": {
        "setup": (str, ""),  # a thesis setup of rvelab.build (granular_setup / crystal_setup)
        "builder": (str, ""),  # granular | fcc_cube | triangular_lattice
        "dimension": (int, 3),
        "particles": (int, 0),
        "radii": (list, []),
        "packing_fraction": ((int, float), 0.0),
        "shape": (str, "cell"),
        "density": ((int, float), 1.0),
        "cells": (int, 0),
        "lattice_constant": ((int, float), 0.0),
        "mass": ((int, float), 1.0),
        "data": (str, ""),  # an existing RVE instead: data + frame file (relative to the scene)
        "frame": (str, ""),
    },
    "contact": {
        "model": (str, REQUIRED),  # hertz (3D) | hooke (2D)
        "youngs_modulus": ((int, float), 0.0),  # hertz
        "poisson": ((int, float), 0.3),  # hertz
        "normal_stiffness": ((int, float), 0.0),  # hooke
        "tangential_stiffness": ((int, float), 0.0),  # hooke
        "friction_angle": ((int, float), REQUIRED),  # degrees
        "normal_damping": ((int, float), 0.5),
        "tangential_damping": ((int, float), 0.5),
    },
    "potential": {
        "style": (str, REQUIRED),  # eam/alloy | morse | lj/cut
        "file": (str, ""),
        "elements": (list, []),
        "coeffs": (list, []),  # morse: D0 alpha r0; lj/cut: epsilon sigma
        "cutoff": ((int, float), 0.0),
    },
    "constraints": {
        "run": (list, REQUIRED),  # any of D, P, S
        "penalty_D": (list, []),
        "penalty_P": (list, []),
        "penalty_S": (list, []),
        "rotate_D": (str, "fixed"),
        "inertia": (bool, False),
    },
    "load": {
        "path": (str, REQUIRED),  # compression_shear | triaxial_shear | sawtooth | table
        "compression": ((int, float), 0.0),
        "compression_steps": (int, 0),
        "shear": ((int, float), 0.0),
        "shear_steps": (int, 0),
        "shear_component": (list, [1, 2]),
        "amplitude": ((int, float), 0.0),
        "cycles": (int, 0),
        "steps_per_ramp": (int, 0),
        "table": (str, ""),
    },
    "relax": {
        "method": (str, "thesis"),  # thesis | cundall
        "tol": ((int, float), 1e-8),
        "max_steps": (int, 20000),
        "chunk": (int, 50),
        "alpha_g0": ((int, float), 20.0),
        "n_r0": (int, 50),
        "alpha_bar": ((int, float), 1.0),
        "cundall": ((int, float), 0.7),
    },
    "md": {
        "temperature": ((int, float), REQUIRED),
        "thermostat": (str, "langevin"),
        "damp": ((int, float), 0.1),
        "equilibration": (int, 1000),
        "relax_steps": (int, 1000),
        "average_steps": (int, 500),
        "sample_every": (int, 10),
    },
    "static": {
        "etol": ((int, float), 0.0),
        "ftol": ((int, float), 1e-8),
        "max_iterations": (int, 5000),
    },
    "output": {
        "dump_every": (int, 0),  # 0: no trajectory dump
        "rve_snapshots": (int, 4),  # fe2: RVEs whose particle positions are stored every load step
    },
    # the FE² sections ([micro], [macro], [coupling]) live with FE²: rvelab.fe2.scene.SCHEMA
}
SCHEMA.update(FE2_SCHEMA)

KIND_SECTIONS = {
    "granular": {"required": {"scene", "build", "contact", "constraints", "load", "relax"},
                 "allowed": {"output"}},
    "atomistic": {"required": {"scene", "build", "potential", "constraints", "load"},
                  "allowed": {"md", "static", "output"}},
    "fe2": FE2_SECTIONS,
}


@dataclass
class Scene:
    """A validated scene: ``sections`` maps section name -> {key: value} with defaults filled."""

    path: Path
    text: str
    sections: dict

    def __getitem__(self, section):
        return self.sections[section]

    def has(self, section):
        return section in self.sections

    @property
    def name(self):
        return self.sections["scene"]["name"]

    @property
    def kind(self):
        return self.sections["scene"]["kind"]

    def resolve(self, relative):
        """A path given in the scene, relative to the scene file."""
        p = Path(relative)
        return p if p.is_absolute() else self.path.parent / p


def _fail(path, msg):
    raise SetupError(f"scene {path}: {msg}")


def load_scene(path):
    """Read and validate a scene file."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as err:
        raise SetupError(f"scene {path}: cannot read it ({err.strerror})") from None
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        _fail(path, f"not valid TOML: {err}")
    return validate(raw, path, text)


def validate(raw, path="<scene>", text=""):
    """Check a parsed scene against the schema and fill defaults."""
    for name, value in raw.items():
        if name not in SCHEMA:
            _fail(path, f"unknown section [{name}]; allowed: {', '.join(sorted(SCHEMA))}")
        if not isinstance(value, dict):
            _fail(path, f"'{name}' must be a section [{name}], got a {type(value).__name__}")
    kind = raw.get("scene", {}).get("kind")
    if kind not in KIND_SECTIONS:
        _fail(path, f"[scene] kind must be one of {', '.join(KIND_SECTIONS)}, got {kind!r}")
    rules = KIND_SECTIONS[kind]
    for name in sorted(set(rules["required"]) - set(raw)):
        _fail(path, f"a {kind} scene needs a [{name}] section")
    for name in sorted(set(raw) - set(rules["required"]) - set(rules["allowed"])):
        _fail(path, f"section [{name}] does not apply to a {kind} scene")
    if kind == "atomistic" and ("md" in raw) == ("static" in raw):
        _fail(path, "an atomistic scene needs exactly one of [md] (finite temperature) or [static] (0 K)")

    sections = {}
    for name, given in raw.items():
        schema = SCHEMA[name]
        for key in given:
            if key not in schema:
                _fail(path, f"unknown key '{key}' in [{name}]; allowed: {', '.join(schema)}")
        out = {}
        for key, (types, default) in schema.items():
            if key not in given:
                if default is REQUIRED:
                    _fail(path, f"[{name}] needs '{key}'")
                out[key] = default
                continue
            value = given[key]
            if isinstance(value, bool) and types is not bool and bool not in _as_tuple(types):
                _fail(path, f"[{name}] {key} must be {_type_names(types)}, got {value!r}")
            if not isinstance(value, types):
                _fail(path, f"[{name}] {key} must be {_type_names(types)}, got {value!r}")
            out[key] = value
        sections[name] = out
    _check_values(sections, path)
    return Scene(path=Path(path), text=text, sections=sections)


def _as_tuple(types):
    return types if isinstance(types, tuple) else (types,)


def _type_names(types):
    return " or ".join({int: "an integer", float: "a number", str: "a string", list: "a list",
                        bool: "true or false"}[t] for t in _as_tuple(types))


def _check_values(s, path):
    sc = s["scene"]
    if not sc["timestep"] > 0:
        _fail(path, f"[scene] timestep must be > 0, got {sc['timestep']}")
    if sc["kind"] == "fe2":
        _check_fe2(s, path)
        return
    runs = s["constraints"]["run"]
    if not runs or any(c not in ("D", "P", "S") for c in runs) or len(set(runs)) != len(runs):
        _fail(path, f"[constraints] run must list distinct constraints among D, P, S, got {runs}")
    if s["constraints"]["rotate_D"] not in ("fixed", "macro", "free"):
        _fail(path, f"[constraints] rotate_D must be fixed, macro or free, got {s['constraints']['rotate_D']!r}")
    b = s["build"]
    if not (b["setup"] or b["builder"] or b["data"]):
        _fail(path, "[build] needs 'setup' (a thesis setup), 'builder', or 'data' + 'frame'")
    if bool(b["data"]) != bool(b["frame"]):
        _fail(path, "[build] 'data' and 'frame' go together")
    if b["shape"] == "circle" and "P" in runs:
        _fail(path, "[constraints] run: P needs a periodic frame, but [build] shape is 'circle' (D and S only)")
    if "relax" in s:
        r = s["relax"]
        if r["method"] not in ("thesis", "cundall"):
            _fail(path, f"[relax] method must be thesis or cundall, got {r['method']!r}")
        if not 0 < r["tol"] < 1:
            _fail(path, f"[relax] tol must be in (0, 1), got {r['tol']}")
    if "contact" in s and s["contact"]["model"] not in ("hertz", "hooke"):
        _fail(path, f"[contact] model must be hertz or hooke, got {s['contact']['model']!r}")
    if "md" in s and s["md"]["thermostat"] not in ("langevin", "nose-hoover", "none"):
        _fail(path, f"[md] thermostat must be langevin, nose-hoover or none, got {s['md']['thermostat']!r}")
    if "potential" in s:
        p = s["potential"]
        if p["style"] not in ("eam/alloy", "morse", "lj/cut"):
            _fail(path, f"[potential] style must be eam/alloy, morse or lj/cut, got {p['style']!r}")
        if p["style"] == "eam/alloy" and not p["file"]:
            _fail(path, "[potential] eam/alloy needs 'file' (e.g. Cu_mishin1.eam.alloy) and 'elements'")
    if s["load"]["path"] not in ("compression_shear", "triaxial_shear", "sawtooth", "table"):
        _fail(path, f"[load] path must be compression_shear, triaxial_shear, sawtooth or table, "
                    f"got {s['load']['path']!r}")


def _check_fe2(s, path):
    """Values of an FE² scene: a 2D granular RVE under P on a plane-strain macro mesh.

    Its optional sections are filled with their defaults first.
    """
    for name in FE2_SECTIONS["defaults"]:
        if name not in s:
            s[name] = {key: default for key, (_, default) in SCHEMA[name].items()}
    check_fe2(s, lambda msg: _fail(path, msg))
