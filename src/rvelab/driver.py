"""Run a scene: build the RVE, then for each constraint (D, P, S) follow the load
path, relax or sample after every increment, and append the step to the HDF5
result file.

Each constraint runs on its own LAMMPS instance, one after the other. After
every completed load step the instance is written to a restart file
(``<out>.work/<C>-<k>.restart``) before the step is appended to the result
file, so ``resume=True`` continues every constraint from its last recorded
step with contacts, reference positions and F exactly as they were. SIGTERM
and Ctrl-C stop the run between LAMMPS commands and leave the file valid.
"""

import json
import signal
import time
import warnings
from pathlib import Path

import numpy as np

import rvelab
from rvelab.engine import commands, lammps_instance
from rvelab.errors import ContactLossWarning, RVEError, SetupError
from rvelab.library import output_array
from rvelab.loadpath import build_path
from rvelab.results import ResultFile

STYLE = {"D": "rve/linear", "P": "rve/periodic", "S": "rve/traction"}
STRESS_UNIT = {"lj": "lj pressure", "metal": "bar", "real": "atm", "si": "Pa"}


class Interrupted(RVEError):
    """The run was stopped by a signal; the result file holds the completed steps."""


def run_scene(scene, out, resume=False, progress=print):
    """Run ``scene`` (a :class:`rvelab.scene.Scene`) into the HDF5 file ``out``; returns ``out``."""
    out = Path(out)
    work = out.with_suffix(".work")
    if resume and not out.exists():
        raise SetupError(f"scene {scene.path}: --resume needs the result file {out}, which does not exist")
    work.mkdir(parents=True, exist_ok=True)
    data, frame, dim = _prepare_rve(scene, work, resume)
    path = np.concatenate([np.eye(3)[None], build_path(scene["load"], dim, scene.path, scene.resolve)])

    lmp = None
    previous = _install_signal_handlers()
    try:
        with ResultFile(out, _attributes(scene, dim), resume=resume) as res:
            for c in scene["constraints"]["run"]:
                done = res.rows(c) if resume else 0
                if done >= len(path):
                    progress(f"[{c}] all {len(path)} load steps done")
                    continue
                lmp = _instance(scene, c, data, frame, work, done)
                contact_rows = res.read(c, "frame_contacts", done) if done else None
                step_fn = _step_function(scene, lmp, c, frame, contact_rows)
                t_start = time.perf_counter()
                for k in range(done, len(path)):
                    t0 = time.perf_counter()
                    f = path[k]
                    commands(lmp, "fix_modify C F " + " ".join(repr(float(v)) for v in f.ravel()),
                             where=f"scene {scene.name}, {c}, load step {k}")
                    record, history = step_fn(k)
                    _check_finite(record, f"scene {scene.name}, constraint {c}, load step {k}")
                    record.update(F=f, wall_time=time.perf_counter() - t0)
                    restart = work / f"{c}-{k}.restart"
                    commands(lmp, f"write_restart {restart}", where=f"scene {scene.name}, {c}")
                    if history is not None:
                        res.put(f"{c}/relaxation/{k:05d}", history)
                    res.append(c, record)
                    old = work / f"{c}-{k - 1}.restart"
                    if old.exists():
                        old.unlink()
                    elapsed = time.perf_counter() - t_start
                    left = elapsed / (k + 1 - done) * (len(path) - k - 1)
                    progress(f"[{c}] load step {k}/{len(path) - 1} done  F11 {f[0, 0]:.4f} "
                             f"F12 {f[0, 1]:.4f} F13 {f[0, 2]:.4f}  sigma11 {record['sigma'][0, 0]:.6g}  "
                             f"relax {int(record['relax_steps'])}  ETA {_clock(left)}"
                             + (f"  frame particles that lost all contacts {int(record['frame_lost_contacts'])}"
                                if record.get("frame_lost_contacts") else ""))
                lmp.close()
                lmp = None
    except KeyboardInterrupt:
        raise Interrupted(f"scene {scene.name}: interrupted; {out} holds the completed load steps, "
                          f"continue with --resume") from None
    finally:
        if lmp is not None:
            lmp.close()
        _restore_signal_handlers(previous)
    return out


def _clock(seconds):
    m, s = divmod(int(seconds), 60)
    return f"{m}m{s:02d}s"


def _install_signal_handlers():
    def stop(signum, frame):
        raise KeyboardInterrupt

    return signal.signal(signal.SIGTERM, stop)


def _restore_signal_handlers(previous):
    signal.signal(signal.SIGTERM, previous)


def _attributes(scene, dim):
    import h5py

    return {
        "scene_name": scene.name,
        "scene": scene.text,
        "kind": scene.kind,
        "units": scene["scene"]["units"],
        "stress_unit": STRESS_UNIT.get(scene["scene"]["units"], scene["scene"]["units"]),
        "dimension": dim,
        "constraints": json.dumps(scene["constraints"]["run"]),
        "rvelab_version": rvelab.__version__,
        "lammps_version": _lammps_version(),
        "h5py_version": h5py.__version__,
    }


def _lammps_version():
    import importlib.metadata as md

    return md.version("lammps")


def _prepare_rve(scene, work, resume):
    """Data and frame file of the scene's RVE (built once, reused on resume)."""
    b = scene["build"]
    if b["data"]:
        data, frame = scene.resolve(b["data"]), scene.resolve(b["frame"])
        for f in (data, frame):
            if not f.is_file():
                raise SetupError(f"scene {scene.path}: [build] file {f} not found")
        from rvelab.frame import Frame

        return data, frame, Frame.read(frame).dimension
    data, frame, summary = work / "rve.data", work / "rve.frame", work / "summary.json"
    if resume and data.exists() and frame.exists() and summary.exists():
        return data, frame, json.loads(summary.read_text())["dimension"]
    rve = build_rve(scene)
    rve.write(work)
    return data, frame, rve.dimension


def build_rve(scene):
    from rvelab import build

    b, seed = scene["build"], scene["scene"]["seed"]
    if b["setup"]:
        if b["setup"] in build.GRANULAR:
            return build.granular_setup(b["setup"], seed=seed)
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
        packing = build.periodic_packing(b["particles"], tuple(b["radii"]), b["packing_fraction"],
                                         dimension=b["dimension"], seed=seed)
        return build.granular_rve(packing, shape=b["shape"], density=b["density"])
    if b["builder"] == "fcc_cube":
        return build.fcc_cube(b["cells"], b["lattice_constant"], mass=b["mass"])
    raise SetupError(f"scene {scene.path}: [build] builder must be granular or fcc_cube, got {b['builder']!r}")


def _instance(scene, c, data, frame, work, done):
    """A LAMMPS instance with the RVE, its interactions and the constraint fix.

    ``done`` > 0 continues from the restart file of load step ``done - 1``. A
    granular pair style and its contact history come back from the restart
    file (:func:`rvelab.models.granular_restart_commands`); ``eam/alloy``,
    ``morse`` and ``lj/cut`` are. An atomistic RVE is first relaxed free, and
    that cluster (with its frame re-referenced) is the configuration F = 1.
    """
    from rvelab.models import contact_commands, granular_restart_commands, potential_commands

    where = f"scene {scene.name}, {c}"
    sc, cons = scene["scene"], scene["constraints"]
    granular = scene.kind == "granular"
    lmp = lammps_instance()
    if done:
        restart = work / f"{c}-{done - 1}.restart"
        head = (granular_restart_commands(restart) if granular
                else [f"read_restart {restart}"] + potential_commands(scene["potential"], scene.path))
        if not granular:
            frame = work / f"reference-{c}.frame"
    else:
        d = _dimension(frame)
        head = [f"units {sc['units']}", f"dimension {d}",
                f"atom_style {'sphere' if granular else 'atomic'}", "atom_modify map array",
                f"boundary s s {'p' if d == 2 else 's'}", f"read_data {data}"]
        if granular:
            commands(lmp, head, where=where)
            head = contact_commands(scene["contact"], scene.path, _mean_radius(lmp))
        else:
            head += potential_commands(scene["potential"], scene.path)
    head += [f"timestep {sc['timestep']!r}", f"neighbor {0.1 if granular else 0.3} bin",
             "neigh_modify every 1 delay 0 check yes"]
    if not done and not granular:
        # the reference is the cluster relaxed free: D, P and S then start stress-free
        commands(lmp, head, where=where)
        head = [f"minimize 0 {float(scene['static']['ftol'] if scene.has('static') else 1e-8)!r} 5000 50000",
                "reset_timestep 0"]
        commands(lmp, head, where=f"{where}, free relaxation of the reference")
        frame = _relaxed_frame(lmp, frame, work / f"reference-{c}.frame")
        head = []
    fix = f"fix C all {STYLE[c]} frame {frame}"
    if cons[f"penalty_{c}"]:
        fix += " penalty " + " ".join(repr(float(v)) for v in cons[f"penalty_{c}"])
    if c == "D" and granular:
        fix += f" rotate {cons['rotate_D']}"
    if cons["inertia"]:
        fix += " inertia yes"
    head += [fix, "fix_modify C energy yes"]
    commands(lmp, head, where=where)

    tail = []
    if lmp.extract_setting("dimension") == 2:
        tail.append("fix rvelab_2d all enforce2d")
    if granular:
        tail += ["compute rvelab_contacts all contact/atom",
                 "compute rvelab_z all reduce ave c_rvelab_contacts",
                 "compute rvelab_pairs all pair/local dx dy dz cutoff radius"]
    every = scene["output"]["dump_every"] if scene.has("output") else 0
    if every:
        cols = "id type radius x y z vx vy vz" if granular else "id type x y z vx vy vz"
        tail += [f"dump rvelab_dump all custom {every} {work / f'{c}.lammpstrj'} {cols}",
                 "dump_modify rvelab_dump append yes"]
    commands(lmp, tail, where=where)
    return lmp


def _mean_radius(lmp):
    n = lmp.get_natoms()
    return float(np.ctypeslib.as_array(lmp.gather_atoms("radius", 1, 1), shape=(n,)).mean())


def _relaxed_frame(lmp, frame, path):
    """Frame file with area vectors and volume of the current (relaxed) positions."""
    from rvelab.builders.surface import rereferenced
    from rvelab.frame import Frame

    n = lmp.get_natoms()
    x = np.ctypeslib.as_array(lmp.gather_atoms("x", 1, 3), shape=(3 * n,)).reshape(n, 3)
    if lmp.extract_setting("world_rank") == 0:
        rereferenced(Frame.read(frame), x).write(path)
    return path


def _dimension(frame):
    from rvelab.frame import Frame

    return Frame.read(frame).dimension


ROSE_BINS = 18


def _load_plane(scene):
    """The plane of the rose diagram: the axes of the driven shear (1-2 by default)."""
    i, j = (c - 1 for c in scene["load"]["shear_component"])
    if scene["load"]["path"] == "triaxial_shear":
        i, j = 0, 2
    return i, j


def contact_fabric(lmp, plane):
    """Fabric tensor sum n (x) n / N_c of the contact normals, and their orientation
    histogram in ``plane`` (ROSE_BINS bins over [0, pi): a contact has no sign).
    Contacts are the pairs closer than the sum of their radii, on this rank."""
    from lammps import LMP_SIZE_ROWS, LMP_STYLE_LOCAL, LMP_TYPE_ARRAY

    n = lmp.extract_compute("rvelab_pairs", LMP_STYLE_LOCAL, LMP_SIZE_ROWS)
    if not n:
        return np.zeros((3, 3)), np.zeros(ROSE_BINS)
    d = np.array(lmp.numpy.extract_compute("rvelab_pairs", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY)).reshape(-1, 3)
    nrm = d / np.linalg.norm(d, axis=1, keepdims=True)
    fabric = nrm.T @ nrm / len(nrm)
    i, j = plane
    angle = np.mod(np.arctan2(nrm[:, j], nrm[:, i]), np.pi)
    rose, _ = np.histogram(angle, bins=ROSE_BINS, range=(0.0, np.pi))
    return fabric, rose.astype(float)


def _check_finite(record, where):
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


def _step_function(scene, lmp, c, frame=None, contact_history=None):
    """The relax-or-sample of one load step: k -> (record, relaxation history or None).

    ``frame`` (the frame file; granular) is used to count frame particles without
    contacts after each step; ``contact_history`` holds their contacts at the
    steps recorded before a resume.
    """
    nktv2p = lmp.extract_global("nktv2p")
    where = f"scene {scene.name}, {c}"

    def stresses(row):
        return row[:9].reshape(3, 3) * nktv2p, row[9:18].reshape(3, 3) * nktv2p

    if scene.kind == "granular":
        from rvelab.relax import QuasiStatic

        relax = QuasiStatic(scene["relax"], scene["scene"]["timestep"], scene["scene"]["seed"], where)
        relax.setup(lmp)

        plane = _load_plane(scene)
        from rvelab.contacts import FrameContacts
        from rvelab.frame import Frame

        contacts = FrameContacts(Frame.read(frame), c, history=contact_history) if frame else None

        def granular_step(k):
            r = relax.relax(lmp)
            row = output_array(lmp, "C")[0]
            sigma, pk1 = stresses(row)
            fabric, rose = contact_fabric(lmp, plane)
            record = {"sigma": sigma, "P": pk1, "volume": row[18], "residual": row[19],
                      "penalty_energy": row[21], "kinetic_energy": r.kinetic_energy,
                      "kinetic_energy_max": r.kinetic_energy_max, "converged": float(r.converged),
                      "potential_energy": lmp.get_thermo("pe"),
                      "coordination": lmp.extract_compute("rvelab_z", 0, 0),
                      "fabric": fabric, "rose": rose,
                      "relax_steps": r.steps}
            if contacts is not None:
                per_atom = contacts.counts(lmp)
                without, lost = contacts.update(per_atom)
                record.update(frame_contacts=per_atom, frame_without_contacts=without,
                              frame_lost_contacts=lost)
                if lost:
                    warnings.warn(contact_loss_message(scene.name, c, k, without, lost, contacts.particles),
                                  ContactLossWarning, stacklevel=2)
            return record, np.array(r.history, dtype=float).reshape(-1, 2)

        return granular_step

    if scene.has("static"):
        st = scene["static"]

        def static_step(k):
            n0 = lmp.extract_global("ntimestep")
            commands(lmp, f"minimize {float(st['etol'])!r} {float(st['ftol'])!r} {st['max_iterations']} "
                          f"{10 * st['max_iterations']}", where=f"{where}, load step {k}")
            row = output_array(lmp, "C")[0]
            sigma, pk1 = stresses(row)
            return {"sigma": sigma, "P": pk1, "volume": row[18], "residual": row[19],
                    "penalty_energy": row[21], "kinetic_energy": 0.0,
                    "potential_energy": lmp.get_thermo("pe"),
                    "relax_steps": lmp.extract_global("ntimestep") - n0}, None

        return static_step

    from rvelab.sampling import initial_velocity_command, sample_load_step, thermostat_commands

    md = scene["md"]
    seed = scene["scene"]["seed"]
    lines = thermostat_commands(md["thermostat"], md["temperature"], md["damp"], seed)
    if lmp.extract_global("ntimestep") == 0:
        lines = [initial_velocity_command(md["temperature"], seed)] + lines
    commands(lmp, lines, where=where)
    if lmp.extract_global("ntimestep") == 0 and md["equilibration"]:
        commands(lmp, f"run {md['equilibration']} post no", where=f"{where}, equilibration")

    def md_step(k):
        s = sample_load_step(lmp, "C", md["relax_steps"], md["average_steps"], md["sample_every"])
        return {"sigma": s["sigma"][0] * nktv2p, "sigma_err": s["sigma_err"][0] * nktv2p,
                "P": s["P"][0] * nktv2p, "volume": s["volume"][0],
                "kinetic_energy": s["kinetic_energy"], "potential_energy": s["potential_energy"],
                "stationary": float(s["stationary"][0]),
                "relax_steps": md["relax_steps"] + md["average_steps"]}, None

    return md_step
