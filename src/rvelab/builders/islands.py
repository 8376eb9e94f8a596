"""K copies of an RVE as islands in one box, for one fix driving many RVEs (FE²).

The copies sit on a grid with ``gap`` between their bounding boxes, so no
interaction reaches from one island to the next when ``gap`` exceeds the
interaction cutoff (plus the neighbor skin). Copy k holds tags
``k N + 1 .. (k + 1) N`` and RVE k of the frame file.
"""

import numpy as np

from rvelab.builders.rve import RVE
from rvelab.errors import SetupError
from rvelab.frame import Frame, RVEInfo


def islands(rve, count, gap):
    """An RVE holding ``count`` translated copies of ``rve``, each its own RVE in the frame.

    Parameters
    ----------
    rve : RVE
        One built RVE (a single RVE in its frame).
    count : int
        Number of copies K >= 1, laid out on a near-square (2D) or near-cubic grid.
    gap : float
        Distance between the bounding boxes (with particle radii) of neighbouring
        copies, length units; must exceed the interaction cutoff plus skin.
    """
    if isinstance(count, bool) or int(count) != count or count < 1:
        raise SetupError(f"islands: count must be an integer >= 1, got {count}")
    if not gap > 0:
        raise SetupError(f"islands: gap must be > 0 (length units, above the cutoff), got {gap}")
    if len(rve.frame.rves) != 1:
        raise SetupError(f"islands: the RVE must hold one RVE, it holds {len(rve.frame.rves)}")
    d, n, k = rve.dimension, rve.natoms, int(count)
    x = np.asarray(rve.positions, dtype=float)
    r = np.zeros(n) if rve.radii is None else np.asarray(rve.radii)
    size = (x + r[:, None]).max(axis=0) - (x - r[:, None]).min(axis=0)
    side = int(np.ceil(k ** (1.0 / d) - 1e-9))
    grid = np.stack(np.unravel_index(np.arange(k), (side,) * d), axis=1)
    shift = np.zeros((k, 3))
    shift[:, :d] = grid * (size[:d] + gap)

    fr = rve.frame
    info = fr.rves[0]
    tags = lambda t, c: np.asarray(t) + c * n  # noqa: E731
    frame = Frame(
        dimension=d,
        rves=[RVEInfo(info.volume, tuple(np.asarray(info.origin) + shift[c]), (c * n + 1, (c + 1) * n))
              for c in range(k)],
        tags=np.concatenate([tags(fr.tags, c) for c in range(k)]),
        rve=np.repeat(np.arange(k), len(fr.tags)),
        area=None if fr.area is None else np.tile(fr.area, (k, 1)),
        links=np.concatenate([tags(fr.links, c) for c in range(k)]),
        facets=np.concatenate([tags(fr.facets, c) for c in range(k)]),
        facet_rve=np.repeat(np.arange(k), len(fr.facets)),
    )
    info_out = dict(rve.info, islands=k, island_gap=float(gap))
    shapes = {}
    if rve.semi_axes is not None:  # ellipses: every copy keeps the shapes and orientations
        shapes = {"semi_axes": np.tile(rve.semi_axes, (k, 1)), "orientations": np.tile(rve.orientations, k)}
    return RVE(positions=np.concatenate([x + shift[c] for c in range(k)]), dimension=d, frame=frame,
               cell=rve.cell, radii=None if rve.radii is None else np.tile(r, k), density=rve.density,
               mass=rve.mass, info=info_out, **shapes)
