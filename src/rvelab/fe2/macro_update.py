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
"""

import numpy as np

from rvelab.errors import RVEError


class DynamicRelaxationUpdate:
    def __init__(self, run):
        self.run = run
        self.micro_check = run.scheme == "staggered"  # nested: every RVE is relaxed each iteration

    def start(self, k, fext):
        r = self.run
        p, s = r.problem, r.state
        s.d = p.guess(k, s.d).copy()
        s.d[p.prescribed] = p.values(k)
        s.v[p.prescribed] = 0.0
        s.kinetic_max, s.d_prev, s.r_prev = 0.0, None, None

    def advance(self, F):
        farm = self.run.farm
        farm.set_F(F)
        if self.run.scheme == "nested":
            steps, _ = farm.relax()  # an RVE at max_steps still returns its stress
            return steps
        return farm.advance(self.run.micro_steps)

    def measure(self, k, it, residual, residual_ratio):
        """(settled, ratio): the macro kinetic energy after the update the residual drives."""
        r, s, m = self.run, self.run.state, self.run.macro
        ek = r.dr.update(s, residual)
        s.kinetic_max = max(s.kinetic_max, ek)
        ratio = ek / s.kinetic_max if s.kinetic_max > 0 else 0.0
        if not np.isfinite(ek) or (s.kinetic_max > 0 and ek > 1e12 * s.kinetic_max):
            raise RVEError(f"scene {r.scene.name}: the macro relaxation diverged at load step {k} "
                           f"(E_kin = {ek:.3g}); lower [macro] dt_max ({m['dt_max']}) or raise density")
        return it >= m["min_iterations"] and ratio <= m["tol"], ratio

    def move(self, residual):
        pass  # measure() moved the mesh

    def finish(self, F_start, P_start):
        # the tangent seen between relaxed states bounds the next steps (within a load
        # step the RVEs' stresses carry their own dynamics, no tangent)
        r = self.run
        r.stable.observe(r.P_last - P_start, r.F_last - F_start)

    def describe(self, ratio, residual):
        s = self.run.state
        return (f"E_kin/E_max {ratio:.3e}  alpha {s.alpha:.3g}  dt {s.dt:.3g}  "
                f"|r| {np.max(np.abs(residual[self.run.free]), initial=0.0):.3g}")


class QuasiNewtonUpdate:
    micro_check = True

    def __init__(self, run):
        self.run = run

    def start(self, k, fext):
        r = self.run
        p, s = r.problem, r.state
        s.d = r.qn.predict(s.d.copy(), p.values(k), fext - r.mesh.internal_force(r.P_last),
                           p.values(k) - p.values(k - 1))
        r.qn.start()

    def advance(self, F):
        r = self.run
        c = r.scene["coupling"]
        steps = r.micro_steps
        if c["strain_rate"] > 0:  # no RVE's F moves faster than this per micro step
            change = np.abs(np.asarray(F)[:, :2, :2] - r.farm.F[:, :2, :2]).max()
            steps = max(steps, int(np.ceil(change / c["strain_rate"] / c["ramp_steps"])) * c["ramp_steps"])
        return r.farm.ramp_to(F, steps, c["ramp_steps"])

    def measure(self, k, it, residual, residual_ratio):
        return True, residual_ratio  # the residual alone decides

    def move(self, residual):
        s = self.run.state
        s.d = self.run.qn.update(s.d, residual)

    def finish(self, F_start, P_start):
        pass

    def describe(self, ratio, residual):
        return f"|r|/|f_int| {ratio:.3e}"


def macro_update(run):
    """The strategy of ``run``'s coupling scheme."""
    return QuasiNewtonUpdate(run) if run.scheme == "quasi-newton" else DynamicRelaxationUpdate(run)
