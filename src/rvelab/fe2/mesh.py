"""The macro scale: plane-strain P1 / P2 triangles on a scikit-fem mesh (thesis 6.1).

Total Lagrangian: nodal displacements d give the deformation gradient at the
sampling points, F = 1 + B d (6.4); the first Piola-Kirchhoff stresses P
returned by the RVEs there give the internal force f_int = int B^T P dV (6.6).
The sampling points are the thesis's: one at the centroid of a P1 triangle,
three at the area coordinates (2/3, 1/6, 1/6) and permutations, weight 1/3,
for a P2 triangle (6.21). Masses are HRZ-lumped (6.12 and 6.1.3): the
diagonal of the consistent element mass matrix scaled to the element's mass.
All vectors are skfem's dof vectors (interleaved x, y per node and, for P2,
per edge midpoint).
"""

import numpy as np

from rvelab.errors import SetupError
from rvelab.extras import require

SAMPLING = {
    "P1": (np.array([[1 / 3], [1 / 3]]), np.array([0.5])),
    "P2": (np.array([[2 / 3, 1 / 6, 1 / 6], [1 / 6, 2 / 3, 1 / 6]]), np.full(3, 1 / 6)),
}


class MacroMesh:
    """A plane-strain triangle mesh with its vector basis at the RVE sampling points.

    Parameters
    ----------
    mesh : skfem.MeshTri
        Reference configuration (P1 geometry).
    element : {"P1", "P2"}
    """

    def __init__(self, mesh, element="P1"):
        require("skfem", "FE² (scikit-fem)", "fe2")
        from skfem import Basis, ElementTriP1, ElementTriP2, ElementVector

        if element not in SAMPLING:
            raise SetupError(f"fe2 mesh: element must be P1 or P2, got {element!r}")
        scalar = {"P1": ElementTriP1, "P2": ElementTriP2}[element]()
        self.mesh, self.element = mesh, element
        self.basis = Basis(mesh, ElementVector(scalar), quadrature=SAMPLING[element])
        self._scalar = scalar
        self.ndofs = self.basis.N
        self.positions = self.basis.doflocs  # (2, ndofs): location of every dof
        self.component = np.zeros(self.ndofs, dtype=int)  # 0: x, 1: y
        for dofs in (self.basis.nodal_dofs, getattr(self.basis, "facet_dofs", None)):
            if dofs is not None and dofs.size:
                self.component[dofs[1]] = 1
        self.nelems, self.per_element = self.basis.dx.shape
        self.npoints = self.nelems * self.per_element
        self.weights = self.basis.dx.ravel()  # reference area of every sampling point

    # -- kinematics and forces -------------------------------------------------------
    def deformation_gradients(self, d):
        """F (npoints, 3, 3) at the sampling points (element-major), plane strain."""
        grad = self.basis.interpolate(d).grad  # (2, 2, nelems, per_element)
        F = np.zeros((self.npoints, 3, 3))
        F[:, :2, :2] = np.moveaxis(grad.reshape(2, 2, -1), -1, 0)
        F += np.eye(3)
        return F

    def internal_force(self, P):
        """f_int = int B^T P dV from P (npoints, 3, 3) (its in-plane 2x2 block)."""
        require("skfem", "FE² (scikit-fem)", "fe2")
        from skfem import LinearForm
        from skfem.helpers import ddot, grad

        block = np.moveaxis(np.asarray(P)[:, :2, :2], 0, -1).reshape(2, 2, self.nelems, self.per_element)
        return LinearForm(lambda v, w: ddot(w["P"], grad(v))).assemble(self.basis, P=block)

    def lumped_mass(self, density):
        """HRZ lumped mass per dof: consistent diagonal scaled to each element's mass."""
        Basis = require("skfem", "FE² (scikit-fem)", "fe2").Basis

        # the consistent diagonal needs an exact quadrature of N_a^2 (degree 2p)
        b = Basis(self.mesh, self._scalar, intorder=2 * (1 if self.element == "P1" else 2))
        diag = np.stack([(np.asarray(b.basis[a][0]) ** 2 * b.dx).sum(axis=1) for a in range(b.Nbfun)])
        area = b.dx.sum(axis=1)
        nodal = density * area * diag / diag.sum(axis=0)  # (Nbfun, nelems)
        m = np.zeros(b.N)
        np.add.at(m, b.element_dofs, nodal)
        out = np.empty(self.ndofs)
        out[self.basis.nodal_dofs[0]] = m[b.nodal_dofs[0]]
        out[self.basis.nodal_dofs[1]] = m[b.nodal_dofs[0]]
        if self.element == "P2":
            out[self.basis.facet_dofs[0]] = m[b.facet_dofs[0]]
            out[self.basis.facet_dofs[1]] = m[b.facet_dofs[0]]
        return out

    def boundary_load(self, where, traction):
        """Equivalent nodal forces of a dead traction ``traction(x, n)`` -> (2, ...)
        on the reference boundary facets whose midpoints satisfy ``where(x)``."""
        require("skfem", "FE² (scikit-fem)", "fe2")
        from skfem import FacetBasis, LinearForm, ElementVector
        from skfem.helpers import dot

        facets = self.mesh.facets_satisfying(where, boundaries_only=True)
        if len(facets) == 0:
            return np.zeros(self.ndofs)
        fb = FacetBasis(self.mesh, ElementVector(self._scalar), facets=facets, intorder=4)
        return LinearForm(lambda v, w: dot(traction(w.x, w.n), v)).assemble(fb)

    def dofs_where(self, where, component):
        """Dofs of ``component`` (0: x, 1: y) whose locations satisfy ``where(x)``."""
        return np.flatnonzero(where(self.positions) & (self.component == component))

    def affine(self, F):
        """Nodal displacement of the homogeneous deformation x = F X (origin fixed)."""
        H = np.asarray(F)[:2, :2] - np.eye(2)
        return np.einsum("ni,in->n", H[self.component], self.positions)

    def nodal_positions(self, d):
        """Current positions (2, nvertices) of the mesh vertices."""
        p = self.mesh.p.copy()
        nd = self.basis.nodal_dofs
        p[0] += d[nd[0]]
        p[1] += d[nd[1]]
        return p

    def sampling_points(self):
        """Reference coordinates (npoints, 2) of the sampling points (element-major)."""
        X = self.basis.mapping.F(self.basis.X)  # (2, nelems, per_element)
        return X.reshape(2, -1).T
