"""The macro boundary-value problems of the FE² scenes (thesis 6.3).

* ``patch``: a rectangle with every boundary node on the homogeneous
  deformation x = F X, F ramped from 1 over the load steps; the interior starts
  on it too, so a uniform RVE response is in equilibrium there (patch test).
* ``square``: the compression test of a square specimen (6.3.1): bottom nodes
  fixed, top nodes fixed horizontally and moved down by ``displacement``,
  a confining pressure on the left and right sides ramped up over
  ``pressure_steps``, the displacement over all ``load_steps``.
* ``biaxial``: the upper-left quarter of a biaxial specimen (6.3.2): right
  side (vertical symmetry axis) ux = 0, bottom (horizontal symmetry axis)
  uy = 0, the confining pressure on the left side over the first
  ``pressure_steps`` steps, then the top nodes (fixed horizontally) moved
  down by ``displacement`` over the remaining steps. Reports the Roscoe
  measures s = (sigma_1 + sigma_3)/2, t = (sigma_1 - sigma_3)/2 and the
  mobilised friction angle sin(phi_m) = t/s against the logarithmic axial
  strain -ln(H/H_0).

Pressures are dead loads on the reference boundary, as the thesis's
equivalent nodal loads. The load is the force the top nodes need,
F_v = -sum of their vertical internal forces (per unit thickness), so
compression is positive.
"""

import numpy as np

from rvelab.extras import require
from rvelab.fe2.mesh import MacroMesh


def rectangle(width, height, nx, ny):
    MeshTri = require("skfem", "FE² (scikit-fem)", "fe2").MeshTri

    return MeshTri.init_tensor(np.linspace(0.0, width, nx + 1), np.linspace(0.0, height, ny + 1))


class Problem:
    """Prescribed dofs and values, external forces and measures of one macro problem."""

    def __init__(self, m):
        self.p = m
        self.steps = m["load_steps"]
        self.mesh = MacroMesh(rectangle(m["width"], m["height"], m["nx"], m["ny"]), m["element"])
        tol = 1e-9 * max(m["width"], m["height"])
        W, H = m["width"], m["height"]
        self.on = {"left": lambda x: np.abs(x[0]) < tol, "right": lambda x: np.abs(x[0] - W) < tol,
                   "bottom": lambda x: np.abs(x[1]) < tol, "top": lambda x: np.abs(x[1] - H) < tol}
        self.top_y = self.mesh.dofs_where(self.on["top"], 1)
        self.prescribed = np.array([], dtype=int)

    def values(self, k):
        """Values of the prescribed dofs at load step k (0 ... steps)."""
        raise NotImplementedError

    def external(self, k):
        """External nodal forces at load step k."""
        return np.zeros(self.mesh.ndofs)

    def guess(self, k, d):
        """Start of the relaxation of load step k (default: where the last one ended)."""
        return d

    def pressure_scale(self, k):
        n = self.p["pressure_steps"]
        return 1.0 if n == 0 else min(k / n, 1.0)

    def measures(self, k, d, fint):
        """Load-displacement quantities of a relaxed state."""
        top = self.top_y
        return {"displacement": float(np.mean(d[top])) if len(top) else 0.0,
                "load": -float(np.sum(fint[top])) if len(top) else 0.0}

    def _pressure_load(self, sides, k):
        p = self.p["pressure"] * self.pressure_scale(k)
        f = np.zeros(self.mesh.ndofs)
        for side in sides:
            f += self.mesh.boundary_load(self.on[side], lambda x, n: -p * n)
        return f


class PatchTest(Problem):
    def __init__(self, m):
        super().__init__(m)
        on = self.on
        boundary = lambda x: on["left"](x) | on["right"](x) | on["bottom"](x) | on["top"](x)  # noqa: E731
        self.prescribed = np.flatnonzero(boundary(self.mesh.positions))
        F = np.eye(3)
        F[:2, :2] = np.reshape(m["F"], (2, 2))
        self.F = F

    def F_at(self, k):
        return np.eye(3) + (k / self.steps) * (self.F - np.eye(3))

    def values(self, k):
        return self.mesh.affine(self.F_at(k))[self.prescribed]

    def guess(self, k, d):
        return self.mesh.affine(self.F_at(k))


class SquareSpecimen(Problem):
    def __init__(self, m):
        super().__init__(m)
        mesh, on = self.mesh, self.on
        self.prescribed = np.concatenate([mesh.dofs_where(on["bottom"], 0), mesh.dofs_where(on["bottom"], 1),
                                          mesh.dofs_where(on["top"], 0), self.top_y])

    def values(self, k):
        v = np.zeros(len(self.prescribed))
        v[-len(self.top_y):] = self.p["displacement"] * k / self.steps
        return v

    def external(self, k):
        return self._pressure_load(("left", "right"), k)


class BiaxialQuarter(Problem):
    def __init__(self, m):
        super().__init__(m)
        mesh, on = self.mesh, self.on
        self.prescribed = np.unique(np.concatenate([
            mesh.dofs_where(on["right"], 0), mesh.dofs_where(on["bottom"], 1),
            mesh.dofs_where(on["top"], 0), self.top_y]))
        self.is_top_y = np.isin(self.prescribed, self.top_y)

    def values(self, k):
        n = self.p["pressure_steps"]
        s = max(k - n, 0) / max(self.steps - n, 1)
        v = np.zeros(len(self.prescribed))
        v[self.is_top_y] = self.p["displacement"] * s
        return v

    def external(self, k):
        return self._pressure_load(("left",), k)

    def measures(self, k, d, fint):
        out = super().measures(k, d, fint)
        H0 = self.p["height"]
        sigma1 = out["load"] / self.p["width"]  # top nodes are held horizontally: the width stays
        sigma3 = self.p["pressure"] * self.pressure_scale(k)
        s, t = 0.5 * (sigma1 + sigma3), 0.5 * (sigma1 - sigma3)
        out.update(axial_strain=-np.log((H0 + out["displacement"]) / H0), roscoe_s=s, roscoe_t=t,
                   friction_angle=np.degrees(np.arcsin(np.clip(t / s, -1, 1))) if s > 0 else 0.0)
        return out


PROBLEM = {"patch": PatchTest, "square": SquareSpecimen, "biaxial": BiaxialQuarter}


def make_problem(macro):
    return PROBLEM[macro["problem"]](macro)
