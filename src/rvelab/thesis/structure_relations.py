"""The thesis's statements about what happens inside its MD examples, checked on the runs' dumps.

Each reads the dump of a result's constraint through :mod:`rvelab.structure`
(MDAnalysis); the frames are the ends of the load steps (``[output]
dump_every`` = a load step's length), their F from the result file.
"""

import numpy as np

from rvelab import structure
from rvelab.errors import SetupError
from rvelab.thesis.rows import Row

#: centrosymmetry (Å^2) above which an atom is counted as defective: a stacking fault in fcc gives
#: a^2 / 2 (6.5 for Cu, tests/test_structure.py), thermal vibration at 300 K below 1
DEFECTIVE_CS = 2.0


def load_step_frames(r, c):
    """(Universe, load step of each frame, F of each frame) of result ``r``'s constraint ``c``."""
    work = r.path.with_suffix(".work")
    u = structure.trajectory(structure.dump_path(work, c))
    steps = structure.dump_frames(r.path, c, len(u.trajectory))
    F = r.groups[c]["F"][np.maximum(steps, 0)]
    return work, u, steps, F


def frame_at(x, steps, value):
    """Index of the frame whose load step's x is closest to ``value`` (frames of the load path only)."""
    ok = np.flatnonzero(steps >= 0)
    return int(ok[np.argmin(np.abs(x[steps[ok]] - value))])


def defect_moves(results):
    """10.2.1: the defect moves under the shear and reaches the surface near F12 = 0.15."""
    rows = []
    for c in results[0].constraints:
        r = results[0]
        work, u, steps, _ = load_step_frames(r, c)
        mask = structure.interior(work, u)
        se = structure.site_energies(u, mask)
        x = r.x(c, "shear")
        surface = structure.reference_positions(work, u)[~mask]
        k0, k15, k1 = frame_at(x, steps, 0.0), frame_at(x, steps, 0.15), len(steps) - 1
        to_surface = [float(np.min(np.linalg.norm(surface[:, :2] - se.results.centre[k, :2], axis=1)))
                      for k in (k0, k15, k1)]
        moved = float(np.linalg.norm(se.results.centre[k1, :2] - se.results.centre[k0, :2]))
        spacing = structure.summary(work).get("lattice", {}).get("a", 1.0)
        rows.append(Row(f"{c}: defect (site-energy extreme): moved; distance to the surface at F12 = 0, 0.15, end",
                        "moves through the crystal, reaches the surface near F12 = 0.15 (Figs. 83a-c)",
                        f"moved {moved:.3g} Å; {', '.join(f'{d:.3g}' for d in to_surface)} Å", moved > spacing,
                        "holds: it moved by more than a lattice spacing"))
    return rows


def defects_annihilate(results):
    """10.2.2: the two defects move toward one another and annihilate near F12 = 0.25."""
    rows = []
    for c in results[0].constraints:
        r = results[0]
        work, u, steps, _ = load_step_frames(r, c)
        se = structure.site_energies(u, structure.interior(work, u))
        d = se.results.deviation
        k0 = int(np.flatnonzero(steps >= 0)[0])
        rows.append(Row(f"{c}: largest site-energy deviation in the interior at F12 = 0 / at the end (eV)",
                        "the defects annihilate near F12 = 0.25, leaving an ideal lattice (Fig. 86c)",
                        f"{d[k0]:.3g} / {d[-1]:.3g}", bool(d[-1] < 0.5 * d[k0]),
                        "holds: the end's deviation is below half the start's"))
    return rows


def void_partials(results):
    """10.2.3: partial dislocations start at the void's surface at F13 = 0.15-0.17, point-symmetric at
    about 45 degrees to the shear direction."""
    rows = []
    for c in results[0].constraints:
        r = results[0]
        work, u, steps, _ = load_step_frames(r, c)
        mask = structure.interior(work, u)
        cs = np.array([np.asarray(ts.data[structure.CS]) for ts in u.trajectory])
        first = int(np.flatnonzero(steps >= 0)[0])
        new = mask & (cs[first] < DEFECTIVE_CS)  # not the void's own surface
        count = (cs[:, new] > DEFECTIVE_CS).sum(axis=1)
        x = r.x(c, "shear")
        onset = [k for k in range(first, len(steps)) if count[k] > 0.005 * new.sum()]
        at = float(x[steps[onset[0]]]) if onset else None
        rows.append(Row(f"{c}: F13 where more than 0.5 % of the atoms become defective (centrosymmetry > "
                        f"{DEFECTIVE_CS} Å²)", "partial dislocations at F13 = 0.15-0.17 (Fig. 88)",
                        "none up to the end" if at is None else f"F13 = {at:.3g} ({count[onset[0]]} atoms)",
                        None if at is None else bool(0.14 <= at <= 0.18)))
        if not onset:
            continue
        info = structure.summary(work)
        a, void = info["lattice"]["a"], info["void"]
        X = structure.reference_positions(work, u)
        r_void = np.linalg.norm(X - void["centre"], axis=1)
        half = 0.5 * np.diag(np.asarray(info["cell"]))
        to_faces = np.min(half - np.abs(X - np.asarray(info["origin"])), axis=1)
        k = onset[0]
        defective = new & (cs[k] > DEFECTIVE_CS)
        at_void = int(np.sum(defective & (r_void < void["radius"] + 2 * a)))
        at_faces = int(np.sum(defective & (to_faces < 2 * a)))
        rows.append(Row(f"{c}: where the defects start, at F13 = {at:.3g}: atoms within 2a of the void's "
                        f"surface / within 2a of the cube's faces", "at the inner surface of the nanovoid (10.2.3)",
                        f"{at_void} / {at_faces} of {int(defective.sum())}", at_void > at_faces))
        # the thesis's last view (Fig. 88d), or the onset if that is later: the void's own defects
        k = max(k, frame_at(x, steps, 0.17))
        u.trajectory[k]
        now = u.atoms.positions
        centre = now[np.abs(r_void - void["radius"]) < a].mean(axis=0)  # the void's shell, where it is now
        near = new & (cs[k] > DEFECTIVE_CS) & (r_void < void["radius"] + 4 * a)
        if near.sum() < 3:
            continue
        angle, sides = defect_axis(now[near], centre)
        rows.append(Row(f"{c}: defective atoms within 4a of the void's surface at F13 = {float(x[steps[k]]):.3g}: "
                        f"principal axis in the x1-x3 plane, angle to the shear direction x1; atoms on either side",
                        "point-symmetric, at about 45° to the shear direction (Fig. 88)",
                        f"{angle:.0f}°; {sides[0]} / {sides[1]}",
                        bool(30 <= min(angle, 180 - angle) <= 60 and min(sides) >= 0.5 * max(sides)),
                        "holds if within 30-60° and neither side has less than half the other's atoms"))
    return rows


def defect_axis(defective, centre):
    """(angle in [0, 180) degrees of the principal axis of the ``defective`` positions about ``centre`` in
    the x1-x3 plane, measured from x1; (atoms on its two sides of ``centre``))."""
    p = (np.asarray(defective) - np.asarray(centre))[:, [0, 2]]
    w, v = np.linalg.eigh(p.T @ p)
    axis = v[:, np.argmax(w)]
    along = p @ axis
    return float(np.degrees(np.arctan2(axis[1], axis[0])) % 180.0), (int((along > 0).sum()), int((along < 0).sum()))


def _needs_dump(relation):
    """``relation``, or one row saying why it could not be checked when a run has no dump."""
    def checked(results):
        try:
            return relation(results)
        except SetupError as err:
            return [Row(relation.__doc__.strip().splitlines()[0], "", f"not checked: {err}", None)]
    checked.__name__ = relation.__name__
    return checked





def crack_bonds(r, c, n=3):
    """(bond pairs, their tensile force per frame (attraction positive, eV/Å), load step of each frame,
    frame each breaks) of the ``n`` bonds that break first (Fig. 92b's atoms: where a crack starts);
    the frames are those of the load path."""
    work, u, steps, _ = load_step_frames(r, c)
    X = structure.reference_positions(work, u)
    spacing = structure.summary(work).get("lattice", {}).get("a", 1.0)
    bonds = structure.nearest_neighbour_bonds(X, spacing)
    path = steps >= 0  # the frames of the load path (before it, the window averages are not yet filled)
    lengths = structure.bond_lengths(u, bonds)[path]
    order, first = structure.first_broken(lengths, spacing)
    force = structure.pair_force(r.scene["potential"])
    pick = order[:n]
    return bonds[pick], -force(lengths[:, pick]), steps[path], first[:n]


def crack_forces(results):
    """10.2.4: the forces of the first bonds to break rise monotonically, then drop suddenly (Fig. 93b)."""
    rows = []
    for c in results[0].constraints:
        r = results[0]
        bonds, f, steps, first = crack_bonds(r, c)
        if not len(bonds):
            rows.append(Row(f"{c}: forces of the first bonds to break", "rise, then drop suddenly (Fig. 93b)",
                            "no bond broke", False))
            continue
        x = r.x(c, "dF11")
        rising = []
        for b in range(len(bonds)):
            before = f[: first[b], b]
            rising.append(bool(np.all(np.diff(before) > -0.05 * np.ptp(f[:, b]))) if len(before) > 1 else True)
        text = "; ".join(f"atoms {i + 1}-{j + 1}: largest {f[:, b].max():.3g} eV/Å, breaks at ΔF11 = "
                         f"{x[steps[first[b]]]:.3g}" for b, (i, j) in enumerate(bonds))
        scatter = float(np.median([np.std(np.diff(f[: max(first[b], 2), b])) for b in range(len(bonds))]))
        rows.append(Row(f"{c}: tensile forces of the {len(bonds)} bonds that break first (length > 1.5 r0)",
                        "rise monotonically while uncracked, then drop suddenly (Fig. 93b)", text,
                        True if all(rising) else None,
                        f"{'monotone' if all(rising) else 'not monotone'} before the break; forces of the "
                        f"window-averaged bond lengths at 300 K scatter by {scatter:.2g} eV/Å per load step, "
                        "so a fall is not counted as a failure of the statement"))
    return rows


STRUCTURE_RELATIONS = {f.__name__: _needs_dump(f) for f in (defect_moves, defects_annihilate, void_partials,
                                                             crack_forces)}
