"""What happens in one load step of a scene, after F̄ is set: relax, minimise or sample, then record.

:func:`load_step` gives the step of a scene's kind as ``step(k) -> (record,
history)``: ``record`` maps the result file's dataset names to this step's
values (stresses in the unit style's pressure unit), ``history`` is the
relaxation history (granular) or None.

* granular: quasi-static relaxation (:class:`rvelab.relax.QuasiStatic`), the
  contact fabric and rose, coordination, frame particles without contacts, and
  how far the relaxed state is from equilibrium (:meth:`rvelab.relax.QuasiStatic.unbalanced`);
* atomistic at 0 K (``[static]``): energy minimisation;
* atomistic MD (``[md]``): thermostat, then time-averaged stresses with error
  bars (:func:`rvelab.sampling.sample_load_step`).
"""

import numpy as np

from rvelab.engine import gather_by_id
from rvelab.errors import ContactLossWarning, RVEError

#: bins of the contact-normal rose over [0, pi)
ROSE_BINS = 18
#: load steps between two stored particle configurations (the pictures of a run), by default
CONFIGURATION_EVERY = 10


def load_plane(scene):
    """The plane of the rose diagram: the axes of the driven shear (1-2 by default)."""
    i, j = (c - 1 for c in scene["load"]["shear_component"])
    if scene["load"]["path"] == "triaxial_shear":
        i, j = 0, 2
    return i, j


def contact_fabric(lmp, plane):
    """Fabric tensor sum n (x) n / N_c of the contact normals, and their orientation
    histogram in ``plane`` (ROSE_BINS bins over [0, pi): a contact has no sign).
    Contacts are those of ``compute rvelab_pairs`` on this rank: the pairs closer
    than the sum of their radii (its first three columns the branch vectors), or
    the contacts of ellipses (its first three columns the normals)."""
    from lammps import LMP_SIZE_COLS, LMP_SIZE_ROWS, LMP_STYLE_LOCAL, LMP_TYPE_ARRAY

    n = lmp.extract_compute("rvelab_pairs", LMP_STYLE_LOCAL, LMP_SIZE_ROWS)
    if not n:
        return np.zeros((3, 3)), np.zeros(ROSE_BINS)
    cols = lmp.extract_compute("rvelab_pairs", LMP_STYLE_LOCAL, LMP_SIZE_COLS)
    d = np.array(lmp.numpy.extract_compute("rvelab_pairs", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY)).reshape(-1, cols)
    return _fabric(d[:, :3], plane)


def _fabric(directions, plane):
    """Fabric tensor and rose (over [0, pi) in ``plane``) of unsigned directions."""
    nrm = directions / np.linalg.norm(directions, axis=1, keepdims=True)
    fabric = nrm.T @ nrm / len(nrm)
    i, j = plane
    angle = np.mod(np.arctan2(nrm[:, j], nrm[:, i]), np.pi)
    rose, _ = np.histogram(angle, bins=ROSE_BINS, range=(0.0, np.pi))
    return fabric, rose.astype(float)


def configuration(lmp, particles):
    """The particles and contacts of this state, for the pictures (:mod:`rvelab.plot_grains`).

    ``x`` (N, 3) by tag; ``shape`` (N, 2): the semi-axes (ellipses) or the radius twice;
    ``theta`` (N,) the angle of the long axis; ``contacts`` (C, 4): tag A, tag B, the
    normal and the tangential contact force (discs: the pair force, 0), on this rank.
    """
    from lammps import LMP_SIZE_COLS, LMP_SIZE_ROWS, LMP_STYLE_LOCAL, LMP_TYPE_ARRAY

    x = gather_by_id(lmp, "x", 3)
    n = len(x)
    out = {"x": x}
    rows = lmp.extract_compute("rvelab_pairs", LMP_STYLE_LOCAL, LMP_SIZE_ROWS) or 0
    if particles == "ellipse":
        q = gather_by_id(lmp, "quat", 4)
        out["theta"] = 2.0 * np.arctan2(q[:, 3], q[:, 0])
        out["shape"] = gather_by_id(lmp, "d2_ellipse", 2)
        contacts = np.zeros((0, 4))
        if rows:
            cols = lmp.extract_compute("rvelab_pairs", LMP_STYLE_LOCAL, LMP_SIZE_COLS)
            d = np.array(lmp.numpy.extract_compute("rvelab_pairs", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY)).reshape(-1, cols)
            contacts = d[:, [7, 8, 3, 4]]
    else:
        r = gather_by_id(lmp, "radius")
        out["theta"] = np.zeros(n)
        out["shape"] = np.stack([r, r], axis=1)
        contacts = np.zeros((0, 4))
        if rows:
            tags = np.array(lmp.numpy.extract_compute("rvelab_pair_tags", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY)).reshape(-1, 2)
            force = np.array(lmp.numpy.extract_compute("rvelab_pairs", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY)).reshape(-1, 4)[:, 3]
            contacts = np.column_stack([tags, np.abs(force), np.zeros(len(force))])
    out["contacts"] = contacts
    return out


def orientation_fabric(lmp):
    """Ellipses: fabric tensor sum m (x) m / N and rose (over [0, pi), in the x-y plane) of the
    grains' long axes m, from their quaternions (all ranks)."""
    q = gather_by_id(lmp, "quat", 4)
    n = len(q)
    theta = 2.0 * np.arctan2(q[:, 3], q[:, 0])
    return _fabric(np.stack([np.cos(theta), np.sin(theta), np.zeros(n)], axis=1), (0, 1))


def check_finite(record, where):
    """A non-finite stress stops the run with the step named (never a silent NaN in the file)."""
    bad = [name for name in ("sigma", "P") if name in record and not np.all(np.isfinite(record[name]))]
    if bad:
        extra = ""
        if "frame_without_contacts" in record:
            extra = (f"; {int(record['frame_without_contacts'])} frame particles have no contact "
                     f"({int(record['frame_lost_contacts'])} lost theirs in this run)")
        raise RVEError(f"{where}: the homogenized stress ({', '.join(bad)}) is not finite{extra}")


def contact_loss_message(scene_name, c, k, without, lost, particles):
    """The warning text for frame particles that lost all contacts in load step ``k``."""
    return (f"scene {scene_name}, constraint {c}, load step {k}: {lost} of {particles} frame particles "
            f"lost all contacts ({without} without any contact now); a frame particle without contacts "
            f"transmits no load between the packing and the constraint")


def _stress_record(rve):
    o = rve.output(0).in_pressure_units(rve.nktv2p)
    return {"sigma": o.sigma, "P": o.P, "volume": o.volume, "residual": o.residual,
            "penalty_energy": o.energy}


def load_step(scene, rve, c, frame=None, contact_history=None, notices=None):
    """The relax-or-sample of one load step of ``scene`` on ``rve`` (a :class:`LammpsRVE`).

    ``frame`` (the frame file; granular) is used to count frame particles without
    contacts after each step; ``contact_history`` holds their contacts at the
    steps recorded before a resume. Conditions worth a warning go to
    ``notices`` (:class:`rvelab.notices.Notices`; default: a new one).
    """
    if scene.kind == "granular":
        from rvelab.notices import Notices

        return _granular_step(scene, rve, c, frame, contact_history, notices or Notices())
    if scene.has("static"):
        return _static_step(scene, rve)
    return _md_step(scene, rve)


def _granular_step(scene, rve, c, frame, contact_history, notices):
    from rvelab.relax import QuasiStatic

    plane = load_plane(scene)
    every = scene["output"]["configuration_every"] if scene.has("output") else CONFIGURATION_EVERY
    contacts = None
    if frame:
        from rvelab.contacts import FrameContacts
        from rvelab.frame import Frame

        contacts = FrameContacts(Frame.read(frame), c, history=contact_history)
    relax = QuasiStatic(scene["relax"], scene["scene"]["timestep"], scene["scene"]["seed"], rve.where,
                        frame_tags=None if contacts is None else contacts.tags)
    lmp = rve.lmp

    def granular_step(k):
        r = rve.relax(relax)
        record = _stress_record(rve)
        fabric, rose = contact_fabric(lmp, plane)
        record.update(kinetic_energy=r.kinetic_energy, kinetic_energy_max=r.kinetic_energy_max,
                      converged=float(r.converged), frozen=float(r.frozen),
                      potential_energy=rve.get_property("potential_energy"),
                      coordination=lmp.extract_compute("rvelab_z", 0, 0), fabric=fabric, rose=rose,
                      relax_steps=r.steps)
        if rve.particles == "ellipse":
            axes_fabric, axes_rose = orientation_fabric(lmp)
            record.update(orientation_fabric=axes_fabric, orientation_rose=axes_rose)
        if every and k % every == 0:
            record["configuration"] = configuration(lmp, rve.particles)
        if contacts is not None:
            ratio, worst = relax.unbalanced(lmp)
            record.update(unbalanced_force=ratio, max_bulk_force=worst, unjammed=float(r.unjammed),
                          bulk_coordination=relax.bulk_coordination(lmp))
            per_atom = contacts.counts(lmp)
            without, lost = contacts.update(per_atom)
            record.update(frame_contacts=per_atom, frame_without_contacts=without, frame_lost_contacts=lost)
            if lost:
                notices.report(f"[{c}] frame particles that lost all contacts", lost, f"load step {k}",
                               contact_loss_message(scene.name, c, k, without, lost, contacts.particles),
                               ContactLossWarning)
        return record, np.array(r.history, dtype=float).reshape(-1, 2)

    rve.use(relax)  # its fixes exist before the first step, as in the restart files
    return granular_step


def _static_step(scene, rve):
    st = scene["static"]

    def static_step(k):
        steps = rve.minimize(st["etol"], st["ftol"], st["max_iterations"], 10 * st["max_iterations"])
        record = _stress_record(rve)
        record.update(kinetic_energy=0.0, potential_energy=rve.get_property("potential_energy"),
                      relax_steps=steps)
        return record, None

    return static_step


def _md_step(scene, rve):
    from rvelab.sampling import (RESEEDED, initial_velocity_command, load_step_seed, thermostat_commands,
                                 thermostat_fix_ids)

    md, seed = scene["md"], scene["scene"]["seed"]
    kind = md["thermostat"]
    lines = thermostat_commands(kind, md["temperature"], md["damp"], seed)
    if rve.step == 0:
        lines = [initial_velocity_command(md["temperature"], seed)] + lines
    rve.command(lines)
    if rve.step == 0 and md["equilibration"]:
        rve.command(f"run {md['equilibration']} post no", where=f"{rve.where}, equilibration")
    p = rve.nktv2p

    def md_step(k):
        if kind in RESEEDED:  # a stream of its own per load step (load_step_seed)
            rve.command([f"unfix {i}" for i in thermostat_fix_ids(kind)]
                        + thermostat_commands(kind, md["temperature"], md["damp"], load_step_seed(seed, k)))
        s = rve.sample(md["relax_steps"], md["average_steps"], md["sample_every"])
        return {"sigma": s["sigma"][0] * p, "sigma_err": s["sigma_err"][0] * p, "P": s["P"][0] * p,
                "volume": s["volume"][0], "kinetic_energy": s["kinetic_energy"],
                "potential_energy": s["potential_energy"], "stationary": float(s["stationary"][0]),
                "relax_steps": md["relax_steps"] + md["average_steps"]}, None

    return md_step
