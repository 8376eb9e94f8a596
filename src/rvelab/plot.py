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


def plot_result(result, png=None):
    """Overview of a scene's result: D/P/S stress paths overlaid, relaxation steps, E_kin decay.

    The x axis is the load step; the stress components shown are the normal
    stress 11 and the shear component the load path drives (largest off-diagonal
    of F), with error bars for time averages. Granular runs add the relaxation
    steps per load step, the kinetic energy decay of each group's last load step
    and the contact-normal rose (thesis figs 35, 37, 38, 49, 51); atomistic runs
    the potential and kinetic energies (figs 81, 85).
    """
    import json

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    png = Path(png or Path(result).with_suffix(".png"))
    with h5py.File(result, "r") as h5:
        groups = [g for g in json.loads(h5.attrs.get("constraints", "[]")) if g in h5]
        unit = h5.attrs.get("stress_unit", "")
        rose = any("rose" in h5[g] for g in groups)
        fig = plt.figure(figsize=(15 if rose else 10, 7))
        axes = np.array([[fig.add_subplot(2, 3 if rose else 2, c + 1 + r * (3 if rose else 2))
                          for c in range(2)] for r in range(2)])
        polar = fig.add_subplot(1, 3, 3, projection="polar") if rose else None
        off = None
        for g in groups:
            f = h5[g]["F"][:]
            if off is None:
                d = np.abs(f - np.eye(3))
                d[:, [0, 1, 2], [0, 1, 2]] = 0
                off = np.unravel_index(np.argmax(d.max(axis=0)), (3, 3))
            s = h5[g]["sigma"][:]
            step = np.arange(len(s))
            err = h5[g]["sigma_err"][:] if "sigma_err" in h5[g] else None
            for ax, (i, j) in zip(axes[0], [(0, 0), off]):
                e = None if err is None else err[:, i, j]
                ax.errorbar(step, s[:, i, j], yerr=e, marker="o", ms=3, label=g)
                ax.set_ylabel(f"$\\sigma_{{{i + 1}{j + 1}}}$ [{unit}]")
            if h5.attrs.get("kind") == "atomistic":
                axes[1, 0].plot(step, h5[g]["potential_energy"][:], "-o", ms=3, label=f"{g}: pe")
                axes[1, 1].plot(step, h5[g]["kinetic_energy"][:], "-s", ms=3, label=f"{g}: ke")
            elif "relax_steps" in h5[g]:
                axes[1, 0].plot(step, h5[g]["relax_steps"][:], "-o", ms=3, label=g)
            if polar is not None and "rose" in h5[g]:
                counts = h5[g]["rose"][-1]
                edges = np.linspace(0, np.pi, len(counts) + 1)
                mid = 0.5 * (edges[1:] + edges[:-1])
                theta = np.concatenate([mid, mid + np.pi, mid[:1]])
                polar.plot(theta, np.concatenate([counts, counts, counts[:1]]) / max(counts.sum(), 1), label=g)
            hist = sorted(h5[g]["relaxation"]) if "relaxation" in h5[g] else []
            if hist:
                h = h5[g]["relaxation"][hist[-1]][:]
                if len(h) and np.any(h[:, 1] > 0):
                    axes[1, 1].semilogy(h[:, 0], np.maximum(h[:, 1] / h[:, 1].max(), 1e-16), label=g)
        for ax in axes[0]:
            ax.set_xlabel("load step")
            ax.axhline(0, color="0.7", lw=0.8)
            ax.legend()
        axes[1, 0].set_xlabel("load step")
        if h5.attrs.get("kind") == "atomistic":
            axes[1, 0].set_ylabel("potential energy (thermo pe)")
            axes[1, 1].set_xlabel("load step")
            axes[1, 1].set_ylabel("kinetic energy")
        else:
            axes[1, 0].set_ylabel("relaxation steps")
            axes[1, 1].set_xlabel("relaxation step (last load step)")
            axes[1, 1].set_ylabel("$E_{kin}/E_{kin,max}$")
        for ax in axes[1]:
            if ax.lines:
                ax.legend()
        if polar is not None:
            polar.set_title("contact normals, last load step\n(in the plane of the shear)")
            polar.legend(loc="lower right", fontsize="small")
        fig.suptitle(str(h5.attrs.get("scene_name", Path(result).stem)))
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return png
