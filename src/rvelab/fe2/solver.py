"""The FE² loop (thesis Boxes 10 and 11): macro dynamic relaxation, an RVE at every sampling point.

Per load step (A2) the prescribed displacements and loads are raised; then
every macro iteration sets F at all sampling points (A3.1), advances the RVEs
(A3.2), reads their first Piola-Kirchhoff stresses (A3.3), and makes one
dynamic-relaxation step (A5, A7), until E_kin / E_kin,max <= tol (A6). Two
coupling schemes:

* ``nested`` (the thesis): every RVE is relaxed to its own tolerance at every
  macro iteration (Box 11 inside Box 10);
* ``staggered``: each macro iteration advances the RVEs by ``micro_steps``
  steps only, so both scales relax together; the load step ends when the
  macro criterion holds and every RVE's E_kin / E_kin,max (the maximum over
  the load step) is below the micro tolerance as well.
* ``quasi-newton``: as staggered, but the macro scale has no dynamics: each
  iteration moves it by the elastically preconditioned residual with
  Anderson mixing (:mod:`rvelab.fe2.quasi_newton`), from a predictor; the
  macro criterion is |r| <= ``[macro] residual_tol`` |f_int|.

After every load step the step's record is appended to the result file and
the state is checkpointed there (:mod:`rvelab.fe2.checkpoint`), so ``resume``
continues from the last completed load step. A load step can take hours: a
SIGTERM or Ctrl-C stops it at the next macro iteration after checkpointing
the iteration it reached (as ``[output] checkpoint_iterations`` does every so
many iterations), and ``resume`` continues the load step from there; a second
signal stops the run at once.
"""

import time

import numpy as np

from rvelab.engine import default_communicator
from rvelab.errors import RVEError, SetupError
from rvelab.extras import require
from rvelab.fe2 import checkpoint as checkpoints
from rvelab.fe2 import microstructure
from rvelab.fe2.comm import self_communicator, world
from rvelab.fe2.dynamic_relaxation import DynamicRelaxation, StableStep
from rvelab.fe2.farm import MicroSettings, RVEFarm, legacy_groups
from rvelab.fe2.floor import RelaxationFloor
from rvelab.fe2.macro_state import MacroState
from rvelab.fe2.macro_update import DynamicRelaxationUpdate, QuasiNewtonUpdate
from rvelab.fe2.path_floor import path_cap, rve_path_floor
from rvelab.fe2.problems import make_problem
from rvelab.fe2.quasi_newton import QuasiNewton, elastic_stiffness, moduli_from_tangent
from rvelab.fe2.scene import micro_steps
from rvelab.fe2.step_record import GROUP, StepWork, step_line, step_record
from rvelab.fe2.tangent import ContactLaw
from rvelab.lifecycle import Interrupted, record_resumed_scene, result_attributes, run_lifecycle
from rvelab.signals import deferred_interrupts, interrupt_pending


def micro_settings(scene, mean_radius):
    from rvelab.models import contact_commands

    m = scene["micro"]
    weak = ()
    if m["weak_friction_angle"] > 0:  # the band's RVEs: the same law with less friction
        weak = contact_commands(dict(scene["contact"], friction_angle=m["weak_friction_angle"]), scene.path,
                                mean_radius)
    c = scene["contact"]
    return MicroSettings(timestep=float(scene["scene"]["timestep"]), alpha=float(m["alpha"]), tol=float(m["tol"]),
                         chunk=int(m["chunk"]), max_steps=int(m["max_steps"]),
                         contact=contact_commands(c, scene.path, mean_radius),
                         penalty=tuple(m["penalty"]), skin=float(m["skin"]), weak_contact=weak,
                         law=contact_law(c), weak_law=contact_law(c, m["weak_friction_angle"]) if weak else None)


def contact_law(contact, friction_angle=None):
    """The :class:`rvelab.fe2.tangent.ContactLaw` of a ``[contact]`` section, or None for a law without a
    contact tangent (only the thesis's law under ``measure depth`` has one)."""
    if contact["model"] != "ellipse" or contact["measure"] != "depth":
        return None
    angle = contact["friction_angle"] if friction_angle is None else friction_angle
    return ContactLaw(kn=float(contact["normal_stiffness"]), kt=float(contact["tangential_stiffness"]),
                      mu=float(np.tan(np.radians(angle))), hardening=float(contact["hardening"]))


def reference_path_cap(scene, ref):
    """The path floor's cap of the run (:func:`rvelab.fe2.path_floor.path_cap`) from the reference RVE."""
    return path_cap(float(scene["coupling"]["strain_rate"]), float(scene["scene"]["timestep"]),
                    2.0 * float(np.mean(ref.rve.radii)), float(ref.rve.density), microstructure.mean_pressure(ref.P0))


def weak_band_classes(mesh, band):
    """1 for the sampling points of the elements whose centroid lies within ``band`` = [x0, y0, angle_deg,
    half_width] of its line, 0 for the others (all 0 without a band)."""
    classes = np.zeros(mesh.npoints, dtype=int)
    if not band:
        return classes
    centroids = mesh.mesh.p[:, mesh.mesh.t].mean(axis=1).T  # (nelems, 2)
    classes[np.repeat(near_band(centroids, band), mesh.per_element)] = 1
    return classes


def near_band(points, band):
    """Which of ``points`` (n, 2) lie within ``band`` = [x0, y0, angle_deg, half_width] of its line."""
    x0, y0, angle, half = (float(v) for v in band)
    t = np.radians(angle)
    points = np.asarray(points, dtype=float)
    return np.abs(-(points[:, 0] - x0) * np.sin(t) + (points[:, 1] - y0) * np.cos(t)) <= half


def run_fe2(scene, out, resume=False, progress=print, comm=None, allow_changes=False):
    """Run the FE² scene ``scene`` into the HDF5 file ``out``; returns ``out``.

    Under MPI, an error on one rank ends every rank (MPI_Abort) after the rank
    has said what went wrong, instead of leaving the others waiting in a
    collective call; the result file holds the completed load steps.
    """
    require("skfem", "FE² (scikit-fem)", "fe2")  # before any folder, mesh or RVE
    threadpoolctl = require("threadpoolctl", "FE² (one BLAS thread)", "fe2")
    # numpy's BLAS on one thread whatever was imported first: the frictional RVEs amplify the round-off
    # a thread count changes (a 2-thread pinv put 6.3.1-square-quick's load step 2 on another path)
    with threadpoolctl.threadpool_limits(limits=1, user_api="blas"):
        return _run_fe2(scene, out, resume, progress, comm, allow_changes)


def _run_fe2(scene, out, resume, progress, comm, allow_changes):
    comm = comm or world()
    say = progress if comm.rank == 0 else (lambda *a, **k: None)
    run = None
    try:
        with run_lifecycle(scene, out, resume, rank=comm.rank, barrier=comm.barrier,
                           allow_changes=allow_changes) as paths:
            try:
                run = FE2Run(scene, paths.out, paths.work, comm, resume, say, paths)
                run.run()
            finally:
                if run is not None:
                    run.close()
    except MacroStop:  # every rank stops alike: none is left waiting
        raise
    except Exception as err:
        if not (isinstance(err, Interrupted) and run is not None and run.stopped_together):
            abort_others(comm, err)
        raise
    return out


class MacroStop(RVEError):
    """The run cannot go on with this scene (an RVE came apart, an element collapsed); every rank sees it
    alike, from replicated data, and the result file records it (attribute ``stopped``)."""


def abort_others(comm, err):
    """On several ranks: say which rank failed and why, then end all ranks (no rank left waiting)."""
    if comm.size <= 1:
        return
    import sys

    print(f"rvelab: rank {comm.rank} of {comm.size}: {err}; ending every rank", file=sys.stderr, flush=True)
    comm.Abort(1)


class FE2Run:
    """One FE² run: the macro problem, the RVE farm and the result file, stepped through the load steps.

    The macro iteration's state is a :class:`rvelab.fe2.macro_state.MacroState`, which the scheme's
    strategy (:mod:`rvelab.fe2.macro_update`) changes together with the farm; each load step's row
    is built by :mod:`rvelab.fe2.step_record`.
    """

    def __init__(self, scene, out, work, comm, resume, say, paths=None):
        self.scene, self.out, self.work, self.comm, self.say = scene, out, work, comm, say
        m, c = scene["macro"], scene["coupling"]
        self.macro, self.scheme = m, c["scheme"]
        self.problem = make_problem(m)
        mesh = self.mesh = self.problem.mesh
        mass = mesh.lumped_mass(m["density"])
        self.free = np.setdiff1d(np.arange(mesh.ndofs), self.problem.prescribed)
        self.stable = StableStep(mesh, mass, self.free)
        self.dr = DynamicRelaxation(mass, self.free, m["alpha0"], m["dt_max"], m["damping"], self.stable)
        self.res = None
        self.farm = None
        self.trace = 0  # print the relaxation every so many macro iterations (0: quiet)
        self.stopped_together = False  # every rank stopped at one safe point (a signal, checkpointed)

        checkpoint = self._read_checkpoint() if resume else None
        ref = self._reference(resume)
        self.stable.modulus = ref.modulus
        self.micro = micro_settings(scene, float(np.mean(ref.rve.radii)))
        self.cap = reference_path_cap(scene, ref)
        self.update = self._strategy(ref)
        per = scene["micro"]["rves_per_instance"]
        sizes = None if checkpoint is None else checkpoint["group_sizes"] or legacy_groups(mesh.npoints, per)
        self.classes = weak_band_classes(mesh, m["weak_band"])
        #: the state inside the load step a resume continues (rvelab.fe2.checkpoint.InStep), else None
        self.in_step = None if checkpoint is None else checkpoint["in_step"]
        blobs = None if checkpoint is None else (self.in_step.blobs if self.in_step else checkpoint["blobs"])
        self.farm = RVEFarm(ref.rve, mesh.npoints, self.micro, work, comm, per, restart=blobs,
                            group_sizes=sizes, classes=self.classes)
        if checkpoint is not None:  # the F the instances' restart files hold, where the next ramp starts
            self.farm.set_F(self.in_step.farm_F if self.in_step else checkpoint["F"])
        self.checkpoint_every = int(scene["output"]["checkpoint_iterations"])
        self.radii = np.asarray(ref.rve.radii)
        self.floor = None
        if c["measure_floor"]:  # from this rank's instances at the start of the current load step
            start = None if checkpoint is None else {g: checkpoint["blobs"][g] for g in self.farm.mine}
            self.floor = RelaxationFloor(ref.rve, self.micro, work, comm, per, mesh.npoints, self.classes, start)
        self.snapshots = self._snapshot_points(scene["output"]["rve_snapshots"])
        if comm.rank == 0:
            from rvelab.results import ResultFile

            self.res = ResultFile(out, self._attributes(ref), resume=resume)
            if resume:
                self.res.truncate(GROUP, checkpoint["step"] + 1)
                if "stopped" in self.res.attrs:  # going on: what stopped it last time is not the end any more
                    with self.res.step() as h5:
                        del h5.attrs["stopped"]
                if paths is not None:
                    record_resumed_scene(self.res, scene, paths)
            else:
                with self.res.step():
                    self._write_static(ref)
        if checkpoint is None:
            self.state = MacroState(self.dr.initial_state(mesh.ndofs))
            self.first = 0
        else:
            self.state = MacroState(checkpoint["state"], F_last=checkpoint["F"], P_last=checkpoint["P"])
            self.state.begin_step()
            self.stable.modulus = checkpoint["modulus"]
            self.first = checkpoint["step"] + 1
            if self.in_step is not None:
                self._restore_in_step(self.in_step)

    def _strategy(self, ref):
        """The macro update of the scene's coupling scheme (:mod:`rvelab.fe2.macro_update`)."""
        c, steps = self.scene["coupling"], micro_steps(self.scene)
        if self.scheme != "quasi-newton":
            return DynamicRelaxationUpdate(self.problem, self.dr, self.stable, self.macro,
                                           nested=self.scheme == "nested", micro_steps=steps, name=self.scene.name)
        lam, mu = moduli_from_tangent(ref.tangent or reference_tangent_missing(self.scene))
        qn = QuasiNewton(elastic_stiffness(self.mesh, lam, mu), self.free, self.problem.prescribed,
                         c["anderson_depth"])
        per_rve = c["micro_work"] == "per-rve"
        if per_rve and not (c["strain_rate"] > 0 or self.cap.cap > 0):
            raise SetupError(f"scene {self.scene.path}: [coupling] micro_work = \"per-rve\" steps every RVE at "
                             f"a cap, and there is none: no [coupling] strain_rate and {self.cap.source}")
        return QuasiNewtonUpdate(self.problem, self.mesh, qn, c["micro_steps"] if per_rve else steps,
                                 c["strain_rate"], c["ramp_steps"], preconditioner=c["preconditioner"],
                                 moduli=(lam, mu), micro_work=c["micro_work"], cap=self.cap.cap,
                                 settle_tol=c["settle_tol"], micro_tol=self.micro.tol, settle_from=c["settle_from"],
                                 residual_tol=self.macro["residual_tol"])

    @property
    def qn(self):
        """The quasi-Newton iteration (its secants are checkpointed), or None for the other schemes."""
        return getattr(self.update, "qn", None)

    # -- setup ----------------------------------------------------------------------
    def _reference(self, resume):
        """The jammed reference RVE, made (or, resuming, read) on rank 0 and sent to all."""
        ref = None
        if self.comm.rank == 0:
            # rank 0 builds alone: its LAMMPS instances must not wait for the other ranks
            with default_communicator(self_communicator(self.comm)):
                ref = self._build_reference(resume)
        return self.comm.bcast(ref, root=0)

    def _build_reference(self, resume):
        from rvelab.scene_rve import build_rve

        if resume and (self.work / "reference.pickle").exists():
            return microstructure.load(self.work)
        rve = build_rve(self.scene)
        if rve.dimension != 2 or rve.radii is None:
            raise SetupError(f"scene {self.scene.path}: the FE² RVE must be 2D granular (discs or ellipses)")
        grains = "ellipses" if rve.semi_axes is not None else "discs"
        mi = self.scene["micro"]
        how = f"to the mean pressure {mi['jam_pressure']}" if mi["jam_pressure"] > 0 else f"jam strain {mi['jam_strain']}"
        self.say(f"[fe2] jamming the reference RVE ({rve.natoms} {grains}, {how})")
        settings = micro_settings(self.scene, float(np.mean(rve.radii)))
        ref = microstructure.jammed_reference(rve, settings, mi["jam_strain"], self.work / "reference",
                                              jam_pressure=mi["jam_pressure"])
        if mi["jam_pressure"] > 0:
            self.say(f"[fe2] jam strain {ref.rve.info['jam_strain']:.6g} gives the mean pressure "
                     f"{microstructure.mean_pressure(ref.P0):.6g}")
        microstructure.save(ref, self.work)
        return ref

    def _snapshot_points(self, n):
        """Sampling points whose RVEs are stored every step: near the quarter points of the mesh."""
        if n <= 0:
            return np.array([], dtype=int)
        X = self.mesh.sampling_points()
        W, H = self.macro["width"], self.macro["height"]
        targets = [(0.25 * W, 0.75 * H), (0.75 * W, 0.75 * H), (0.25 * W, 0.25 * H), (0.75 * W, 0.25 * H),
                   (0.5 * W, 0.5 * H)]
        picks = []
        for t in targets:
            for k in np.argsort(np.linalg.norm(X - np.asarray(t), axis=1)):
                if k not in picks:
                    picks.append(int(k))
                    break
        return np.array(picks[:n], dtype=int)

    def _attributes(self, ref):
        return result_attributes(
            self.scene, units="lj", stress_unit="lj force/length (2D)", dimension=2, scheme=self.scheme,
            problem=self.macro["problem"], element=self.macro["element"], ranks=self.comm.size,
            rves_per_instance=self.scene["micro"]["rves_per_instance"], rve_particles=ref.rve.natoms,
            rve_modulus_estimate=ref.modulus, path_floor_cap=self.cap.cap, path_floor_cap_source=self.cap.source)

    def _write_static(self, ref):
        m = self.mesh
        self.res.put("mesh/vertices", m.mesh.p.T)
        self.res.put("mesh/triangles", m.mesh.t.T)
        self.res.put("mesh/sampling_points", m.sampling_points())
        self.res.put("mesh/sampling_weights", m.weights)
        self.res.put("mesh/weak", self.classes)  # 1: the sampling points of the weak band's elements
        self.res.put("rve/radii", ref.rve.radii)
        self.res.put("rve/reference_positions", np.asarray(ref.rve.positions)[:, :2])
        self.res.put("rve/snapshot_points", self.snapshots)

    # -- the loop -------------------------------------------------------------------
    def run(self):
        if self.first == 0:
            t0, self.cpu0 = time.perf_counter(), time.process_time()
            self.farm.set_F(np.broadcast_to(np.eye(3), (self.mesh.npoints, 3, 3)))
            steps, ok = self.farm.relax()
            self.state.observe(self.mesh.deformation_gradients(self.state.dr.d), self.farm.first_piola())
            self.state.begin_step()  # load step 0 starts and ends at F = 1: a path floor of 0
            fint = self.mesh.internal_force(self.state.P_last)
            self._finish_step(0, fint, iterations=0, micro=steps, converged=ok, t0=t0, ratio=0.0)
            self.first = 1
        try:
            with deferred_interrupts():  # a signal stops a load step at its next macro iteration, kept
                for k in range(self.first, self.problem.steps + 1):
                    self._load_step(k)
        except MacroStop as err:  # an RVE came apart, an element collapsed: the file says why the run ended
            if self.res is not None:
                self.res.set_attrs({"stopped": str(err)})
            self.comm.barrier()  # no rank exits (and has mpiexec end the others) before it is written
            raise

    def _macro_F(self, k, it):
        """F at every sampling point from the current displacements."""
        F = self.mesh.deformation_gradients(self.state.dr.d)
        check_deformation(F, self.mesh.per_element,
                          f"scene {self.scene.name}, load step {k}, macro iteration {it}", self.farm.min_det)
        return F

    def _internal_force(self, k, it, F):
        """f_int from the RVEs' stresses under ``F`` (kept as the last F and P)."""
        P = self.farm.first_piola()
        self.state.observe(F, P)
        fint = self.mesh.internal_force(P)
        if not np.all(np.isfinite(fint)):
            raise RVEError(f"scene {self.scene.name}: load step {k}, macro iteration {it}: "
                           f"an RVE returned a non-finite stress")
        return fint

    def _residual_ratio(self, r, fint):
        """|r| over the free dofs against |f_int|: the equilibrium a load step must reach."""
        return float(np.linalg.norm(r[self.free]) / max(np.linalg.norm(fint), np.finfo(float).tiny))

    def _micro_check(self, micro_max):
        """Every RVE's E_kin against the largest any RVE had in this load step (an RVE the step
        barely excited has nothing to relax); returns (ok, updated maxima, the ratio)."""
        ke = self.farm.kinetic_energies()
        micro_max = np.maximum(micro_max, ke)
        top = micro_max.max()
        ratio = float(ke.max() / top) if top > 0 else 0.0
        return ratio <= self.micro.tol, micro_max, ratio

    def _load_step(self, k):
        """Load step ``k``: the scheme's start, then iterations until equilibrium (rvelab.fe2.macro_update);
        or, resumed inside it, the iterations from the one its checkpoint reached."""
        m, upd, state = self.macro, self.update, self.state
        fext = self.problem.external(k)
        if self.in_step is None:
            state.begin_step()
            upd.start(k, state, fext, self.farm)
            tally, first = checkpoints.StepTally(micro_max=np.zeros(self.mesh.npoints)), 1
        else:  # restored in __init__ (_restore_in_step)
            tally, first, self.in_step = self.in_step.tally, self.in_step.iteration, None
        t0, self.cpu0 = time.perf_counter() - tally.wall, time.process_time() - tally.cpu
        converged = False
        for it in range(first, m["max_iterations"] + 1):
            self._safe_point(k, it, tally, t0, first)
            F = self._macro_F(k, it)
            tally.micro += upd.advance(F, self.farm, tally)
            fint = self._internal_force(k, it, F)
            r = fext - fint
            residual = self._residual_ratio(r, fint)
            settled, tally.ratio = upd.measure(k, it, state, r, residual)
            if upd.micro_check:
                tally.micro_ok, tally.micro_max, tally.micro_ratio = self._micro_check(tally.micro_max)
            # a state already in equilibrium moves at round-off level (a patch test)
            at_rest = np.max(np.abs(r[self.free]), initial=0.0) <= 1e-12 * np.max(np.abs(fint))
            if self.trace and it % self.trace == 0:
                self.say(f"  it {it}: {upd.describe(state, tally.ratio, r)}  micro {tally.micro_ratio:.3e}")
            # a small kinetic energy alone is not equilibrium: a heavily damped mesh on RVEs that
            # lag behind creeps with little of it (the thesis's 6.3.1 data: 15-85 % residual)
            if (settled and residual <= m["residual_tol"] or at_rest) and tally.micro_ok:
                converged = True
                break
            upd.move(state, r)
        upd.finish(state)
        self._finish_step(k, fint, iterations=it, micro=tally.micro, converged=converged, t0=t0,
                          ratio=tally.ratio)

    # -- inside a load step -----------------------------------------------------------
    def _safe_point(self, k, it, tally, t0, first):
        """Before macro iteration ``it`` of load step ``k``: on a stop signal (any rank's), checkpoint
        the step here and stop; every ``checkpoint_iterations`` iterations, checkpoint it and go on
        (not at ``first``, the iteration this run took the step up at: nothing is new there)."""
        stop = self.comm.allreduce(int(interrupt_pending())) > 0
        due = self.checkpoint_every > 0 and it > first and (it - 1) % self.checkpoint_every == 0
        if not (stop or due):
            return
        tally.wall = time.perf_counter() - t0
        tally.cpu = time.process_time() - self.cpu0
        self._write_in_step(k, it, tally)
        if stop:
            self.stopped_together = True
            self.comm.barrier()  # no rank exits (and has mpiexec end the others) before it is written
            self.say(f"[fe2] stopped in load step {k} before macro iteration {it}; its state is checkpointed "
                     f"in {self.out}, --resume continues the step from there")
            raise KeyboardInterrupt

    def _write_in_step(self, k, it, tally):
        blobs = self.farm.restart_blobs()  # every instance's next run is a full setup, as after a resume
        cpu = self.comm.gather(tally.cpu, root=0)
        if self.comm.rank != 0:
            return
        history = self.qn.history if self.qn is not None else []
        s = self.state
        ck = checkpoints.InStep(step=k, iteration=it, state=s.dr, farm_F=self.farm.F, F_last=s.F_last,
                                P_last=s.P_last, tally=tally, history=history, cpu=cpu, blobs=blobs,
                                tangents=getattr(self.update, "tangents", None))
        with self.res.step() as h5:
            checkpoints.write_in_step(h5, ck)

    def _restore_in_step(self, ck):
        """The macro state of an in-step checkpoint (the farm was built from its restart files)."""
        if ck.step != self.first:
            raise SetupError(f"--resume: {self.out}: the checkpoint inside load step {ck.step} does not follow "
                             f"the one of load step {self.first - 1}")
        self.state.dr, self.state.F_last, self.state.P_last = ck.state, ck.F_last, ck.P_last
        if self.qn is not None:
            self.qn.history = list(ck.history)
        if ck.tangents is not None:  # the load step's preconditioner, from the state it started at
            self.update.use_tangents(ck.tangents)
        # this rank's CPU seconds before the stop (a rank that did not exist then starts at 0)
        ck.tally.cpu = float(ck.cpu[self.comm.rank]) if self.comm.rank < len(ck.cpu) else 0.0

    def _finish_step(self, k, fint, iterations, micro, converged, t0, ratio):
        s = self.state
        measures = self.problem.measures(k, s.dr.d, fint)
        report = self.farm.step_report(self.snapshots)
        mine, blobs = self.farm.checkpoint_blobs()
        floor = None if self.floor is None else self.floor.measure(k, s.F_last, [len(g) for g in self.farm.groups],
                                                                     mine)
        # CPU seconds of every rank in this load step: a rank that waits asleep uses less than the wall time
        cpu = self.comm.gather(time.process_time() - self.cpu0, root=0)
        if self.comm.rank == 0:
            work = StepWork(iterations=iterations, micro=micro, converged=converged, ratio=ratio,
                            wall=time.perf_counter() - t0, cpu=cpu)
            record = step_record(s, measures, report, work, self.radii,
                                 rve_path_floor(s.F_start, s.F_last, self.cap.cap), floor)
            with self.res.step() as h5:  # the step's record and its checkpoint, or neither
                self.res.append(GROUP, record)
                self._write_checkpoint(h5, k, blobs)
            self.say(step_line(k, self.problem.steps, record))
        check_rves_together(report.outside, self.farm.natoms, self.scene["micro"]["max_outside"], self.farm.F,
                            self.mesh.per_element, f"scene {self.scene.name}, load step {k}")

    # -- checkpoints ----------------------------------------------------------------
    def _write_checkpoint(self, h5, k, blobs):
        """The state after load step ``k`` into ``h5`` (the open step of the result file)."""
        s = self.state
        checkpoints.write_step(h5, k, s.dr, s.F_last, s.P_last, self.stable.modulus,
                               [len(grp) for grp in self.farm.groups], blobs)

    def _read_checkpoint(self):
        ck = checkpoints.read(self.out) if self.comm.rank == 0 else None
        return self.comm.bcast(ck, root=0)

    def close(self):
        if self.farm is not None:
            self.farm.close()
        if self.res is not None:
            self.res.close()


def reference_tangent_missing(scene):
    raise SetupError(f"scene {scene.path}: the saved reference RVE predates the quasi-newton scheme (it has no "
                     f"probed moduli); start the run anew, or resume it with [coupling] scheme = \"staggered\"")


def check_deformation(F, per_element, where, min_det):
    """Stop before an RVE is handed an F the fixes refuse (det F < ``min_det``): name the element and its det F.

    A macro element this distorted means the relaxation ran away or the material
    localised into one element; the result file keeps the completed load steps.
    """
    det = np.linalg.det(F)
    q = int(np.argmin(det))
    if det[q] < min_det:
        raise MacroStop(f"{where}: the macro deformation inverted or collapsed element {q // per_element} "
                       f"(sampling point {q}: det F = {det[q]:.3g} < {min_det:g}, F11 F12 F21 F22 = "
                       f"{F[q, 0, 0]:.4g} {F[q, 0, 1]:.4g} {F[q, 1, 0]:.4g} {F[q, 1, 1]:.4g}); "
                       f"the completed load steps are in the result file. Try smaller load steps "
                       f"([macro] load_steps) or a smaller [macro] dt_max")


def check_rves_together(outside, natoms, max_outside, F, per_element, where):
    """Stop once an RVE has come apart (more than ``max_outside`` of its particles outside
    its frame box, :meth:`RVEFarm.outside`): its stress no longer describes the material.

    This is where a localised macro deformation ends what a framed RVE can follow;
    the load step that showed it is already in the result file.
    """
    frac = np.asarray(outside) / natoms
    q = int(np.argmax(frac))
    if frac[q] > max_outside:
        f = F[q, :2, :2].ravel()
        raise MacroStop(f"{where}: the RVE at sampling point {q} (element {q // per_element}) has come "
                       f"apart: {int(outside[q])} of its {natoms} particles lie outside its frame box "
                       f"(more than [micro] max_outside = {max_outside:g} of them), under F11 F12 F21 F22 "
                       f"= {f[0]:.4g} {f[1]:.4g} {f[2]:.4g} {f[3]:.4g}. The macro deformation has "
                       f"localised beyond what a framed RVE can follow; this load step and the ones "
                       f"before it are in the result file (dataset rve_outside counts every RVE)")


def summary(path):
    """Totals of an FE² result file: load steps, micro steps, wall time."""
    import h5py

    with h5py.File(path, "r") as h5:
        g = h5[GROUP]
        return {"load_steps": int(g["F"].shape[0]), "micro_steps": int(np.sum(g["micro_steps"][()])),
                "macro_iterations": int(np.sum(g["macro_iterations"][()])),
                "wall_time": float(np.sum(g["wall_time"][()])), "scheme": h5.attrs["scheme"],
                "converged": bool(np.all(g["converged"][()] > 0))}
