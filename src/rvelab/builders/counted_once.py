"""Each physical interaction once: the pairs an RVE cut from a periodic cell holds twice.

A cut (:mod:`rvelab.builders.periodic_cut`) keeps every atom of a - face and
adds its copies translated by the cell vectors P_a; an atom is the + copy
along a if its offset from its original holds P_a. Two atoms that are both +
copies along the same a are the translate of two atoms 1 P_a lower, which the
RVE holds as well: their interaction is the same physical one, counted twice
(on a face, or four times along an edge). Excluding from the neighbour lists
every pair of two + copies along a common axis leaves each translate class of
pairs exactly once, the one with the lowest offsets (doc/exact_constraints.md):

    neigh_modify exclude group rvelab_copies_a rvelab_copies_a   (one per axis a)

Exact for pair interactions whose every bond has a translate inside the closed
cell (nearest neighbours of a lattice whose faces are lattice planes, contacts
of a packing's frame particles) while the copies stay the translates of their
originals (D, and P when enforced exactly). Not exact for many-body potentials
(an EAM copy's density loses the excluded neighbours, and both the original's
and the copy's embedding energies are counted), for bonds that cross the cell
boundary between interior atoms, or under S, whose copies move on their own.
"""

import numpy as np

from rvelab.errors import SetupError

GROUP = "rvelab_copies_{}"


def copy_axes(positions, links, cell, dimension, tol=1e-6):
    """For every linked copy the cell vectors its offset from the original holds.

    Parameters
    ----------
    positions : (N, 3) array
        Reference positions by tag (tag t at row t - 1).
    links : (L, 2) int array
        ``tag_minus tag_plus``: original and copy (:func:`~rvelab.builders.periodic_cut.periodic_links`).
    cell : (3, 3) array
        Cell vectors as rows.
    dimension : int

    Returns
    -------
    dict
        copy tag -> (dimension,) 0/1 integer array, its offset in cell vectors.
    """
    x = np.asarray(positions, dtype=float)
    d = int(dimension)
    inverse = np.linalg.inv(np.asarray(cell, dtype=float)[:d, :d])
    out = {}
    for minus, plus in np.asarray(links, dtype=np.int64).reshape(-1, 2):
        n = (x[plus - 1, :d] - x[minus - 1, :d]) @ inverse
        whole = np.rint(n)
        if np.abs(n - whole).max() > tol or not np.isin(whole, (0.0, 1.0)).all() or not whole.any():
            raise SetupError(f"counted once: link {minus} {plus} is not a translate by a sum of distinct cell "
                             f"vectors (offset {np.round(n, 6).tolist()} cell vectors); it is not a periodic cut")
        out[int(plus)] = whole.astype(int)
    return out


def copy_groups(positions, links, cell, dimension):
    """Per cell axis a, the sorted tags of the + copies along a (empty axes left out)."""
    axes = copy_axes(positions, links, cell, dimension)
    groups = {}
    for a in range(int(dimension)):
        tags = sorted(t for t, n in axes.items() if n[a])
        if tags:
            groups[a + 1] = tags
    return groups


def exclusion_commands(groups):
    """LAMMPS commands that leave the pairs of two + copies along one axis out of the neighbour lists."""
    lines = [f"group {GROUP.format(a)} id {' '.join(map(str, tags))}" for a, tags in groups.items()]
    if groups:
        lines.append("neigh_modify " + " ".join(f"exclude group {GROUP.format(a)} {GROUP.format(a)}"
                                                 for a in groups))
    return lines


def rve_exclusions(rve):
    """The exclusion commands of a built :class:`~rvelab.builders.rve.RVE` ([] without periodic links)."""
    if rve.cell is None or len(rve.frame.links) == 0:
        return []
    return exclusion_commands(copy_groups(rve.positions, rve.frame.links, rve.cell, rve.dimension))
