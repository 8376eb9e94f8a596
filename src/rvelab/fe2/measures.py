"""Quantities read off an FE² state for its record, its plot and its export: rotations and contacts."""

import numpy as np


def rotation_angle(F):
    """Angle (rad) of the rotation R of F = R U, in the 1-2 plane, for F (..., 3, 3)."""
    F = np.asarray(F)
    return np.arctan2(F[..., 1, 0] - F[..., 0, 1], F[..., 0, 0] + F[..., 1, 1])


def contacts(x, r):
    """Pairs (i, j) in contact and their overlaps, for positions (N, 2) and radii (N,)."""
    from scipy.spatial import cKDTree

    pairs = np.array(sorted(cKDTree(x).query_pairs(2 * r.max())), dtype=int).reshape(-1, 2)
    if not len(pairs):
        return pairs, np.zeros(0)
    dist = np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1)
    overlap = r[pairs[:, 0]] + r[pairs[:, 1]] - dist
    keep = overlap > 0
    return pairs[keep], overlap[keep]
