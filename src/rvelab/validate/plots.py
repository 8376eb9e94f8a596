"""Plots of the validation (matplotlib is imported only here)."""

import numpy as np


def plot_size_errors(errs, png):
    """Cauchy-Born error against 1/n (log-log), one line per constraint and load case."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    colors = {"D": "C0", "P": "C1", "S": "C2"}
    markers = ["o", "s", "^", "v"]
    cases = sorted({case for _, case in errs})
    for (kind, case), rows in errs.items():
        n = np.array([r[0] for r in rows], dtype=float)
        e = np.array([r[1] for r in rows])
        ok = np.array([not r[2] for r in rows])
        if not ok.any():
            continue
        ax.loglog(1 / n[ok], e[ok], marker=markers[cases.index(case) % 4], color=colors[kind],
                  label=f"{kind} {case}")
    h = np.array([1 / 13, 1 / 3.5])
    ax.loglog(h, 0.5 * h, "k--", lw=0.8, label="slope 1")
    ax.set_xlabel("1/n (n = unit cells per edge)")
    ax.set_ylabel("relative error of sigma(F) - sigma(I)")
    ax.set_title("fcc Cu RVE vs Cauchy-Born")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return png


def plot_granular_peer(case, png):
    """Pressure and sigma_12 along the path: periodic box, P-RVE weighted and unweighted."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    step = np.arange(len(case["path"]))
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.8))
    curves = [("box_sigma", "periodic box (fix deform)", "k-o"),
              ("rve_weighted", "P-RVE, contacts / copies", "C1-s"),
              ("rve_sigma", "P-RVE fix stress", "C0--^")]
    for key, label, style in curves:
        s = case[key]
        axes[0].plot(step, -np.trace(s, axis1=1, axis2=2) / 3, style, ms=4, label=label)
        axes[1].plot(step, s[:, 0, 1], style, ms=4, label=label)
    axes[0].set_ylabel("pressure -tr(sigma)/3")
    axes[1].set_ylabel("sigma_12")
    for ax in axes:
        ax.set_xlabel("load step (compression 1-4, shear 5-6)")
        ax.legend(fontsize=7)
    fig.suptitle(f"{case['n']} spheres (seed {case['seed']}): P-frame RVE vs periodic box", fontsize=10)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return png


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


COLORS = {"D": "C0", "P": "C1", "S": "C2"}


def plot_md_windows(md, png):
    """MD: RMS error of the time-averaged stress against window and wall time, with the error bars."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(9.5, 4))
    for kind, r in md.items():
        w, wall = np.array(r["windows"]) * r["timestep_ps"], np.array(r["wall"])
        for ax, x in zip(axes, (w, wall)):
            ax.loglog(x, r["rms"], "-o", color=COLORS[kind], label=f"{kind}: RMS error")
            ax.loglog(x, r["predicted"], "--", color=COLORS[kind], lw=0.9, label=f"{kind}: block-average error bar")
    x = np.array(md[next(iter(md))]["windows"]) * md[next(iter(md))]["timestep_ps"]
    axes[0].loglog(x, md[next(iter(md))]["rms"][0] * np.sqrt(x[0] / x), "k:", lw=0.8, label="slope -1/2")
    axes[0].set_xlabel("averaging window [ps]")
    axes[1].set_xlabel("wall time of the window [s]")
    from matplotlib.ticker import NullFormatter

    for ax in axes:
        ax.set_ylabel("error of time-averaged sigma [GPa]")
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.legend(fontsize=7)
    fig.suptitle("fcc Cu RVE at 300 K: time average vs a 10x longer reference", fontsize=10)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return png


def plot_relaxation(relax, png):
    """Granular: stress error against the relaxation tolerance and the wall time, per damping."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(9.5, 4))
    styles = ["-o", "-s", "-^", "-v"]
    for i, ((kind, name), r) in enumerate(relax.items()):
        if not any(e > 0 for e in r["error"]):
            continue  # identical runs (none converged): nothing to show on a log scale
        label = f"{kind}, {name}"
        color = f"C{i}"
        axes[0].loglog(r["tol"], r["error"], styles[i % 4], color=color, label=label)
        axes[1].loglog(r["wall"], r["error"], styles[i % 4], color=color, label=label)
    axes[0].set_xlabel("relaxation tolerance E_kin / E_kin,max")
    axes[0].invert_xaxis()
    axes[1].set_xlabel("wall time of the load path [s]")
    for ax in axes:
        ax.set_ylabel("stress error along the path / path scale")
        ax.legend(fontsize=7)
    fig.suptitle("granular RVE (100 spheres): error against tolerance and time", fontsize=10)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return png


def plot_penalty(pen, png):
    """Penalty: residual and stress error against eps/eps_default, the largest stable dt, wall against error."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    for kind, r in pen.items():
        f = np.array(r["factor"])
        c = COLORS[kind]
        axes[0].loglog(f, r["error"], "-o", color=c, label=f"{kind}: stress error")
        axes[0].loglog(f, np.array(r["residual"]) / max(r["residual"]) * max(r["error"]), ":", color=c,
                       label=f"{kind}: residual (scaled)")
        axes[1].loglog(f, r["dt_max"], "-o", color=c, ms=8 - 2 * list(pen).index(kind),
                       label=f"{kind}: largest stable dt (guard)")
        axes[1].loglog(f, r["dt"], "--", color=c, lw=0.9, label=f"{kind}: dt used (omega dt <= 0.5)")
        axes[2].loglog(r["wall"], r["error"], "-o", color=c, label=f"{kind}: omega dt <= 0.5")
        if "wall_edge" in r:
            axes[2].loglog(r["wall_edge"], r["error_edge"], "--x", color=c, lw=0.9, label=f"{kind}: 0.9 dt_max")
    axes[0].set_xlabel("eps / eps_default")
    axes[0].set_ylabel("error of sigma(F) - sigma(I)")
    axes[1].set_xlabel("eps / eps_default")
    axes[1].set_ylabel("time step [ps] (the same for D, P, S: the default is relative to dt)")
    axes[2].set_xlabel("wall time [s]")
    axes[2].set_ylabel("error of sigma(F) - sigma(I)")
    for ax in axes:
        ax.legend(fontsize=7)
    fig.suptitle("penalty: fcc Cu 3^3 RVE relaxed at 0 K by damped dynamics", fontsize=10)
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return png
