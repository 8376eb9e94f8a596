"""Quasi-static macro iteration: an elastic preconditioner with Anderson mixing.

Dynamic relaxation (:mod:`rvelab.fe2.dynamic_relaxation`) lets the macro
mesh oscillate towards equilibrium with a fictitious mass; coupled to RVEs
that themselves relax, the two dynamics take several RVE relaxation times
per load step. Here the macro scale has no dynamics: every iteration moves
the free displacements by the preconditioned residual,

    d <- d + K0^-1 r,   r = f_ext - f_int(d),

with K0 the plane-strain stiffness of an isotropic elastic solid whose
moduli come from the reference RVE's probes (stiffer than the RVEs' secant
response, so the plain iteration under-relaxes and cannot overshoot), and
Anderson mixing over the last ``depth`` iterations (the secant information
of the actual RVE responses) to reach the fixed point in few iterations.
The history restarts every load step and whenever the preconditioned
residual grows, which is where the RVEs' transients make old secants stale.
A load step starts from the elastic predictor K0 dd = r for the residual of
the new loads at the converged state and the changed prescribed values.

The RVEs are not handed the new F at once: :meth:`RVEFarm.ramp_to` moves
it there linearly over the iteration's micro steps, so the granular RVEs
are loaded quasi-statically. (Handed at once, the affine jump of every
contact put fe2-square-quick's RVEs on a softer path of their frictional
response, 2 to 3 % of the peak load below the nested scheme's curve.)
"""

import numpy as np

from rvelab.errors import SetupError
from rvelab.extras import require


def elastic_stiffness(mesh, lam, mu):
    """Plane-strain isotropic stiffness matrix (sparse, all dofs) of ``mesh`` (:class:`MacroMesh`)."""
    require("skfem", "FE² (scikit-fem)", "fe2")
    from skfem import BilinearForm
    from skfem.helpers import ddot, eye, sym_grad, trace

    def form(u, v, w):
        e = sym_grad(u)
        return ddot(2 * mu * e + lam * eye(trace(e), 2), sym_grad(v))

    return BilinearForm(form).assemble(mesh.basis).tocsc()


def moduli_from_tangent(C):
    """Isotropic (lambda, mu) from the reference RVE's probes (:attr:`Reference.tangent`).

    The uniaxial probe gives lambda + 2 mu = dP11/dF11 and lambda = dP22/dF11,
    the shear probe mu = dP12/dF12; of the two estimates of mu the larger is
    taken (a stiffer preconditioner under-relaxes, a softer one overshoots).
    """
    lam2mu, lam, shear = C["1111"], C["2211"], C["1212"]
    mu = max(0.5 * (lam2mu - lam), shear)
    if not mu > 0:
        raise SetupError(f"fe2 quasi-newton: the reference RVE's probes give no positive shear modulus "
                         f"(dP11/dF11 {lam2mu:.4g}, dP22/dF11 {lam:.4g}, dP12/dF12 {shear:.4g})")
    return max(lam, 0.0), mu


class QuasiNewton:
    """The macro update of the ``quasi-newton`` coupling scheme.

    Parameters
    ----------
    K : sparse (ndofs, ndofs), the elastic preconditioner (:func:`elastic_stiffness`)
    free, prescribed : indices of the free and of the prescribed dofs (the problem's order)
    depth : Anderson history length (0: the plain preconditioned iteration)
    """

    def __init__(self, K, free, prescribed, depth=5):
        require("scipy", "FE² (scikit-fem)", "fe2")
        self.free, self.prescribed = np.asarray(free), np.asarray(prescribed)
        self.set_stiffness(K)
        self.depth = int(depth)
        self.history = []  # (d, g) pairs of this load step: g = K0^-1 r at d

    def set_stiffness(self, K):
        """Precondition with ``K`` (sparse, all dofs) from now on, e.g. the RVEs' contact tangents of a new
        load step (:mod:`rvelab.fe2.tangent_stiffness`); factorised once."""
        from scipy.sparse.linalg import splu

        self.K = K
        self.lu = splu(K[self.free][:, self.free].tocsc()) if len(self.free) else None

    def start(self):
        """Forget the secants: a new load step."""
        self.history = []

    def predict(self, d_now, prescribed_now, residual, prescribed_change):
        """Start of a load step from the converged ``d_now``: the elastic increment
        K0 dd = r - K0_fp dd_p of the free dofs, with ``residual`` = f_ext (this load step)
        - f_int (the converged state) and the change of the prescribed values.

        The residual, not the change of f_ext: the start need not be in equilibrium (load
        step 0 relaxes the RVEs at F = 1 with their jamming pressure on free boundaries).
        (Repeating the last step's increment instead put the fe2-square-quick RVEs on
        another path of their frictional response: 8 % below the nested scheme's load.)
        """
        d = d_now.copy()
        d[self.prescribed] = prescribed_now
        f = self.free
        if len(f):
            rhs = residual[f] - self.K[f][:, self.prescribed] @ prescribed_change
            d[f] += self.lu.solve(np.asarray(rhs, dtype=float))
        return d

    def update(self, d, residual):
        """The next free displacements from ``d`` and its residual f_ext - f_int(d)."""
        f = self.free
        if not len(f):
            return d
        g = self.lu.solve(np.asarray(residual[f], dtype=float))
        x = d[f].copy()
        if self.history and np.linalg.norm(g) > 2.0 * np.linalg.norm(self.history[-1][1]):
            self.history = []  # the residual grew: the secants no longer describe the RVEs
        self.history.append((x, g))
        self.history = self.history[-(self.depth + 1):]
        new = d.copy()
        new[f] = x + g if len(self.history) < 2 else self._mixed(x, g)
        return new

    def _mixed(self, x, g):
        """Anderson (type II): the combination of the last iterates whose residual is smallest."""
        X = np.array([h[0] for h in self.history])
        G = np.array([h[1] for h in self.history])
        dX, dG = np.diff(X, axis=0).T, np.diff(G, axis=0).T
        gamma, *_ = np.linalg.lstsq(dG, g, rcond=1e-10)
        return x + g - (dX + dG) @ gamma
