"""Contacts of the frame particles of a granular RVE: which have none, and which lost them.

A frame particle that loses all its contacts (a loose frame under S in
tension, a face particle pulled off the packing) no longer transmits load
between the packing and the constraint: the constraint still moves it, but
the RVE's stress no longer sees the material behind it. The driver counts such
particles after every granular load step (:class:`FrameContacts`), records
the counts and warns (:class:`rvelab.errors.ContactLossWarning`).

A *frame particle* is one frame atom under D and S. Under P the copies of one
particle on opposite faces (linked in the frame file) are one particle: its
contacts are those of all its copies, since a copy that only grazes its face
often has none while the particle is held through the others.

Contacts are those of ``compute contact/atom`` (two particles closer than the
sum of their radii).
"""

import numpy as np

from rvelab.engine import gather_by_id


def _groups(tags, links):
    """Index of the group of each frame atom (connected components of the link graph)."""
    index = {int(t): q for q, t in enumerate(tags)}
    parent = list(range(len(tags)))

    def root(q):
        while parent[q] != q:
            parent[q] = parent[parent[q]]
            q = parent[q]
        return q

    for a, b in links:
        ra, rb = root(index[int(a)]), root(index[int(b)])
        if ra != rb:
            parent[max(ra, rb)] = min(ra, rb)
    roots = np.array([root(q) for q in range(len(tags))])
    _, group = np.unique(roots, return_inverse=True)
    return group.reshape(-1)


class FrameContacts:
    """Contact bookkeeping of the frame particles of one constraint's run.

    Parameters
    ----------
    frame : rvelab.frame.Frame
        The RVE's frame (tags, links).
    constraint : str
        ``"D"``, ``"P"`` or ``"S"``; under P linked copies count as one particle.
    compute : str
        ID of the ``compute contact/atom`` of the instance.
    history : (k, M) array, optional
        Contacts of every frame atom at the earlier load steps (the
        ``frame_contacts`` rows of the result file, when a run is resumed), so
        a particle that had contacts before the restart counts as having had them.
    """

    def __init__(self, frame, constraint, compute="rvelab_contacts", history=None):
        self.tags = np.asarray(frame.tags, dtype=np.int64)
        self.compute = compute
        links = frame.links if constraint == "P" else np.zeros((0, 2), dtype=np.int64)
        self.group = _groups(self.tags, links)
        self.particles = int(self.group.max()) + 1 if len(self.group) else 0
        self.touched = np.zeros(self.particles, dtype=bool)
        if history is not None and len(history):
            for row in np.asarray(history, dtype=float).reshape(-1, len(self.tags)):
                self.touched |= self._per_particle(row) > 0

    def _per_particle(self, per_atom):
        return np.bincount(self.group, weights=per_atom, minlength=self.particles)

    def counts(self, lmp):
        """Contacts of every frame atom now, (M,) in the order of the frame's tags."""
        from lammps import LMP_STYLE_ATOM, LMP_TYPE_VECTOR

        lmp.extract_compute(self.compute, LMP_STYLE_ATOM, LMP_TYPE_VECTOR)  # evaluates it if stale
        every = gather_by_id(lmp, f"c_{self.compute}")
        return every[self.tags - 1]

    def update(self, per_atom):
        """Account for one load step's contacts (M,): returns (without, lost).

        ``without``: frame particles with no contact now; ``lost``: those of
        them that had a contact at the end of an earlier load step of this run.
        """
        c = self._per_particle(np.asarray(per_atom, dtype=float))
        none = c == 0
        lost = int(np.count_nonzero(none & self.touched))
        self.touched |= ~none
        return int(np.count_nonzero(none)), lost
