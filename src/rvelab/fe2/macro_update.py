"""How the macro scale moves within a load step: one strategy per coupling scheme.

The load-step loop (:meth:`rvelab.fe2.solver.FE2Run._load_step`) is the same
for every scheme: F at the sampling points, the RVEs advanced, their stresses
into f_int, the residual r = f_ext - f_int, the checks, the next
displacements. A strategy says where the step starts, how the RVEs are
advanced, what ends it besides |r| <= ``residual_tol`` |f_int|, and how the
mesh moves:

* :class:`DynamicRelaxationUpdate` (``nested``, ``staggered``): the thesis's
  dynamic relaxation (6.10-6.18); its kinetic energy ratio must fall below
  ``[macro] tol`` after ``min_iterations``; the mesh moves as the ratio is
  measured (the velocity update is the measurement);
* :class:`QuasiNewtonUpdate` (``quasi-newton``): an elastic predictor, then the
  preconditioned residual with Anderson mixing (:mod:`rvelab.fe2.quasi_newton`);
  the mesh moves after the checks, and not once the step has converged.

A strategy is given what it works with when it is made (the problem, the
relaxation or the preconditioner, the settings) and, at every call, the
explicit :class:`rvelab.fe2.macro_state.MacroState` and the RVE farm; it sees
nothing else of the run.
"""

import warnings

import numpy as np

from rvelab.errors import RVEError

#: under ``settle_from``, iterations without a new low of the unsettled |r|/|f_int| before the RVEs settle:
#: the residual then stays at the noise of stresses read as the ramps leave them
STALL_ITERATIONS = 20
#: no quasi-newton iteration takes a sampling point's area (det F) below this part of what it was
KEEP_AREA = 0.5


class DynamicRelaxationUpdate:
    """``nested`` and ``staggered``: the thesis's dynamic relaxation of the mesh.

    Parameters
    ----------
    problem : the macro problem (:mod:`rvelab.fe2.problems`)
    dr : :class:`rvelab.fe2.dynamic_relaxation.DynamicRelaxation`
    stable : :class:`rvelab.fe2.dynamic_relaxation.StableStep`, told the secant seen by every load step
    macro : the scene's ``[macro]`` section (min_iterations, tol, dt_max)
    nested : relax every RVE at every iteration (else advance it by ``micro_steps``)
    micro_steps : micro steps per iteration of the staggered scheme
    name : the scene's name, for messages
    """

    def __init__(self, problem, dr, stable, macro, nested, micro_steps, name):
        self.problem, self.dr, self.stable, self.macro = problem, dr, stable, macro
        self.nested, self.micro_steps, self.name = bool(nested), int(micro_steps), name
        self.micro_check = not self.nested  # nested: every RVE is relaxed each iteration

    def start(self, k, state, fext, farm):
        """Load step ``k``: the problem's guess, the prescribed values, the mesh at rest."""
        p, s = self.problem, state.dr
        s.d = p.guess(k, s.d).copy()
        s.d[p.prescribed] = p.values(k)
        s.v[p.prescribed] = 0.0
        s.kinetic_max, s.d_prev, s.r_prev = 0.0, None, None

    def advance(self, F, farm, tally):
        """Hand ``F`` to the RVEs of ``farm`` and advance them; returns the micro steps done."""
        farm.set_F(F)
        if self.nested:
            steps, _ = farm.relax()  # an RVE at max_steps still returns its stress
            return steps
        return farm.advance(self.micro_steps)

    def measure(self, k, it, state, residual, residual_ratio):
        """(settled, ratio): the macro kinetic energy after the update the residual drives."""
        s, m = state.dr, self.macro
        ek = self.dr.update(s, residual)
        s.kinetic_max = max(s.kinetic_max, ek)
        ratio = ek / s.kinetic_max if s.kinetic_max > 0 else 0.0
        if not np.isfinite(ek) or (s.kinetic_max > 0 and ek > 1e12 * s.kinetic_max):
            raise RVEError(f"scene {self.name}: the macro relaxation diverged at load step {k} "
                           f"(E_kin = {ek:.3g}); lower [macro] dt_max ({m['dt_max']}) or raise density")
        return it >= m["min_iterations"] and ratio <= m["tol"], ratio

    def move(self, state, residual):
        """Nothing: :meth:`measure` moved the mesh."""

    def finish(self, state):
        """The secant of the converged step bounds the next steps' macro time step."""
        # the tangent seen between relaxed states bounds the next steps (within a load
        # step the RVEs' stresses carry their own dynamics, no tangent)
        self.stable.observe(state.P_last - state.P_start, state.F_last - state.F_start)

    def describe(self, state, ratio, residual):
        """One line on the iteration, for tracing."""
        s = state.dr
        return (f"E_kin/E_max {ratio:.3e}  alpha {s.alpha:.3g}  dt {s.dt:.3g}  "
                f"|r| {np.max(np.abs(residual[self.dr.free]), initial=0.0):.3g}")


class QuasiNewtonUpdate:
    """``quasi-newton``: a predictor, then the preconditioned residual with Anderson mixing.

    Parameters
    ----------
    problem : the macro problem (:mod:`rvelab.fe2.problems`)
    mesh : :class:`rvelab.fe2.mesh.MacroMesh` (f_int of the converged state, for the predictor)
    qn : :class:`rvelab.fe2.quasi_newton.QuasiNewton`
    micro_steps : the fewest micro steps per iteration (``uniform``); under ``per-rve`` the fewest of an
        RVE that moves (0: what its move needs at the cap)
    strain_rate : the largest change of an RVE's F per micro step (0: micro_steps alone; ``per-rve``
        takes ``cap`` then)
    ramp_steps : the RVEs' F moves to its new value in runs of this many steps
    preconditioner : ``elastic`` (the isotropic K0 of the reference's probes, ``qn``'s own) or ``tangent``
        (the RVEs' contact tangents at the start of every load step, :mod:`rvelab.fe2.tangent_stiffness`)
    moduli : (λ, μ) of the reference's probes, whose isotropic tangent regularises the contact tangents
    micro_work : ``uniform`` (every RVE steps as far as the one that moves most) or ``per-rve`` (every
        RVE as far as its own F moves at the cap, then those that moved relaxed to ``settle_tol``)
    cap : the cap of ``per-rve`` without a ``strain_rate`` (the path floor's, :mod:`rvelab.fe2.path_floor`)
    settle_tol : under ``per-rve``, after its ramp an RVE that moved (or still settles) relaxes until its
        kinetic energy is at most this part of the largest any RVE had in the load step (0: no settling)
    settle_from : under ``per-rve``, the RVEs settle only from the first iteration of a load step whose
        |r|/|f_int| is at most this on, or from the first after :data:`STALL_ITERATIONS` without a new low
        (0: from the first iteration); before, their stresses are read as the ramps leave them, which is
        enough to bring the mesh near equilibrium and costs only the ramps
    micro_tol : the micro tolerance ([micro] tol)
    residual_tol : the macro tolerance ([macro] residual_tol): after an iteration that reached it, every RVE
        settles to ``micro_tol`` (the check every load step's end needs) before its stress is read
    """

    micro_check = True

    def __init__(self, problem, mesh, qn, micro_steps, strain_rate, ramp_steps, preconditioner="elastic",
                 moduli=None, micro_work="uniform", cap=None, settle_tol=1e-3, micro_tol=1e-4, settle_from=0.0,
                 residual_tol=1e-3):
        self.problem, self.mesh, self.qn = problem, mesh, qn
        self.micro_steps, self.strain_rate, self.ramp_steps = int(micro_steps), float(strain_rate), int(ramp_steps)
        self.preconditioner, self.moduli = preconditioner, moduli
        self.micro_work, self.cap = micro_work, cap
        self.settle_tol, self.settle_from = float(settle_tol), float(settle_from)
        self.micro_tol, self.residual_tol = float(micro_tol), float(residual_tol)
        self.tangents = None  # (npoints, 4, 4) the contact tangents of this load step (checkpointed)

    def start(self, k, state, fext, farm):
        """Load step ``k``: the contact tangents of the converged state (``tangent``), then the predictor
        from it; the secants forgotten."""
        if self.preconditioner == "tangent":
            self.use_tangents(farm.contact_tangents())
        p, s = self.problem, state.dr
        s.d = self.qn.predict(s.d.copy(), p.values(k), fext - self.mesh.internal_force(state.P_last),
                              p.values(k) - p.values(k - 1))
        self.qn.start()

    def use_tangents(self, C):
        """Precondition with the RVEs' tangents ``C`` (npoints, 4, 4), regularised (a resumed step's own)."""
        from rvelab.fe2.tangent_stiffness import regularised, tangent_stiffness

        self.tangents = np.asarray(C, dtype=float)
        self.qn.set_stiffness(tangent_stiffness(self.mesh, regularised(self.tangents, *self.moduli)))

    def advance(self, F, farm, tally):
        """Ramp the RVEs of ``farm`` to ``F``, no faster than the cap; returns the micro steps done.
        ``tally`` (:class:`rvelab.fe2.checkpoint.StepTally`): the load step's counts, the last iteration's
        residual ratio among them; under ``per-rve`` it also keeps whether the RVEs settle yet."""
        if self.micro_work == "per-rve":
            steps, settle = self.steps_per_rve(F, farm, tally.micro_max)
            done = farm.ramp_each(F, steps, self.ramp_steps)
            tally.settling = tally.settling or tally.ratio <= self.settle_from or self._stalled(tally)
            check = tally.ratio <= self.residual_tol  # the last iteration was in equilibrium: confirm it settled
            if check or (tally.settling or self.settle_from <= 0) and self.settle_tol > 0 and settle.any():
                top = max(float(np.max(tally.micro_max, initial=0.0)), float(farm.kinetic_energies().max()))
                done += farm.relax(tol=0.0, only=None if check else settle,
                                   threshold=(0.5 * self.micro_tol if check else self.settle_tol) * top)[0]
            return done
        steps = self.micro_steps
        if self.strain_rate > 0:  # no RVE's F moves faster than this per micro step
            steps = max(steps, int(self._ramp_steps(changes(F, farm).max(), self.strain_rate)))
        return farm.ramp_to(F, steps, self.ramp_steps)

    def _stalled(self, tally):
        """Under ``settle_from``: the unsettled residual ratio has not reached a new low for
        :data:`STALL_ITERATIONS` iterations (the RVEs' unsettled noise is above ``settle_from``)."""
        if self.settle_from <= 0:
            return False
        if tally.ratio < tally.lowest:
            tally.lowest, tally.since_lowest = tally.ratio, 0
        else:
            tally.since_lowest += 1
        return tally.since_lowest >= STALL_ITERATIONS

    def _ramp_steps(self, change, cap):
        """Whole ramps of steps that move F by ``change`` no faster than ``cap`` per step."""
        return np.ceil(np.asarray(change) / cap / self.ramp_steps).astype(int) * self.ramp_steps

    def steps_per_rve(self, F, farm, micro_max):
        """Under ``per-rve``: every RVE's ramp steps (npoints,), its own largest change of F at the cap
        (whole ramps, at least ``micro_steps`` if it moves), and which RVEs then settle (mask): those
        that moved and those still above ``micro_tol`` of the load step's largest kinetic energy."""
        cap = self.strain_rate if self.strain_rate > 0 else self.cap
        change = changes(F, farm)
        steps = self._ramp_steps(change, cap)
        steps = np.where(change > 0, np.maximum(steps, self.micro_steps), 0)
        settle = change > 0
        top = float(np.max(micro_max, initial=0.0))
        if top > 0:
            settle |= farm.kinetic_energies() > self.micro_tol * top
        return steps, settle

    def measure(self, k, it, state, residual, residual_ratio):
        """(True, the residual ratio): the residual alone decides."""
        return True, residual_ratio

    def move(self, state, residual):
        """The next displacements: the preconditioned residual, Anderson-mixed, shortened (and the
        secants forgotten) where it would take a sampling point below :data:`KEEP_AREA` of its area."""
        old = state.dr.d
        state.dr.d = self.qn.update(old, residual)
        scale = area_safe_scale(self.mesh, old, state.dr.d)
        if scale < 1.0:  # the preconditioner (a near-stressless RVE's soft tangent) or the secants overshot
            state.dr.d = old + scale * (state.dr.d - old)
            self.qn.start()

    def finish(self, state):
        """Nothing to carry to the next load step."""

    def describe(self, state, ratio, residual):
        """One line on the iteration, for tracing."""
        return f"|r|/|f_int| {ratio:.3e}"


def area_safe_scale(mesh, d_old, d_new, halvings=20):
    """The largest 2^-j (j <= ``halvings``) such that the move ``d_old`` -> ``d_old`` + 2^-j (``d_new`` -
    ``d_old``) keeps every sampling point's det F at least :data:`KEEP_AREA` of its det F at ``d_old``."""
    det = lambda d: np.linalg.det(mesh.deformation_gradients(d)[:, :2, :2])  # noqa: E731
    floor, step, scale = KEEP_AREA * det(d_old), d_new - d_old, 1.0
    for _ in range(halvings):
        if np.all(det(d_old + scale * step) >= floor):
            break
        scale *= 0.5
    return scale


def changes(F, farm):
    """Every RVE's largest change (npoints,) of an in-plane component of F from the farm's F to ``F``."""
    return np.abs(np.asarray(F)[:, :2, :2] - farm.F[:, :2, :2]).reshape(len(F), -1).max(axis=1)


def macro_update(run):
    """Deprecated: the strategy of ``run``'s coupling scheme is ``run.update`` (built by the run)."""
    warnings.warn("rvelab.fe2.macro_update.macro_update(run) is deprecated: the run builds its strategy, "
                  "use run.update", DeprecationWarning, stacklevel=2)
    return run.update
