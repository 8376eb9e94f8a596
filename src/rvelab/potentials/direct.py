"""Energy, forces and virial of an embedded-atom form summed over all pairs in numpy.

No tables, no neighbour lists, no LAMMPS: the independent reference the setfl
tables are checked against. k_i = 1 unless a density factor is given (the
surface-density correction). For every ordered pair (i, j, T), with T a
translation of the periodic cell (T = 0 only for a cluster) and
d = x_i - x_j - T, r = |d| < r_c:

    rho_i = k_i sum rho(r),   E = 1/2 sum phi(r) + sum_i F(rho_i),
    f_i   = -sum g d / r,  g = phi'(r) + (k_i F'(rho_i) + k_j F'(rho_j)) rho'(r),
    W     = -1/2 sum g d (x) d / r     (virial sum r (x) f; periodic: -stress x volume).

Cost O(N^2 x images); meant for a few hundred atoms.
"""

from dataclasses import dataclass

import numpy as np


@dataclass
class DirectEvaluation:
    """Energy (eV), forces (N, 3) in eV/Å, virial (3, 3) in eV and per-atom density (N,)."""

    energy: float
    forces: np.ndarray
    virial: np.ndarray
    densities: np.ndarray


def translations(cell, cutoff):
    """(K, 3) cell translations that can bring an image within ``cutoff`` of an atom in the cell."""
    cell = np.asarray(cell, dtype=float)
    widths = 1.0 / np.linalg.norm(np.linalg.inv(cell).T, axis=1)  # distances between opposite faces
    n = np.ceil(cutoff / widths).astype(int) + 1
    grids = [np.arange(-k, k + 1) for k in n]
    g = np.stack(np.meshgrid(*grids, indexing="ij"), -1).reshape(-1, 3)
    return g @ cell


def evaluate_direct(form, positions, cutoff, cell=None, density_factor=None):
    """Evaluate ``form`` on atoms at ``positions`` (N, 3), Å.

    Parameters
    ----------
    form : SuttonChen or HuangEAM
        Closed-form potential (:mod:`rvelab.potentials.forms`).
    positions : (N, 3) array
        Å; inside ``cell`` if periodic.
    cutoff : float
        r_c, Å; pairs at r >= r_c are left out (truncated, as the tables are).
    cell : (3, 3) array, optional
        Rows a, b, c of a cell periodic in all three directions; None for a cluster.
    density_factor : (N,) array, optional
        rho_i = k_i sum_j rho(r_ij) (the surface-density correction, :mod:`rvelab.potentials.surface`);
        default 1 for every atom.

    Returns
    -------
    DirectEvaluation
    """
    x = np.asarray(positions, dtype=float)
    shifts = np.zeros((1, 3)) if cell is None else translations(cell, cutoff)
    pairs = []  # (i, j, d, r) of every ordered pair within the cutoff
    for T in shifts:
        d = x[:, None, :] - x[None, :, :] - T
        r = np.linalg.norm(d, axis=2)
        keep = (r < cutoff) & (r > 0)
        i, j = np.nonzero(keep)
        pairs.append((i, j, d[i, j], r[i, j]))
    i, j, d, r = (np.concatenate(p) for p in zip(*pairs))
    k = np.ones(len(x)) if density_factor is None else np.asarray(density_factor, dtype=float)
    rho = k * np.bincount(i, weights=form.density(r), minlength=len(x))
    energy = 0.5 * np.sum(form.pair(r)) + np.sum(form.embedding(rho))
    Fp = k * form.embedding(rho, 1)  # dE/d(sum_j rho) of each atom
    g = form.pair(r, 1) + (Fp[i] + Fp[j]) * form.density(r, 1)
    unit = d / r[:, None]
    forces = -np.stack([np.bincount(i, weights=g * unit[:, k], minlength=len(x)) for k in range(3)], axis=1)
    virial = -0.5 * np.einsum("p,pa,pb->ab", g, unit, d)
    return DirectEvaluation(float(energy), forces, virial, rho)
