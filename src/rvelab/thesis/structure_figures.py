"""The thesis's views inside its MD examples, from a run's dump (:mod:`rvelab.structure`).

* 2D lattices (Figs. 83, 86, 91-92): atoms at their averaged positions coloured
  by their averaged site energy U_i at the example's states, and the
  fluctuation |w_x| + |w_y| (Fig. 90b's measure) at the last one;
* 3D (the nanovoid, Figs. 88, 90): the atoms whose centrosymmetry marks them
  defective (not the void's own surface, drawn grey, not the frame), projected
  on the x-z plane, at the states; and |w_x| + |w_z| in the slice through the
  void's centre.
"""

from pathlib import Path

import numpy as np

from rvelab import structure
from rvelab.thesis.structure_relations import DEFECTIVE_CS, frame_at, load_step_frames


def _bulk_limits(ax, xy, pad=0.08):
    """Axis limits around the RVE: atoms that left it (a fractured S RVE's evaporated ones) do not set
    them. Returns the mask of the atoms inside."""
    lo, hi = np.percentile(xy, 1, axis=0), np.percentile(xy, 99, axis=0)
    span = hi - lo
    lo, hi = lo - pad * span, hi + pad * span
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    return np.all((xy >= lo) & (xy <= hi), axis=1)


def structure_figure(example, result, constraint, png):
    """One row of panels for ``example``'s states from ``result``'s dump of ``constraint``; returns ``png``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    work, u, steps, F = load_step_frames(result, constraint)
    kind = example.panels[0].x if example.panels else "shear"
    x = result.x(constraint, kind)
    frames = [frame_at(x, steps, s) for s in example.states]
    mask = structure.interior(work, u)
    X = structure.reference_positions(work, u)
    w = structure.fluctuations(u, X, F)
    three_d = result.dimension == 3
    bonds = "crack_forces" in example.relations
    n = len(frames) + 1 + int(bonds)
    fig, ax = plt.subplots(1, n, figsize=(3.6 * n, 3.6), squeeze=False)
    fluct = ax[0, -2] if bonds else ax[0, -1]
    label = f"ΔF̄{kind[2:]}" if kind.startswith("dF") else "F̄{}{}".format(*(a + 1 for a in result.shear_axes()))
    if bonds:  # Fig. 93b: the forces of the bonds where a crack starts
        from rvelab.thesis.structure_relations import crack_bonds

        pairs, f, bond_steps, _ = crack_bonds(result, constraint)
        for b, (i, j) in enumerate(pairs):
            ax[0, -1].plot(x[bond_steps], f[:, b], lw=1.0, label=f"atoms {i + 1}-{j + 1}")
        ax[0, -1].set_title("tensile force of the first bonds to break (Fig. 93b)", fontsize=7)
        ax[0, -1].set_xlabel(label)
        ax[0, -1].set_ylabel("eV/Å")
        ax[0, -1].legend(fontsize=6)
    cs = np.array([np.asarray(ts.data[structure.CS]) for ts in u.trajectory]) if three_d else None
    for a, k in zip(ax[0], frames):
        u.trajectory[k]
        ts = u.trajectory.ts
        pos = np.stack([ts.data[c] for c in structure.AVERAGED[:3]], axis=1).astype(float)
        if three_d:
            void = mask & (cs[frames[0]] >= DEFECTIVE_CS)  # the void's own surface, for orientation
            pick = mask & (cs[frames[0]] < DEFECTIVE_CS) & (cs[k] > DEFECTIVE_CS)
            a.scatter(pos[void, 0], pos[void, 2], color="0.8", s=2)
            sc = a.scatter(pos[pick, 0], pos[pick, 2], c=cs[k][pick], s=3, cmap="viridis", vmin=0, vmax=15)
            a.set_xlim(pos[:, 0].min(), pos[:, 0].max())
            a.set_ylim(pos[:, 2].min(), pos[:, 2].max())
            a.set_ylabel("z (Å)")
            title = f"centrosymmetry > {DEFECTIVE_CS:g} Å² (Fig. 88)"
        else:
            e = np.asarray(ts.data[structure.AVERAGED[3]], dtype=float)
            lo, hi = np.percentile(e[mask], [2, 98])
            sc = a.scatter(pos[:, 0], pos[:, 1], c=e, s=6, cmap="viridis", vmin=lo, vmax=hi)
            _bulk_limits(a, pos[:, :2])
            a.set_ylabel("y (Å)")
            title = "site energy U_i (eV), time-averaged"
        a.set_title(f"{label} = {x[steps[k]]:.3g}: {title}", fontsize=7)
        a.set_xlabel("x (Å)")
        a.set_aspect("equal")
        fig.colorbar(sc, ax=a, shrink=0.7)
    last = frames[-1]
    u.trajectory[last]
    pos = np.stack([u.trajectory.ts.data[c] for c in structure.AVERAGED[:3]], axis=1).astype(float)
    if three_d:
        centre = X.mean(axis=0)
        band = np.abs(X[:, 1] - centre[1]) < 0.5 * structure.summary(work).get("lattice", {}).get("a", 3.6)
        wt = np.abs(w[last][:, 0]) + np.abs(w[last][:, 2])
        sc = fluct.scatter(pos[band, 0], pos[band, 2], c=wt[band], s=5, cmap="magma")
        fluct.set_title(f"|w_x| + |w_z| (Å) in the mid-slice, {label} = {x[steps[last]]:.3g} (Fig. 90b)",
                            fontsize=7)
    else:
        wt = np.abs(w[last][:, 0]) + np.abs(w[last][:, 1])
        inside = _bulk_limits(fluct, pos[:, :2])
        sc = fluct.scatter(pos[:, 0], pos[:, 1], c=wt, s=6, cmap="magma", vmax=np.percentile(wt[inside], 99))
        fluct.set_title(f"|w_x| + |w_y| (Å), {label} = {x[steps[last]]:.3g} (Fig. 90b's measure)", fontsize=7)
    fluct.set_aspect("equal")
    fig.colorbar(sc, ax=fluct, shrink=0.7)
    fig.suptitle(f"{example.section} {example.name}, {constraint}: {example.figures}", fontsize=9)
    fig.tight_layout()
    Path(png).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=90)
    plt.close(fig)
    return png
