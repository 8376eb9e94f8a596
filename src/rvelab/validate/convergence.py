"""Size convergence: observed order in 1/n and extrapolation to the infinite RVE."""

import numpy as np


def observed_order(sizes, errors):
    """Order p of ``error ~ C n^-p``: least-squares slope of log(error) against log(1/n).

    Returns nan for fewer than two sizes or non-positive errors.
    """
    n, e = np.asarray(sizes, dtype=float), np.asarray(errors, dtype=float)
    if len(n) < 2 or np.any(~np.isfinite(e)) or np.any(e <= 0):
        return float("nan")
    return float(np.polyfit(np.log(1.0 / n), np.log(e), 1)[0])


def richardson(n1, v1, n2, v2):
    """Value at 1/n = 0 of the line through (1/n1, v1) and (1/n2, v2).

    If ``v(n) = v_inf + c/n + O(1/n^2)``, this removes the c/n term:
    ``(n2 v2 - n1 v1) / (n2 - n1)``. Works elementwise on arrays.
    """
    return (n2 * np.asarray(v2) - n1 * np.asarray(v1)) / float(n2 - n1)


def extrapolate(sizes, values, degree=1):
    """Value at 1/n = 0 of the least-squares polynomial of ``degree`` in 1/n through the sizes.

    ``values`` has shape (len(sizes), ...); the fit is elementwise. The degree is
    capped at len(sizes) - 1.
    """
    h = 1.0 / np.asarray(sizes, dtype=float)
    v = np.asarray(values, dtype=float)
    deg = min(int(degree), len(h) - 1)
    flat = v.reshape(len(h), -1)
    coef = np.polynomial.polynomial.polyfit(h, flat, deg)
    return coef[0].reshape(v.shape[1:])
