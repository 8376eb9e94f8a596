"""The thesis's surface-density correction of the EAM (8.21-8.22), carried by an ``eam/fs`` table.

An RVE cut from a crystal has free surfaces: its surface atoms see a lower
electron density than the bulk ones. The thesis multiplies each surface atom's
density by the ratio of the mean densities,

    k = mean_bulk(rho_i) / mean_surf(rho_i)    (8.21; rho_i is the thesis's "coordination" n_i, 8.14)
    rho_i := k rho_i  for the surface atoms     (8.22).

**How a table carries it.** LAMMPS's ``eam/fs`` (Finnis-Sinclair setfl)
tabulates, in the block of element a, the density function b: what an atom
of element a contributes at an atom of element b (``PairEAM::compute`` reads
``type2rhor[jtype][itype]``). rvelab writes a two-element table: the crystal's own
element (the bulk atoms) and a copy named ``<symbol>_s`` (the surface atoms,
atom type 2) whose received density is k rho(r) from every neighbour; F and
phi are the same for both. The
surface atoms are the RVE's frame atoms.

**Fixed at the reference.** k is computed once, from the RVE as built (the
perfect lattice cut, F = 1), and is part of the table (its name carries k), so
it stays fixed while the RVE deforms; the thesis's text leaves open whether it
recomputed k. Each surface atom still sees its current neighbours (its
density is k times the current sum).

Sources: an analytic form of :mod:`rvelab.potentials.forms`, or a
single-element ``eam/alloy`` file (its F, rho and r phi are copied; rho_i of
the factor is summed with a cubic interpolation of its rho(r)).
"""

import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rvelab.errors import SetupError

LAYOUT = 2  # of the written eam/fs file: a change of it must not reuse tables written before


@dataclass
class Setfl:
    """A single-element setfl table: grids, the element line and F, rho, r phi."""

    nrho: int
    drho: float
    nr: int
    dr: float
    cutoff: float
    symbol: str
    element_line: str
    F: np.ndarray
    rho: np.ndarray
    rphi: np.ndarray
    comments: tuple

    def density(self, r):
        """rho(r) by cubic interpolation of the table (for the factor only)."""
        from scipy.interpolate import CubicSpline

        grid = np.arange(self.nr) * self.dr
        return CubicSpline(grid, self.rho)(np.asarray(r, dtype=float))


def read_setfl(path):
    """Read a single-element ``eam/alloy`` (setfl) file; refuses several elements."""
    lines = Path(path).read_text().splitlines()
    words = " ".join(lines[3:]).split()
    n_el = int(words[0])
    if n_el != 1:
        raise SetupError(f"surface-density correction: {path} has {n_el} elements; it takes a "
                         "single-element eam/alloy file")
    symbol = words[1]
    nrho, drho, nr, dr, cutoff = int(words[2]), float(words[3]), int(words[4]), float(words[5]), float(words[6])
    element = words[7:11]
    values = np.array(words[11:], dtype=float)
    if len(values) < nrho + 2 * nr:
        raise SetupError(f"surface-density correction: {path} is shorter than its grids ({nrho} + 2 x {nr} values)")
    F, rho, rphi = values[:nrho], values[nrho:nrho + nr], values[nrho + nr:nrho + 2 * nr]
    return Setfl(nrho, drho, nr, dr, cutoff, symbol, " ".join(element), F, rho, rphi, tuple(lines[:3]))


def setfl_of_form(form, cutoff=None):
    """The :class:`Setfl` rvelab writes for an analytic ``form`` (the same grids as its eam/alloy table)."""
    from rvelab.potentials import setfl

    cutoff = form.default_cutoff() if cutoff is None else float(cutoff)
    r, rho_grid, F, rho_r, rphi, drho, dr, _ = setfl.tabulate(form, cutoff)
    lattice, a = form.lattice
    return Setfl(len(rho_grid), drho, len(r), dr, cutoff, form.symbol, f"{form.number} {form.mass!r} {a!r} {lattice}",
                 F, rho_r, rphi, (f"rvelab {form.name} {getattr(form, 'label', form.symbol)}",))


def densities(positions, density, cutoff):
    """rho_i = sum_j rho(r_ij) over the neighbours within ``cutoff`` (no periodic images: an island RVE)."""
    from scipy.spatial import cKDTree

    x = np.asarray(positions, dtype=float)
    pairs = cKDTree(x).query_pairs(cutoff, output_type="ndarray")
    r = np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1)
    w = density(r)
    return np.bincount(pairs[:, 0], w, len(x)) + np.bincount(pairs[:, 1], w, len(x))


def surface_factor(rho, surface):
    """k = mean rho of the bulk atoms / mean rho of the surface atoms (8.21)."""
    surface = np.asarray(surface, dtype=bool)
    if surface.all() or not surface.any():
        raise SetupError("surface-density correction: the RVE needs both surface (frame) and bulk atoms")
    return float(np.mean(rho[~surface]) / np.mean(rho[surface]))


def _block(values):
    v = np.asarray(values, dtype=float)
    return "\n".join(" ".join(f"{x:.16e}" for x in v[i:i + 5]) for i in range(0, len(v), 5))


def write_surface_fs(table, factor, path):
    """Write the two-element ``eam/fs`` file (``<symbol>``, ``<symbol>_s``) of ``table`` with factor k."""
    s = table.symbol
    header = [f"rvelab surface-density correction (thesis 8.21-8.22) of: {table.comments[0][:120]}",
              f"elements {s} (bulk) and {s}_s (surface): rho_s*(r) = k rho(r), k = {factor!r} (fixed at the reference)",
              "written by rvelab.potentials.surface", f"2 {s} {s}_s",
              f"{table.nrho} {table.drho!r} {table.nr} {table.dr!r} {table.cutoff!r}"]
    body = []
    for _ in range(2):  # per element a: its line, F, then what an atom of a contributes at a bulk atom
        # and at a surface atom (LAMMPS reads block a, function b as the density a gives to b)
        body += [table.element_line, _block(table.F), _block(table.rho), _block(factor * table.rho)]
    body += [_block(table.rphi)] * 3  # r phi for (1,1), (2,1), (2,2)
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text("\n".join(header + body) + "\n")
    tmp.replace(path)
    return path


def surface_table(potential, positions, surface, where="potential"):
    """(path of the eam/fs table, k, symbol) for a scene's ``[potential]`` and its RVE as built."""
    from rvelab.potentials.tables import analytic_table, tables_dir

    if potential.get("analytic"):
        path, form = analytic_table(potential["analytic"], potential["parameters"], potential.get("cutoff"), where)
        table = setfl_of_form(form, potential.get("cutoff") or None)
        density = form.density
    else:
        from rvelab.models import potential_commands

        path = Path(potential_commands(potential, where)[1].split()[3])
        table = read_setfl(path)
        density = table.density
    rho = densities(positions, density, table.cutoff)
    k = surface_factor(rho, surface)
    digest = hashlib.sha1(f"{path.name} {k!r} {LAYOUT}".encode()).hexdigest()[:10]
    out = tables_dir() / f"{path.name.split('.eam')[0]}_surface_{digest}.eam.fs"
    if not out.is_file():
        write_surface_fs(table, k, out)
    return out, k, table.symbol
