"""Plots of result files (matplotlib is imported only here).

Stress is drawn against the deformation the load path drives, as in the
thesis (figs 35, 51, 54, 81, 85): the path stored in a result file (``F``,
one row per load step) is cut into segments by :func:`path_segments`, one per
driven component of F̄ (e.g. F̄11 while compressing, then F̄13 while shearing),
and every segment gets its own panel of σ̄ against that component.
"""

import json
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

MAX_SEGMENTS = 4  # more segments than this: the path has no few driven components; plot against load step
_TIE = 0.99  # components changing by at least this fraction of the largest change count as driven alongside it
_MARKERS = "osD^v<>"
_STYLES = ["-", "--", ":", "-."]


@dataclass(frozen=True)
class Segment:
    """Load steps ``start..stop`` (inclusive; ``start`` is the step the segment starts from).

    ``component`` is the (i, j) index of F̄ whose change drives the segment, or
    None for the fallback "against load step"; ``alongside`` are further
    components changing as much (e.g. F̄22 with F̄11 in biaxial compression).
    """

    start: int
    stop: int
    component: tuple | None
    alongside: tuple = ()

    @property
    def steps(self):
        return np.arange(self.start, self.stop + 1)

    def x(self, f):
        """The x data of the segment for the stored path ``f`` (n, 3, 3)."""
        if self.component is None:
            return self.steps.astype(float)
        i, j = self.component
        return f[self.start:self.stop + 1, i, j]

    def label(self):
        if self.component is None:
            return "load step"
        text = _fname(self.component)
        if self.alongside:
            text += " (with " + ", ".join(_fname(c) for c in self.alongside) + ")"
        return text


def _fname(c):
    return f"$\\bar F_{{{c[0] + 1}{c[1] + 1}}}$"


def _sname(c):
    return f"$\\bar\\sigma_{{{c[0] + 1}{c[1] + 1}}}$"


def path_segments(f, max_segments=MAX_SEGMENTS):
    """Cut a load path ``f`` (n, 3, 3) into segments by the component of F̄ each step drives.

    A step drives the component of F̄ that changes most from the previous step
    (when several change equally, the one the current segment already drives is
    kept); consecutive steps driving the same component form one segment, which
    starts at the step before its first step, so that the curves of successive
    segments join. Steps where F̄ does not change belong to the segment around
    them. A compression-then-shear path gives two segments (F̄11, then the
    shear component); a sawtooth one segment of its shear component.

    Returns a list of :class:`Segment`, or a single segment against load step
    (``component`` None) if F̄ never changes or the path needs more than
    ``max_segments`` segments.
    """
    f = np.asarray(f, dtype=float).reshape(-1, 3, 3)
    n = len(f)
    fallback = [Segment(0, max(n - 1, 0), None)]
    if n < 2:
        return fallback
    drive = []
    for k in range(1, n):
        d = np.abs(f[k] - f[k - 1])
        top = d.max()
        if top == 0:
            drive.append(None)
            continue
        ties = [tuple(int(v) for v in c) for c in np.argwhere(d >= _TIE * top)]
        prev = next((c for c in reversed(drive) if c is not None), None)
        drive.append(prev if prev in ties else tuple(int(v) for v in np.unravel_index(np.argmax(d), (3, 3))))
    if all(c is None for c in drive):
        return fallback
    # unchanged steps join the segment before them (or the first one)
    first = next(c for c in drive if c is not None)
    filled, cur = [], first
    for c in drive:
        cur = c if c is not None else cur
        filled.append(cur)
    segments, start = [], 0
    for k in range(1, len(filled) + 1):
        if k == len(filled) or filled[k] != filled[start]:
            segments.append((start, k, filled[start]))  # steps start+1 .. k of f
            start = k
    if len(segments) > max_segments:
        return fallback
    out = []
    for a, b, comp in segments:
        travel = np.abs(np.diff(f[a:b + 1], axis=0)).sum(axis=0)  # total variation of every component
        along = tuple(tuple(int(v) for v in c) for c in np.argwhere(travel >= _TIE * travel[comp])
                      if tuple(int(v) for v in c) != comp)
        out.append(Segment(a, b, comp, along))
    return out


def _stress_scale(unit):
    return (1e-4, "GPa") if unit == "bar" else (1.0, unit)


def _components(segment, segments):
    """σ̄ components of a segment's panel: its driven ones, then the normal ones driven anywhere."""
    comps = []
    for c in ([segment.component, *segment.alongside] if segment.component else []):
        comps.append(tuple(sorted(c)))
    for s in segments:
        for c in ([s.component, *s.alongside] if s.component else []):
            if c[0] == c[1]:
                comps.append(c)
    comps = list(dict.fromkeys(comps))
    return comps[:4] or [(0, 0), (1, 1), (0, 1)]


def _draw_segments(axes, h5, groups, path, segments, scale):
    """σ̄ against the driven component, one panel per segment, every group overlaid."""
    colours = {g: f"C{n}" for n, g in enumerate(groups)}
    for ax, seg in zip(axes, segments):
        comps = _components(seg, segments)
        for g in groups:
            f, s = h5[g]["F"][:], h5[g]["sigma"][:] * scale
            err = h5[g]["sigma_err"][:] * scale if "sigma_err" in h5[g] else None
            stop = min(seg.stop, len(f) - 1)
            if stop < seg.start:
                continue
            part = Segment(seg.start, stop, seg.component, seg.alongside)
            x = part.x(f)
            for n, c in enumerate(comps):
                i, j = c
                y = s[part.start:part.stop + 1, i, j]
                e = None if err is None else err[part.start:part.stop + 1, i, j]
                cont = ax.errorbar(x, y, yerr=e, color=colours[g], ls=_STYLES[n % len(_STYLES)],
                                   marker=_MARKERS[n % len(_MARKERS)], ms=3, capsize=2,
                                   label=f"{g}: {_sname(c)}")
                cont.lines[0].set_gid(f"{g}:sigma{i + 1}{j + 1}")
        ax.set_xlabel(seg.label())
        x = seg.x(path)
        if seg.component is not None and x[-1] < x[0]:
            ax.invert_xaxis()  # compression: F̄11 decreasing, drawn left to right
        ax.axhline(0, color="0.7", lw=0.8)
        _legend(ax, [(g, dict(color=colours[g])) for g in groups],
                [(_sname(c), dict(color="k", ls=_STYLES[n % len(_STYLES)], marker=_MARKERS[n % len(_MARKERS)],
                                  ms=3)) for n, c in enumerate(comps)])


def _legend(ax, *parts):
    """One compact legend: a colour per group, then a line style per stress component."""
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], **style, label=label) for part in parts for label, style in part]
    ax.legend(handles=handles, fontsize="small", ncol=len(parts))


def _longest_path(h5, groups):
    return max((h5[g]["F"][:] for g in groups), key=len, default=np.eye(3)[None])


def plot_stress_path(result, png=None):
    """Stress components against the driven F̄ component, one panel per path segment."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    png = Path(png or Path(result).with_suffix(".png"))
    with h5py.File(result, "r") as h5:
        groups = [g for g in h5 if isinstance(h5[g], h5py.Group) and "F" in h5[g]]
        path = _longest_path(h5, groups)
        segments = path_segments(path)
        scale, label = _stress_scale(h5.attrs.get("stress_unit", ""))
        fig, axes = plt.subplots(1, len(segments), figsize=(5 * len(segments), 4), squeeze=False)
        _draw_segments(axes[0], h5, groups, path, segments, scale)
        axes[0, 0].set_ylabel(f"homogenized Cauchy stress [{label}]")
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return png


def overview_figure(result):
    """The figure of :func:`plot_result` (the caller saves and closes it).

    Top row: one panel per segment of the load path (:func:`path_segments`),
    σ̄ of every constraint group against the F̄ component the segment drives,
    with error bars for time averages (``sigma_err``). Bottom row: granular
    runs the relaxation steps per load step, the kinetic energy decay of each
    group's last load step and the contact-normal rose (thesis figs 35, 37,
    38, 49, 51); atomistic runs the potential and kinetic energies (figs 81,
    85). The top-row panels are ``fig.segment_axes``, their segments
    ``fig.segments``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with h5py.File(result, "r") as h5:
        groups = [g for g in json.loads(h5.attrs.get("constraints", "[]")) if g in h5]
        if not groups:
            groups = [g for g in h5 if isinstance(h5[g], h5py.Group) and "F" in h5[g]]
        scale, unit = _stress_scale(h5.attrs.get("stress_unit", ""))
        atomistic = h5.attrs.get("kind") == "atomistic"
        rose = any("rose" in h5[g] for g in groups)
        path = _longest_path(h5, groups)
        segments = path_segments(path)
        nbottom = 3 if rose else 2
        fig = plt.figure(figsize=(5 * max(len(segments), nbottom), 8))
        gs = fig.add_gridspec(2, 1)
        tgs, bgs = gs[0].subgridspec(1, len(segments)), gs[1].subgridspec(1, nbottom)
        seg_axes = [fig.add_subplot(tgs[0, k]) for k in range(len(segments))]
        low = [fig.add_subplot(bgs[0, 0]), fig.add_subplot(bgs[0, 1])]
        polar = fig.add_subplot(bgs[0, 2], projection="polar") if rose else None
        _draw_segments(seg_axes, h5, groups, path, segments, scale)
        seg_axes[0].set_ylabel(f"homogenized Cauchy stress [{unit}]")
        for g in groups:
            step = np.arange(len(h5[g]["F"]))
            if atomistic:
                low[0].plot(step, h5[g]["potential_energy"][:], "-o", ms=3, label=f"{g}: pe")
                low[1].plot(step, h5[g]["kinetic_energy"][:], "-s", ms=3, label=f"{g}: ke")
            elif "relax_steps" in h5[g]:
                low[0].plot(step, h5[g]["relax_steps"][:], "-o", ms=3, label=g)
            if polar is not None and "rose" in h5[g]:
                counts = h5[g]["rose"][-1]
                edges = np.linspace(0, np.pi, len(counts) + 1)
                mid = 0.5 * (edges[1:] + edges[:-1])
                theta = np.concatenate([mid, mid + np.pi, mid[:1]])
                polar.plot(theta, np.concatenate([counts, counts, counts[:1]]) / max(counts.sum(), 1), label=g)
            hist = sorted(h5[g]["relaxation"], key=int) if "relaxation" in h5[g] else []
            if hist:
                h = h5[g]["relaxation"][hist[-1]][:]
                if len(h) and np.any(h[:, 1] > 0):
                    low[1].semilogy(h[:, 0], np.maximum(h[:, 1] / h[:, 1].max(), 1e-16), label=g)
        # where the path changes its driven component, on the load-step axes
        steps_axes = low if atomistic else low[:1]
        for ax in steps_axes:
            ax.set_xlabel("load step")
            for seg in segments[1:]:
                ax.axvline(seg.start, color="0.7", lw=0.8, ls=":")
        if atomistic:
            low[0].set_ylabel("potential energy (thermo pe)")
            low[1].set_ylabel("kinetic energy")
        else:
            low[0].set_ylabel("relaxation steps")
            low[1].set_xlabel("relaxation step (last load step)")
            low[1].set_ylabel("$E_{kin}/E_{kin,max}$")
        for ax in low:
            if ax.lines:
                ax.legend(fontsize="small")
        if polar is not None:
            polar.set_title("contact normals, last load step\n(in the plane of the shear)")
            polar.legend(loc="lower right", fontsize="small")
        fig.suptitle(str(h5.attrs.get("scene_name", Path(result).stem)))
    fig.segment_axes, fig.segments = seg_axes, segments
    fig.tight_layout()
    return fig


def plot_result(result, png=None):
    """Write the overview of a scene's result (:func:`overview_figure`) as a PNG; returns its path.

    A 2D granular result with stored configurations also gets ``<png>-grains.png``: the
    grains and force chains of every constraint (:func:`rvelab.plot_grains.plot_rve_states`),
    and ``<png>-roses.png``, the roses at six states (:func:`rvelab.plot_grains.plot_roses`).
    """
    from rvelab.plot_grains import plot_roses, plot_rve_states

    png = Path(png or Path(result).with_suffix(".png"))
    fig = overview_figure(result)
    import matplotlib.pyplot as plt

    fig.savefig(png, dpi=110)
    plt.close(fig)
    with h5py.File(result, "r") as h5:
        planar = int(h5.attrs.get("dimension", 3)) == 2
    if planar:
        plot_rve_states(result, png.with_name(png.stem + "-grains.png"))
        plot_roses(result, png.with_name(png.stem + "-roses.png"))
    return png
