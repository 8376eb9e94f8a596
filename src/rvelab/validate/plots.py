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
