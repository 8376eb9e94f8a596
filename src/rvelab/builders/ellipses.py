"""Periodic packings of 2D elliptical grains, made by LAMMPS with the plugin's ``pair_style rve/ellipse``.

:func:`ellipse_packing` draws the grains (aspect ratio a/b uniform in its range,
the minor radius b uniform in [r_min, r_max / aspect] so that every principal
radius lies in [r_min, r_max], orientations uniform), inserts them by random
sequential addition of their bounding circles into a dilute periodic box,
compresses the box to the target solid fraction with ``fix deform`` under
damped dynamics (``fix rve/relax``) with a frictionless linear repulsion
(``pair_coeff ... measure depth``) and relaxes at the final box until the
kinetic energy has died out. The exact overlaps are then checked
(:mod:`rvelab.ellipse_geometry`). :func:`rvelab.builders.granular.granular_rve`
cuts the packing into an RVE, as for discs.
"""

import tempfile
from pathlib import Path

import numpy as np

from rvelab.builders.granular import OVERLAP_TOL, Packing
from rvelab.ellipse_geometry import max_ellipse_overlap
from rvelab.errors import SetupError

#: bounding-circle area fraction of the dilute start (random sequential addition stays below 0.547)
START_FRACTION = 0.3


def _draw(n, radii, aspect_ratio, rng):
    rmin, rmax = radii
    lo, hi = aspect_ratio
    aspect = rng.uniform(lo, hi, n)
    b = rng.uniform(rmin, rmax / aspect)
    theta = rng.uniform(0.0, np.pi, n)
    return np.stack([aspect * b, b], axis=1), theta


def _insert(bounding, lengths, rng, tries=20000):
    """Random sequential addition of bounding circles in a periodic rectangle (largest first)."""
    order = np.argsort(-bounding)
    x = np.zeros((len(bounding), 2))
    placed = []
    for i in order:
        for _ in range(tries):
            p = rng.uniform(0.0, 1.0, 2) * lengths
            if placed:
                q = x[placed]
                dv = p - q
                dv -= lengths * np.round(dv / lengths)
                if np.any(np.hypot(dv[:, 0], dv[:, 1]) < bounding[i] + bounding[placed]):
                    continue
            x[i] = p
            placed.append(i)
            break
        else:
            raise SetupError(f"ellipse_packing: could not insert particle {len(placed) + 1} of {len(bounding)} "
                             f"into the dilute start box")
    return x


def ellipse_packing(n, radii, aspect_ratio, packing_fraction, *, seed=0, aspect=None, volume=None,
                    stiffness=1000.0, compress_steps=20000, relax_steps=10000, overlap_tol=OVERLAP_TOL):
    """Polydisperse periodic packing of ellipses at a target solid (area) fraction.

    Parameters
    ----------
    n : int
        Number of ellipses in the periodic cell, >= 2.
    radii : (float, float)
        Smallest and largest principal radius (r_min <= b <= a <= r_max).
    aspect_ratio : (float, float)
        Range of a/b, 1 <= lo <= hi, with r_min * hi <= r_max.
    packing_fraction : float
        Target solid fraction (the thesis's volume density rho-bar), below jamming.
    seed : int
        Seed of the shapes, insertion and orientations.
    aspect : (float, float), optional
        Relative edge lengths of the rectangular cell (default square).
    volume : float, optional
        Area of the periodic cell: all lengths are then scaled by one factor so
        that the drawn grains fill exactly this area at ``packing_fraction``
        (``radii`` give the shapes' spread, the summary the scaled radii).
    stiffness : float
        Normal stiffness of the repulsion (force per overlap, lengths in units of r_max).
    compress_steps, relax_steps : int
        Damped-dynamics steps of the compression and of the relaxation at the final box.
    overlap_tol : float
        Largest exact overlap allowed at the end, relative to the smallest minor diameter.

    Returns
    -------
    Packing
        ``semi_axes`` and ``orientations`` set, ``radii`` the major radii.
    """
    name = "ellipse_packing"
    try:
        rmin, rmax = (float(r) for r in radii)
        lo, hi = (float(a) for a in aspect_ratio)
    except (TypeError, ValueError):
        raise SetupError(f"{name}: radii and aspect_ratio must be two numbers each, got {radii!r}, "
                         f"{aspect_ratio!r}") from None
    if not 0 < rmin <= rmax:
        raise SetupError(f"{name}: radii must satisfy 0 < r_min <= r_max, got ({rmin}, {rmax})")
    if not 1.0 <= lo <= hi:
        raise SetupError(f"{name}: aspect_ratio must satisfy 1 <= lo <= hi (a/b of an ellipse is >= 1), "
                         f"got ({lo}, {hi})")
    if rmin * hi > rmax * (1 + 1e-12):
        raise SetupError(f"{name}: an aspect ratio of {hi} needs r_max >= {rmin * hi} with r_min = {rmin}, "
                         f"got r_max = {rmax}")
    if not (isinstance(n, (int, np.integer)) and n >= 2):
        raise SetupError(f"{name}: n must be an integer >= 2, got {n!r}")
    if not 0 < packing_fraction < 0.9:
        raise SetupError(f"{name}: packing_fraction must be in (0, 0.9), got {packing_fraction}")
    rng = np.random.default_rng(seed)
    ab, theta = _draw(int(n), (rmin / rmax, 1.0), (lo, hi), rng)  # lengths in units of r_max
    cell_aspect = np.ones(2) if aspect is None else np.asarray(aspect, float)
    area = np.pi * np.prod(ab, axis=1).sum()
    if volume is not None:
        if not volume > 0:
            raise SetupError(f"{name}: volume must be > 0, got {volume}")
        rmax = float(np.sqrt(volume * packing_fraction / area))  # the length unit that gives this area

    def box(phi):
        return cell_aspect * np.sqrt(area / phi / np.prod(cell_aspect))

    phi0 = min(START_FRACTION * area / (np.pi * np.sum(ab[:, 0] ** 2)), packing_fraction)
    l0, l1 = box(phi0), box(packing_fraction)
    if np.any(l1 < 4.0):
        raise SetupError(f"{name}: the cell would be narrower than two largest diameters "
                         f"({(l1 * rmax).tolist()}); use more particles (n = {n})")
    x0 = _insert(ab[:, 0], l0, rng)
    x, theta, ke = _run(x0, ab, theta, l0, l1, stiffness, compress_steps, relax_steps)
    cell = np.diag([l1[0], l1[1], 1.0]) * np.array([rmax, rmax, 1.0])
    pos = np.zeros((len(x), 3))
    pos[:, :2] = x * rmax
    packing = Packing(positions=pos, radii=ab[:, 0] * rmax, cell=cell, lo=np.zeros(3), dimension=2,
                      seed=int(seed), semi_axes=ab * rmax, orientations=theta)
    overlap = max_ellipse_overlap_periodic(packing)
    packing.info = {"compress_steps": int(compress_steps), "relax_steps": int(relax_steps),
                    "size_scale": rmax if volume is not None else 1.0,
                    "kinetic_energy_after_relax": ke, "max_overlap": overlap, "overlap_tol": float(overlap_tol),
                    "target_packing_fraction": float(packing_fraction),
                    "packing_method": "bounding-circle insertion, fix deform compression under damped "
                                      "dynamics with a frictionless linear repulsion (pair rve/ellipse)"}
    if overlap > overlap_tol:
        raise SetupError(f"{name}: after relaxation ellipses still overlap by {overlap:.3g} of the smallest "
                         f"minor diameter (tolerance {overlap_tol}); packing_fraction {packing_fraction} is too "
                         f"close to jamming for these shapes: lower it or raise relax_steps")
    return packing


def _run(x0, ab, theta, l0, l1, k, compress_steps, relax_steps):
    """Compression and relaxation in LAMMPS; positions (wrapped into the final box), orientations, E_kin."""
    from rvelab.builders.rve import RVE
    from rvelab.builders.write import write_data
    from rvelab.engine import commands, lammps_instance
    from rvelab.particle_kinds import read_data_commands

    m = np.pi * np.prod(ab, axis=1)
    dt = float(0.05 / np.sqrt(k / m.min()))
    alpha = float(0.5 * np.sqrt(k / m.mean()))  # damping rate, near critical for a mean contact
    pos = np.zeros((len(x0), 3))
    pos[:, :2] = x0
    rve = RVE(positions=pos, dimension=2, frame=None, radii=ab[:, 0], density=1.0, semi_axes=ab,
              orientations=theta)
    where = "ellipse_packing"
    lmp = lammps_instance()
    try:
        with tempfile.TemporaryDirectory() as tmp:
            data = Path(tmp) / "packing.data"
            write_data(rve, data, box=((0.0, l0[0]), (0.0, l0[1])))
            head, read = read_data_commands("ellipse", data)
            commands(lmp, ["units lj", "dimension 2"] + head + ["boundary p p p"] + read, where)
        commands(lmp, f"""
            pair_style rve/ellipse
            pair_coeff * * {float(k)!r} 0.0 0.0 0.0 0.0 measure depth
            comm_modify vel yes
            neighbor 0.1 bin
            neigh_modify every 1 delay 0 check yes
            timestep {dt!r}
            fix relax all rve/relax alpha {alpha!r}
            fix plane all enforce2d
            fix squeeze all deform 1 x final 0 {float(l1[0])!r} y final 0 {float(l1[1])!r} remap x
            thermo_style custom step pe ke
            run {int(compress_steps)}
            unfix squeeze
            run {int(relax_steps)}
        """, where)
        ke = float(lmp.get_thermo("ke"))
        nlocal = lmp.extract_setting("nlocal")
        ids = np.asarray(lmp.numpy.extract_atom("id"), dtype=np.int64)[:nlocal]
        order = np.argsort(ids)
        x = np.asarray(lmp.numpy.extract_atom("x"))[:nlocal, :2][order].copy()
        q = np.asarray(lmp.numpy.extract_atom("quat"))[:nlocal][order].copy()
    finally:
        lmp.close()
    th = np.mod(2.0 * np.arctan2(q[:, 3], q[:, 0]), np.pi)  # an ellipse is the same turned by pi
    return np.mod(x, l1), th, ke


def max_ellipse_overlap_periodic(packing):
    """:func:`max_ellipse_overlap` of a packing in its (rectangular) periodic cell."""
    cell = np.diag(packing.cell)[:2]
    return max_ellipse_overlap(packing.positions - packing.lo, packing.semi_axes, packing.orientations, cell)
