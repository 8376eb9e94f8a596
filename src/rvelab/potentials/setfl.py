"""Write an analytic embedded-atom form as a LAMMPS setfl (``eam/alloy``) file.

The setfl format (LAMMPS ``pair_style eam/alloy``, also read by ASE's ``EAM``
calculator): three comment lines; ``1 Symbol``; ``Nrho drho Nr dr cutoff``; the
element line ``Z mass a lattice``; F on rho = k drho (k = 0 .. Nrho-1); rho on
r = k dr (k = 0 .. Nr-1); then r phi(r) on the same grid (eV Å).

Choices, each stated in the file's comment lines and in doc/potentials.md:

* **Cutoff: truncated, not shifted.** LAMMPS drops pairs at r >= r_c (the
  header's cutoff), so phi and rho act unchanged up to r_c and not beyond, as
  the thesis's r_c does. The r grid runs ``BEYOND`` points past r_c with the
  closed forms so that LAMMPS's spline slopes near r_c are its interior
  fourth-order ones, not one-sided.
  The energy jumps by phi(r_c) + F' rho(r_c) when a pair crosses r_c.
* **Short range.** Sutton–Chen's phi and rho diverge at r = 0; below
  ``r_min = CORE * r_nn`` the table continues phi and rho linearly with their
  slope at r_min (still repulsive, finite at r = 0). Nothing in a solid or a melt
  comes that close (phi(r_min) is ~10^2 eV for every metal of Table 3).
* **Density range** 0 .. rho_max = ``DENSITY_HEADROOM`` x the density of a
  perfect fcc lattice compressed to 70 % of the form's nearest-neighbour
  distance; beyond it LAMMPS extrapolates F linearly.

With the default grids (``NR`` r points, ``NRHO`` density points) the tables
reproduce the closed forms to round-off in energy, forces and virial
(tests/test_potentials.py states the measured tolerance).
"""

import os
from pathlib import Path

import numpy as np

from rvelab.errors import SetupError

NR = 10001
NRHO = 40001
BEYOND = 8  # grid points past the cutoff
CORE = 0.5  # r_min / nearest-neighbour distance
DENSITY_HEADROOM = 2.0


def densest_density(form, cutoff):
    """Electron density of an fcc lattice at 70 % of the form's nearest-neighbour distance."""
    from rvelab.potentials.lattice import fcc_shells

    radii, counts = fcc_shells(0.7 * form.nearest_neighbour * np.sqrt(2.0), cutoff)
    return float(np.sum(counts * form.density(radii)))


def tabulate(form, cutoff, nr=NR, nrho=NRHO, rho_max=None):
    """(r, rho grid, F, rho(r), r phi(r), drho, dr, rho_max) of ``form`` on setfl grids."""
    cutoff = float(cutoff)
    if not cutoff > form.nearest_neighbour:
        raise SetupError(f"{form.name} {form.symbol}: cutoff {cutoff} Å must exceed the nearest-neighbour "
                         f"distance {form.nearest_neighbour:.4f} Å")
    if nr < 100 or nrho < 100:
        raise SetupError(f"{form.name} {form.symbol}: setfl grids need >= 100 points, got Nr {nr} Nrho {nrho}")
    dr = cutoff / (nr - 1 - BEYOND)
    r = np.arange(nr) * dr
    r_min = CORE * form.nearest_neighbour
    core = r < r_min
    rr = np.where(core, r_min, r)
    phi = form.pair(rr) + np.where(core, (r - r_min) * form.pair(r_min, 1), 0.0)
    rho_r = form.density(rr) + np.where(core, (r - r_min) * form.density(r_min, 1), 0.0)
    if rho_max is None:
        rho_max = DENSITY_HEADROOM * densest_density(form, cutoff)
    rho_max = float(rho_max)
    drho = rho_max / (nrho - 1)
    rho = np.arange(nrho) * drho
    return r, rho, form.embedding(rho), rho_r, r * phi, drho, dr, rho_max


def table_name(form, cutoff):
    """File name that says which form, parameters and cutoff a table holds."""
    label = getattr(form, "label", form.symbol)
    return f"{form.name}_{label}_rc{cutoff:.6g}.eam.alloy"


def _block(values):
    """Values five per line, full double precision."""
    v = np.asarray(values, dtype=float)
    rows = [" ".join(f"{x:.16e}" for x in v[i:i + 5]) for i in range(0, len(v), 5)]
    return "\n".join(rows)


def write_setfl(form, path, cutoff=None, nr=NR, nrho=NRHO, rho_max=None):
    """Write ``form`` as a setfl file at ``path``; returns the path.

    Parameters
    ----------
    form : SuttonChen or HuangEAM
        The analytic form with its parameters (:mod:`rvelab.potentials.forms`).
    path : str or Path
        File to write; a directory gets :func:`table_name`.
    cutoff : float, optional
        r_c in Å; default the form's own (2.1 a for Sutton–Chen, 2.5 r* for Huang).
    nr, nrho : int
        Grid points in r and rho.
    rho_max : float, optional
        Largest tabulated density (default: module docstring).
    """
    cutoff = form.default_cutoff() if cutoff is None else float(cutoff)
    path = Path(path)
    if path.is_dir():
        path = path / table_name(form, cutoff)
    r, rho, F, rho_r, rphi, drho, dr, rho_max = tabulate(form, cutoff, nr, nrho, rho_max)
    lattice, a = form.lattice
    params = {k: v for k, v in vars(form).items() if k not in ("symbol", "mass", "number", "label")}
    header = [
        f"rvelab {form.name} {getattr(form, 'label', form.symbol)}: " + " ".join(f"{k}={v}" for k, v in params.items()),
        f"cutoff {cutoff!r} A truncated (not shifted); phi, rho linear below r_min = {CORE * form.nearest_neighbour:.6g} A",
        f"rho_max {rho_max:.10g}; written by rvelab.potentials.write_setfl",
        f"1 {form.symbol}",
        f"{nrho} {drho!r} {nr} {dr!r} {cutoff!r}",
        f"{form.number} {form.mass!r} {a!r} {lattice}",
    ]
    text = "\n".join(header + [_block(F), _block(rho_r), _block(rphi)]) + "\n"
    tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    tmp.replace(path)  # readers never see half a table
    return path
