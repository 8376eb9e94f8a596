"""Periodic links of a frame, and cutting a periodic configuration into an RVE.

A periodic cell with lattice vectors P_alpha (rows of ``cell``) is cut into an RVE
whose opposite frame faces are exact translates: the atoms on a - face are kept
at their position near the face and copied to + P_alpha (edge atoms to the three
other edges, a corner atom to the seven other corners). Every copy is a separate
atom, linked to its - original (a star of links for edges and corners); the
links are what the periodic constraint P pairs.

Cell coordinates ``t = (x - lo) P^-1`` are exactly 0 or 1 on a face; the
surface triangulation (:mod:`rvelab.builders.surface`) uses them, so the + faces
are meshed exactly as translates of the - faces.
"""

from dataclasses import dataclass

import numpy as np

from rvelab.errors import SetupError


def periodic_links(t, tags, decimals=9):
    """Links between frame atoms that are translates of each other by lattice vectors.

    Parameters
    ----------
    t : (M, d) float array
        Cell coordinates of frame atoms (0 or 1 exactly on faces).
    tags : (M,) int array
        Their atom tags.
    decimals : int
        Cell coordinates are compared after rounding to this many decimals.

    Returns
    -------
    links : (L, 2) int array
        ``tag_minus tag_plus``: the original (all cell coordinates < 1) linked to
        each of its copies.
    unlinked : (K,) int array
        Tags of frame atoms without a translate.
    """
    t = np.asarray(t, dtype=float)
    tags = np.asarray(tags, dtype=np.int64)
    key = np.round(np.mod(t, 1.0), decimals)
    key[key == 1.0] = 0.0
    groups = {}
    for i, k in enumerate(map(tuple, key.tolist())):
        groups.setdefault(k, []).append(i)
    links, unlinked = [], []
    for members in groups.values():
        if len(members) == 1:
            unlinked.append(tags[members[0]])
            continue
        members = np.array(members)
        orig = members[np.all(t[members] < 1.0 - 10.0 ** -decimals, axis=1)]
        if len(orig) != 1:
            raise SetupError(
                f"periodic_links: atoms {tags[members].tolist()} are translates of each other but "
                f"{len(orig)} of them lie inside the cell (need exactly one original)"
            )
        for j in members[members != orig[0]]:
            links.append((tags[orig[0]], tags[j]))
    links = np.array(sorted(links), dtype=np.int64).reshape(-1, 2)
    return links, np.array(sorted(unlinked), dtype=np.int64)


@dataclass
class PeriodicCut:
    """Result of :func:`cut_periodic`.

    Attributes
    ----------
    positions : (N, 3) float array
        RVE positions: bulk atoms, then - face originals, then their copies.
    source : (N,) int array
        Index of the periodic atom each RVE atom is an image of.
    t : (N, d) float array
        Cell coordinates used for the frame surface (snapped to 0/1 on faces).
    frame : (N,) bool array
        Frame atoms (originals and copies).
    """

    positions: np.ndarray
    source: np.ndarray
    t: np.ndarray
    frame: np.ndarray


def cut_periodic(positions, cell, faces, wrapped_t, dimension):
    """Cut a periodic configuration into an RVE with exact translate faces.

    Parameters
    ----------
    positions : (n, 3) float array
        One image of every periodic atom (any image).
    cell : (3, 3) float array
        Lattice vectors P_alpha as rows (2D: the third row is e_z).
    faces : (n, dimension) bool array
        ``faces[i, a]`` is True if atom i is on the boundary pair of direction a.
    wrapped_t : (n, dimension) float array
        Cell coordinates in which the boundary is at 0 (it may differ from the
        affine coordinates for a cell with curved sides); atoms on a face of
        direction a are placed at their image nearest to ``wrapped_t[a] = 0``,
        the others at their image with ``wrapped_t[a]`` in [0, 1). The caller
        computes them from its cell origin; the cut itself needs no origin (it
        only shifts atoms by whole lattice vectors).
    dimension : int

    Returns
    -------
    PeriodicCut
    """
    x = np.asarray(positions, dtype=float)
    cell = np.asarray(cell, dtype=float)
    d = dimension
    s = np.asarray(wrapped_t, dtype=float)
    # image choice: shift so that s is in [-0.5, 0.5) on a face direction, [0, 1) otherwise
    shift = np.where(faces, -np.floor(s + 0.5), -np.floor(s))
    s_img = s + shift
    base = x + shift @ cell[:d]
    bulk = ~faces.any(axis=1)
    out_pos, out_src, out_t, out_frame = [], [], [], []
    order = np.concatenate([np.nonzero(bulk)[0], np.nonzero(~bulk)[0]])
    copies = []
    for i in order:
        t = s_img[i].copy()
        t[faces[i]] = 0.0
        out_pos.append(base[i])
        out_src.append(i)
        out_t.append(t)
        out_frame.append(not bulk[i])
        if bulk[i]:
            continue
        dirs = np.nonzero(faces[i])[0]
        for m in range(1, 2 ** len(dirs)):
            sel = dirs[[(m >> k) & 1 == 1 for k in range(len(dirs))]]
            tc = t.copy()
            tc[sel] = 1.0
            copies.append((base[i] + cell[sel].sum(axis=0), i, tc))
    for p, i, tc in copies:
        out_pos.append(p)
        out_src.append(i)
        out_t.append(tc)
        out_frame.append(True)
    return PeriodicCut(
        positions=np.array(out_pos),
        source=np.array(out_src, dtype=np.int64),
        t=np.array(out_t),
        frame=np.array(out_frame, dtype=bool),
    )
