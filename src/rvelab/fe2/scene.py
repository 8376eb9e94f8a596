"""The FE² sections of a scene (``kind = "fe2"``): their schema and checks (doc/scenes.md).

An FE² scene has the RVE of a granular scene ([build], [contact]) in 2D, the
micro relaxation ([micro]), the macro problem ([macro]) and the coupling
scheme ([coupling], optional). Missing optional sections get their defaults.
"""

from rvelab.scene_rules import choice, count, flag, number, numbers
from rvelab.schema import REQUIRED

PROBLEMS = ("patch", "square", "biaxial")
SCHEMES = ("nested", "staggered", "quasi-newton")
PRECONDITIONERS = ("elastic", "tangent")
MICRO_WORK = ("uniform", "per-rve")
#: micro steps per macro iteration when a scene gives none ([coupling] micro_steps = 0)
DEFAULT_MICRO_STEPS = {"nested": 0, "staggered": 10, "quasi-newton": 100}

#: the FE² sections, merged into :data:`rvelab.scene.SCHEMA`: section -> key -> (types, default)
FE2_SCHEMA = {
    "micro": {
        "jam_strain": ((int, float), 0.02),  # isotropic compression that jams the reference RVE
        "jam_pressure": ((int, float), 0.0),  # > 0: jam instead to this mean pressure (finds the strain)
        "alpha": ((int, float), 10.0),  # fix rve/relax damping, 1/time
        "tol": ((int, float), 1e-4),  # E_kin / E_kin,max per RVE
        "chunk": (int, 50),
        "max_steps": (int, 20000),
        "penalty": (list, []),
        "rves_per_instance": (int, 16),
        "max_outside": ((int, float), 0.05),  # fraction of an RVE's particles outside its frame box
        "skin": ((int, float), 0.1),  # neighbour skin, in the RVE's length unit
        "weak_friction_angle": ((int, float), 0.0),  # the friction angle in the [macro] weak_band elements
    },
    "macro": {
        "problem": (str, REQUIRED),  # patch | square | biaxial
        "width": ((int, float), 1.0),
        "height": ((int, float), 1.0),
        "nx": (int, 2),
        "ny": (int, 2),
        "element": (str, "P1"),  # P1 | P2
        "F": (list, []),  # patch: [F11, F12, F21, F22]
        "weak_band": (list, []),  # [x0, y0, angle_deg, half_width]: elements whose centroid is that near the line
        "displacement": ((int, float), 0.0),  # top nodes, vertical (negative: compression)
        "pressure": ((int, float), 0.0),  # lateral confining pressure (positive: compressive)
        "load_steps": (int, REQUIRED),
        "pressure_steps": (int, 0),  # steps over which the pressure is ramped up
        "density": ((int, float), 100.0),  # fictitious macro density
        "alpha0": ((int, float), 2.0),
        "dt_max": ((int, float), 5e-3),
        "tol": ((int, float), 1e-5),  # macro E_kin / E_kin,max (nested, staggered)
        "residual_tol": ((int, float), 1e-3),  # |r_free| / |f_int| a load step must reach (every scheme)
        "min_iterations": (int, 10),
        "max_iterations": (int, 20000),
        "damping": (str, "underwood"),  # underwood | thesis
    },
    "coupling": {
        "scheme": (str, "staggered"),  # nested (thesis: relax every RVE at every macro step) | staggered | quasi-newton
        "micro_steps": (int, 0),  # micro steps per macro iteration; 0: the scheme's (staggered 10, quasi-newton 100)
        "ramp_steps": (int, 10),  # quasi-newton: the RVEs' F moves to its new value in runs of this many steps
        "anderson_depth": (int, 3),  # quasi-newton: secants kept by the Anderson mixing
        "strain_rate": ((int, float), 0.0),  # quasi-newton: largest change of an RVE's F per micro step (0: none)
        "measure_floor": (bool, False),  # relax every RVE alone after each load step's ΔF (rvelab.fe2.floor)
        "preconditioner": (str, "elastic"),  # quasi-newton: elastic (isotropic, the probes) | tangent (contacts)
        "micro_work": (str, "uniform"),  # quasi-newton: uniform (every RVE as the one moving most) | per-rve
        "settle_tol": ((int, float), 1e-3),  # per-rve: a moved RVE relaxes to this E_kin / the step's largest
        "settle_from": ((int, float), 0.0),  # per-rve: settle only from this |r|/|f_int| on (0: every iteration)
    },
}

#: section -> key -> rvelab.scene_rules.Rule of the FE² sections, merged into :data:`rvelab.scene.RULES`
FE2_RULES = {
    "micro": {
        "jam_strain": number(ge=0, lt=0.5),
        "jam_pressure": number(ge=0, why="the reference RVE's mean pressure after jamming; 0: jam by jam_strain"),
        "alpha": number(ge=0, why="fix rve/relax damping"),
        "tol": number(gt=0, lt=1),
        "chunk": count(1),
        "max_steps": count(1),
        "penalty": numbers((1, 2), gt=0, allowed="[eps_f] or [eps_f, eps_c] with numbers > 0"),
        "rves_per_instance": count(1),
        "max_outside": number(gt=0, le=1, why="the fraction of an RVE's particles that may lie outside its "
                                              "frame box"),
        "skin": number(gt=0, why="the neighbour skin, in the RVE's length unit"),
        "weak_friction_angle": number(ge=0, lt=90, why="degrees, in the weak band's elements"),
    },
    "macro": {
        "problem": choice(*PROBLEMS),
        "width": number(gt=0),
        "height": number(gt=0),
        "nx": count(1),
        "ny": count(1),
        "element": choice("P1", "P2"),
        "F": numbers((4,), allowed="[F11, F12, F21, F22] (four numbers)"),
        "weak_band": numbers((0, 4), allowed="[x0, y0, angle_deg, half_width] (four numbers): the elements whose "
                                              "centroid lies within half_width of the line through (x0, y0); "
                                              "[]: no band"),
        "displacement": number(why="of the top nodes, negative: down"),
        "pressure": number(ge=0, why="confining, positive: compressive; a cohesionless packing carries no "
                                     "tension"),
        "load_steps": count(1),
        "pressure_steps": count(0),
        "density": number(gt=0),
        "alpha0": number(ge=0),
        "dt_max": number(gt=0),
        "tol": number(gt=0, lt=1),
        "residual_tol": number(gt=0, lt=1, why="|r| / |f_int| a load step must reach"),
        "min_iterations": count(0),
        "max_iterations": count(1),
        "damping": choice("underwood", "thesis"),
    },
    "coupling": {
        "scheme": choice(*SCHEMES),
        "micro_steps": count(0),
        "ramp_steps": count(1),
        "anderson_depth": count(0),
        "strain_rate": number(ge=0, why="the largest change of an RVE's F per micro step; 0: micro_steps alone"),
        "measure_floor": flag(why="relax every RVE alone after each load step's change of F"),
        "preconditioner": choice(*PRECONDITIONERS),
        "micro_work": choice(*MICRO_WORK),
        "settle_tol": number(ge=0, lt=1, why="per-rve: after its ramp an RVE relaxes until its E_kin is this "
                                             "part of the largest any RVE had in the load step; 0: no settling"),
        "settle_from": number(ge=0, lt=1, why="per-rve: the RVEs settle after their ramps only once "
                                              "|r|/|f_int| has reached this in the load step; 0: always"),
    },
}

def micro_steps(scene):
    """Micro steps per macro iteration of ``scene``: ``[coupling] micro_steps``, or the scheme's default."""
    c = scene["coupling"]
    return c["micro_steps"] or DEFAULT_MICRO_STEPS[c["scheme"]]


#: the sections of an FE² scene; ``defaults`` are filled in when absent
FE2_SECTIONS = {"required": ("scene", "build", "contact", "micro", "macro"), "allowed": ("coupling", "output"),
                "defaults": ("coupling", "output")}


def _grains(build):
    """The grains of an FE² RVE: "discs" (LAMMPS spheres), "round" (discs written as ellipses) or "ellipses"."""
    from rvelab.builders.thesis import GRANULAR

    if build["setup"]:
        return GRANULAR[build["setup"]]["packing"].get("grains", "discs") if build["setup"] in GRANULAR else "discs"
    if build["data"]:
        from rvelab.particle_kinds import data_kind

        try:
            return "ellipses" if data_kind(build["data"], default="sphere") == "ellipse" else "discs"
        except OSError:  # a relative or missing file: checked when the RVE is read
            return None
    return "ellipses" if build["aspect_ratio"] else "discs"


def _grains_source(build):
    return f"setup {build['setup']!r}" if build["setup"] else ("its data file" if build["data"] else "builder")


def check(s, fail):
    """Check the values of an FE² scene ``s`` (sections with defaults filled); ``fail(message)`` raises."""
    b, m, mi, c = s["build"], s["macro"], s["micro"], s["coupling"]
    if s["scene"]["units"] != "lj":
        fail(f"[scene] units: an FE² scene uses lj units (stress in the RVE's force/length), "
             f"got {s['scene']['units']!r}")
    if not (b["builder"] == "granular" or b["setup"] or b["data"]):
        fail("[build] an FE² scene needs a granular RVE: builder = \"granular\", a 2D granular setup, "
             "or data + frame")
    if b["setup"]:
        from rvelab.builders.thesis import GRANULAR

        fit = [n for n, g in GRANULAR.items() if g["packing"]["dimension"] == 2 and g["rve"]["shape"] == "cell"]
        if b["setup"] not in fit:
            fail(f"[build] setup: an FE² RVE is a periodic 2D granular cell, one of {', '.join(fit)}; "
                 f"got {b['setup']!r}")
    if b["builder"] == "granular" and b["dimension"] != 2:
        fail(f"[build] dimension: the FE² macro scale is plane strain, so the RVE must be 2D, "
             f"got {b['dimension']}")
    if b["shape"] != "cell":
        fail(f"[build] shape: the FE² RVEs are periodic (P) and need a periodic cell, got {b['shape']!r}")
    grains = _grains(b)
    allowed = {"discs": "hooke", "round": "ellipse", "ellipses": "ellipse", None: s["contact"]["model"]}[grains]
    if s["contact"]["model"] != allowed:
        fail(f"[contact] model: the RVE's grains are {grains} ({_grains_source(b)}), whose law is {allowed!r} "
             f"(hooke: LAMMPS discs; ellipse: pair rve/ellipse, the thesis's law, for discs written as "
             f"ellipses and for ellipses), got {s['contact']['model']!r}")
    if bool(m["weak_band"]) != (mi["weak_friction_angle"] > 0):
        fail(f"[macro] weak_band and [micro] weak_friction_angle go together (the band's elements get that "
             f"friction angle), got weak_band = {m['weak_band']} and weak_friction_angle = "
             f"{mi['weak_friction_angle']}")
    if m["weak_band"] and len(m["weak_band"]) == 4 and not m["weak_band"][3] > 0:
        fail(f"[macro] weak_band: half_width must be > 0, got {m['weak_band'][3]}")
    if mi["weak_friction_angle"] > 0 and "friction_angle" in s["contact"] \
            and not mi["weak_friction_angle"] < s["contact"]["friction_angle"]:
        fail(f"[micro] weak_friction_angle must be below the [contact] friction_angle = "
             f"{s['contact']['friction_angle']} (it weakens the band), got {mi['weak_friction_angle']}")
    if m["problem"] not in PROBLEMS:
        fail(f"[macro] problem must be one of {', '.join(PROBLEMS)}, got {m['problem']!r}")
    if m["element"] not in ("P1", "P2"):
        fail(f"[macro] element must be P1 or P2, got {m['element']!r}")
    for key in ("width", "height", "density", "dt_max"):
        if not m[key] > 0:
            fail(f"[macro] {key} must be > 0, got {m[key]}")
    for key in ("nx", "ny", "load_steps", "max_iterations"):
        if m[key] < 1:
            fail(f"[macro] {key} must be >= 1, got {m[key]}")
    if not 0 < m["tol"] < 1:
        fail(f"[macro] tol must be in (0, 1), got {m['tol']}")
    if m["damping"] not in ("underwood", "thesis"):
        fail(f"[macro] damping must be underwood or thesis, got {m['damping']!r}")
    if m["problem"] == "patch" and len(m["F"]) != 4:
        fail(f"[macro] a patch test needs F = [F11, F12, F21, F22], got {m['F']}")
    if m["problem"] != "patch" and m["F"]:
        fail(f"[macro] F applies to the patch test only (problem {m['problem']!r} is driven "
             f"by displacement and pressure)")
    if m["problem"] == "patch" and len(m["F"]) == 4 and all(isinstance(x, (int, float)) for x in m["F"]):
        f11, f12, f21, f22 = m["F"]
        if not f11 * f22 - f12 * f21 > 0:
            fail(f"[macro] F = {m['F']}: det F must be > 0, got {f11 * f22 - f12 * f21:.6g}")
    if m["problem"] != "patch" and not abs(m["displacement"]) < m["height"]:
        fail(f"[macro] displacement must be smaller in magnitude than height = {m['height']} (the top "
             f"would pass the bottom), got {m['displacement']}")
    if m["min_iterations"] > m["max_iterations"]:
        fail(f"[macro] min_iterations must be <= max_iterations = {m['max_iterations']}, "
             f"got {m['min_iterations']}")
    if m["pressure_steps"] < 0 or m["pressure_steps"] > m["load_steps"]:
        fail(f"[macro] pressure_steps must be in [0, load_steps = {m['load_steps']}], got {m['pressure_steps']}")
    if not 0 <= mi["jam_strain"] < 0.5:
        fail(f"[micro] jam_strain must be in [0, 0.5), got {mi['jam_strain']}")
    if not 0 < mi["tol"] < 1:
        fail(f"[micro] tol must be in (0, 1), got {mi['tol']}")
    if mi["alpha"] < 0 or mi["chunk"] < 1 or mi["max_steps"] < mi["chunk"] or mi["rves_per_instance"] < 1:
        fail(f"[micro] needs alpha >= 0, chunk >= 1, max_steps >= chunk and rves_per_instance >= 1, got "
             f"{mi['alpha']}, {mi['chunk']}, {mi['max_steps']}, {mi['rves_per_instance']}")
    if not 0 < mi["max_outside"] <= 1:
        fail(f"[micro] max_outside (the fraction of an RVE's particles that may lie outside its "
             f"frame box) must be in (0, 1], got {mi['max_outside']}")
    if c["scheme"] not in SCHEMES:
        fail(f"[coupling] scheme must be one of {', '.join(SCHEMES)}, got {c['scheme']!r}")
    if c["strain_rate"] > 0 and c["scheme"] != "quasi-newton":
        fail(f"[coupling] strain_rate caps how fast the quasi-newton scheme moves an RVE's F; the "
             f"{c['scheme']} scheme moves it by micro_steps alone: use scheme = \"quasi-newton\" or "
             f"strain_rate = 0, got strain_rate = {c['strain_rate']}")
    for key, plain in (("preconditioner", "elastic"), ("micro_work", "uniform")):
        if c[key] != plain and c["scheme"] != "quasi-newton":
            fail(f"[coupling] {key} = {c[key]!r} belongs to the quasi-newton scheme; the {c['scheme']} scheme "
                 f"takes only {key} = {plain!r}")
    for key in ("settle_tol", "settle_from"):
        if c[key] != FE2_SCHEMA["coupling"][key][1] and c["micro_work"] != "per-rve":
            fail(f"[coupling] {key} belongs to micro_work = \"per-rve\" (the other micro work settles every "
                 f"RVE by micro_steps), got {key} = {c[key]} with micro_work = {c['micro_work']!r}")
    if c["preconditioner"] == "tangent" and not (s["contact"]["model"] == "ellipse"
                                                  and s["contact"].get("measure") == "depth"):
        fail(f"[coupling] preconditioner = \"tangent\" needs the thesis's law with the overlap as its measure "
             f"([contact] model = \"ellipse\", measure = \"depth\"), got model {s['contact']['model']!r}"
             + (f", measure {s['contact'].get('measure')!r}" if s["contact"]["model"] == "ellipse" else ""))
    if c["micro_steps"] < 0:
        fail(f"[coupling] micro_steps must be >= 1 (or 0: the scheme's default), got {c['micro_steps']}")
