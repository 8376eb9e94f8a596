"""Bad scenes end in one clear message (``rvelab: scene <file>: [section] key ...``), exit code 2, no traceback.

Every case goes through ``rvelab check`` (which must refuse it without starting
LAMMPS or building an RVE) and through ``rvelab run`` (the same message, before
anything is written). The cases only a run can find (LAMMPS reading a broken
data file, the fixes' stability guard on a built RVE) are run for real; they
stop within a second.
"""

import re
from pathlib import Path

import pytest

from rvelab.cli import main

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "inputs" / "scenes"
PACKAGED = ROOT / "src" / "rvelab" / "scenes"
G3, G2 = "granular-3d-quick.toml", "granular-2d-quick.toml"
CS, CM, FP, FS = "cu-static-quick.toml", "cu-md-quick.toml", "fe2-patch.toml", "fe2-square-quick.toml"
LJ = "lj-data"  # the atomistic LJ cluster of inputs/decks/ as [build] data + frame (below)

LJ_SCENE = """
[scene]
name = "lj-data"
kind = "atomistic"
units = "lj"
timestep = 0.005

[build]
data = "rve.data"
frame = "rve.frame"

[potential]
style = "lj/cut"
coeffs = [1.0, 1.0]
cutoff = 2.5

[constraints]
run = ["D"]

[load]
path = "compression_shear"
compression = 0.01
compression_steps = 1
shear = 0.01
shear_steps = 1
shear_component = [1, 3]

[md]
temperature = 0.01
equilibration = 10
relax_steps = 10
average_steps = 80
sample_every = 10
"""

TABLE = 'path = "table"\ntable = "t.F"'
G3_LOAD = ('path = "compression_shear"\ncompression = 0.06\ncompression_steps = 3\nshear = 0.06\n'
           'shear_steps = 3\nshear_component = [1, 2]')
FRAME_ATOM = "\n5 1\n"

# (id, base scene, [(old, new), ...], {file: content}, message regex)
CASES = [
    # counts and damping in their ranges
    ("chunk-0", G3, [("chunk = 50", "chunk = 0")], {}, r"\[relax\] chunk must be an integer >= 1, got 0"),
    ("cundall-2", G2, [("cundall = 0.7", "cundall = 2.0")], {},
     r"\[relax\] cundall \(Cundall's damping coefficient.*\) must be in \[0, 1\), got 2\.0"),
    ("max_steps-0", G3, [("max_steps = 10000", "max_steps = 0")], {},
     r"\[relax\] max_steps must be an integer >= 1, got 0"),
    ("max_steps-negative", G3, [("max_steps = 10000", "max_steps = -5")], {},
     r"\[relax\] max_steps must be an integer >= 1, got -5"),
    ("max_steps-below-chunk", G3, [("max_steps = 10000", "max_steps = 10")], {},
     r"\[relax\] max_steps must be >= chunk = 50 .*, got 10"),
    ("alpha_bar-0", G3, [("alpha_bar = 2000.0", "alpha_bar = 0")], {},
     r"\[relax\] alpha_bar \(alpha_g grows as .*\) must be > 0, got 0"),
    ("alpha_g0-negative", G3, [("alpha_g0 = 2.0", "alpha_g0 = -1.0")], {}, r"\[relax\] alpha_g0 .* must be >= 0"),
    ("n_r0-negative", G3, [("n_r0 = 100", "n_r0 = -1")], {}, r"\[relax\] n_r0 .* must be an integer >= 0"),
    ("tol-1", G3, [("tol = 1e-4", "tol = 1.0")], {}, r"\[relax\] tol must be in \(0, 1\), got 1\.0"),
    # the RVE
    ("particles-float", G3, [("particles = 100", "particles = 1e8")], {},
     r"\[build\] particles must be an integer, got 100000000\.0"),
    ("particles-huge", G3, [("particles = 100", "particles = 100000000")], {},
     r"\[build\] particles = 100000000: the run needs an estimated [\d.e+]+ GB of memory .*more than the "
     r"limit [\d.]+ GB .*raise \[scene\] max_memory_gb"),
    ("particles-huge-time", G3, [("particles = 100", "particles = 100000000"),
                                 ("seed = 7", "seed = 7\nmax_memory_gb = 1e6")], {},
     r"the run would take an estimated [\d.]+ days on one core .*more than the limit \[scene\] max_hours = 24"),
    ("particles-few", G3, [("particles = 100", "particles = 5")], {},
     r"\[build\] particles = 5: the periodic cell .* must be at least 2"),
    ("particles-1", G3, [("particles = 100", "particles = 1")], {}, r"\[build\] particles .* must be an integer >= 2"),
    ("radii-reversed", G3, [("radii = [0.8, 1.2]", "radii = [1.2, 0.8]")], {},
     r"\[build\] radii must be \[r_min, r_max\] with 0 < r_min <= r_max, got \[1\.2, 0\.8\]"),
    ("radii-one", G3, [("radii = [0.8, 1.2]", "radii = [0.8]")], {}, r"\[build\] radii must be \[r_min, r_max\]"),
    ("radii-nan", G3, [("radii = [0.8, 1.2]", "radii = [nan, 1.2]")], {},
     r"\[build\] radii must be finite numbers, got \[nan, 1\.2\]"),
    ("packing-spheres", G3, [("packing_fraction = 0.60", "packing_fraction = 0.80")], {},
     r"\[build\] packing_fraction must be in \(0, 0\.74\) for spheres"),
    ("packing-1", G3, [("packing_fraction = 0.60", "packing_fraction = 1.5")], {},
     r"\[build\] packing_fraction must be in \(0, 1\), got 1\.5"),
    ("density-0", G3, [("packing_fraction = 0.60", "packing_fraction = 0.60\ndensity = 0.0")], {},
     r"\[build\] density must be > 0, got 0\.0"),
    ("builder-kind", G3, [('builder = "granular"', 'builder = "fcc_cube"')], {},
     r"\[build\] builder 'fcc_cube' does not build the RVE of a granular scene"),
    ("setup-unknown", CS, [('builder = "fcc_cube"', 'setup = "fcc-1"')], {}, r"\[build\] setup must be one of"),
    ("setup-crystal-particles", CS, [('builder = "fcc_cube"', 'setup = "fcc-4631"\nparticles = 10')], {},
     r"\[build\] particles resizes a granular setup; 'fcc-4631' is a crystal setup"),
    ("data-missing", LJ, [('data = "rve.data"', 'data = "nope.data"')], {},
     r"\[build\] data file .*nope\.data not found"),
    # contacts and units
    ("units-metal", G3, [('units = "lj"', 'units = "metal"')], {},
     r"\[scene\] units: a granular scene uses lj units .*got 'metal'"),
    ("units-unknown", CS, [('units = "metal"', 'units = "cgs"')], {}, r"\[scene\] units must be one of lj, metal"),
    ("kn-1e30", G2, [("normal_stiffness = 1e4", "normal_stiffness = 1e30")], {},
     r"\[scene\] timestep = 0\.002 is above the largest stable time step [\d.e+-]+ of a hooke contact of the "
     r"smallest particles .*\(or softer \[contact\] normal_stiffness"),
    ("c_p-1e30", G3, [("youngs_modulus = 1e4", "normal_stiffness = 1e30\ntangential_stiffness = 1e4"),
                      ("normal_damping = 0.5\ntangential_damping = 1.0", "contact_damping = 0.01")], {},
     r"\[scene\] timestep = 0\.002 is above the largest stable time step [\d.e+-]+ of a Hertz contact"),
    ("c_p-normal_damping", G3, [("youngs_modulus = 1e4", "normal_stiffness = 1e4\ntangential_stiffness = 1e4")],
     {}, r"\[contact\] hertz with normal_stiffness c_p .* is damped by contact_damping alpha_c .*; "
         r"normal_damping and tangential_damping belong to youngs_modulus and hooke"),
    ("timestep-1e10", G3, [("timestep = 2e-3", "timestep = 1e10")], {},
     r"\[scene\] timestep = 1e\+10 is above the largest stable time step 0\.0\d+ of a Hertz contact"),
    ("timestep-1e10-atomistic", CS, [("timestep = 0.001", "timestep = 1e10")], {},
     r"\[scene\] timestep = 1e\+10 is above the largest stable time step 0\.01\d* of the fastest lattice "
     r"vibration of a metal"),
    ("timestep-nan", G3, [("timestep = 2e-3", "timestep = nan")], {},
     r"\[scene\] timestep must be a finite number, got nan"),
    ("timestep-inf", G3, [("timestep = 2e-3", "timestep = inf")], {},
     r"\[scene\] timestep must be a finite number, got inf"),
    ("timestep-0", G3, [("timestep = 2e-3", "timestep = 0")], {}, r"\[scene\] timestep must be > 0, got 0"),
    ("friction-90", G3, [("friction_angle = 25.0", "friction_angle = 90.0")], {},
     r"\[contact\] friction_angle \(degrees\) must be in \[0, 90\), got 90\.0"),
    ("poisson-0.5", G3, [("poisson = 0.3", "poisson = 0.5")], {},
     r"\[contact\] poisson \(Poisson's ratio\) must be in \[0, 0\.5\), got 0\.5"),
    ("hooke-kt-0", G2, [("tangential_stiffness = 3e3", "tangential_stiffness = 0.0")], {},
     r"\[contact\] hooke needs normal_stiffness and tangential_stiffness > 0"),
    ("restitution", G3, [("normal_damping = 0.5", "normal_damping = 1.5")], {},
     r"\[contact\] normal_damping .*coefficient of restitution\) must be in \[0, 1\], got 1\.5"),
    ("seed-0", G3, [("seed = 7", "seed = 0")], {}, r"\[scene\] seed .* must be an integer from 1 to 900000000"),
    ("name-slash", G3, [('name = "granular-3d-quick"', 'name = "a/b"')], {},
     r"\[scene\] name must be a non-empty name without '/'"),
    ("max_hours-0", G3, [("seed = 7", "seed = 7\nmax_hours = 0")], {},
     r"\[scene\] max_hours \(the longest estimated run time accepted\) must be > 0, got 0"),
    # the load path
    ("compression-1.5", G3, [("compression = 0.06", "compression = 1.5")], {},
     r"\[load\] compression \(F11 goes to 1 - compression\) must be in \[0, 1\), got 1\.5"),
    ("compression-negative", G3, [("compression = 0.06", "compression = -5.0")], {},
     r"\[load\] compression .* must be in \[0, 1\), got -5\.0"),
    ("shear-1e6", G3, [("shear = 0.06", "shear = 1e6")], {},
     r"\[load\] load step 4 \(the increment from step 3\): det F = .* principal stretch .* is beyond "
     r"the limit .*a shear step \(\[load\] shear = 1e\+06 in shear_steps = 3\); raise shear_steps"),
    ("compression-steep", G3, [("compression = 0.06", "compression = 0.9"), ("compression_steps = 3",
                                                                            "compression_steps = 1")], {},
     r"\[load\] load step 1 .* the smallest principal stretch 0\.1 .* a compression step"),
    ("table-stretch", G3, [(G3_LOAD, TABLE)], {"t.F": "0.99 0 0 0 1 0 0 0 1\n0.3 0 0 0 1 0 0 0 1\n"},
     r"\[load\] load step 2 \(the increment from step 1\): .* smallest principal stretch 0\.30\d* .* it is "
     r"row 2 of \[load\] table t\.F"),
    ("table-binary", G3, [(G3_LOAD, TABLE)], {"t.F": b"\x89HDF\r\n\x1a\n\x00\x00\xff\xfe"},
     r"\[load\] table .*t\.F: not a text file"),
    ("table-ragged", G3, [(G3_LOAD, TABLE)], {"t.F": "1 0 0 0 1 0 0 0 1\n0.99 0 0 0 1 0\n"},
     r"\[load\] table .*t\.F line 2: needs 9 numbers per line \(F11 F12 \.\.\. F33\), got 6"),
    ("table-word", G3, [(G3_LOAD, TABLE)], {"t.F": "# F\n1 0 0 0 1 0 0 0 x\n"},
     r"\[load\] table .*t\.F line 2: 'x' is not a number"),
    ("table-nan", G3, [(G3_LOAD, TABLE)], {"t.F": "nan 0 0 0 1 0 0 0 1\n"}, r"t\.F line 1: F must be finite"),
    ("table-empty", G3, [(G3_LOAD, TABLE)], {"t.F": "# nothing here\n"}, r"t\.F: no rows"),
    ("table-missing", G3, [(G3_LOAD, TABLE)], {}, r"\[load\] table .*t\.F: cannot read it"),
    ("table-det", G3, [(G3_LOAD, TABLE)], {"t.F": "1 0 0 0 1 0 0 0 -1\n"}, r"row 1: det F must be > 0"),
    # found by the fuzzer (tests/test_fuzz_scenes.py): a traceback, an overflow, a hang
    ("kind-list", G3, [('kind = "granular"', "kind = [1, 2, 3]")], {}, r"\[scene\] kind must be one of .*got \[1, 2, 3\]"),
    ("lattice_constant-1e308", CS, [("lattice_constant = 3.615", "lattice_constant = 1e308")], {},
     r"\[build\] lattice_constant = 1e\+308 is too large or too small for the checks' arithmetic"),
    ("load_steps-1e30", FP, [("load_steps = 1", "load_steps = 1000000000000000000000000000000")], {},
     r"the run would take|\[macro\] load_steps"),
    ("table-1e308", G3, [(G3_LOAD, TABLE)], {"t.F": "1e308 0 0 0 1e308 0 0 0 1e308\n"},
     r"row 1: F's entries \(largest 1e\+308\) give no finite det F; a deformation gradient's entries are of "
     r"order 1 \(line 1\)"),
    ("table-not-given", G3, [(G3_LOAD, 'path = "table"')], {}, r"\[load\] path table needs 'table'"),
    ("shear_steps-missing", G3, [("shear_steps = 3\n", "")], {},
     r"\[load\] path compression_shear needs 'shear_steps'"),
    ("compression_steps-huge", G3, [("compression_steps = 3", "compression_steps = 1000000000000")], {},
     r"\[load\] compression_steps = 1000000000000, shear_steps = 3: 1000000000003 load steps need an estimated "
     r"[\d.e+]+ GB of memory"),
    ("compression_steps-long", G3, [("compression_steps = 3", "compression_steps = 10000000")], {},
     r"the run would take an estimated .* more than the limit \[scene\] max_hours = 24"),
    ("shear_component-same", G3, [("shear_component = [1, 2]", "shear_component = [1, 1]")], {},
     r"\[load\] shear_component \(simple shear F_ij\) must be two different axes \[i, j\] in 1\.\.3, got \[1, 1\]"),
    ("shear_component-4", G3, [("shear_component = [1, 2]", "shear_component = [1, 4]")], {},
     r"\[load\] shear_component .* got \[1, 4\]"),
    ("shear_component-word", G3, [("shear_component = [1, 2]", 'shear_component = ["a", 2]')], {},
     r"\[load\] shear_component .* got \['a', 2\]"),
    ("shear_component-short", G3, [("shear_component = [1, 2]", "shear_component = [1]")], {},
     r"\[load\] shear_component .* got \[1\]"),
    ("shear_component-not-list", G3, [("shear_component = [1, 2]", "shear_component = 12")], {},
     r"\[load\] shear_component must be a list, got 12"),
    ("shear_component-2d", G2, [("shear_component = [1, 2]", "shear_component = [1, 3]")], {},
     r"\[load\] shear_component must be two different axes 1\.\.2 \(the RVE is 2D\), got \[1, 3\]"),
    # penalties
    ("penalty-three", G3, [('run = ["D", "P", "S"]', 'run = ["D", "P", "S"]\nenforce = "penalty"\npenalty_D = [1.0, 2.0, 3.0]')], {},
     r"\[constraints\] penalty_D must be \[eps_f\] or \[eps_f, eps_c\] with numbers > 0, got \[1\.0, 2\.0, 3\.0\]"),
    ("penalty-negative", G3, [('run = ["D", "P", "S"]', 'run = ["D", "P", "S"]\nenforce = "penalty"\npenalty_P = [-1.0]')], {},
     r"\[constraints\] penalty_P must be .* got \[-1\.0\]"),
    ("penalty-word", G3, [('run = ["D", "P", "S"]', 'run = ["D", "P", "S"]\nenforce = "penalty"\npenalty_D = ["stiff"]')], {},
     r"\[constraints\] penalty_D must be .* got \['stiff'\]"),
    ("penalty-S-two", G3, [('run = ["D", "P", "S"]', 'run = ["D", "P", "S"]\nenforce = "penalty"\npenalty_S = [1.0, 2.0]')], {},
     r"\[constraints\] penalty_S must be \[eps_f\] with eps_f > 0 \(S has no rotation penalty\)"),
    ("penalty-not-list", G3, [('run = ["D", "P", "S"]', 'run = ["D", "P", "S"]\nenforce = "penalty"\npenalty_D = 5.0')], {},
     r"\[constraints\] penalty_D must be a list, got 5\.0"),
    ("penalty-D-too-stiff", G3, [('run = ["D", "P", "S"]', 'run = ["D", "P", "S"]\nenforce = "penalty"\npenalty_D = [1e12]')], {},
     r"\[constraints\] penalty_D = \[1000000000000\.0\]: eps_f = 1e\+12 is too stiff for the time step 0\.002"),
    ("penalty-S-too-stiff-frame", LJ, [('run = ["D"]', 'run = ["S"]\nenforce = "penalty"\npenalty_S = [1e9]')], {"areas": True},
     r"\[constraints\] penalty_S = .* too stiff for the time step 0\.005: the traction mode of \[build\] frame"),
    # exact enforcement and counted once
    ("exact-with-penalty", G3, [('run = ["D", "P", "S"]', 'run = ["D", "P", "S"]\nenforce = "exact"\npenalty_P = [10.0]')],
     {}, r"\[constraints\] penalty_P: enforce = \"exact\" \(the default\) imposes the constraints without a penalty"),
    ("enforce-word", G3, [('run = ["D", "P", "S"]', 'run = ["D", "P", "S"]\nenforce = "strict"')], {},
     r"\[constraints\] enforce must be penalty or exact, got 'strict'"),
    ("counted-once-with-S", G3, [('run = ["D", "P", "S"]', 'run = ["D", "P", "S"]\nenforce = "exact"\n'
                                 'counted_once = "on"')], {},
     r"counted_once = \"on\" is exact only under D and exact P .*: S lets the copies move on their own"),
    ("counted-once-penalty-P", G3, [('run = ["D", "P", "S"]', 'run = ["P"]\nenforce = "penalty"\ncounted_once = "on"')], {},
     r"counted_once = \"on\" .*: penalty P does not keep the copies the translates of their originals"),
    ("S-without-areas", LJ, [('run = ["D"]', 'run = ["S"]')], {},
     r"\[constraints\] run: S needs the area vectors of the frame atoms, but \[build\] frame .* has none"),
    ("P-without-links", LJ, [('run = ["D"]', 'run = ["P"]')], {},
     r"\[constraints\] run: P needs a frame with periodic links, but \[build\] frame .* has none"),
    # bad frames through [build] frame: the reader names the file and the line
    ("frame-not-a-frame", LJ, [], {"rve.frame": ("rvelab frame", "LAMMPS frame")},
     r"rve\.frame line 1: not a frame file"),
    ("frame-tag", LJ, [], {"rve.frame": (FRAME_ATOM, "\n5x 1\n")},
     r"frame file .*rve\.frame line 19: '5x' in 'Frame Atoms' is not an integer"),
    ("frame-columns", LJ, [], {"rve.frame": (FRAME_ATOM, "\n5 1 0.5\n")},
     r"frame file .*rve\.frame line 19: a 'Frame Atoms' line has the columns tag rve \[Ax Ay Az\], got 3 numbers"),
    ("frame-count", LJ, [], {"rve.frame": ("110 frame atoms", "111 frame atoms")},
     r"frame file .*rve\.frame line 5: the header says 111 frame atoms, section 'Frame Atoms' has 110"),
    ("frame-header", LJ, [], {"rve.frame": ("3 dimension", "3 dimensions")},
     r"frame file .*rve\.frame line 3: unknown header line '3 dimensions'"),
    ("frame-no-rves", LJ, [], {"rve.frame": ("\nRVEs\n", "\nRVE\n")},
     r"frame file .*rve\.frame line \d+: unknown header line 'RVE'"),
    ("frame-volume", LJ, [], {"rve.frame": ("1 100.46680408627203", "1 big")},
     r"frame file .*rve\.frame line 10: 'big' in 'RVEs' is not a number"),
    ("frame-binary", LJ, [], {"rve.frame": b"rvelab frame\n\xff\xfe\x00"},
     r"frame file .*rve\.frame: not a text file"),
    ("data-binary", LJ, [], {"rve.data": b"\x00\x01\xff"}, r"\[build\] data file .*rve\.data: not a text file"),
    ("data-no-atoms", LJ, [], {"rve.data": ("172 atoms", "172 particles")},
     r"\[build\] data file .*: no 'N atoms' line"),
    # atomistic
    ("eam-element", CS, [('elements = ["Cu"]', 'elements = ["Xx"]')], {},
     r"\[potential\] elements \['Xx'\]: Xx not in .*Cu_mishin1\.eam\.alloy \(it has Cu\)"),
    ("eam-lj-units", CS, [('units = "metal"', 'units = "lj"')], {},
     r"\[scene\] units: an eam/alloy potential file is in metal units"),
    ("analytic-unknown-metal", CS, [('file = "Cu_mishin1.eam.alloy"', 'analytic = "sutton-chen"\nparameters = "Fe"')],
     {}, r"\[potential\] parameters = 'Fe': sutton-chen has parameters for Al, Au, Pb, Ag, Cu"),
    ("analytic-unknown-form", CS, [('file = "Cu_mishin1.eam.alloy"', 'analytic = "tersoff"\nparameters = "Cu"')],
     {}, r"\[potential\] analytic must be sutton-chen or huang-eam, got 'tersoff'"),
    ("analytic-and-file", CS, [('elements = ["Cu"]', 'elements = ["Cu"]\nanalytic = "sutton-chen"\nparameters = "Cu"')],
     {}, r"\[potential\] analytic = 'sutton-chen' writes an eam/alloy table itself: it takes .*no 'file'"),
    ("analytic-cutoff-short", CS, [('file = "Cu_mishin1.eam.alloy"',
                                    'analytic = "sutton-chen"\nparameters = "Cu"\ncutoff = 2.0')],
     {}, r"\[potential\] cutoff = 2\.0 Å must exceed the nearest-neighbour distance 2\.5527 Å of sutton-chen Cu"),
    ("eam-file-cutoff", CS, [('elements = ["Cu"]', 'elements = ["Cu"]\ncutoff = 6.0')], {},
     r"\[potential\] cutoff = 6\.0: an eam/alloy file carries its own cutoff .*takes an analytic table"),
    ("eam-missing-file", CS, [("Cu_mishin1.eam.alloy", "Cu_nope.eam.alloy")], {},
     r"\[potential\] file Cu_nope\.eam\.alloy not found \(looked in"),
    ("morse-coeffs", LJ, [("coeffs = [1.0, 1.0]", "coeffs = [1.0, 1.0, 1.0, 1.0]")], {},
     r"\[potential\] coeffs must be a list of 2 or 3 numbers > 0"),
    ("md-damp", CM, [("damp = 0.1", "damp = 0.001")], {},
     r"\[md\] damp \(the thermostat's relaxation time\) must be longer than \[scene\] timestep = 0\.002"),
    ("md-samples", CM, [("sample_every = 1 ", "sample_every = 100 ")], {},
     r"\[md\] average_steps must be a multiple of sample_every = 100 holding at least 8 samples"),
    ("md-temperature", CM, [("temperature = 300.0", "temperature = -1.0")], {},
     r"\[md\] temperature must be >= 0, got -1\.0"),
    ("nose-hoover-0K", CM, [("temperature = 300.0", "temperature = 0.0"), ('"langevin"', '"nose-hoover"')], {},
     r"\[md\] temperature must be > 0 for the nose-hoover thermostat"),
    ("static-iterations", CS, [("max_iterations = 3000", "max_iterations = 0")], {},
     r"\[static\] max_iterations must be an integer >= 1, got 0"),
    # FE²
    ("fe2-F-det", FP, [("F = [0.995, 0.002, 0.0, 0.997]", "F = [1.0, 0.0, 0.0, -1.0]")], {},
     r"\[macro\] F = \[1\.0, 0\.0, 0\.0, -1\.0\]: det F must be > 0"),
    ("fe2-F-stretch", FP, [("F = [0.995, 0.002, 0.0, 0.997]", "F = [3.0, 0.0, 0.0, 1.0]")], {},
     r"\[macro\] F = \[3\.0, 0\.0, 0\.0, 1\.0\], load step 1: .* beyond the limit 2.*raise \[macro\] load_steps"),
    ("fe2-displacement", FS, [("displacement = -0.2", "displacement = -2.0")], {},
     r"\[macro\] displacement must be smaller in magnitude than height"),
    ("fe2-penalty", FS, [("[micro]\n", "[micro]\npenalty = [1.0, 2.0, 3.0]\n")], {},
     r"\[micro\] penalty must be \[eps_f\] or \[eps_f, eps_c\]"),
    ("fe2-max_steps", FS, [("[micro]\n", "[micro]\nmax_steps = 0\n")], {}, r"\[micro\] needs alpha >= 0, chunk >= 1"),
    ("fe2-pressure", FS, [("pressure = 300.0", "pressure = -300.0")], {}, r"\[macro\] pressure .* must be >= 0"),
    ("fe2-iterations", FS, [("[macro]\n", "[macro]\nmax_iterations = 0\n")], {},
     r"\[macro\] max_iterations must be >= 1"),
]


#: cases the run finds after making its folders (and building the RVE) but before it starts LAMMPS;
#: ``rvelab check`` finds them at once (test_scene.py loads such a scene and expects the message later)
FOUND_BY_THE_RUN_BEFORE_LAMMPS = {"eam-missing-file"}


def _edit(text, edits):
    for old, new in edits:
        assert old in text, old
        text = text.replace(old, new)
    return text


def write_scene(tmp_path, base, edits=(), files=None):
    """The scene ``base`` (a shipped scene, or LJ) with ``edits`` applied, and its extra files, in tmp_path."""
    files = dict(files or {})
    if base == LJ:
        text = LJ_SCENE
        decks = ROOT / "inputs" / "decks"
        if files.pop("areas", False):
            from rvelab.build import fcc_cube

            fcc_cube(3, 1.5496).write(tmp_path)  # the same cluster, with area vectors
        else:
            for name, src in (("rve.data", "linear_demo.data"), ("rve.frame", "linear_demo.frame")):
                if name not in files or isinstance(files[name], tuple):
                    (tmp_path / name).write_text((decks / src).read_text())
    else:
        text = (SCENES / base).read_text()
    text = _edit(text, edits)
    for name, content in files.items():
        f = tmp_path / name
        if isinstance(content, tuple):
            f.write_text(_edit(f.read_text(), [content]))
        elif isinstance(content, bytes):
            f.write_bytes(content)
        else:
            f.write_text(content)
    path = tmp_path / "scene.toml"
    path.write_text(text)
    return path


@pytest.fixture
def no_lammps(monkeypatch):
    """Fail the test if anything starts LAMMPS."""
    import rvelab.engine
    import rvelab.lammps_rve

    def boom(*args, **kwargs):
        raise AssertionError("LAMMPS was started")

    monkeypatch.setattr(rvelab.engine, "lammps_instance", boom)
    monkeypatch.setattr(rvelab.lammps_rve, "lammps_instance", boom)


def refused(capsys, argv, message):
    """``main(argv)`` exits 2 with 'rvelab: <message>' on stderr and no traceback."""
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 2, (out, err)
    assert "Traceback" not in err and "Traceback" not in out
    assert err.startswith("rvelab: ") and err.count("\n") <= 3, err
    assert re.search(message, err), err
    return err


@pytest.mark.parametrize("case, base, edits, files, message", CASES, ids=[c[0] for c in CASES])
def test_check_and_run_refuse_a_bad_scene_before_lammps(tmp_path, capsys, no_lammps, case, base, edits, files,
                                                        message):
    path = write_scene(tmp_path, base, edits, files)
    err = refused(capsys, ["check", str(path)], message)
    assert f"scene {path}: [" in err or f"scene {path}: the run would take" in err
    out = tmp_path / "out" / "r.h5"
    assert refused(capsys, ["run", str(path), "--out", str(out), "--no-plot"], message) == err
    if case not in FOUND_BY_THE_RUN_BEFORE_LAMMPS:
        assert not out.parent.exists()  # refused before anything is written


def test_every_case_has_a_message_and_the_table_covers_the_issue():
    names = {c[0] for c in CASES}
    assert len(names) == len(CASES)
    for needed in ("chunk-0", "cundall-2", "particles-float", "particles-huge", "compression-1.5", "shear-1e6",
                   "table-stretch", "max_steps-0", "table-binary", "table-ragged", "shear_component-same",
                   "penalty-three", "alpha_bar-0", "compression_steps-huge", "frame-tag", "units-metal",
                   "kn-1e30", "timestep-1e10"):
        assert needed in names


def test_a_key_raises_the_limits(tmp_path, capsys, no_lammps):
    path = write_scene(tmp_path, G3, [("compression_steps = 3", "compression_steps = 200000")])
    refused(capsys, ["check", str(path)], r"max_hours = 24")
    path = write_scene(tmp_path, G3, [("compression_steps = 3", "compression_steps = 200000"),
                                      ("seed = 7", "seed = 7\nmax_hours = 1e9")])
    assert main(["check", str(path)]) == 0
    assert re.search(r"estimate +memory .* run time [\d.]+ (h|days) on one core", capsys.readouterr().out)


def test_every_rule_key_is_in_the_schema_and_every_schema_key_has_a_rule():
    from rvelab.scene import RULES, SCHEMA

    assert set(RULES) == set(SCHEMA)
    for section, keys in SCHEMA.items():
        assert set(RULES[section]) == set(keys), section


@pytest.mark.parametrize("path", sorted(SCENES.glob("*.toml")) + sorted(PACKAGED.glob("*.toml")),
                         ids=lambda p: p.name)
def test_every_shipped_scene_passes_check(capsys, no_lammps, path):
    assert main(["check", str(path)]) == 0
    out, err = capsys.readouterr()
    assert out.startswith(f"scene {path}: ok") and not err
    assert re.search(r"estimate +memory [\d.]+ GB \(limit [\d.]+ GB\), run time .* \(limit 24 h\); a rough bound",
                     out)


def test_check_prints_what_the_default_scene_would_do(capsys, no_lammps):
    assert main(["check", str(PACKAGED / "default.toml")]) == 0
    out = capsys.readouterr().out
    assert "granular, 3D, lj units, time step 0.002" in out
    assert "D, P, S" in out and "9 load steps per constraint" in out
    assert "builder granular: 300 spheres in the periodic cell; about 475 particles per RVE" in out
    assert re.search(r"largest stable time step 0\.04\d* \(0\.049 of it\): a Hertz contact", out)


# -- found only at run time: LAMMPS or the fixes say it, still one message and no traceback -----------------
RUN_TIME = [
    ("data-atoms-section", LJ, [], {"rve.data": ("\n5 1 0.7748 0.7748 0.0\n", "\n5 1 0.7748 oops\n")},
     r"rvelab: scene lj-data, D: LAMMPS command 'read_data .*rve\.data' failed: ERROR: Incorrect format in "
     r"Atoms section"),
    ("S-penalty-built-rve", LJ, [('data = "rve.data"\nframe = "rve.frame"',
                                  'builder = "fcc_cube"\ncells = 2\nlattice_constant = 1.5496'),
                                 ('run = ["D"]', 'run = ["S"]\nenforce = "penalty"\npenalty_S = [1e9]')], {},
     r"rvelab: scene .*(penalty_S = \[1000000000\.0\] is unstable|penalty unstable for timestep 0\.005)"),
]


@pytest.mark.parametrize("case, base, edits, files, message", RUN_TIME, ids=[c[0] for c in RUN_TIME])
def test_run_time_errors_end_in_one_message(tmp_path, capsys, case, base, edits, files, message):
    path = write_scene(tmp_path, base, edits, files)
    assert main(["check", str(path)]) == 0  # nothing a check can see
    capsys.readouterr()
    refused(capsys, ["run", str(path), "--out", str(tmp_path / "r.h5"), "--no-plot"], message)
