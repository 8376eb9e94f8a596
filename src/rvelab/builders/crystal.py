"""Crystal RVEs: lattice blocks whose frame is the layer of surface atoms.

The block's far faces are included (thesis 10.1.1), so the atoms on opposite
faces of a perfect lattice are translates of each other and are linked for the
periodic constraint. The frame surface is the bounding box of the atoms,
triangulated face by face (3D) or the polygon through the surface atoms (2D).
"""

import numpy as np

from rvelab.builders.periodic_cut import periodic_links
from rvelab.builders.rve import RVE
from rvelab.builders.surface import area_vectors, cell_surface, enclosed_volume, star_polygon
from rvelab.errors import SetupError
from rvelab.frame import Frame, RVEInfo

_TOL = 1e-9  # relative to the block size: "on a face"


def crystal_block(positions, dimension, *, surface=None, thickness=0.0, builder="crystal_block",
                  mass=1.0, info=None):
    """RVE from the atoms of a crystal block; frame = surface atoms (+ an optional layer).

    Parameters
    ----------
    positions : (N, 3) float array
        Atom positions (z = 0 in 2D); tags are 1..N in this order.
    dimension : int
        2 or 3.
    surface : (N,) bool array, optional
        Surface atoms (they carry the frame surface and its area vectors). Default:
        the atoms on the faces of the bounding box. A 2D surface that is not on the
        box sides (zig-zag sides of a triangular lattice) is closed as a polygon
        ordered by angle about the box centre.
    thickness : float
        Width of the frame layer (length units): atoms within this distance of the
        bounding box are frame atoms too (with zero area vector). 0 gives one
        atomic layer.
    builder : str
        Name recorded in the summary and used in error messages.
    mass : float
        Atom mass for the data file.
    info : dict, optional
        Extra summary entries (lattice, thesis counts, ...).

    Returns
    -------
    RVE
    """
    x = np.asarray(positions, dtype=float).reshape(-1, 3)
    d = int(dimension)
    if d not in (2, 3):
        raise SetupError(f"{builder}: dimension must be 2 or 3, got {dimension}")
    if not thickness >= 0:
        raise SetupError(f"{builder}: frame thickness must be >= 0 (length units), got {thickness}")
    lo, hi = x[:, :d].min(axis=0), x[:, :d].max(axis=0)
    size = hi - lo
    if np.any(size <= 0):
        raise SetupError(f"{builder}: the atoms span no {d}D block (extent {size.tolist()})")
    t = (x[:, :d] - lo) / size
    t[np.abs(t) < _TOL] = 0.0
    t[np.abs(t - 1.0) < _TOL] = 1.0
    on_face = np.any((t == 0.0) | (t == 1.0), axis=1)
    surface = on_face if surface is None else np.asarray(surface, dtype=bool)
    dist = np.minimum(t, 1.0 - t) * size
    frame = surface | np.any(dist <= thickness * (1 + _TOL), axis=1)

    sidx = np.nonzero(surface)[0]
    ncorner = int(np.count_nonzero(np.all((t == 0.0) | (t == 1.0), axis=1)))
    if d == 3 and ncorner != 8:
        raise SetupError(
            f"{builder}: the block has atoms at {ncorner} of the 8 corners of its bounding box; a cuboid "
            "frame needs all 8 (include the far faces, as fcc_cube does, or cut a periodic crystal)"
        )
    if d == 3 or np.all(on_face[sidx]):
        facets = cell_surface(t[sidx], d)
    else:
        centre = np.concatenate([lo + 0.5 * size, [0.0]])
        facets = star_polygon(x[sidx], centre)
    area_s = area_vectors(x[sidx], facets)
    volume = enclosed_volume(x[sidx], facets, d)

    tags = np.nonzero(frame)[0] + 1
    area = np.zeros((len(tags), 3))
    area[np.searchsorted(tags, sidx + 1)] = area_s
    links, unlinked = periodic_links(t[sidx], sidx + 1)
    origin = np.zeros(3)
    origin[:d] = lo + 0.5 * size
    fr = Frame(
        dimension=d,
        rves=[RVEInfo(volume=volume, origin=tuple(origin), tag_range=(1, len(x)))],
        tags=tags,
        area=area,
        links=links,
        facets=(sidx + 1)[facets],
    )
    cell = np.eye(3)
    cell[np.arange(d), np.arange(d)] = size
    summary = {"builder": builder, "thickness": float(thickness),
               "unlinked_frame_atoms": int(len(unlinked) + np.count_nonzero(frame & ~surface))}
    summary.update(info or {})
    return RVE(positions=x, dimension=d, frame=fr, cell=cell, mass=mass, info=summary)


def fcc_cube(n, a, *, void_radius=None, thickness=0.0, mass=1.0):
    """fcc cube of ``n``^3 unit cells including the far faces.

    Every lattice point with ``0 <= x, y, z <= n a`` is an atom, so the cube has
    (n+1)^3 + 3 n^2 (n+1) atoms (n = 10: 4631, with 1202 on the surface; thesis
    10.1.1). The RVE origin is the cube centre, its volume (n a)^3. Opposite
    surface atoms are linked (a star from the - original to each copy).

    Parameters
    ----------
    n : int
        Unit cells per edge, >= 1.
    a : float
        Lattice constant (length units).
    void_radius : float, optional
        Remove the atoms within this distance of the cube centre (length units;
        thesis 10.2.3: 2a in a 20^3 cube leaves 34320 atoms, 4802 on the surface).
    thickness : float
        Frame layer width (length units); 0 = the surface atoms only.
    mass : float
        Atom mass for the data file.
    """
    if isinstance(n, bool) or int(n) != n or n < 1:
        raise SetupError(f"fcc_cube: n must be an integer >= 1, got {n}")
    if not a > 0:
        raise SetupError(f"fcc_cube: lattice constant a must be > 0, got {a}")
    n = int(n)
    basis = np.array([[0, 0, 0], [0, 1, 1], [1, 0, 1], [1, 1, 0]]) / 2.0
    cells = np.stack(np.meshgrid(*[np.arange(n + 1)] * 3, indexing="ij"), -1).reshape(-1, 3)
    pts = (cells[:, None, :] + basis[None, :, :]).reshape(-1, 3)
    pts = pts[np.all(pts <= n + 1e-9, axis=1)]
    pts = pts[np.lexsort((pts[:, 0], pts[:, 1], pts[:, 2]))]
    info = {"lattice": {"type": "fcc", "a": float(a), "cells": [n, n, n]}}
    if void_radius is not None:
        r = float(void_radius) / a
        if not 0 < r < n / 2 - 0.5:
            raise SetupError(
                f"fcc_cube: void_radius must be > 0 and leave the surface layer intact "
                f"(< {(n / 2 - 0.5) * a}), got {void_radius}"
            )
        keep = np.linalg.norm(pts - n / 2.0, axis=1) > r + 1e-9
        info["void"] = {"centre": [n * a / 2.0] * 3, "radius": float(void_radius),
                        "removed_atoms": int(np.count_nonzero(~keep))}
        pts = pts[keep]
    return crystal_block(pts * a, 3, thickness=thickness, builder="fcc_cube", mass=mass, info=info)
