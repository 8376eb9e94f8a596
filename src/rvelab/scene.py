"""Scenes: TOML files that say what to build, how it interacts, which constraints
to run, along which load path, and how each load step is relaxed or sampled.

The schema is in ``doc/scenes.md``. Every section and key is checked against
it: an unknown key, a wrong type, ``nan`` or ``inf``, a value out of its range
(:data:`RULES`, one rule per key) or values that do not fit together is a
:class:`~rvelab.errors.SetupError` that names the file, the section, the key,
the value and what is allowed. :func:`load_scene` then runs
:func:`rvelab.check.preflight` (files, load path, time step, size and run
time) and keeps its plan on the scene.
A scene lists only what it needs: a granular scene has ``[contact]`` and
``[relax]``, an atomistic one ``[potential]`` and either ``[md]`` or
``[static]``.
"""

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

from rvelab.builders.thesis import CRYSTAL, GRANULAR
from rvelab.check import preflight
from rvelab.errors import SetupError
from rvelab.fe2.scene import FE2_RULES, FE2_SCHEMA, FE2_SECTIONS
from rvelab.fe2.scene import check as check_fe2
from rvelab.scene_rules import (Rule, check_value, choice, count, filename, flag, number, numbers, show, strings,
                                text)
from rvelab.schema import REQUIRED
from rvelab.statistics import DRIFT_MIN_BLOCKS

#: ``[constraints] enforce`` of a scene that does not say (result files record it: a file of a run
#: before the key existed ran the penalty, rvelab.resume_check)
DEFAULT_ENFORCE = "exact"

# section -> key -> (type or tuple of types, default or REQUIRED)
SCHEMA = {
    "scene": {
        "name": (str, REQUIRED),
        "kind": (str, REQUIRED),  # granular | atomistic | fe2 | gravity
        "description": (str, ""),
        "units": (str, "lj"),
        "timestep": ((int, float), REQUIRED),
        "seed": (int, 1),
        "max_hours": ((int, float), 24.0),  # refuse a run estimated to take longer (rvelab.check)
        "threads": (int, 1),  # OpenMP threads of each LAMMPS instance (the /omp pair styles)
        "max_memory_gb": ((int, float), None),  # ... or to need more memory (None: half of the machine's)
    },
    "build": {
        "setup": (str, ""),  # a thesis setup of rvelab.build (granular_setup / crystal_setup)
        "builder": (str, ""),  # granular | fcc_cube
        "dimension": (int, 3),
        "particles": (int, 0),
        "radii": (list, []),
        "aspect_ratio": (list, []),  # [lo, hi] of a/b: elliptical grains (2D); empty: discs or spheres
        "packing_fraction": ((int, float), 0.0),
        "shape": (str, "cell"),
        "density": ((int, float), 1.0),
        "cells": (int, 0),
        "lattice_constant": ((int, float), 0.0),
        "void_radius": ((int, float), 0.0),  # fcc_cube: atoms within it of the centre removed (10.2.3)
        "mass": ((int, float), 1.0),
        "data": (str, ""),  # an existing RVE instead: data + frame file (relative to the scene)
        "frame": (str, ""),
    },
    "contact": {
        "model": (str, REQUIRED),  # hertz (3D) | hooke (2D) | ellipse (2D elliptical grains)
        "youngs_modulus": ((int, float), 0.0),  # hertz
        "poisson": ((int, float), 0.3),  # hertz
        "normal_stiffness": ((int, float), 0.0),  # hooke
        "tangential_stiffness": ((int, float), 0.0),  # hooke
        "friction_angle": ((int, float), REQUIRED),  # degrees
        "normal_damping": ((int, float), 0.5),
        "tangential_damping": ((int, float), 0.5),
        "hardening": ((int, float), 0.0),  # ellipse: h of the cohesion h alpha (4.21, 5.1)
        "contact_damping": ((int, float), 0.0),  # ellipse, hertz with c_p: alpha_c (5.4)
        "measure": (str, "area"),  # ellipse: the thesis's a/l (4.15) or the depth
    },
    "potential": {
        "style": (str, REQUIRED),  # eam/alloy | morse | lj/cut
        "file": (str, ""),
        "analytic": (str, ""),  # eam/alloy written by rvelab.potentials: sutton-chen | huang-eam
        "parameters": (str, ""),  # analytic: a Table 3 metal (sutton-chen) or Al-2d/Al-3d (huang-eam)
        "surface_density": (bool, False),  # eam/alloy: the thesis's surface-density correction (8.21-8.22)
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
        "enforce": (str, DEFAULT_ENFORCE),  # exact (projection, doc/exact_constraints.md) | penalty (the thesis)
        "counted_once": (str, "auto"),  # auto | on | off: leave out the pairs a periodic cut holds twice
    },
    "load": {
        "path": (str, REQUIRED),  # compression_shear | triaxial_shear | sawtooth | proportional | table
        "compression": ((int, float), 0.0),
        "compression_steps": (int, 0),
        "shear": ((int, float), 0.0),
        "shear_steps": (int, 0),
        "shear_component": (list, [1, 2]),
        "amplitude": ((int, float), 0.0),
        "cycles": (int, 0),
        "steps_per_ramp": (int, 0),
        "table": (str, ""),
        "final": (list, []),  # proportional: F at the end, 9 numbers row-major
        "steps": (int, 0),  # proportional
    },
    "relax": {
        "method": (str, "thesis"),  # thesis | cundall
        "criterion": (str, "kinetic"),  # kinetic (the thesis's E_kin / E_kin,max) | unbalanced
        "tol": ((int, float), 1e-8),
        "unbalanced_tol": ((int, float), 1e-3),
        "gas_coordination": ((int, float), 1.0),  # unbalanced: a load step of a packing come apart ends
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
    "gravity": {  # kind gravity: the thesis's examples without a frame (rvelab.gravity)
        "experiment": (str, REQUIRED),  # incline | heap
        "g": ((int, float), 9.81),
        "alpha_g": ((int, float), 1.0),  # Box 4: global damping
        "slope": ((int, float), 25.0),  # incline: degrees
        "tilt": ((int, float), 30.0),  # incline: the long axis against the plane at the drop, degrees
        "semi_axes": (list, [20.0, 10.0]),  # incline: the ellipse (the disc has its area)
        "steps": (int, 20000),  # incline: the drop
        "creep_steps": (int, 10000),  # incline: at rest, the creep measured over these
        "column": (list, [1.0, 1.5]),  # heap: width and height of the column, relative
        "wall_steps": (int, 20000),  # heap: settling between the walls
        "times": (list, [75.0, 375.0, 750.0]),  # heap: stages after the walls went (Fig. 33)
    },
    "output": {
        "dump_every": (int, 0),  # 0: no trajectory dump
        "rve_snapshots": (int, 4),  # fe2: RVEs whose particle positions are stored every load step
        "checkpoint_iterations": (int, 0),  # fe2: checkpoint inside a load step every n macro iterations (0: on a stop signal only)
        "configuration_every": (int, 10),  # granular: particles and contacts stored every n load steps (0: never)
    },
    # the FE² sections ([micro], [macro], [coupling]) live with FE²: rvelab.fe2.scene.SCHEMA
}
SCHEMA.update(FE2_SCHEMA)

#: LAMMPS's random number generators take 0 < seed <= 9e8
MAX_SEED = 900_000_000
#: the unit styles a scene may name (their pressure units: rvelab.lifecycle.STRESS_UNIT)
UNIT_STYLES = ("lj", "metal", "real", "si")
#: densest packings: discs (hexagonal, 0.907) and spheres (fcc, 0.740); the builder stays below 0.9 and 0.74
MAX_PACKING = {2: 0.9, 3: 0.74}

#: section -> key -> :class:`rvelab.scene_rules.Rule`: what a given value may be (every key of SCHEMA has one)
RULES = {
    "scene": {
        "name": Rule(lambda v: bool(v.strip()) and not any(c in v for c in "/\\") and v not in (".", ".."),
                     "a non-empty name without '/' (it names the result file)"),
        "kind": choice("granular", "atomistic", "fe2", "gravity"),
        "description": text(),
        "units": choice(*UNIT_STYLES),
        "timestep": number(gt=0),
        "seed": Rule(lambda v: 1 <= v <= MAX_SEED, f"an integer from 1 to {MAX_SEED}",
                     "the seed of the packing and of LAMMPS's random numbers"),
        "max_hours": number(gt=0, why="the longest estimated run time accepted"),
        "threads": count(1, "OpenMP threads per LAMMPS instance"),
        "max_memory_gb": number(gt=0, why="the most estimated memory accepted"),
    },
    "build": {
        "setup": choice(*GRANULAR, *CRYSTAL),
        "builder": choice("granular", "fcc_cube"),
        "dimension": choice(2, 3),
        "particles": count(2, "particles in the periodic cell"),
        "radii": Rule(lambda v: (len(v) == 2 and all(isinstance(r, (int, float)) and not isinstance(r, bool)
                                                    for r in v) and 0 < v[0] <= v[1]),
                      "[r_min, r_max] with 0 < r_min <= r_max"),
        "aspect_ratio": Rule(lambda v: (len(v) == 2 and all(isinstance(r, (int, float)) and not isinstance(r, bool)
                                                           for r in v) and 1 <= v[0] <= v[1]),
                             "[lo, hi] with 1 <= lo <= hi (a/b of an ellipse is at least 1)"),
        "packing_fraction": number(gt=0, lt=1),
        "shape": choice("cell", "circle"),
        "density": number(gt=0),
        "cells": count(1, "unit cells per edge"),
        "lattice_constant": number(gt=0),
        "void_radius": number(ge=0, why="atoms within it of the cube's centre are removed"),
        "mass": number(gt=0),
        "data": filename(),
        "frame": filename(),
    },
    "contact": {
        "model": choice("hertz", "hooke", "ellipse"),
        "youngs_modulus": number(ge=0),
        "poisson": number(ge=0, lt=0.5, why="Poisson's ratio"),
        "normal_stiffness": number(ge=0),
        "tangential_stiffness": number(ge=0),
        "friction_angle": number(ge=0, lt=90, why="degrees"),
        "normal_damping": number(ge=0),
        "tangential_damping": number(ge=0),
        "hardening": number(ge=0),
        "contact_damping": number(ge=0),
        "measure": choice("area", "depth"),
    },
    "potential": {
        "style": choice("eam/alloy", "morse", "lj/cut"),
        "file": filename(),
        "analytic": choice("sutton-chen", "huang-eam"),
        "parameters": Rule(lambda v: bool(v), "a parameter set of the analytic form (e.g. \"Cu\", \"Al-2d\")"),
        "surface_density": flag(),
        "elements": strings(1),
        "coeffs": numbers((2, 3), gt=0),
        "cutoff": number(gt=0),
    },
    "constraints": {
        "run": Rule(lambda v: bool(v) and all(c in ("D", "P", "S") for c in v) and len(set(v)) == len(v),
                    "a list of distinct constraints among D, P, S"),
        "penalty_D": numbers((1, 2), gt=0, allowed="[eps_f] or [eps_f, eps_c] with numbers > 0"),
        "penalty_P": numbers((1, 2), gt=0, allowed="[eps_f] or [eps_f, eps_c] with numbers > 0"),
        "penalty_S": numbers((1,), gt=0, allowed="[eps_f] with eps_f > 0 (S has no rotation penalty)"),
        "rotate_D": choice("fixed", "macro", "free"),
        "inertia": flag(why="the inertia term of the dynamic stress (9.17)"),
        "enforce": choice("penalty", "exact"),
        "counted_once": choice("auto", "on", "off"),
    },
    "load": {
        "path": choice("compression_shear", "triaxial_shear", "sawtooth", "proportional", "table"),
        "compression": number(ge=0, lt=1, why="F11 goes to 1 - compression"),
        "compression_steps": count(1),
        "shear": number(),
        "shear_steps": count(1),
        "shear_component": Rule(lambda v: (len(v) == 2 and all(isinstance(c, int) and not isinstance(c, bool)
                                                              and 1 <= c <= 3 for c in v) and v[0] != v[1]),
                                "two different axes [i, j] in 1..3", "simple shear F_ij"),
        "amplitude": number(),
        "cycles": count(1),
        "steps_per_ramp": count(1),
        "table": filename(),
        "final": numbers((9,), allowed="9 numbers F11 F12 ... F33 (row-major)", why="F at the end of the path"),
        "steps": count(1),
    },
    "relax": {
        "method": choice("thesis", "cundall"),
        "criterion": choice("kinetic", "unbalanced"),
        "tol": number(gt=0, lt=1),
        "unbalanced_tol": number(gt=0, lt=1, why="mean resultant on the bulk over the mean contact force"),
        "gas_coordination": number(ge=0, why="contacts per bulk particle below which the packing is a gas "
                                             "(criterion unbalanced); 0: off"),
        "max_steps": count(1),
        "chunk": count(1),
        "alpha_g0": number(ge=0, why="the thesis schedule's initial damping"),
        "n_r0": count(0, "steps at alpha_g0 before the damping grows"),
        "alpha_bar": number(gt=0, why="alpha_g grows as (n - n_r0)^2 / alpha_bar"),
        "cundall": number(ge=0, lt=1, why="Cundall's damping coefficient: 0 none, 1 would stop every motion"),
    },
    "md": {
        "temperature": number(ge=0),
        "thermostat": choice("langevin", "nose-hoover", "none"),
        "damp": number(gt=0, why="the thermostat's relaxation time"),
        "equilibration": count(0),
        "relax_steps": count(0),
        "average_steps": count(1),
        "sample_every": count(1),
    },
    "static": {
        "etol": number(ge=0, lt=1),
        "ftol": number(ge=0),
        "max_iterations": count(1),
    },
    "gravity": {
        "experiment": choice("incline", "heap"),
        "g": number(gt=0),
        "alpha_g": number(ge=0, why="the global damping C = alpha_g M"),
        "slope": number(ge=0, lt=90, why="degrees"),
        "tilt": number(gt=-90, lt=90, why="degrees"),
        "semi_axes": numbers((2,), gt=0, allowed="[a, b] with a >= b > 0"),
        "steps": count(1),
        "creep_steps": count(1),
        "column": numbers((2,), gt=0, allowed="[width, height] > 0"),
        "wall_steps": count(0),
        "times": Rule(lambda v: bool(v) and all(isinstance(t, (int, float)) and not isinstance(t, bool) and t > 0
                                                for t in v) and list(v) == sorted(set(v)),
                      "increasing times > 0"),
    },
    "output": {
        "dump_every": count(0, "0: no trajectory dump"),
        "rve_snapshots": count(0),
        "checkpoint_iterations": count(0, "fe2: macro iterations between checkpoints inside a load step; 0: only "
                                          "when a signal stops the run"),
        "configuration_every": count(0, "0: no particle configurations in the result"),
    },
}
RULES.update(FE2_RULES)

KIND_SECTIONS = {
    "granular": {"required": {"scene", "build", "contact", "constraints", "load", "relax"},
                 "allowed": {"output"}},
    "atomistic": {"required": {"scene", "build", "potential", "constraints", "load"},
                  "allowed": {"md", "static", "output"}},
    "fe2": FE2_SECTIONS,
    "gravity": {"required": {"scene", "contact", "gravity"}, "allowed": {"build", "output"}},
}


@dataclass
class Scene:
    """A validated scene: ``sections`` maps section name -> {key: value} with defaults filled."""

    path: Path
    text: str
    sections: dict
    plan: object = None  # rvelab.check.Plan: what the run would do and its estimate (load_scene)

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

    def input_files(self):
        """Every file the scene reads, as (what, path): the scene file itself, then each file key's value."""
        files = [("the scene file", self.path)]
        for section, rules in RULES.items():
            for key, rule in rules.items():
                value = self.sections.get(section, {}).get(key) if rule.names_file else None
                if value:
                    files.append((f"[{section}] {key}", self.resolve(value)))
        return files

    #: the constraints' enforcement of a scene that gives none (recorded in every result file)
    enforce_default = DEFAULT_ENFORCE

    def stored(self, raw, text):
        """The scene a result file stores (``raw``, parsed from ``text``), validated by today's rules under
        this scene's path: what a resume compares this scene with."""
        return validate(raw, self.path, text)


def _fail(path, msg):
    raise SetupError(f"scene {path}: {msg}")


def load_scene(path):
    """Read and validate a scene file, then run every check of :func:`rvelab.check.preflight` on it.

    The values are checked against :data:`SCHEMA` and :data:`RULES`
    (:func:`validate`), then the files the scene names, its load path, its time
    step and its estimated size and run time; the returned scene's ``plan`` says
    what its run would do. Nothing is computed and LAMMPS is not started.
    """
    path = Path(path)
    try:
        text = scene_text_of(path.read_bytes(), path)
    except OSError as err:
        raise SetupError(f"scene {path}: cannot read it ({err.strerror})") from None
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        _fail(path, f"not valid TOML: {err}")
    scene = validate(raw, path, text)
    try:
        scene.plan = preflight(scene)
    except (OverflowError, ZeroDivisionError) as err:  # a value within its rule, beyond float arithmetic
        section, key, value = _most_extreme_value(scene)
        _fail(path, f"[{section}] {key} = {value!r} is too large or too small for the checks' arithmetic "
                    f"({type(err).__name__}: {err}); give it a physical size")
    return scene


def _most_extreme_value(scene):
    """(section, key, value) of the scene's number farthest from 1 in magnitude (what an overflow names)."""
    best, score = ("scene", "kind", scene.kind), -1.0
    for section, keys in scene.sections.items():
        for key, value in keys.items():
            if isinstance(value, (int, float)) and not isinstance(value, bool) and value != 0:
                far = abs(math.log10(abs(float(value))))
                if far > score:
                    best, score = (section, key, value), far
    return best


def scene_text_of(data, path):
    """The text of scene file ``path`` from its bytes: UTF-8 (as TOML is), a leading byte-order mark skipped."""
    data = data.removeprefix(b"\xef\xbb\xbf")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data[:err.start].count(b"\n") + 1
        column = err.start - (data.rfind(b"\n", 0, err.start) + 1) + 1
        _fail(path, f"not UTF-8 text (byte 0x{data[err.start]:02x} at line {line}, column {column}); a scene "
                    f"is a TOML file, which is UTF-8: save it as UTF-8")


def validate(raw, path="<scene>", text=""):
    """Check a parsed scene against the schema and fill defaults."""
    if not raw:
        _fail(path, f"the scene is empty; it needs at least [scene] with kind = one of {', '.join(KIND_SECTIONS)}")
    for name, value in raw.items():
        if not isinstance(value, dict) and name not in SCHEMA:
            _fail(path, f"'{name} = ...' stands outside any section; every key belongs to one, e.g. [scene] or "
                        f"[load] (sections: {', '.join(sorted(SCHEMA))})")
        if name not in SCHEMA:
            _fail(path, f"unknown section [{name}]; allowed: {', '.join(sorted(SCHEMA))}")
        if not isinstance(value, dict):
            _fail(path, f"'{name}' must be a section [{name}], got a {type(value).__name__}")
    kind = raw.get("scene", {}).get("kind")
    if not isinstance(kind, str) or kind not in KIND_SECTIONS:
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
            _check_finite(name, key, value, path)
            out[key] = value
        sections[name] = out
    _check_values(sections, path)
    for name, given in raw.items():
        for key, value in given.items():
            check_value(RULES[name][key], name, key, value, lambda msg: _fail(path, msg))
    _check_combinations(sections, raw, path)
    return Scene(path=Path(path), text=text, sections=sections)


def _check_finite(section, key, value, path):
    """No nan or inf (TOML has them), also inside lists."""
    items = value if isinstance(value, list) else [value]
    if any(isinstance(v, float) and not math.isfinite(v) for v in items):
        what = "finite numbers" if isinstance(value, list) else "a finite number"
        _fail(path, f"[{section}] {key} must be {what}, got {show(value)}")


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
    if sc["kind"] == "gravity":
        _check_gravity(s, path)
        return
    runs = s["constraints"]["run"]
    if not runs or any(c not in ("D", "P", "S") for c in runs) or len(set(runs)) != len(runs):
        _fail(path, f"[constraints] run must list distinct constraints among D, P, S, got {runs}")
    if s["constraints"]["rotate_D"] not in ("fixed", "macro", "free"):
        _fail(path, f"[constraints] rotate_D must be fixed, macro or free, got {s['constraints']['rotate_D']!r}")
    _check_enforcement(s, path)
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
    if "contact" in s and s["contact"]["model"] not in ("hertz", "hooke", "ellipse"):
        _fail(path, f"[contact] model must be hertz, hooke or ellipse, got {s['contact']['model']!r}")
    if "md" in s and s["md"]["thermostat"] not in ("langevin", "nose-hoover", "none"):
        _fail(path, f"[md] thermostat must be langevin, nose-hoover or none, got {s['md']['thermostat']!r}")
    if "potential" in s:
        p = s["potential"]
        if p["style"] not in ("eam/alloy", "morse", "lj/cut"):
            _fail(path, f"[potential] style must be eam/alloy, morse or lj/cut, got {p['style']!r}")
        if p["style"] == "eam/alloy" and not (p["file"] or p["analytic"]):
            _fail(path, "[potential] eam/alloy needs 'file' (e.g. Cu_mishin1.eam.alloy) and 'elements', "
                        "or 'analytic' (sutton-chen, huang-eam) and 'parameters'")
        if p["analytic"] and (p["style"] != "eam/alloy" or p["file"]):
            _fail(path, f"[potential] analytic = {p['analytic']!r} writes an eam/alloy table itself: it takes "
                        f"style = \"eam/alloy\" and no 'file' (got style {p['style']!r}, file {p['file']!r})")
        if p["analytic"]:
            from rvelab.potentials.forms import FORMS

            if p["analytic"] not in FORMS:
                _fail(path, f"[potential] analytic must be {' or '.join(FORMS)}, got {p['analytic']!r}")
            sets = FORMS[p["analytic"]]
            if p["parameters"] not in sets:
                _fail(path, f"[potential] parameters = {p['parameters']!r}: {p['analytic']} has parameters for "
                            f"{', '.join(sets)}")
            form = sets[p["parameters"]]
            if p["cutoff"] and not p["cutoff"] > form.nearest_neighbour:
                _fail(path, f"[potential] cutoff = {p['cutoff']} Å must exceed the nearest-neighbour distance "
                            f"{form.nearest_neighbour:.4f} Å of {p['analytic']} {p['parameters']}")
        if p["surface_density"] and p["style"] != "eam/alloy":
            _fail(path, f"[potential] surface_density corrects an EAM's densities (thesis 8.21-8.22); style "
                        f"{p['style']!r} has none: use it with eam/alloy")
        if p["file"] and p["cutoff"]:
            _fail(path, f"[potential] cutoff = {p['cutoff']}: an eam/alloy file carries its own cutoff (the "
                        f"fifth line of {p['file']}); a cutoff of your own takes an analytic table")
    if s["load"]["path"] not in ("compression_shear", "triaxial_shear", "sawtooth", "proportional", "table"):
        _fail(path, f"[load] path must be compression_shear, triaxial_shear, sawtooth, proportional or table, "
                    f"got {s['load']['path']!r}")


def pairwise(scene):
    """Do the scene's interactions act pair by pair (contacts, lj/cut, morse; not an EAM)?"""
    if scene["scene"]["kind"] == "granular":
        return True
    p = scene["potential"]
    return p["style"] in ("lj/cut", "morse") and not p["analytic"]


def _check_enforcement(s, path):
    """enforce exact takes no penalty; counted_once on only where the rule is exact."""
    c = s["constraints"]
    if c["enforce"] == "exact":
        given = [f"penalty_{k}" for k in "DPS" if c[f"penalty_{k}"]]
        if given:
            _fail(path, f"[constraints] {', '.join(given)}: enforce = \"exact\" (the default) imposes the "
                        "constraints without a penalty; drop the penalty or set enforce = \"penalty\"")
    if c["counted_once"] != "on":
        return
    why = []
    if "S" in c["run"]:
        why.append("S lets the copies move on their own, and the bounds D >= P >= S need the same "
                   "interactions for all three")
    if "P" in c["run"] and c["enforce"] != "exact":
        why.append("penalty P does not keep the copies the translates of their originals")
    if not pairwise(s):
        why.append(f"{s['potential']['style']} is many-body: a copy's density would lose the excluded neighbours")
    if s["build"]["shape"] == "circle":
        why.append("a circular RVE is no periodic cut and has no copies")
    if why:
        _fail(path, "[constraints] counted_once = \"on\" is exact only under D and exact P with pair "
                    "interactions on a periodic cut: " + "; ".join(why) + " (use \"auto\" or \"off\")")


def counted_once(scene):
    """Does the scene leave out the duplicated pairs? ``auto``: where exact (D and exact P, pair
    interactions, no S among the constraints so that all see the same interactions)."""
    c = scene["constraints"]
    if c["counted_once"] != "auto":
        return c["counted_once"] == "on"
    return (c["enforce"] == "exact" and "S" not in c["run"] and pairwise(scene)
            and scene["build"]["shape"] != "circle")


def _check_gravity(s, path):
    """Values of a gravity scene (:mod:`rvelab.gravity`); [build] gets its defaults if absent."""
    if "build" not in s:
        s["build"] = {key: default for key, (_, default) in SCHEMA["build"].items()}
    g, b = s["gravity"], s["build"]
    if s["contact"]["model"] != "ellipse":
        _fail(path, f"[contact] model of a gravity scene must be ellipse (its grains), got {s['contact']['model']!r}")
    if g["experiment"] == "incline":
        a, b_minor = (g["semi_axes"] + [0, 0])[:2]
        if not (isinstance(a, (int, float)) and isinstance(b_minor, (int, float)) and a >= b_minor > 0):
            _fail(path, f"[gravity] semi_axes must be [a, b] with a >= b > 0 (aspect ratio a/b >= 1), "
                        f"got {g['semi_axes']}")
    elif g["experiment"] == "heap":
        if b["builder"] != "granular" or not b["aspect_ratio"]:
            _fail(path, "[build] a heap needs builder = \"granular\" with particles, radii, aspect_ratio and "
                        "packing_fraction (its grains, packed into the column)")
        b["dimension"] = 2


def _ellipse_rve(s):
    """True if the scene's RVE is of ellipses, False if not, None if only its data file would say."""
    b = s["build"]
    if b["setup"]:
        return GRANULAR.get(b["setup"], {}).get("packing", {}).get("grains") in ("ellipses", "round")
    if b["builder"]:
        return bool(b["aspect_ratio"])
    return None


def _setup_dimension(name):
    """The dimension of a thesis setup of rvelab.build."""
    if name in GRANULAR:
        return GRANULAR[name]["packing"]["dimension"]
    return 3 if CRYSTAL[name]["builder"] == "fcc_cube" else 2


def _check_combinations(s, raw, path):
    """Values that are only right or wrong together: what a kind, a builder, a contact law or a path needs."""
    def fail(msg):
        _fail(path, msg)

    def given(section, key):
        return key in raw.get(section, {})

    sc, b, kind = s["scene"], s["build"], s["scene"]["kind"]
    # -- the unit style against the model
    if kind in ("granular", "gravity") and sc["units"] != "lj":
        fail(f"[scene] units: a granular scene uses lj units (its contact laws, builders and stresses are "
             f"written for them), got {sc['units']!r}")
    if "potential" in s and s["potential"]["style"] == "eam/alloy" and sc["units"] != "metal":
        fail(f"[scene] units: an eam/alloy potential file is in metal units (eV, Angstrom), "
             f"got {sc['units']!r}")
    # -- the RVE
    sources = [k for k in ("setup", "builder", "data") if b[k]]
    if len(sources) > 1:
        fail(f"[build] gives {' and '.join(sources)}: give one of setup, builder, or data + frame")
    dim = None
    if b["setup"]:
        granular_setup = b["setup"] in GRANULAR
        if (kind == "atomistic") == granular_setup:
            other = [n for n in (CRYSTAL if kind == "atomistic" else GRANULAR)]
            fail(f"[build] setup {b['setup']!r} is a {'granular' if granular_setup else 'crystal'} setup; "
                 f"a {kind} scene takes one of {', '.join(other)}")
        dim = _setup_dimension(b["setup"])
    if b["builder"]:
        if (kind == "atomistic") != (b["builder"] == "fcc_cube"):
            fail(f"[build] builder {b['builder']!r} does not build the RVE of a {kind} scene "
                 f"(granular: builder = \"granular\"; atomistic: builder = \"fcc_cube\")")
        if b["builder"] == "granular":
            dim = b["dimension"]
            if b["aspect_ratio"] and dim != 2:
                fail(f"[build] aspect_ratio makes elliptical grains, which are 2D only (3D non-spherical "
                     f"grains are out of scope), but dimension is {dim}")
            for key in ("particles", "radii", "packing_fraction"):
                if not given("build", key):
                    fail(f"[build] builder granular needs '{key}'")
            if b["packing_fraction"] >= MAX_PACKING[dim]:
                fail(f"[build] packing_fraction must be in (0, {MAX_PACKING[dim]}) for "
                     f"{'discs' if dim == 2 else 'spheres'} (denser than the densest packing, the builder "
                     f"jams before it), got {b['packing_fraction']}")
            if b["shape"] == "circle" and dim != 2:
                fail(f"[build] shape 'circle' is a 2D RVE, but dimension is {dim}")

        else:
            dim = 3
            for key in ("cells", "lattice_constant"):
                if not given("build", key):
                    fail(f"[build] builder fcc_cube needs '{key}'")
    if (b["setup"] in GRANULAR and GRANULAR[b["setup"]]["rve"]["shape"] == "circle" and "constraints" in s
            and "P" in s["constraints"]["run"]):
        fail(f"[constraints] run: P needs a periodic frame, but [build] setup {b['setup']!r} is a circular "
             f"RVE (D and S only)")
    # -- contacts
    if "contact" in s:
        c = s["contact"]
        if c["model"] == "hertz":
            if (c["youngs_modulus"] > 0) == (c["normal_stiffness"] > 0):
                fail(f"[contact] hertz takes either youngs_modulus E > 0 (LAMMPS hertz/material) or "
                     f"normal_stiffness c_p > 0 (the thesis's law), not both and not neither; got "
                     f"youngs_modulus = {c['youngs_modulus']}, normal_stiffness = {c['normal_stiffness']}")
            if c["normal_stiffness"] > 0 and not c["tangential_stiffness"] > 0:
                fail(f"[contact] hertz with normal_stiffness c_p needs tangential_stiffness c_t > 0, "
                     f"got {c['tangential_stiffness']}")
            damping_keys = [k for k in ("normal_damping", "tangential_damping") if given("contact", k)]
            if c["normal_stiffness"] > 0 and damping_keys:
                fail(f"[contact] hertz with normal_stiffness c_p (the thesis's law) is damped by "
                     f"contact_damping alpha_c (5.3-5.4: P_v = alpha_c c_p d(eps)/dt, T_v = alpha_c c_t "
                     f"d(gamma)/dt); {' and '.join(damping_keys)} belong to youngs_modulus and hooke")
            if c["youngs_modulus"] > 0 and not c["normal_damping"] <= 1:
                fail(f"[contact] normal_damping of hertz with youngs_modulus (damping tsuji: a coefficient "
                     f"of restitution) must be in [0, 1], got {c['normal_damping']}")
        elif not (c["normal_stiffness"] > 0 and c["tangential_stiffness"] > 0):
            fail(f"[contact] {c['model']} needs normal_stiffness and tangential_stiffness > 0, got "
                 f"{c['normal_stiffness']} and {c['tangential_stiffness']}")
        ellipses = _ellipse_rve(s)
        if c["model"] == "ellipse" and "relax" in s and s["relax"]["method"] == "cundall":
            fail("[relax] method cundall integrates with fix nve/sphere, which does not turn the ellipses' "
                 "quaternions; ellipses take method = \"thesis\" (fix rve/relax)")
        if ellipses is not None and ellipses != (c["model"] == "ellipse"):
            fail(f"[contact] model {c['model']!r} does not fit the RVE: "
                 + ("its grains are ellipses, which take model = \"ellipse\"" if ellipses else
                    "model ellipse needs elliptical grains ([build] aspect_ratio, an ellipses setup or an "
                    "ellipse data file)"))
    if "potential" in s:
        p = s["potential"]
        if p["style"] == "eam/alloy" and not p["elements"] and not p["analytic"]:
            fail("[potential] eam/alloy needs 'elements' (e.g. [\"Cu\"])")
        if p["style"] in ("morse", "lj/cut"):
            need = {"morse": "3 numbers D0 alpha r0", "lj/cut": "2 numbers epsilon sigma"}[p["style"]]
            if len(p["coeffs"]) != {"morse": 3, "lj/cut": 2}[p["style"]]:
                fail(f"[potential] {p['style']} needs coeffs ({need}), got {p['coeffs']}")
            if not given("potential", "cutoff"):
                fail(f"[potential] {p['style']} needs a cutoff > 0")
    # -- the load path
    if "load" in s:
        ld = s["load"]
        need = {"compression_shear": ("compression_steps", "shear_steps"),
                "triaxial_shear": ("compression_steps", "shear_steps"),
                "sawtooth": ("compression_steps", "cycles", "steps_per_ramp"), "table": ("table",),
                "proportional": ("final", "steps")}[ld["path"]]
        for key in need:
            if not given("load", key):
                fail(f"[load] path {ld['path']} needs '{key}'")
        i, j = ld["shear_component"]
        if dim is not None and ld["path"] in ("compression_shear", "sawtooth") and max(i, j) > dim:
            fail(f"[load] shear_component must be two different axes 1..{dim} (the RVE is {dim}D), "
                 f"got {ld['shear_component']}")
    # -- relaxation and sampling
    if "relax" in s and s["relax"]["max_steps"] < s["relax"]["chunk"]:
        r = s["relax"]
        fail(f"[relax] max_steps must be >= chunk = {r['chunk']} (E_kin is checked every chunk steps), "
             f"got {r['max_steps']}")
    if "md" in s:
        md = s["md"]
        if md["thermostat"] == "nose-hoover" and not md["temperature"] > 0:
            fail(f"[md] temperature must be > 0 for the nose-hoover thermostat, got {md['temperature']}")
        if md["thermostat"] != "none" and not md["damp"] > sc["timestep"]:
            fail(f"[md] damp (the thermostat's relaxation time) must be longer than [scene] timestep = "
                 f"{sc['timestep']}, got {md['damp']}")
        every, avg = md["sample_every"], md["average_steps"]
        if avg % every or avg // every < DRIFT_MIN_BLOCKS:
            fail(f"[md] average_steps must be a multiple of sample_every = {every} holding at least "
                 f"{DRIFT_MIN_BLOCKS} samples (for the error bars), got {avg}")


def _check_fe2(s, path):
    """Values of an FE² scene: a 2D granular RVE under P on a plane-strain macro mesh.

    Its optional sections are filled with their defaults first.
    """
    for name in FE2_SECTIONS["defaults"]:
        if name not in s:
            s[name] = {key: default for key, (_, default) in SCHEMA[name].items()}
    check_fe2(s, lambda msg: _fail(path, msg))
