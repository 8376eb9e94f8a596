"""The macro stiffness from the RVEs' contact tangents: the quasi-Newton iteration's preconditioner.

K = ∫ grad(v) : C : grad(u) dV over the macro mesh, with C (npoints, 4, 4) the
tangent dP̄/dF̄ of the RVE at every sampling point (:mod:`rvelab.fe2.tangent`;
rows and columns 11, 12, 21, 22), so that df_int = K dd. The tangents are not
symmetric (the remap), nor is K; it is factorised as it is.

An RVE that has lost all its contacts has a zero tangent, and an element
whose sampling points all have one would make K singular, so that the
predictor could move it without bound and invert it. Every tangent is
therefore regularised by a small part of the isotropic elastic tangent the
reference RVE's probes give, C + η C_iso with η = :data:`REGULARISATION`:
a stressless element keeps 1 % of the jammed material's stiffness, which
bounds how far one iteration moves it; a jammed RVE's tangent changes by
about 1 %. The preconditioner only sets the step: the residual decides the
equilibrium, so the regularisation does not change what a load step
converges to.
"""

import numpy as np

from rvelab.extras import require

#: the part of the reference's isotropic tangent added to every RVE's tangent
REGULARISATION = 1e-2


def isotropic_tangent(lam, mu):
    """C_iso (4, 4) of plane-strain isotropic elasticity about F = 1: λ δ_iJ δ_kL + μ (δ_ik δ_JL + δ_iL δ_Jk)."""
    d = np.eye(2)
    C = lam * np.einsum("ij,kl->ijkl", d, d) + mu * (np.einsum("ik,jl->ijkl", d, d) + np.einsum("il,jk->ijkl", d, d))
    return C.reshape(4, 4)


def regularised(C, lam, mu, eta=REGULARISATION):
    """The tangents (npoints, 4, 4) with η C_iso added (module doc)."""
    return np.asarray(C, dtype=float) + eta * isotropic_tangent(lam, mu)


def tangent_stiffness(mesh, C):
    """K (sparse, all dofs) of ``mesh`` (:class:`rvelab.fe2.mesh.MacroMesh`) from the tangents C (npoints, 4, 4)."""
    require("skfem", "FE² (scikit-fem)", "fe2")
    from skfem import BilinearForm
    from skfem.helpers import grad

    block = np.moveaxis(np.asarray(C, dtype=float).reshape(-1, 2, 2, 2, 2), 0, -1)
    block = block.reshape(2, 2, 2, 2, mesh.nelems, mesh.per_element)

    def form(u, v, w):
        return np.einsum("ijkl...,kl...,ij...->...", w["C"], grad(u), grad(v))

    return BilinearForm(form).assemble(mesh.basis, C=block).tocsc()
