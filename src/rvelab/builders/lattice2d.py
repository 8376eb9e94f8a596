"""2D triangular lattices with point defects and voids (thesis 10.2.1, 10.2.2, 10.2.4).

Rows ``j = 0..ny`` lie at ``y = j a sqrt(3)/2``; even rows hold ``nx + 1`` atoms at
``x = i a``, odd rows ``nx`` atoms at ``x = (i + 1/2) a``. The surface atoms are the
bottom and top rows and the first and last atom of every other row, so the
sides zig-zag (thesis 10.2.4: nx = 50, ny = 57 gives 2929 sites and 213 surface
atoms). The frame surface is the polygon through them.
"""

import numpy as np

from rvelab.builders.crystal import crystal_block
from rvelab.errors import SetupError

ROW = np.sqrt(3.0) / 2.0


def triangular_sites(nx, ny, a):
    """Sites of the ``nx`` x ``ny`` patch: positions (k, 3) and row index (k,)."""
    pts, rows = [], []
    for j in range(ny + 1):
        xs = np.arange(nx + 1) if j % 2 == 0 else np.arange(nx) + 0.5
        pts.append(np.column_stack([xs * a, np.full(len(xs), j * ROW * a), np.zeros(len(xs))]))
        rows.append(np.full(len(xs), j))
    return np.concatenate(pts), np.concatenate(rows)


def _pt(p):
    return f"({float(p[0]):.6g}, {float(p[1]):.6g})"


def _surface_of_rows(x, rows, ny):
    surf = (rows == 0) | (rows == ny)
    for j in range(1, ny):
        idx = np.nonzero(rows == j)[0]
        if len(idx):
            surf[idx[np.argmin(x[idx, 0])]] = True
            surf[idx[np.argmax(x[idx, 0])]] = True
    return surf


def triangular_lattice(nx, ny, a, *, vacancies=(), interstitials=(), void=None, thickness=0.0,
                       mass=1.0):
    """2D triangular lattice patch whose frame is its surface atoms.

    Parameters
    ----------
    nx : int
        Lattice spacings along x (even rows have nx + 1 atoms), >= 2.
    ny : int
        Row spacings along y (ny + 1 rows), >= 2.
    a : float
        Nearest-neighbour distance (length units).
    vacancies : sequence of (x, y)
        Remove the site nearest to each point (must be an interior site).
    interstitials : sequence of (x, y)
        Add an atom at each point (inside the patch, not on a site).
    void : (cx, cy, ax, ay), optional
        Remove the sites strictly inside the ellipse with centre (cx, cy) and
        semi-axes ax, ay (length units).
    thickness : float
        Frame layer width (length units); 0 = the surface atoms only.
    mass : float

    Returns
    -------
    RVE
        Opposite side atoms that are translates (even-row ends; bottom and top rows
        when ny is even) are linked; the odd-row ends of the zig-zag sides have no
        translate and stay unlinked (``unlinked_frame_atoms`` in the summary).
    """
    name = "triangular_lattice"
    for label, v in (("nx", nx), ("ny", ny)):
        if isinstance(v, bool) or int(v) != v or v < 2:
            raise SetupError(f"{name}: {label} must be an integer >= 2, got {v}")
    if not a > 0:
        raise SetupError(f"{name}: nearest-neighbour distance a must be > 0, got {a}")
    nx, ny = int(nx), int(ny)
    x, rows = triangular_sites(nx, ny, a)
    surf = _surface_of_rows(x, rows, ny)
    remove = np.zeros(len(x), dtype=bool)
    info = {"lattice": {"type": "triangular", "a": float(a), "nx": nx, "ny": ny, "sites": int(len(x))}}
    for p in vacancies:
        k = int(np.argmin(np.hypot(x[:, 0] - p[0], x[:, 1] - p[1])))
        if surf[k]:
            raise SetupError(f"{name}: vacancy at {_pt(p)} would remove the surface atom at "
                             f"{_pt(x[k])}; vacancies must be interior sites")
        remove[k] = True
    if void is not None:
        cx, cy, ax, ay = (float(v) for v in void)
        if not (ax > 0 and ay > 0):
            raise SetupError(f"{name}: void semi-axes must be > 0, got {ax}, {ay}")
        inside = ((x[:, 0] - cx) / ax) ** 2 + ((x[:, 1] - cy) / ay) ** 2 < 1.0
        if np.any(inside & surf):
            raise SetupError(f"{name}: void {tuple(float(v) for v in void)} reaches the surface; it must lie inside the patch")
        info["void"] = {"centre": [cx, cy], "semi_axes": [ax, ay], "removed_atoms": int(inside.sum())}
        remove |= inside
    info["defects"] = {"vacancies": [list(map(float, p)) for p in vacancies],
                       "interstitials": [list(map(float, p)) for p in interstitials]}
    keep = ~remove
    x, surf = x[keep], surf[keep]
    extra = np.array([[float(p[0]), float(p[1]), 0.0] for p in interstitials]).reshape(-1, 3)
    width, height = nx * a, ny * ROW * a
    for p in extra:
        if not (0 < p[0] < width and 0 < p[1] < height):
            raise SetupError(f"{name}: interstitial at {_pt(p)} is outside the patch "
                             f"(0..{width}, 0..{height})")
        if np.hypot(*(x[:, :2] - p[:2]).T).min() < 0.25 * a:
            raise SetupError(f"{name}: interstitial at {_pt(p)} sits on a lattice site")
    x = np.concatenate([x, extra])
    surf = np.concatenate([surf, np.zeros(len(extra), dtype=bool)])
    return crystal_block(x, 2, surface=surf, thickness=thickness, builder=name, mass=mass, info=info)
