"""Pictures of 2D granular RVEs: the grains as their outlines with the contact force chains.

:func:`draw_grains` draws one configuration (ellipses or discs as matplotlib
patches, a line between the centres of every contact as wide as its normal
force: the thesis's "branch mesh", Figs. 34, 41, 44). :func:`plot_rve_states`
draws the configurations a scene run stored (``[output] configuration_every``)
for every constraint side by side, with the rose of the contact normals and,
for ellipses, of the long axes (the orientation fabric).
"""

from pathlib import Path

import h5py
import numpy as np


def draw_grains(ax, x, shape, theta, contacts=None, *, face="0.85", edge="0.35", chain="C3", width=4.0,
                force_max=None):
    """Draw grains with centres ``x`` (N, 2+), semi-axes ``shape`` (N, 2), long-axis angles ``theta``
    (radians) and, if given, ``contacts`` (C, 3+: tag A, tag B, normal force) as force chains.

    ``force_max`` sets the normal force drawn ``width`` points wide (default: the largest).
    """
    from matplotlib.collections import EllipseCollection, LineCollection

    x, shape = np.asarray(x, float)[:, :2], np.asarray(shape, float)
    grains = EllipseCollection(2 * shape[:, 0], 2 * shape[:, 1], np.degrees(theta), units="xy", offsets=x,
                               offset_transform=ax.transData, facecolors=face, edgecolors=edge, linewidths=0.4)
    ax.add_collection(grains)
    if contacts is not None and len(contacts):
        c = np.asarray(contacts, float)
        a, b = c[:, 0].astype(int) - 1, c[:, 1].astype(int) - 1
        fn = np.abs(c[:, 2])
        top = force_max or (fn.max() if fn.max() > 0 else 1.0)
        ax.add_collection(LineCollection(np.stack([x[a], x[b]], axis=1), linewidths=width * fn / top,
                                         colors=chain, capstyle="round"))
    reach = np.max(shape)
    ax.set_xlim(x[:, 0].min() - reach, x[:, 0].max() + reach)
    ax.set_ylim(x[:, 1].min() - reach, x[:, 1].max() + reach)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])


def _save(fig, png, dpi):
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(png, dpi=dpi)
    plt.close(fig)
    return png


def stored_steps(h5, group):
    """Load steps with a stored configuration in ``group``."""
    if group not in h5 or "configuration" not in h5[group]:
        return []
    return sorted(int(k) for k in h5[group]["configuration"])


def _rose(ax, counts, label):
    edges = np.linspace(0, np.pi, len(counts) + 1)
    mid = 0.5 * (edges[1:] + edges[:-1])
    angle = np.concatenate([mid, mid + np.pi, mid[:1]])
    ax.plot(angle, np.concatenate([counts, counts, counts[:1]]) / max(counts.sum(), 1), label=label)


def rose_steps(f12, targets=(0.25, 0.5, 0.75, 1.0)):
    """Load steps for the roses (thesis Fig. 38): the start, the end of the compression, and the
    steps nearest each shear F12 in ``targets`` that the path reaches."""
    f12 = np.asarray(f12)
    shear = np.nonzero(f12 != 0.0)[0]
    steps = [0, int(shear[0]) - 1 if len(shear) else len(f12) - 1]
    top = np.abs(f12).max()
    steps += [int(np.argmin(np.abs(f12 - t * top / max(targets)))) for t in targets] if top > 0 else []
    return sorted(set(steps))


def plot_roses(result, png=None):
    """Roses of the contact normals (and, for ellipses, of the long axes) at the states of
    :func:`rose_steps`, one row per constraint group (thesis Fig. 38); returns the PNG path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with h5py.File(result, "r") as h5:
        groups = [g for g in h5 if isinstance(h5[g], h5py.Group) and "rose" in h5[g]]
        if not groups:
            return None
        steps = rose_steps(h5[groups[0]]["F"][:, 0, 1])
        fig = plt.figure(figsize=(2.6 * len(steps), 2.8 * len(groups)))
        for row, g in enumerate(groups):
            for col, k in enumerate(steps):
                ax = fig.add_subplot(len(groups), len(steps), row * len(steps) + col + 1, projection="polar")
                _rose(ax, h5[g]["rose"][k], "contact normals")
                if "orientation_rose" in h5[g]:
                    _rose(ax, h5[g]["orientation_rose"][k], "long axes")
                f = h5[g]["F"][k]
                ax.set_title(f"{g}: F11 {f[0, 0]:.4f}, F12 {f[0, 1]:.2f}", fontsize="small")
                ax.set_yticklabels([])
                if row == 0 and col == 0:
                    ax.legend(loc="lower left", fontsize="x-small", bbox_to_anchor=(-0.3, -0.3))
        fig.suptitle(f"{h5.attrs.get('scene_name', Path(result).stem)}: orientations in 10 degree bins, "
                     f"fraction of all")
    png = Path(png or Path(result).with_name(Path(result).stem + "-roses.png"))
    return _save(fig, png, 70)


def plot_rve_states(result, png=None, steps=None):
    """Reference and deformed states of every constraint group (rows) at ``steps`` (columns;
    default: the first, a middle and the last stored step), then the roses of the last
    load step; returns the PNG path, or None if the result stores no configurations."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with h5py.File(result, "r") as h5:
        groups = [g for g in h5 if isinstance(h5[g], h5py.Group) and stored_steps(h5, g)]
        if not groups:
            return None
        stored = stored_steps(h5, groups[0])
        if steps is None:
            steps = sorted({stored[0], stored[len(stored) // 2], stored[-1]})
        ellipses = "orientation_rose" in h5[groups[0]]
        ncol = len(steps) + 1
        fig = plt.figure(figsize=(3.2 * ncol, 3.2 * len(groups)))
        for row, g in enumerate(groups):
            # one force scale per constraint (D's fixed frame grains carry far more than P's and S's)
            force_max = max(h5[g]["configuration"][f"{k:05d}"]["contacts"][:, 2].max(initial=0.0)
                            for k in steps if f"{k:05d}" in h5[g]["configuration"]) or None
            for col, k in enumerate(steps):
                ax = fig.add_subplot(len(groups), ncol, row * ncol + col + 1)
                if f"{k:05d}" not in h5[g]["configuration"]:
                    ax.axis("off")
                    continue
                c = h5[g]["configuration"][f"{k:05d}"]
                draw_grains(ax, c["x"][:], c["shape"][:], c["theta"][:], c["contacts"][:], force_max=force_max)
                f = h5[g]["F"][k]
                ax.set_title(f"{g}: step {k}, F11 {f[0, 0]:.4f}, F12 {f[0, 1]:.3f}", fontsize="small")
            polar = fig.add_subplot(len(groups), ncol, row * ncol + ncol, projection="polar")
            _rose(polar, h5[g]["rose"][-1], "contact normals")
            if ellipses:
                _rose(polar, h5[g]["orientation_rose"][-1], "long axes")
            polar.set_title(f"{g}: last load step", fontsize="small")
            polar.set_yticklabels([])
            polar.legend(loc="lower right", fontsize="x-small")
        fig.suptitle(f"{h5.attrs.get('scene_name', Path(result).stem)}: grains and force chains "
                     f"(line width: normal force, scaled per constraint)")
    png = Path(png or Path(result).with_name(Path(result).stem + "-grains.png"))
    return _save(fig, png, 80)


def plot_gravity(result, png=None):
    """The stages of a gravity scene (:mod:`rvelab.gravity`): the grains with their force chains
    and the plane (incline) or plate (heap), the measured angles in the titles; returns the PNG path.
    The incline also gets a close-up of the resting ellipse."""
    import tomllib

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from rvelab.ellipse_geometry import support

    with h5py.File(result, "r") as h5:
        experiment = h5.attrs.get("experiment", "")
        scene = tomllib.loads(h5.attrs["scene"])
        g = h5["stages"]
        steps = stored_steps(h5, "stages")
        panels = steps + ([steps[-1]] if experiment == "incline" else [])
        fig, axes = plt.subplots(1, len(panels), figsize=(4.5 * len(panels), 4.2), squeeze=False)
        force_max = max(g["configuration"][f"{k:05d}"]["contacts"][:, 2].max(initial=0.0) for k in steps) or None
        for n, (ax, k) in enumerate(zip(axes[0], panels)):
            c = g["configuration"][f"{k:05d}"]
            x, shape, theta = c["x"][:], c["shape"][:], c["theta"][:]
            draw_grains(ax, x, shape, theta, c["contacts"][:], force_max=force_max)
            t = g["time"][k]
            if experiment == "incline":
                slope = np.radians(scene.get("gravity", {}).get("slope", 25.0))
                along = np.array([np.cos(slope), np.sin(slope)])
                closeup = n == len(panels) - 1
                if closeup:  # around the ellipse
                    reach = 3.0 * shape[0].max()
                    ax.set_xlim(x[0, 0] - reach, x[0, 0] + reach)
                    ax.set_ylim(x[0, 1] - reach, x[0, 1] + reach)
                lo, hi = ax.get_xlim()
                s = np.array([lo, hi]) / along[0]
                ax.plot(s * along[0], s * along[1], color="0.2", lw=1.2)
                title = (f"t = {t:.4g}: ellipse at {g['angle_to_plane'][k]:.2f} deg to the plane, "
                         f"speed {g['speed'][k][0]:.2g}" if closeup else
                         f"t = {t:.4g}: the disc has rolled {-g['travel'][k][1]:.4g} down the plane")
            else:
                plate = float(np.min(x[:, 1] - support(shape, theta, np.tile([0.0, 1.0], (len(x), 1)))))
                ax.axhline(plate, color="0.2", lw=1.2)
                title = f"t = {t:.4g}: slopes {g['slope_left'][k]:.1f} / {g['slope_right'][k]:.1f} deg"
            ax.set_title(title, fontsize="small")
        fig.suptitle(str(h5.attrs.get("scene_name", Path(result).stem)))
    png = Path(png or Path(result).with_suffix(".png"))
    return _save(fig, png, 110)
