"""Plots of result files (matplotlib is imported only here)."""

from pathlib import Path

import h5py
import numpy as np


def plot_stress_path(result, png=None):
    """Stress components against load step for every constraint group in ``result``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    png = Path(png or Path(result).with_suffix(".png"))
    fig, ax = plt.subplots(figsize=(6, 4))
    with h5py.File(result, "r") as h5:
        unit = h5.attrs.get("stress_unit", "")
        scale, label = (1e-4, "GPa") if unit == "bar" else (1.0, unit)
        for name, g in h5.items():
            s = g["sigma"][:] * scale
            step = np.arange(len(s))
            for (i, j), style in zip([(0, 0), (1, 1), (0, 1)], ["-o", "-s", "-^"]):
                ax.plot(step, s[:, i, j], style, label=f"{name}: $\\sigma_{{{i + 1}{j + 1}}}$")
    ax.set_xlabel("load step")
    ax.set_ylabel(f"homogenized Cauchy stress [{label}]")
    ax.axhline(0, color="0.7", lw=0.8)
    ax.legend()
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return png
