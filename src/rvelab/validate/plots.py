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
