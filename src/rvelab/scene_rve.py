"""A scene's RVE: built (or read) once, then one :class:`~rvelab.lammps_rve.LammpsRVE` per constraint.

* :func:`build_rve` makes the RVE a scene's ``[build]`` asks for;
* :func:`prepare_rve` writes it into the run's work folder once (a resumed
  run reuses it) or names the data and frame files the scene gives;
* :func:`scene_rve` sets up the LAMMPS instance of one constraint with the
  scene's interactions, time step and outputs, new or from the restart file
  of the last completed load step.
"""

import json
from pathlib import Path

import numpy as np

from rvelab.errors import SetupError
from rvelab.lammps_rve import LammpsRVE
from rvelab.scene import counted_once

#: the constraint fix's ID in a scene's instance
FIX = "C"


def build_rve(scene):
    """The :class:`rvelab.builders.rve.RVE` of ``scene``'s ``[build]`` section (a setup, a builder)."""
    from rvelab import build

    b, seed = scene["build"], scene["scene"]["seed"]
    if b["setup"]:
        if b["setup"] in build.GRANULAR:
            return build.granular_setup(b["setup"], seed=seed, density=b["density"],
                                        particles=b["particles"] or None)
        if b["setup"] in build.CRYSTAL:
            kw = {"mass": b["mass"]}
            if b["lattice_constant"]:
                kw["a"] = b["lattice_constant"]
            return build.crystal_setup(b["setup"], **kw)
        raise SetupError(f"scene {scene.path}: [build] setup {b['setup']!r} is not a thesis setup; "
                         f"allowed: {', '.join(list(build.GRANULAR) + list(build.CRYSTAL))}")
    if b["builder"] == "granular":
        if len(b["radii"]) != 2:
            raise SetupError(f"scene {scene.path}: [build] radii must be [r_min, r_max], got {b['radii']}")
        if b["aspect_ratio"]:
            packing = build.ellipse_packing(b["particles"], tuple(b["radii"]), tuple(b["aspect_ratio"]),
                                            b["packing_fraction"], seed=seed)
        else:
            packing = build.periodic_packing(b["particles"], tuple(b["radii"]), b["packing_fraction"],
                                             dimension=b["dimension"], seed=seed)
        return build.granular_rve(packing, shape=b["shape"], density=b["density"])
    if b["builder"] == "fcc_cube":
        return build.fcc_cube(b["cells"], b["lattice_constant"], mass=b["mass"], void_radius=b["void_radius"] or None)
    raise SetupError(f"scene {scene.path}: [build] builder must be granular or fcc_cube, got {b['builder']!r}")


def prepare_rve(scene, work, resume):
    """Data file, frame file and dimension of the scene's RVE (built once into ``work``, reused on resume)."""
    from rvelab.frame import Frame

    b = scene["build"]
    if b["data"]:
        data, frame = scene.resolve(b["data"]), scene.resolve(b["frame"])
        for f in (data, frame):
            if not f.is_file():
                raise SetupError(f"scene {scene.path}: [build] file {f} not found")
        return data, frame, Frame.read(frame).dimension
    data, frame, summary = work / "rve.data", work / "rve.frame", work / "summary.json"
    if resume and data.exists() and frame.exists() and summary.exists():
        return data, frame, json.loads(summary.read_text())["dimension"]
    rve = build_rve(scene)
    rve.write(work)
    if surface_density(scene):  # the frame atoms are the surface element of the eam/fs table
        from rvelab.builders.write import write_data

        write_data(rve, data, surface_type=True)
    return data, frame, rve.dimension


def surface_density(scene):
    """Does the scene ask for the thesis's surface-density correction (8.21-8.22)?"""
    return scene.has("potential") and bool(scene["potential"].get("surface_density"))


def surface_interactions(scene, data, frame, where):
    """``pair_style eam/fs/opt`` lines with the surface-corrected table of the RVE as built (its k noted)."""
    from rvelab.frame import Frame
    from rvelab.potentials.surface import surface_table
    from rvelab.structure import read_data_positions

    ids, x = read_data_positions(data)
    surface = np.isin(ids, Frame.read(frame).tags)
    path, k, symbol = surface_table(scene["potential"], x, surface, where)
    style = "eam/fs/opt" if scene["scene"]["threads"] <= 1 else "eam/fs"  # -sf omp: eam/fs/omp
    return [f"pair_style {style}", f"pair_coeff * * {path} {symbol} {symbol}_s"], k


def counted_once_file(scene, frame):
    """The builder's exclusions next to the RVE's frame file (rvelab.builders.counted_once); None
    under ``auto`` when the RVE has none (not a periodic cut), an error when asked for with ``on``."""
    from rvelab.builders.write import COUNTED_ONCE_NAME

    path = Path(frame).parent / COUNTED_ONCE_NAME
    if not path.is_file() and scene["constraints"]["counted_once"] == "auto":
        return None  # no periodic cut (or files from elsewhere): nothing is held twice that rvelab knows of
    if not path.is_file():
        summary = Path(frame).parent / "summary.json"
        why = json.loads(summary.read_text()).get("counted_once", "") if summary.is_file() else ""
        raise SetupError(f"scene {scene.path}: [constraints] counted_once needs {path}, the pairs the periodic cut "
                         "holds twice, which rvelab's builders write next to rve.frame; this RVE has none ("
                         + (why or "not a periodic cut, or files from elsewhere") + "): set counted_once = \"off\"")
    return path


def restart_file(work, c, k):
    """The restart file of constraint ``c`` after load step ``k``."""
    return work / f"{c}-{k}.restart"


def scene_rve(scene, c, data, frame, work, done=0):
    """The :class:`LammpsRVE` of constraint ``c`` (fix ID :data:`FIX`), with the scene's outputs.

    ``done`` > 0 continues from the restart file of load step ``done - 1``.
    An atomistic RVE is first relaxed free, and that cluster (with its frame
    re-referenced into ``work/reference-<c>.frame``) is the configuration F = 1.
    A granular RVE also gets the computes of its contact records and, if the
    scene asks, a trajectory dump.
    """
    from rvelab.models import contact_commands, potential_commands

    sc, cons = scene["scene"], scene["constraints"]
    granular = scene.kind == "granular"
    reference = work / f"reference-{c}.frame"
    options = []
    if c == "D" and granular:
        options.append(f"rotate {cons['rotate_D']}")
    if cons["inertia"]:
        options.append("inertia yes")
    if cons["enforce"] != "penalty":
        options.append(f"enforce {cons['enforce']}")
    if done and not granular:  # the freely relaxed reference of the first run: links off exact translates
        options.append("links any")
    if granular:
        interactions = lambda lmp: contact_commands(scene["contact"], scene.path, _mean_radius(lmp))  # noqa: E731
    elif surface_density(scene):
        interactions, _ = surface_interactions(scene, data, frame, scene.path)
    else:
        interactions = potential_commands(scene["potential"], scene.path, threads=sc["threads"])
    relax_free = None
    if not granular and not done:
        relax_free = float(scene["static"]["ftol"] if scene.has("static") else 1e-8)
    rve = LammpsRVE(c, reference if (done and not granular) else frame,
                    data=None if done else data, restart=restart_file(work, c, done - 1) if done else None,
                    units=sc["units"], granular=granular, interactions=interactions, timestep=sc["timestep"],
                    penalty=cons[f"penalty_{c}"], fix_options=" ".join(options), relax_free=relax_free,
                    reference_frame=reference, fix_id=FIX, threads=sc["threads"], where=f"scene {scene.name}, {c}",
                    counted_once=counted_once_file(scene, frame) if counted_once(scene) else None)
    if cons[f"penalty_{c}"]:
        _check_penalty(rve, scene, c)
    tail = []
    ellipses = rve.particles == "ellipse"
    if ellipses:  # the pair style's own contacts: a bounding-circle overlap is not one
        tail += ["compute rvelab_contacts all rve/ellipse/contacts",
                 "compute rvelab_z all reduce ave c_rvelab_contacts",
                 "compute rvelab_pairs all rve/ellipse/contacts"]
    elif granular:
        tail += ["compute rvelab_contacts all contact/atom",
                 "compute rvelab_z all reduce ave c_rvelab_contacts",
                 "compute rvelab_pairs all pair/local dx dy dz force cutoff radius",
                 "compute rvelab_pair_tags all property/local patom1 patom2 cutoff radius"]
    every = scene["output"]["dump_every"] if scene.has("output") else 0
    if every:
        cols = "id type radius x y z vx vy vz" if granular else "id type x y z vx vy vz"
        if ellipses:  # shape and orientation for OVITO (aspherical particles) and MDAnalysis
            cols += " d2_ellipse[1] d2_ellipse[2] quatw quati quatj quatk"
        if not granular:
            tail += atomistic_dump_computes(scene, rve.dimension, every)
            cols += " " + " ".join(ATOMISTIC_DUMP_COLUMNS)
        tail += [f"dump rvelab_dump all custom {every} {work / f'{c}.lammpstrj'} {cols}",
                 "dump_modify rvelab_dump append yes"]
    rve.command(tail)
    return rve


#: per-atom columns an atomistic dump adds (rvelab.structure reads them): the site energy U_i, the
#: centrosymmetry parameter, and the site energy and position averaged over the sampling window
ATOMISTIC_DUMP_COLUMNS = ("c_rvelab_pe", "c_rvelab_cs", "f_rvelab_avg[1]", "f_rvelab_avg[2]", "f_rvelab_avg[3]",
                          "f_rvelab_avg[4]")


def atomistic_dump_computes(scene, dimension, every):
    """Computes of an atomistic dump: site energies (``pe/atom``: the EAM's pair half plus embedding),
    the centrosymmetry (Kelchner et al.; 12 neighbours in fcc, 6 in the 2D triangular lattice) and, with
    ``fix ave/atom``, their average over the last ``average_steps`` (MD, sampled every ``sample_every``)
    before each dump, the thesis's averaging window when ``dump_every`` is a load step's length."""
    lines = ["compute rvelab_pe all pe/atom",
             f"compute rvelab_cs all centro/atom {'fcc' if dimension == 3 else 6}"]
    if scene.has("md"):
        md = scene["md"]
        n_every = md["sample_every"] if every % md["sample_every"] == 0 else 1
        repeat = max(1, min(md["average_steps"], every) // n_every)
    else:
        n_every, repeat = 1, 1
    lines.append(f"fix rvelab_avg all ave/atom {n_every} {repeat} {every} x y z c_rvelab_pe")
    return lines


def _check_penalty(rve, scene, c):
    """A scene's own penalty must be stable at its time step: refused before LAMMPS runs, naming the keys."""
    from rvelab.errors import StabilityError
    from rvelab.stability import relax_damping_note, relax_omega_dt

    relax = scene["relax"] if scene.has("relax") else None
    try:
        rve.check_stability(limit=relax_omega_dt(relax))
    except StabilityError as err:
        rve.close()
        raise SetupError(f"scene {scene.path}: [constraints] penalty_{c} = {scene['constraints'][f'penalty_{c}']} "
                         f"is unstable at [scene] timestep = {scene['scene']['timestep']}"
                         f"{relax_damping_note(relax)}: {err}") from None


def _mean_radius(lmp):
    from rvelab.engine import gather_by_id

    return float(gather_by_id(lmp, "radius").mean())
