"""Run a scene: build the RVE, then for each constraint (D, P, S) follow the load
path, relax or sample after every increment, and append the step to the HDF5
result file.

Each constraint runs on its own :class:`~rvelab.lammps_rve.LammpsRVE`, one
after the other (:func:`rvelab.scene_rve.scene_rve`); a load step is
:func:`rvelab.load_steps.load_step`. After every completed load step the
instance is written to a restart file (``<out>.work/<C>-<k>.restart``) before
the step is appended to the result file, so ``resume=True`` continues every
constraint from its last recorded step with contacts, reference positions and
F exactly as they were. A constraint refused at its setup leaves the reason in the file
(attribute ``refused_<C>``) and the constraints before it on disk. SIGTERM and Ctrl-C stop the run between LAMMPS
commands and leave the file valid (:func:`rvelab.lifecycle.run_lifecycle`).
"""

import time

import numpy as np

from rvelab.errors import SetupError
from rvelab.lifecycle import (STRESS_UNIT, Progress, record_resumed_scene, result_attributes,
                              run_lifecycle)
from rvelab.signals import check_interrupt
from rvelab.load_steps import check_finite, load_step
from rvelab.loadpath import path_from_rest
from rvelab.loadpath import check_increments as path_increments
from rvelab.notices import Notices
from rvelab.results import ResultFile
from rvelab.scene_rve import prepare_rve, restart_file, scene_rve


def run_scene(scene, out, resume=False, progress=print, allow_changes=False):
    """Run ``scene`` (a :class:`rvelab.scene.Scene`) into the HDF5 file ``out``; returns ``out``.

    ``resume`` continues every constraint from its last completed load step
    (the file must have been written by the same scene; ``allow_changes``
    accepts changes that cannot alter completed steps, :mod:`rvelab.resume_check`).
    """
    rve = None
    notices = Notices()
    with run_lifecycle(scene, out, resume, allow_changes=allow_changes) as paths:
        work = paths.work
        data, frame, dim = prepare_rve(scene, work, resume)
        path = path_from_rest(scene["load"], dim, scene.path, scene.resolve)
        check_increments(scene, path)
        units = scene["scene"]["units"]
        attrs = result_attributes(scene, units=units, stress_unit=STRESS_UNIT.get(units, units),
                                  dimension=dim, constraints=scene["constraints"]["run"])
        say = Progress(progress)
        try:
            res = ResultFile(paths.out, attrs, resume=resume)
            if resume:
                record_resumed_scene(res, scene, paths)
            for c in scene["constraints"]["run"]:
                done = res.rows(c) if resume else 0
                if done >= len(path):
                    say(f"[{c}] all {len(path)} load steps done")
                    continue
                if done and not restart_file(work, c, done - 1).exists():
                    raise SetupError(f"scene {scene.name}: --resume: {c} completed {done} load steps, but the "
                                     f"restart file {restart_file(work, c, done - 1)} of the last one is "
                                     f"missing; start the run anew without --resume")
                rve = _constraint_rve(scene, c, data, frame, work, done, res)
                contact_rows = res.read(c, "frame_contacts", done) if done else None
                step = load_step(scene, rve, c, frame, contact_rows, notices)
                say.start(done)
                for k in range(done, len(path)):
                    check_interrupt()
                    t0 = time.perf_counter()
                    f = path[k]
                    rve.set_F(f)
                    record, history = step(k)
                    check_finite(record, f"scene {scene.name}, constraint {c}, load step {k}")
                    record.update(F=f, wall_time=time.perf_counter() - t0)
                    rve.write_restart(restart_file(work, c, k))
                    config = record.pop("configuration", None)
                    with res.step():  # the step's rows, relaxation history and configuration, or nothing
                        if history is not None:
                            res.put(f"{c}/relaxation/{k:05d}", history)
                        for name, value in (config or {}).items():
                            res.put(f"{c}/configuration/{k:05d}/{name}", value)
                        res.append(c, record)
                    old = restart_file(work, c, k - 1)
                    if old.exists():
                        old.unlink()
                    lost = int(record.get("frame_lost_contacts", 0))
                    say(f"[{c}] load step {k}/{len(path) - 1} done  F11 {f[0, 0]:.4f} "
                        f"F12 {f[0, 1]:.4f} F13 {f[0, 2]:.4f}  sigma11 {record['sigma'][0, 0]:.6g}  "
                        f"relax {int(record['relax_steps'])}  ETA {say.eta(k, len(path))}"
                        + (f"  frame particles that lost all contacts {lost}" if lost else ""))
                rve.close()
                rve = None
        finally:
            if rve is not None:
                rve.close()
            for line in notices.summary():
                say(f"summary: {line}")
    return out


def _constraint_rve(scene, c, data, frame, work, done, res):
    """:func:`scene_rve` of constraint ``c``; a refusal (e.g. a penalty unstable at the time step) is
    kept in the result file as attribute ``refused_<c>`` beside the constraints already run, and
    cleared once the constraint is set up."""
    key = f"refused_{c}"
    try:
        rve = scene_rve(scene, c, data, frame, work, done)
    except SetupError as err:
        res.set_attrs({key: str(err)})
        raise
    if res.attrs.get(key):
        res.set_attrs({key: ""})
    return rve


def check_increments(scene, path):
    """Refuse a load path with a step no RVE can be driven through in one affine remap
    (:func:`rvelab.loadpath.check_increments`: principal stretches of every increment within 0.5 and 2)."""
    path_increments(path, scene["load"], scene.path, scene.resolve)
