"""Frame surfaces: triangulated faces (3D) or boundary polygons (2D), area vectors, volume.

The frame surface runs through the centres of the frame particles (thesis 4.5.1).
Its facets are triangles in 3D and segments in 2D, ordered counter-clockwise seen
from outside, so their normals point outward. The area vector of a frame particle
is the sum over its facets of 1/3 (3D) or 1/2 (2D) of the facet's area normal
(thesis 4.47-4.48); for a closed surface ``sum_q A_q = 0`` and
``sum_q X_q (x) A_q = |V| 1`` exactly (a facet's share is its centroid times
its area normal), so ``|V| = (1/d) tr sum_q X_q (x) A_q``.

A cell-shaped RVE (cuboid, parallelepiped or a periodic cell with curved sides)
is described by the *cell coordinates* ``t`` of its frame points: ``t`` runs over
``[0, 1]^d`` and is exactly 0 or 1 on a face. Each face is triangulated in its
own two cell coordinates (scipy's ConvexHull of the 3D points would drop points
inside coplanar faces), so points on an edge are shared by both faces that meet
there and the surface is closed. Faces whose cell coordinates are the same give
the same triangulation, so the + face of a periodic RVE is meshed exactly as a
translate of its - face.
"""

import numpy as np

from rvelab.errors import SetupError


def area_vectors(positions, facets, n_atoms=None):
    """Area vectors of the vertices of a closed frame surface.

    Parameters
    ----------
    positions : (n, 2) or (n, 3) float array
        Vertex positions, indexed like the vertex indices in ``facets``.
    facets : (F, 3) or (F, 2) int array
        Triangles (3D) or segments (2D), counter-clockwise seen from outside.
    n_atoms : int, optional
        Number of output rows (default ``len(positions)``).

    Returns
    -------
    (n_atoms, 3) float array
        ``A_q`` in length^2 (3D) or length (2D, ``A_z = 0``): 1/3 of the area
        normal of every triangle at each of its vertices, or 1/2 of the outward
        normal of every segment (length times unit normal) at each end.
    """
    x = _as3(positions)
    facets = np.asarray(facets, dtype=np.int64)
    n = len(x) if n_atoms is None else int(n_atoms)
    out = np.zeros((n, 3))
    if facets.size == 0:
        return out
    if facets.shape[1] == 3:
        a = 0.5 * np.cross(x[facets[:, 1]] - x[facets[:, 0]], x[facets[:, 2]] - x[facets[:, 0]])
        for k in range(3):
            np.add.at(out, facets[:, k], a / 3.0)
    elif facets.shape[1] == 2:
        d = x[facets[:, 1]] - x[facets[:, 0]]
        normal = np.stack([d[:, 1], -d[:, 0], np.zeros(len(d))], axis=1)  # outward for CCW
        for k in range(2):
            np.add.at(out, facets[:, k], 0.5 * normal)
    else:
        raise SetupError(f"area_vectors: facets must have 2 (2D) or 3 (3D) columns, got {facets.shape[1]}")
    return out


def enclosed_volume(positions, facets, dimension):
    """Volume (area in 2D) enclosed by a closed, outward-oriented frame surface.

    Parameters
    ----------
    positions : (n, 2) or (n, 3) float array
    facets : (F, dimension) int array
    dimension : int
        2 (segments, shoelace formula) or 3 (triangles, divergence theorem).
    """
    x = _as3(positions)
    f = np.asarray(facets, dtype=np.int64)
    if dimension == 3:
        return float(np.einsum("ij,ij->i", x[f[:, 0]], np.cross(x[f[:, 1]], x[f[:, 2]])).sum() / 6.0)
    if dimension == 2:
        a, b = x[f[:, 0]], x[f[:, 1]]
        return float(0.5 * (a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1]).sum())
    raise SetupError(f"enclosed_volume: dimension must be 2 or 3, got {dimension}")


def triangulate_face(uv):
    """Delaunay triangulation of the points of one face in its own 2D coordinates.

    Parameters
    ----------
    uv : (k, 2) float array
        In-face coordinates; points on the face's boundary lie exactly on it.

    Returns
    -------
    (m, 3) int array
        Triangles of indices into ``uv``, counter-clockwise in (u, v).
    """
    from scipy.spatial import Delaunay

    uv = np.asarray(uv, dtype=float)
    if len(uv) < 3:
        raise SetupError(f"triangulate_face: a face needs at least 3 points, got {len(uv)}")
    if len(np.unique(uv, axis=0)) != len(uv):
        raise SetupError("triangulate_face: two frame points of one face have the same in-face coordinates")
    tri = Delaunay(uv)
    if len(tri.coplanar):
        raise SetupError(f"triangulate_face: {len(tri.coplanar)} face points were left out of the triangulation")
    t = tri.simplices.astype(np.int64)
    area = _area2(uv, t)
    t[area < 0] = t[area < 0][:, [0, 2, 1]]
    area = np.abs(area)
    if area.min() <= 1e-12 * area.sum():
        raise SetupError("triangulate_face: degenerate (zero-area) triangle in a face triangulation")
    return t


def cell_surface(t, dimension):
    """Closed frame surface of a cell-shaped RVE from the cell coordinates of its frame points.

    Parameters
    ----------
    t : (M, dimension) float array
        Cell coordinates of the frame points that lie on the surface: exactly 0
        or 1 along every direction in which the point is on a face, inside
        ``(0, 1)`` along the others. The 2^dimension corners must be present.
    dimension : int

    Returns
    -------
    (F, dimension) int array
        Triangles (3D) or segments (2D) of indices into ``t``, counter-clockwise
        seen from outside for a right-handed cell.
    """
    t = np.asarray(t, dtype=float).reshape(-1, dimension)
    on = (t == 0.0) | (t == 1.0)
    corners = np.all(on, axis=1)
    if corners.sum() != 2**dimension or len(np.unique(t[corners], axis=0)) != 2**dimension:
        raise SetupError(
            f"cell_surface: the frame needs exactly one point at each of the {2**dimension} cell corners, "
            f"got {int(corners.sum())} corner points"
        )
    if dimension == 2:
        facets = _cell_polygon(t)
    elif dimension == 3:
        facets = []
        for a in range(3):
            b, c = (a + 1) % 3, (a + 2) % 3
            for side in (0.0, 1.0):
                idx = np.nonzero(t[:, a] == side)[0]
                uv = t[idx][:, [b, c]]
                order = np.lexsort((uv[:, 1], uv[:, 0]))  # same points, same triangulation
                tri = idx[order][triangulate_face(uv[order])]
                facets.append(tri if side == 1.0 else tri[:, [0, 2, 1]])
        facets = np.concatenate(facets)
    else:
        raise SetupError(f"cell_surface: dimension must be 2 or 3, got {dimension}")
    check_closed(facets, dimension)
    return facets


def star_polygon(points, centre=None):
    """Boundary polygon through points ordered by angle about a centre (counter-clockwise).

    For a boundary that every ray from ``centre`` crosses once (a circle, a
    rectangle with zig-zag sides); the result is checked to be a simple polygon.

    Returns
    -------
    (M, 2) int array
        Segments ``(i, j)`` of indices into ``points``.
    """
    p = np.asarray(points, dtype=float)[:, :2]
    c = p.mean(axis=0) if centre is None else np.asarray(centre, dtype=float)[:2]
    ang = np.arctan2(p[:, 1] - c[1], p[:, 0] - c[0])
    order = np.lexsort((np.hypot(*(p - c).T), ang))
    if np.any(np.diff(ang[order]) == 0.0):
        raise SetupError("star_polygon: two boundary points lie on one ray from the centre")
    seg = np.stack([order, np.roll(order, -1)], axis=1)
    if _segments_cross(p, seg):
        raise SetupError("star_polygon: the boundary polygon intersects itself")
    return seg


def check_closed(facets, dimension):
    """Raise :class:`SetupError` unless every edge is used once in each direction."""
    f = np.asarray(facets, dtype=np.int64)
    if dimension == 2:
        ends = np.concatenate([f[:, 0], f[:, 1]])
        counts = np.bincount(ends) if len(ends) else np.zeros(0, int)
        starts, stops = np.bincount(f[:, 0], minlength=len(counts)), np.bincount(f[:, 1], minlength=len(counts))
        if np.any(starts != stops) or np.any(counts[counts > 0] != 2):
            raise SetupError("check_closed: the frame polygon is not a closed chain of segments")
        return
    edges = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    key = {tuple(e) for e in edges.tolist()}
    if len(key) != len(edges):
        raise SetupError("check_closed: a directed edge of the frame surface is used twice")
    missing = [e for e in key if (e[1], e[0]) not in key]
    if missing:
        raise SetupError(f"check_closed: the frame surface has {len(missing)} open edges, e.g. {missing[0]}")


def _as3(positions):
    x = np.asarray(positions, dtype=float)
    if x.ndim != 2 or x.shape[1] not in (2, 3):
        raise SetupError(f"surface: positions must have shape (n, 2) or (n, 3), got {x.shape}")
    if x.shape[1] == 2:
        x = np.column_stack([x, np.zeros(len(x))])
    return x


def _area2(uv, t):
    a, b, c = uv[t[:, 0]], uv[t[:, 1]], uv[t[:, 2]]
    return 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))


def _cell_polygon(t):
    """Counter-clockwise polygon of a 2D cell: bottom, right, top, left side."""
    sides = [
        (t[:, 1] == 0.0, t[:, 0]),
        (t[:, 0] == 1.0, t[:, 1]),
        (t[:, 1] == 1.0, -t[:, 0]),
        (t[:, 0] == 0.0, -t[:, 1]),
    ]
    loop = []
    for mask, key in sides:
        idx = np.nonzero(mask)[0]
        for i in idx[np.argsort(key[idx], kind="stable")]:
            if not loop or loop[-1] != i:
                loop.append(int(i))
    if loop[0] == loop[-1]:
        loop.pop()
    loop = np.array(loop)
    return np.stack([loop, np.roll(loop, -1)], axis=1)


def _segments_cross(p, seg):
    """True if two non-adjacent segments of a polygon intersect (O(M^2), for frames)."""
    a, b = p[seg[:, 0]], p[seg[:, 1]]
    m = len(seg)

    def orient(p0, p1, q):
        return np.sign((p1[..., 0] - p0[..., 0]) * (q[..., 1] - p0[..., 1])
                       - (p1[..., 1] - p0[..., 1]) * (q[..., 0] - p0[..., 0]))

    for i in range(m):
        j = np.arange(i + 2, m)
        if i == 0:
            j = j[j != m - 1]
        if not len(j):
            continue
        d1 = orient(a[i], b[i], a[j])
        d2 = orient(a[i], b[i], b[j])
        d3 = orient(a[j], b[j], a[i][None])
        d4 = orient(a[j], b[j], b[i][None])
        if np.any((d1 * d2 < 0) & (d3 * d4 < 0)):
            return True
    return False


def rereferenced(frame, positions):
    """The frame with area vectors and volumes recomputed for new reference positions.

    For a reference configuration that is not the built one (for example a
    crystal cluster relaxed free before the frame is applied): the facets are
    kept, the area vectors and each RVE's |V| follow ``positions`` so that
    sum_q X_q (x) A_q = |V| 1 holds there exactly.

    Parameters
    ----------
    frame : rvelab.frame.Frame
        With facets (and area vectors if the traction constraint is to use it).
    positions : (N, 3) float array
        Positions of atoms 1..N (row ``tag - 1``).
    """
    import copy

    x = np.asarray(positions, dtype=float)
    out = copy.deepcopy(frame)
    if not len(frame.facets):
        return out
    index = {int(t): q for q, t in enumerate(frame.tags)}
    area = np.zeros((len(frame.tags), 3))
    for k, rve in enumerate(out.rves):
        sel = np.asarray(frame.facet_rve) == k
        tags = np.unique(frame.facets[sel])
        local = np.searchsorted(tags, frame.facets[sel])
        pts = x[tags - 1]
        a = area_vectors(pts, local)
        for t, ak in zip(tags, a):
            area[index[int(t)]] = ak
        rve.volume = float(enclosed_volume(pts - np.asarray(rve.origin), local, frame.dimension))
    out.area = area
    return out
