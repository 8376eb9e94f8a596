"""Thesis-like setups: the RVEs of Dettmar (2006), with the thesis's counts beside ours.

Granular counts depend on the packing (and so on the seed); the thesis built its
packings by hand in CAD, so only their character is reproduced: a frame one
particle thick whose centres are not in a plane, at the thesis's packing
fraction and RVE size. Crystal counts are exact where the thesis gives the
geometry (10.1.1, 10.2.3); for the 2D lattices the thesis does not give the
patch or the defects, and the nearest patch with the thesis's surface count is
used.
"""

from dataclasses import replace

import numpy as np

from rvelab.builders.lattice2d import ROW

#: Cu lattice constant of the thesis (Table 3), Angstrom
A_CU = 3.61
#: 2D Al EAM equilibrium distance r* (10.2.1) and LJ distance r0 (10.2.4), Angstrom
R_AL_EAM, R_AL_LJ = 3.365875, 3.4068

GRANULAR = {
    # grains: "discs" (LAMMPS spheres, pair granular), "ellipses" (the ellipse packing builder) or
    # "round" (a disc packing written as ellipses with a = b: the ellipses' law, the thesis's for discs)
    "discs-256": {
        "section": "5.3.1",
        "description": "the disc variant of ellipses-256: a 2D rectangular periodic RVE of discs, "
                       "|V| = 387576.34, porosity 0.16 (thesis: 256 elliptical particles)",
        "packing": {"grains": "round", "dimension": 2, "n": 228, "radii": (6.0, 30.0), "packing_fraction": 0.84,
                    "volume": 387576.34},
        "rve": {"shape": "cell"},
        "thesis": {"atoms": 256, "frame": 56, "porosity": 0.16, "volume": 387576.34},
    },
    "discs-305-circle": {
        "section": "5.3.3",
        "description": "2D circular RVE (D and S only), porosity 0.15 (thesis: 305 elliptical particles)",
        "packing": {"dimension": 2, "n": 420, "radii": (6.0, 30.0), "packing_fraction": 0.84},
        "rve": {"shape": "circle"},
        "thesis": {"atoms": 305, "frame": 59, "porosity": 0.15},
    },
    "discs-187-wavy": {
        "section": "5.3.4",
        "description": "the disc variant of ellipses-187-wavy: a 2D periodic RVE of discs with curved "
                       "sides, |V| = 262440, porosity 0.17 (thesis: 187 circular granules in Fig. 44)",
        "packing": {"grains": "round", "dimension": 2, "n": 160, "radii": (6.0, 30.0), "packing_fraction": 0.83,
                    "volume": 262440.0},
        "rve": {"shape": "cell", "wave": (0.08, 0.08)},
        "thesis": {"atoms": 187, "frame": 54, "porosity": 0.17, "volume": 262440.0},
    },
    "discs-219": {
        "section": "6.3.1",
        "description": "the FE² RVE of 6.3: a 2D rectangular periodic RVE of discs, radii 39-71, "
                       "|V| = 2078160.21, rho = 0.82 (thesis: 219 circular particles, 56 on the frame, 30 links)",
        "packing": {"grains": "round", "dimension": 2, "n": 190, "radii": (39.0, 71.0), "packing_fraction": 0.82,
                    "volume": 2078160.21},
        "rve": {"shape": "cell"},
        "thesis": {"atoms": 219, "frame": 56, "links": 30, "porosity": 0.18, "volume": 2078160.21},
    },
    "ellipses-256": {
        "section": "5.3.1",
        "description": "2D rectangular periodic RVE of ellipses, |V| = 387576.34, rho = 0.84",
        "packing": {"grains": "ellipses", "dimension": 2, "n": 222, "radii": (10.0, 31.0), "aspect_ratio": (1.2, 3.1),
                    "packing_fraction": 0.84, "volume": 387576.34},
        "rve": {"shape": "cell"},
        "thesis": {"atoms": 256, "frame": 56, "volume": 387576.34, "packing_fraction": 0.84, "void_ratio": 0.19},
    },
    "ellipses-305-circle": {
        "section": "5.3.3",
        "description": "2D circular RVE of ellipses (D and S only), |V| = 442704, rho = 0.85",
        "packing": {"grains": "ellipses", "dimension": 2, "n": 480, "radii": (10.0, 31.0), "aspect_ratio": (1.2, 3.1),
                    "packing_fraction": 0.85, "volume": 1.75 * 442704.0},
        "rve": {"shape": "circle", "circle_radius": (442704.0 / 3.141592653589793) ** 0.5},
        "thesis": {"atoms": 305, "frame": 59, "volume": 442704.0, "packing_fraction": 0.85, "void_ratio": 0.18},
    },
    "ellipses-161-circle": {
        "section": "5.3.3",
        "description": "2D circular RVE of ellipses (D and S only), |V| = 220999.26, rho = 0.85",
        "packing": {"grains": "ellipses", "dimension": 2, "n": 256, "radii": (10.0, 31.0), "aspect_ratio": (1.2, 3.1),
                    "packing_fraction": 0.85, "volume": 1.9 * 220999.26},
        "rve": {"shape": "circle", "circle_radius": (220999.26 / 3.141592653589793) ** 0.5},
        "thesis": {"atoms": 161, "frame": 42, "volume": 220999.26, "packing_fraction": 0.85, "void_ratio": 0.18},
    },
    "ellipses-187-wavy": {
        "section": "5.3.4",
        "description": "2D periodic RVE of ellipses with curved sides, |V| = 262440, rho = 0.83",
        "packing": {"grains": "ellipses", "dimension": 2, "n": 157, "radii": (10.0, 31.0), "aspect_ratio": (1.2, 3.1),
                    "packing_fraction": 0.83, "volume": 262440.0},
        "rve": {"shape": "cell", "wave": (0.08, 0.08)},
        "thesis": {"atoms": 187, "frame": 54, "volume": 262440.0, "packing_fraction": 0.83, "void_ratio": 0.20},
    },
    "spheres-513": {
        "section": "5.4.1, Box 7",
        "description": "3D cubic periodic RVE, radii 37-60.5, packing fraction 0.50",
        "packing": {"dimension": 3, "n": 350, "radii": (37.0, 60.5), "packing_fraction": 0.50},
        "rve": {"shape": "cell"},
        "thesis": {"atoms": 513, "frame": 312, "links": 200, "packing_fraction": 0.50},
    },
    "spheres-4076": {
        "section": "5.4.1, Box 7",
        "description": "3D cubic periodic RVE, radii 30-60.5, packing fraction 0.52",
        "packing": {"dimension": 3, "n": 3370, "radii": (30.0, 60.5), "packing_fraction": 0.52},
        "rve": {"shape": "cell"},
        "thesis": {"atoms": 4076, "frame": 1242, "links": 707, "packing_fraction": 0.52},
    },
}

CRYSTAL = {
    "fcc-4631": {
        "section": "10.1.1",
        "description": "fcc Cu cube of 10^3 unit cells including the far faces",
        "builder": "fcc_cube",
        "args": {"n": 10, "a": A_CU},
        "thesis": {"atoms": 4631, "frame": 1202},
    },
    "fcc-void-34320": {
        "section": "10.2.3",
        "description": "fcc Cu cube of 20^3 unit cells, atoms within 2a of the centre removed",
        "builder": "fcc_cube",
        "args": {"n": 20, "a": A_CU, "void_radius": 2 * A_CU},
        "thesis": {"atoms": 34320, "frame": 4802},
    },
    "tri-263-defect": {
        "section": "10.2.1",
        "description": "2D triangular Al lattice with a point defect (a vacancy at the centre)",
        "builder": "triangular_lattice",
        "args": {"nx": 16, "ny": 14, "a": R_AL_EAM, "vacancies": [(7.5 * R_AL_EAM, 7 * ROW * R_AL_EAM)]},
        "thesis": {"atoms": 263, "frame": 60},
    },
    "tri-1440-two-defects": {
        "section": "10.2.2",
        "description": "2D triangular Al lattice with two opposite point defects (a vacancy and an interstitial)",
        "builder": "triangular_lattice",
        "args": {"nx": 37, "ny": 37, "a": R_AL_EAM,
                 "vacancies": [(12.5 * R_AL_EAM, 19 * ROW * R_AL_EAM)],
                 "interstitials": [(24.5 * R_AL_EAM, (18 + 1.0 / 3.0) * ROW * R_AL_EAM)]},
        "thesis": {"atoms": 1440, "frame": 147},
    },
    "tri-2910-void": {
        "section": "10.2.4",
        "description": "2D triangular Al lattice l = 50 r0, h = 49.36 r0, elliptical void d_x = l/8, d_y = l/16 "
                       "at (0.6 l, 0.55 l)",
        "builder": "triangular_lattice",
        "args": {"nx": 50, "ny": 57, "a": R_AL_LJ,
                 "void": (30 * R_AL_LJ, 27.5 * R_AL_LJ, 50 / 16 * R_AL_LJ, 50 / 32 * R_AL_LJ)},
        "thesis": {"atoms": 2910, "frame": 213, "void_atoms": 19},
    },
}


def _with_thesis(rve, name, setup):
    rve.info["setup"] = {"name": name, "section": setup["section"], "description": setup["description"]}
    rve.info["thesis"] = dict(setup["thesis"])
    return rve


def granular_setup(name, seed=1, density=1.0, particles=None, **overrides):
    """Build one of the thesis-like granular setups (:data:`GRANULAR`).

    ``density``: the particles' (mass per volume, in 2D per area); ``particles``:
    the setup at another size (the quick variants of the thesis's examples), that
    many grains in the periodic cell with the setup's grain sizes, its cell volume
    and circle radius scaled with the count; ``overrides`` replace packing
    parameters (``n``, ``compress_steps`` ...).
    """
    from rvelab.builders.ellipses import ellipse_packing
    from rvelab.builders.granular import granular_rve, periodic_packing
    from rvelab.errors import SetupError

    if name not in GRANULAR:
        raise SetupError(f"granular_setup: unknown setup {name!r}; allowed: {', '.join(GRANULAR)}")
    setup = GRANULAR[name]
    kw, rve_kw = dict(setup["packing"]), dict(setup["rve"])
    if particles is not None:
        scale = int(particles) / kw["n"]
        kw["n"] = int(particles)
        if "volume" in kw:
            kw["volume"] *= scale
        if "circle_radius" in rve_kw:
            rve_kw["circle_radius"] *= scale ** (1.0 / kw["dimension"])
    kw.update(overrides)
    grains = kw.pop("grains", "discs")
    if grains == "ellipses":
        kw.pop("dimension")
        packing = ellipse_packing(kw.pop("n"), kw.pop("radii"), kw.pop("aspect_ratio"), kw.pop("packing_fraction"),
                                  seed=seed, **kw)
    else:
        volume = kw.pop("volume", None)
        packing = periodic_packing(kw.pop("n"), kw.pop("radii"), kw.pop("packing_fraction"), seed=seed, **kw)
        if volume is not None:  # the radii give the spread, one factor the size
            packing = packing.scaled((volume / packing.volume) ** (1.0 / packing.dimension))
        if grains == "round":  # discs written as ellipses with a = b, for the ellipses' contact law
            packing = replace(packing, semi_axes=np.stack([packing.radii, packing.radii], axis=1),
                              orientations=np.zeros(len(packing.radii)))
    return _with_thesis(granular_rve(packing, density=density, **rve_kw), name, setup)


def crystal_setup(name, **overrides):
    """Build one of the thesis's crystal setups (:data:`CRYSTAL`)."""
    from rvelab.builders.crystal import fcc_cube
    from rvelab.builders.lattice2d import triangular_lattice
    from rvelab.errors import SetupError

    if name not in CRYSTAL:
        raise SetupError(f"crystal_setup: unknown setup {name!r}; allowed: {', '.join(CRYSTAL)}")
    setup = CRYSTAL[name]
    kw = dict(setup["args"])
    scale = overrides["a"] / kw["a"] if "a" in overrides else 1.0
    for key in ("vacancies", "interstitials"):  # the defects sit at the same lattice sites for another a
        if key in kw:
            kw[key] = [tuple(scale * np.asarray(p)) for p in kw[key]]
    for key in ("void", "void_radius"):
        if key in kw:
            kw[key] = tuple(scale * np.asarray(kw[key])) if key == "void" else scale * kw[key]
    kw.update(overrides)
    build = {"fcc_cube": fcc_cube, "triangular_lattice": triangular_lattice}[setup["builder"]]
    return _with_thesis(build(**kw), name, setup)


def counts_table(rve):
    """Rows (quantity, built, thesis) for the quantities the thesis reports."""
    s = rve.summary()
    thesis = s.get("thesis", {})
    rows = []
    for key in ("atoms", "frame", "links"):
        if key in thesis:
            rows.append((key, s[key], thesis[key]))
    if "void_atoms" in thesis:
        rows.append(("void_atoms", s.get("void", {}).get("removed_atoms"), thesis["void_atoms"]))
    if "porosity" in thesis:
        rows.append(("porosity", round(1 - s["packing_fraction"], 4), thesis["porosity"]))
    if "packing_fraction" in thesis:
        rows.append(("packing_fraction", round(s["packing_fraction"], 4), thesis["packing_fraction"]))
    for key in ("volume", "void_ratio"):
        if key in thesis:
            rows.append((key, round(s["volume"] if key == "volume" else s[key], 4), thesis[key]))
    return rows


__all__ = ["GRANULAR", "CRYSTAL", "granular_setup", "crystal_setup", "counts_table"]
