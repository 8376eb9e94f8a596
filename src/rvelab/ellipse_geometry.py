"""Exact contact geometry of two ellipses in the plane (numpy; the reference of the tests).

The penetration depth of two convex particles A and B is the shortest
translation that separates them. With d = c_B - c_A and h_E(n) = sqrt(n^T S_E n)
the support function of a centred ellipse (S_E = R diag(a^2, b^2) R^T), it is

    delta = min_n  f(n),   f(n) = h_A(n) + h_B(n) - d . n,

over unit vectors n (A and B touch when delta = 0, overlap when delta > 0). The
minimiser is the contact normal (pointing from A to B); the deepest points are
p_A = c_A + S_A n / h_A(n) and p_B = c_B - S_B n / h_B(n), on the common normal.
This module minimises f by a dense scan and a bounded scalar search, which is
slow and robust: the plugin's pair style ``rve/ellipse`` does the same with a few
Newton steps and is checked against it.
"""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Ellipse:
    """An ellipse: centre (2,), orientation theta (radians, of the a axis), semi-axes a >= b > 0."""

    centre: tuple
    theta: float
    a: float
    b: float

    def shape_matrix(self):
        """S = R diag(a^2, b^2) R^T."""
        c, s = np.cos(self.theta), np.sin(self.theta)
        r = np.array([[c, -s], [s, c]])
        return r @ np.diag([self.a**2, self.b**2]) @ r.T

    def outline(self, n=200):
        """(n, 2) points of the outline, counter-clockwise."""
        t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
        c, s = np.cos(self.theta), np.sin(self.theta)
        local = np.stack([self.a * np.cos(t), self.b * np.sin(t)], axis=1)
        return np.asarray(self.centre, float)[:2] + local @ np.array([[c, s], [-s, c]])


@dataclass(frozen=True)
class Contact:
    """Penetration depth (negative: separated by at least that much along the normal),
    unit normal from A to B, deepest points p_A and p_B and their midpoint."""

    depth: float
    normal: np.ndarray
    point_a: np.ndarray
    point_b: np.ndarray

    @property
    def point(self):
        return 0.5 * (self.point_a + self.point_b)


def _f(phi, sa, sb, d):
    n = np.stack([np.cos(phi), np.sin(phi)], axis=-1)
    ha = np.sqrt(np.einsum("...i,ij,...j->...", n, sa, n))
    hb = np.sqrt(np.einsum("...i,ij,...j->...", n, sb, n))
    return ha + hb - n @ d


def contact(a: Ellipse, b: Ellipse, samples=3600):
    """The exact :class:`Contact` of ellipses a and b (the minimum of f over n).

    For separated ellipses the depth is min f < 0, which is at least the gap
    along that normal (the gap itself for the distance-realising direction only
    when f's minimum is unique; the sign is what decides contact).
    """
    from scipy.optimize import minimize_scalar

    sa, sb = a.shape_matrix(), b.shape_matrix()
    d = np.asarray(b.centre, float)[:2] - np.asarray(a.centre, float)[:2]
    phis = np.linspace(0.0, 2.0 * np.pi, samples, endpoint=False)
    k = int(np.argmin(_f(phis, sa, sb, d)))
    step = 2.0 * np.pi / samples
    res = minimize_scalar(lambda p: float(_f(np.array(p), sa, sb, d)),
                          bounds=(phis[k] - step, phis[k] + step), method="bounded",
                          options={"xatol": 1e-13})
    phi = float(res.x)
    n = np.array([np.cos(phi), np.sin(phi)])
    pa = np.asarray(a.centre, float)[:2] + sa @ n / np.sqrt(n @ sa @ n)
    pb = np.asarray(b.centre, float)[:2] - sb @ n / np.sqrt(n @ sb @ n)
    return Contact(float(res.fun), n, pa, pb)


def curvature_radius(e: Ellipse, normal):
    """Radius of curvature a^2 b^2 / h(n)^3 of the ellipse where its outward normal is ``normal``."""
    n = np.asarray(normal, float)
    h = np.sqrt(n @ e.shape_matrix() @ n)
    return e.a**2 * e.b**2 / h**3


def lens_area(depth, rho_a, rho_b):
    """Overlap area (4/3) sqrt(2 rho) depth^(3/2), rho = rho_a rho_b / (rho_a + rho_b): the lens
    of the two osculating circles at the contact, exact to first order in depth / rho."""
    rho = rho_a * rho_b / (rho_a + rho_b)
    return 4.0 / 3.0 * np.sqrt(2.0 * rho) * max(depth, 0.0) ** 1.5


def _newton_depths(sa, sb, d, phi, iterations=8):
    """Vectorised Newton steps on f'(phi) = 0 (the plugin's iteration) for arrays of pairs."""
    def terms(p):
        n = np.stack([np.cos(p), np.sin(p)], axis=-1)
        t = np.stack([-n[..., 1], n[..., 0]], axis=-1)
        q = lambda s, u, v: np.einsum("...i,...ij,...j->...", u, s, v)  # noqa: E731
        ha, hb = np.sqrt(q(sa, n, n)), np.sqrt(q(sb, n, n))
        ga, gb = q(sa, n, t), q(sb, n, t)
        dn, dt = np.einsum("...i,...i->...", d, n), np.einsum("...i,...i->...", d, t)
        f = ha + hb - dn
        f1 = ga / ha + gb / hb - dt
        f2 = (q(sa, t, t) - ha**2) / ha - ga**2 / ha**3 + (q(sb, t, t) - hb**2) / hb - gb**2 / hb**3 + dn
        return f, f1, f2
    for _ in range(iterations):
        f, f1, f2 = terms(phi)
        step = np.where(f2 > 0, -f1 / np.where(f2 > 0, f2, 1.0), 0.0)
        phi = phi + np.clip(step, -0.05, 0.05)
    return terms(phi)[0], phi


def shape_matrices(semi_axes, theta):
    """(n, 2, 2) matrices S = R diag(a^2, b^2) R^T."""
    ab = np.asarray(semi_axes, float)
    c, s = np.cos(theta), np.sin(theta)
    a2, b2 = ab[:, 0] ** 2, ab[:, 1] ** 2
    out = np.empty((len(ab), 2, 2))
    out[:, 0, 0] = a2 * c * c + b2 * s * s
    out[:, 0, 1] = out[:, 1, 0] = (a2 - b2) * c * s
    out[:, 1, 1] = a2 * s * s + b2 * c * c
    return out


def support(semi_axes, theta, normals):
    """h(n) = sqrt(n^T S n) of each ellipse i in direction normals[i] (unit, (n, 2)): its extent along n."""
    s = shape_matrices(semi_axes, theta)
    n = np.asarray(normals, float)
    return np.sqrt(np.einsum("ni,nij,nj->n", n, s, n))


def pair_depths(sa, sb, d, samples=64):
    """Penetration depths (negative: apart) of pairs with shape matrices sa, sb (m, 2, 2) and
    centre offsets d = c_B - c_A (m, 2): the best of a scan, then Newton steps."""
    m = len(d)
    if m == 0:
        return np.zeros(0)
    phis = np.linspace(0.0, 2.0 * np.pi, samples, endpoint=False)
    n = np.stack([np.cos(phis), np.sin(phis)], axis=1)  # (samples, 2)
    ha = np.sqrt(np.einsum("ki,mij,kj->mk", n, sa, n))
    hb = np.sqrt(np.einsum("ki,mij,kj->mk", n, sb, n))
    f = ha + hb - d @ n.T
    best = np.argmin(f, axis=1)
    depth, _ = _newton_depths(sa, sb, d, phis[best])
    return np.minimum(depth, f[np.arange(m), best])


def pairs_within(x, reach, cell=None):
    """Index pairs (i < j) whose centres are closer than reach_i + reach_j, and their offsets x_j - x_i
    (nearest image in a periodic rectangle ``cell`` (2,))."""
    from scipy.spatial import cKDTree

    if cell is None:
        tree = cKDTree(x)
    else:
        tree = cKDTree(np.mod(x, cell), boxsize=cell)
    pairs = tree.query_pairs(2.0 * reach.max(), output_type="ndarray")
    if not len(pairs):
        return pairs.reshape(0, 2), np.zeros((0, 2))
    i, j = pairs[:, 0], pairs[:, 1]
    d = x[j] - x[i]
    if cell is not None:
        d -= cell * np.round(d / cell)
    keep = np.hypot(d[:, 0], d[:, 1]) < reach[i] + reach[j]
    return pairs[keep], d[keep]


def max_ellipse_overlap(positions, semi_axes, orientations, cell=None):
    """Largest exact overlap depth of ellipses, relative to the smallest minor diameter (0 if none)."""
    x = np.asarray(positions, float)[:, :2]
    ab = np.asarray(semi_axes, float)
    pairs, d = pairs_within(x, ab[:, 0], cell)
    if not len(pairs):
        return 0.0
    s = shape_matrices(ab, np.asarray(orientations, float))
    depth = pair_depths(s[pairs[:, 0]], s[pairs[:, 1]], d)
    return float(max(depth.max(), 0.0) / (2.0 * ab[:, 1].min()))
