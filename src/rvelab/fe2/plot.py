"""Plots of an FE² result file (thesis figs 59-62, 64-66).

Panels: the load-displacement curve of the top nodes; the rotation of the
polar decomposition R = F U^-1 at the sampling points, on the deformed mesh
of the last load step (the thesis plots ||R||_F as its localisation measure,
but the Frobenius norm of any rotation is the same, sqrt(2) in the plane, so
the rotation angle is shown); a few RVEs in their last configuration with the
contact force chains (line width proportional to the overlap, i.e. to the
normal force of the linear contact law); micro steps, macro iterations and
wall time per load step; for the biaxial test the Roscoe ratio t/s and the
mobilised friction angle against the axial strain.
"""

from pathlib import Path

import h5py
import numpy as np

from rvelab.fe2.measures import contacts, rotation_angle


def plot_fe2(result, png=None):
    """Overview PNG of an FE² result file; returns its path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection
    from matplotlib.patches import Circle

    png = Path(png or Path(result).with_suffix(".png"))
    with h5py.File(result, "r") as h5:
        g = h5["fe2"]
        data = {k: g[k][()] for k in g}
        verts, tris = h5["mesh/vertices"][()], h5["mesh/triangles"][()].astype(int)
        radii = h5["rve/radii"][()]
        picks = h5["rve/snapshot_points"][()].astype(int)
        problem, scheme = h5.attrs["problem"], h5.attrs["scheme"]
    biaxial = problem == "biaxial"
    nsnap = data["rve_positions"].shape[1] if "rve_positions" in data else 0
    ncols = 3 + (1 if biaxial else 0)
    fig = plt.figure(figsize=(4.2 * ncols, 8))
    gs = fig.add_gridspec(2, max(ncols, nsnap))

    ax = fig.add_subplot(gs[0, 0])
    ax.plot(-data["displacement"], data["load"], "-o", ms=3)
    ax.set_xlabel("top displacement (downwards)")
    ax.set_ylabel("load $F_v$ (per unit thickness)")
    ax.set_title(f"{problem}, {scheme} coupling")

    ax = fig.add_subplot(gs[0, 1])
    nv = len(verts)
    d = data["d"][-1]
    x = verts + np.stack([d[0:2 * nv:2], d[1:2 * nv:2]], axis=1)
    angle = np.degrees(np.abs(rotation_angle(data["F"][-1])))
    per_element = angle.reshape(len(tris), -1).mean(axis=1)
    tpc = ax.tripcolor(x[:, 0], x[:, 1], tris, facecolors=per_element, edgecolors="k", lw=0.3, cmap="viridis")
    fig.colorbar(tpc, ax=ax, shrink=0.6, label=r"rotation of $\bar R = \bar F \bar U^{-1}$ [deg]")
    ax.set_aspect("equal")
    ax.set_title("deformed mesh (last step)", fontsize=10)

    ax = fig.add_subplot(gs[0, 2])
    steps = np.arange(len(data["micro_steps"]))
    ax.bar(steps, data["micro_steps"], color="0.6", label="micro steps (RVE-steps)")
    if "floor_steps" in data:  # [coupling] measure_floor: the RVEs' own relaxation steps
        ax.step(steps, np.where(data["floor_steps"] > 0, data["floor_steps"], np.nan), where="mid", color="k",
                lw=1.2, label="floor (RVEs alone)")
    if "path_floor" in data:  # every RVE strained once along its own path at the allowed rate
        ax.step(steps, np.where(data["path_floor"] > 0, data["path_floor"], np.nan), where="mid", color="C3",
                lw=1.2, ls="--", label="path floor")
    if "floor_steps" in data or "path_floor" in data:
        ax.legend(loc="lower right", fontsize=8)
    ax.set_yscale("log")
    ax.set_xlabel("load step")
    ax.set_ylabel("micro steps")
    ax2 = ax.twinx()
    ax2.plot(steps, data["macro_iterations"], "-o", ms=3, color="C1", label="macro iterations")
    ax2.plot(steps, data["wall_time"], "-s", ms=3, color="C2", label="wall time [s]")
    ax2.legend(loc="upper left", fontsize=8)
    title = f"total {int(data['micro_steps'].sum())} micro steps, {data['wall_time'].sum():.0f} s"
    if "floor_steps" in data and data["floor_steps"].sum() > 0:
        title += f"\n{data['micro_steps'][1:].sum() / data['floor_steps'][1:].sum():.2f} x the floor"
    if "path_floor" in data and np.nansum(data["path_floor"][1:]) > 0:
        title += f"\n{data['micro_steps'][1:].sum() / np.nansum(data['path_floor'][1:]):.2f} x the path floor"
    ax.set_title(title, fontsize=10)

    if biaxial:
        ax = fig.add_subplot(gs[0, 3])
        e = data["axial_strain"]
        ax.plot(e, data["roscoe_t"] / np.where(data["roscoe_s"] > 0, data["roscoe_s"], np.nan), "-o", ms=3,
                label="t/s")
        ax.set_xlabel(r"axial strain $-\ln(H/H_0)$")
        ax.set_ylabel("t / s")
        ax3 = ax.twinx()
        ax3.plot(e, data["friction_angle"], "-s", ms=3, color="C3", label=r"$\phi_m$")
        ax3.set_ylabel(r"mobilised friction angle $\phi_m$ [deg]")

    for c in range(nsnap):
        ax = fig.add_subplot(gs[1, c])
        xr = data["rve_positions"][-1, c]
        for xi, ri in zip(xr, radii):
            ax.add_patch(Circle(xi, ri, fc="0.85", ec="0.5", lw=0.4))
        pairs, overlap = contacts(xr, radii)
        if len(pairs):
            lines = np.stack([xr[pairs[:, 0]], xr[pairs[:, 1]]], axis=1)
            ax.add_collection(LineCollection(lines, linewidths=0.5 + 4 * overlap / overlap.max(), colors="C3"))
        ax.set_xlim(xr[:, 0].min() - radii.max(), xr[:, 0].max() + radii.max())
        ax.set_ylim(xr[:, 1].min() - radii.max(), xr[:, 1].max() + radii.max())
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(f"RVE at sampling point {picks[c]}", fontsize=9)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return png
