"""Figures of the thesis's MD examples (chapter 10): its stress panels and the energies per load step.

The panels are those of :class:`rvelab.thesis.examples.Panel` (e.g. Fig. 81:
sigma_13 and sigma_22 against F13), D/P/S overlaid as lines with the
time-averaged stress's error bar as a band, and below each the same curves
divided by their own largest value; the last column has the potential and
kinetic energy at the end of each load step (Figs. 85, 94 show them in time).
"""


import numpy as np

from rvelab.thesis.figure_style import COLORS, finish



def md_figure(example, results, png):
    """The example's figure from its first result file; returns ``png``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    r = results[0]
    panels = list(example.panels)
    ncol = len(panels) + 1
    fig, ax = plt.subplots(2, ncol, figsize=(3.4 * ncol, 5.6), squeeze=False)
    i, j = r.shear_axes()
    import h5py

    with h5py.File(r.path, "r") as h5:
        unit = str(h5.attrs.get("stress_unit", ""))
    for n, p in enumerate(panels):
        top, low = ax[0, n], ax[1, n]
        for c, g in r.groups.items():
            x, y = r.x(c, p.x), p.sign * g["sigma"][:, p.i, p.j]
            top.plot(x, y, color=COLORS[c], lw=1.2)
            if "sigma_err" in g:
                e = g["sigma_err"][:, p.i, p.j]
                top.fill_between(x, y - e, y + e, color=COLORS[c], alpha=0.25, lw=0)
            low.plot(x, y / (np.abs(y).max() or 1.0), color=COLORS[c], lw=1.0)
        sign = "-" if p.sign < 0 else ""
        xlabel = f"ΔF̄{p.x[2:]}" if p.x.startswith("dF") else f"F̄{i + 1}{j + 1}"
        top.set_title(f"Fig. {p.figure}: {sign}σ̄{p.i + 1}{p.j + 1} against {xlabel} ({unit})", fontsize=8)
        low.set_xlabel(xlabel)
        low.set_ylabel("each curve / its largest |value|", fontsize=7)
    for c, g in r.groups.items():
        steps = np.arange(len(g["F"]))
        ax[0, -1].plot(steps, g["potential_energy"], color=COLORS[c], lw=1.0)
        ax[1, -1].plot(steps, g["kinetic_energy"], color=COLORS[c], lw=1.0)
    ax[0, -1].set_title("potential energy at each load step's end (Fig. 85)", fontsize=8)
    ax[1, -1].set_title("kinetic energy at each load step's end", fontsize=8)
    ax[1, -1].set_xlabel("load step")
    return finish(fig, example, r.groups, png)
