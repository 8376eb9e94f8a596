"""Explicit dynamic relaxation of the macro equilibrium (thesis 6.8-6.19).

M d'' + alpha_g M d' + f_int(d) = f_ext, by central differences with the
damping implicit: the velocity update (6.10) and the displacement update
(6.11). Each iteration the damping alpha_g = 2 omega (6.14) and the step
dt = 1/omega (6.18) follow an estimate of the lowest frequency omega:

* ``underwood`` (default): the Rayleigh quotient (6.15) with the local
  stiffness seen by the last displacement increment,
  omega^2 = -dd . (r_n - r_(n-1)) / (dd . M dd), dd = d_n - d_(n-1), as
  Underwood's dynamic relaxation does;
* ``thesis``: (6.16)-(6.17) as printed, omega^2 = d . r / (d . M d) with the
  free displacements d and the residual r = f_ext - f_int; this goes to 0
  as r does, so the damping fades at the end of every load step (as the
  thesis's fig. 62a shows).

A negative or undefined estimate keeps the last one. The step is capped at
``dt_max`` and at 0.9 of the stability limit 2/omega_max, with omega_max^2
bounded by Gershgorin's theorem on M^-1 K of an isotropic elastic estimate of
the RVEs' tangent (see :class:`StableStep`). The relaxation of a load step
ends when E_kin / E_kin,max <= tol (6.19), E_kin = 1/2 v.M v, E_kin,max the
largest value in this load step.
"""

from dataclasses import dataclass

import numpy as np

from rvelab.errors import SetupError
from rvelab.extras import require

DAMPINGS = ("underwood", "thesis")


class StableStep:
    """Largest stable macro step 2/omega_max for a tangent modulus estimate E.

    K1 is the plane-strain stiffness of an isotropic material with
    lambda = mu = 1/sqrt(10), for which a uniaxial dF gives |dP| / |dF| = 1;
    omega_max^2 <= E * max_a sum_b |K1_ab| / m_a. E is the largest secant
    modulus |dP| / |dF| any RVE has shown between relaxed states (the probes of
    the reference RVE, then every load step).
    """

    def __init__(self, mesh, mass, free):
        require("skfem", "FE² (scikit-fem)", "fe2")
        from skfem import BilinearForm
        from skfem.helpers import ddot, sym_grad, trace, eye

        lam = mu = 1 / np.sqrt(10.0)

        def form(u, v, w):
            e = sym_grad(u)
            return ddot(2 * mu * e + lam * eye(trace(e), 2), sym_grad(v))

        K = BilinearForm(form).assemble(mesh.basis)
        rows = np.asarray(abs(K).sum(axis=1)).ravel()
        self.gershgorin = float(np.max(rows[free] / mass[free])) if len(free) else 0.0
        self.modulus = 0.0

    def observe(self, dP, dF):
        """Update the modulus estimate from stress and F changes (npoints, 3, 3) of the RVEs."""
        num = np.linalg.norm(dP.reshape(len(dP), -1), axis=1)
        den = np.linalg.norm(dF.reshape(len(dF), -1), axis=1)
        ok = den > 1e-12
        if ok.any():
            self.modulus = max(self.modulus, float(np.max(num[ok] / den[ok])))

    def limit(self):
        if self.modulus <= 0 or self.gershgorin <= 0:
            return np.inf
        return 0.9 * 2.0 / np.sqrt(self.modulus * self.gershgorin)


@dataclass
class DRState:
    """What the relaxation carries from one iteration (and load step) to the next."""

    d: np.ndarray
    v: np.ndarray
    alpha: float
    dt: float
    kinetic_max: float = 0.0
    d_prev: np.ndarray = None
    r_prev: np.ndarray = None


class DynamicRelaxation:
    """The macro update of one iteration, with its adaptive damping and step.

    Parameters
    ----------
    mass : (ndofs,) lumped masses
    free : indices of the dofs not prescribed
    alpha0 : initial damping alpha_g (1/time)
    dt_max : largest macro step
    damping : "underwood" or "thesis"
    """

    def __init__(self, mass, free, alpha0, dt_max, damping="underwood", stable=None):
        if damping not in DAMPINGS:
            raise SetupError(f"fe2 [macro] damping must be one of {', '.join(DAMPINGS)}, got {damping!r}")
        if not (dt_max > 0 and alpha0 >= 0):
            raise SetupError(f"fe2 [macro]: dt_max must be > 0 and alpha0 >= 0, got {dt_max}, {alpha0}")
        self.mass, self.free = mass, np.asarray(free)
        self.alpha0, self.dt_max, self.damping, self.stable = alpha0, dt_max, damping, stable

    def initial_state(self, ndofs):
        return DRState(d=np.zeros(ndofs), v=np.zeros(ndofs), alpha=self.alpha0, dt=self.dt_max)

    def step_limit(self):
        return min(self.dt_max, self.stable.limit() if self.stable else np.inf)

    def kinetic_energy(self, s):
        return 0.5 * float(np.dot(s.v * self.mass, s.v))

    def update(self, s, residual):
        """One iteration (6.10)-(6.11) from the residual f_ext - f_int(d_n) (prescribed dofs
        are left as they are); then the damping and step of the next one (6.17)-(6.18)."""
        f = self.free
        r = residual[f]
        s.dt = min(s.dt, self.step_limit())
        a_dt = s.alpha * s.dt
        s.v[f] = ((2 - a_dt) * s.v[f] + 2 * s.dt * r / self.mass[f]) / (2 + a_dt)
        d_old = s.d[f].copy()
        s.d[f] += s.dt * s.v[f]
        omega2 = self._omega2(s, r, d_old)
        if omega2 is not None and omega2 > 0:
            omega = np.sqrt(omega2)
            s.alpha, s.dt = 2 * omega, min(1 / omega, self.step_limit())
        s.d_prev, s.r_prev = d_old, r
        return self.kinetic_energy(s)

    def _omega2(self, s, r, d_old):
        f, m = self.free, self.mass[self.free]
        if self.damping == "thesis":
            d = s.d[f]
            den = float(np.dot(d * m, d))
            return float(np.dot(d, r)) / den if den > 0 else None
        if s.d_prev is None or s.r_prev is None:
            return None
        dd = d_old - s.d_prev
        den = float(np.dot(dd * m, dd))
        return -float(np.dot(dd, r - s.r_prev)) / den if den > 0 else None
