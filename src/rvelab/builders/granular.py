"""Granular RVEs: polydisperse discs (2D) and spheres (3D) packed periodically by LAMMPS.

:func:`periodic_packing` inserts the particles at random into a dilute periodic
LAMMPS box (``create_atoms random ... overlap``), compresses the box to the
target packing fraction with ``fix deform`` under damped dynamics and relaxes
the packing at the final box by damped dynamics and FIRE minimisation, all with a harmonic
repulsion between overlapping particles (``pair_style lepton/sphere``). The
radii come from numpy's generator for ``seed`` and LAMMPS's seed is drawn from
it, so a seed fixes the packing (on one MPI rank, which the builder uses).

:func:`granular_rve` cuts a packing into an RVE: the frame is the layer of
particles that the cell boundary crosses (one particle thick, centres not in a
plane), placed at the - faces and copied to the + faces, edges and corners
(:mod:`rvelab.builders.periodic_cut`); or, for ``shape="circle"`` (2D, D and S
only), the particles that a circle crosses. Discs are LAMMPS spheres in a
``dimension 2`` simulation (mass from ``density`` times the sphere volume).
"""

from dataclasses import dataclass, field

import numpy as np

from rvelab.builders.periodic_cut import cut_periodic, periodic_links
from rvelab.builders.rve import RVE
from rvelab.builders.surface import area_vectors, cell_surface, enclosed_volume, star_polygon
from rvelab.errors import SetupError
from rvelab.frame import Frame, RVEInfo

#: overlap tolerance: largest allowed r_i + r_j - |x_i - x_j|, relative to the smaller diameter
OVERLAP_TOL = 1e-3
_RSA_LIMIT = {2: 0.547, 3: 0.384}  # random sequential addition jamming limits


@dataclass
class Packing:
    """A periodic packing of discs, spheres or (2D) ellipses.

    Attributes
    ----------
    positions : (n, 3) float array
        Particle centres (one image each; z = 0 in 2D).
    radii : (n,) float array
    cell : (3, 3) float array
        Lattice vectors of the periodic cell as rows (2D: third row e_z).
    lo : (3,) float array
        Cell origin.
    dimension : int
    seed : int
    info : dict
        Packing fraction, overlap, LAMMPS steps.
    semi_axes : (n, 2) float array or None
        Ellipses: principal radii (a, b), a >= b; ``radii`` then holds a, the
        bounding radius. None for discs and spheres.
    orientations : (n,) float array or None
        Ellipses: angle of the a axis against x (radians).
    """

    positions: np.ndarray
    radii: np.ndarray
    cell: np.ndarray
    lo: np.ndarray
    dimension: int
    seed: int
    info: dict = field(default_factory=dict)
    semi_axes: np.ndarray = None
    orientations: np.ndarray = None

    @property
    def ellipses(self):
        return self.semi_axes is not None

    def scaled(self, factor):
        """The same packing with every length times ``factor`` (a packing is scale-free)."""
        from dataclasses import replace

        d = self.dimension
        cell = self.cell.copy()
        cell[:d, :d] *= factor
        return replace(self, positions=self.positions * factor, radii=self.radii * factor, cell=cell,
                       lo=self.lo * factor, semi_axes=None if self.semi_axes is None else self.semi_axes * factor,
                       info=dict(self.info, size_scale=float(factor)))

    def extent(self, normals):
        """Half-width of each particle along its unit normal ``normals[i]`` (the radius for discs)."""
        if not self.ellipses:
            return self.radii
        from rvelab.ellipse_geometry import support

        return support(self.semi_axes, self.orientations, np.asarray(normals)[:, :2])

    @property
    def volume(self):
        d = self.dimension
        return float(abs(np.linalg.det(self.cell[:d, :d])))

    @property
    def packing_fraction(self):
        if self.ellipses:
            return float(np.pi * np.prod(self.semi_axes, axis=1).sum() / self.volume)
        return float(particle_volumes(self.radii, self.dimension).sum() / self.volume)


def particle_volumes(radii, dimension):
    """Disc areas (2D) or sphere volumes (3D)."""
    r = np.asarray(radii, dtype=float)
    return np.pi * r**2 if dimension == 2 else 4.0 / 3.0 * np.pi * r**3


def _f(v):
    return repr(float(v))


def _check_number(name, label, value, lo=None, hi=None, integer=False):
    ok = not isinstance(value, bool) and np.isscalar(value) and np.isfinite(value)
    if ok and integer:
        ok = int(value) == value
    if ok and lo is not None:
        ok = value > lo
    if ok and hi is not None:
        ok = value < hi
    if not ok:
        allowed = ("an integer" if integer else "a number") + (f" > {lo}" if lo is not None else "") + (
            f" and < {hi}" if hi is not None else "")
        raise SetupError(f"{name}: {label} must be {allowed}, got {value!r}")


def periodic_packing(n, radii, packing_fraction, *, dimension=3, seed=0, aspect=None, skew=None,
                     compress_steps=20000, overlap_tol=OVERLAP_TOL):
    """Polydisperse periodic packing at a target packing fraction, made by LAMMPS.

    Parameters
    ----------
    n : int
        Number of particles in the periodic cell, >= 2.
    radii : (float, float)
        Smallest and largest radius (length units); radii are uniform in between.
    packing_fraction : float
        Target solid fraction of the cell, reached exactly by the final box
        (2D: disc area fraction, 1 - porosity). It must be below jamming
        (about 0.84 for discs and 0.64 for spheres; wider radius ranges pack denser).
    dimension : int
        2 (discs) or 3 (spheres).
    seed : int
        Seed of everything random (radii, insertion).
    aspect : sequence of float, optional
        Relative edge lengths of the cell (default all 1).
    skew : sequence of float, optional
        Tilt of the cell: (xy,) in 2D or (xy, xz, yz) in 3D, as fractions of the
        tilted edge's length (LAMMPS tilt ``xy = skew[0] * Ly``), each in (-0.5, 0.5).
    compress_steps : int
        MD steps of the ``fix deform`` compression.
    overlap_tol : float
        Largest overlap allowed after relaxation, relative to the smaller diameter.

    Returns
    -------
    Packing
    """
    name = "periodic_packing"
    if dimension not in (2, 3):
        raise SetupError(f"{name}: dimension must be 2 or 3, got {dimension}")
    _check_number(name, "n", n, lo=1, integer=True)
    _check_number(name, "packing_fraction", packing_fraction, lo=0, hi=0.9 if dimension == 2 else 0.74)
    if isinstance(seed, bool) or not np.isscalar(seed) or int(seed) != seed or seed < 0:
        raise SetupError(f"{name}: seed must be an integer >= 0, got {seed!r}")
    _check_number(name, "compress_steps", compress_steps, lo=0, integer=True)
    try:
        rmin, rmax = (float(r) for r in radii)
    except (TypeError, ValueError):
        raise SetupError(f"{name}: radii must be (r_min, r_max), got {radii!r}") from None
    if not 0 < rmin <= rmax:
        raise SetupError(f"{name}: radii must satisfy 0 < r_min <= r_max, got ({rmin}, {rmax})")
    d = dimension
    aspect = np.ones(d) if aspect is None else np.asarray(aspect, dtype=float)
    if aspect.shape != (d,) or np.any(aspect <= 0):
        raise SetupError(f"{name}: aspect must be {d} positive numbers, got {aspect.tolist()}")
    nskew = 1 if d == 2 else 3
    skew = np.zeros(nskew) if skew is None else np.asarray(skew, dtype=float).reshape(-1)
    if skew.shape != (nskew,) or np.any(np.abs(skew) >= 0.5):
        raise SetupError(f"{name}: skew must be {nskew} tilt fractions in (-0.5, 0.5), got {skew.tolist()}")
    n, seed = int(n), int(seed)

    rng = np.random.default_rng(seed)
    unit = rng.uniform(rmin, rmax, n) / rmax  # LAMMPS works with r_max = 1
    lmp_seed = int(rng.integers(1, 900_000_000))
    vsum = particle_volumes(unit, d).sum()

    def box(phi):
        lengths = aspect * (vsum / phi / np.prod(aspect)) ** (1.0 / d)
        return lengths, skew * (lengths[1] if d == 2 else np.array([lengths[1], lengths[2], lengths[2]]))

    phi0 = min(0.5 * _RSA_LIMIT[d] * np.mean(unit**d), packing_fraction)
    l0, tilt0 = box(phi0)
    l1, tilt1 = box(packing_fraction)
    if np.any(l1 < 4.0):
        raise SetupError(f"{name}: the cell would be narrower than two largest diameters "
                         f"({(l1 * rmax).tolist()}); use more particles (n = {n})")

    from rvelab.engine import commands, lammps_instance

    lmp = lammps_instance()
    try:
        info = _run_packing(lmp, commands, n, unit, d, l0, tilt0, l1, tilt1, lmp_seed, compress_steps)
        nlocal = lmp.extract_setting("nlocal")
        ids = np.asarray(lmp.numpy.extract_atom("id"), dtype=np.int64)[:nlocal].copy()
        x = np.asarray(lmp.numpy.extract_atom("x"), dtype=float)[:nlocal].copy()
        boxlo, boxhi, xy, yz, xz = lmp.extract_box()[:5]
    finally:
        lmp.close()
    x = x[np.argsort(ids)]
    lo = np.array(boxlo, dtype=float)
    ext = np.array(boxhi, dtype=float) - lo
    cell = np.array([[ext[0], 0.0, 0.0], [xy, ext[1], 0.0], [xz, yz, ext[2]]])
    if d == 2:
        x[:, 2] = 0.0
        cell[2] = [0.0, 0.0, 1.0]
        lo[2] = 0.0
    # back to the caller's length units
    pos, cell, lo, r = x * rmax, cell * rmax, lo * rmax, unit * rmax
    if d == 2:
        cell[2] = [0.0, 0.0, 1.0]
    packing = Packing(positions=pos, radii=r, cell=cell, lo=lo, dimension=d, seed=seed)
    overlap = max_overlap_periodic(packing)
    info.update({"max_overlap": overlap, "overlap_tol": float(overlap_tol),
                 "target_packing_fraction": float(packing_fraction)})
    packing.info = info
    if overlap > overlap_tol:
        raise SetupError(
            f"{name}: after relaxation particles still overlap by {overlap:.3g} of the smaller diameter "
            f"(tolerance {overlap_tol}); packing_fraction {packing_fraction} is too close to jamming for "
            f"radii ({rmin}, {rmax}): lower it or widen the radius range"
        )
    return packing


def _run_packing(lmp, commands, n, unit, d, l0, tilt0, l1, tilt1, seed, compress_steps):
    """Insertion, fix deform compression and minimisation in a periodic LAMMPS box."""
    where = "periodic_packing"
    k = 1000.0  # contact stiffness: E = k overlap^2 (energy/length^2, r_max = 1)
    m_min = 4.0 / 3.0 * np.pi * unit.min() ** 3
    dt = 0.1 / np.sqrt(2.0 * k / m_min)
    gamma = 0.5 * np.sqrt(2.0 * k * m_min)  # fix viscous drag (force/velocity)
    zlo, zhi = (-0.5, 0.5) if d == 2 else (0.0, l0[2])
    tilts = " ".join(repr(float(v)) for v in (list(tilt0) + [0.0, 0.0])[:3]) if d == 2 else \
        " ".join(repr(float(v)) for v in tilt0)
    tilted = bool(np.any(np.asarray(tilt0) != 0.0))
    region = f"region cell {'prism' if tilted else 'block'} 0 {_f(l0[0])} 0 {_f(l0[1])} {_f(zlo)} {_f(zhi)}" + (
        f" {tilts}" if tilted else "")
    commands(lmp, f"""
        units lj
        dimension {d}
        atom_style sphere
        atom_modify map array
        boundary p p p
        comm_modify vel yes
        {region}
        create_box 1 cell
        create_atoms 1 random {n} {seed} NULL overlap 2.0 maxtry 1000
    """, where)
    if lmp.get_natoms() != n:
        raise SetupError(f"{where}: could insert only {lmp.get_natoms()} of {n} particles into the "
                         "dilute start box; narrow the radius range")
    nlocal = lmp.extract_setting("nlocal")
    ids = np.asarray(lmp.numpy.extract_atom("id"), dtype=np.int64)[:nlocal]
    rad = lmp.numpy.extract_atom("radius")
    rmass = lmp.numpy.extract_atom("rmass")
    rad[:nlocal] = unit[ids - 1]
    rmass[:nlocal] = 4.0 / 3.0 * np.pi * unit[ids - 1] ** 3
    if d == 2:
        commands(lmp, "set group all z 0.0", where)
    dims = f"x final 0 {_f(l1[0])} y final 0 {_f(l1[1])}"
    if d == 3:
        dims += f" z final 0 {_f(l1[2])}"
    if tilted:
        dims += "".join(f" {name} final {_f(v)}" for name, v in zip(("xy", "xz", "yz"), tilt1))
    commands(lmp, f"""
        pair_style lepton/sphere 2.0
        pair_coeff * * "{_f(k)}*(radi+radj-r)^2*step(radi+radj-r)"
        neighbor 0.3 bin
        neigh_modify every 1 delay 0 check yes
        timestep {_f(dt)}
        fix move all nve
        fix drag all viscous {_f(gamma)}
        {'fix plane all enforce2d' if d == 2 else ''}
        fix squeeze all deform 1 {dims} remap x
        thermo_style custom step pe ke
        run {int(compress_steps)}
        unfix squeeze
        run {int(compress_steps) // 4}
        unfix drag
        min_style fire
        minimize 0.0 1e-10 10000 100000
    """, where)
    return {"compress_steps": int(compress_steps), "pair_energy_after_relax": float(lmp.get_thermo("pe"))}


def max_overlap_periodic(packing):
    """Largest overlap r_i + r_j - |x_i - x_j| of a periodic packing, relative to the smaller diameter."""
    from scipy.spatial import cKDTree

    d = packing.dimension
    cell = packing.cell[:d, :d]
    s = (packing.positions[:, :d] - packing.lo[:d]) @ np.linalg.inv(cell)
    s -= np.floor(s)
    images = np.stack(np.meshgrid(*[[-1, 0, 1]] * d, indexing="ij"), -1).reshape(-1, d)
    pts = np.concatenate([(s + m) @ cell for m in images])
    src = np.tile(np.arange(len(s)), len(images))
    tree = cKDTree(pts)
    own = (s @ cell)
    r = packing.radii
    pairs = cKDTree(own).query_ball_tree(tree, 2.0 * r.max())
    worst = 0.0
    for i, js in enumerate(pairs):
        js = np.asarray(js, dtype=int)
        js = js[src[js] != i]
        if not len(js):
            continue
        dist = np.linalg.norm(pts[js] - own[i], axis=1)
        ov = (r[i] + r[src[js]] - dist) / (2.0 * np.minimum(r[i], r[src[js]]))
        worst = max(worst, float(ov.max()))
    return worst


def max_overlap(positions, radii):
    """Largest overlap of a non-periodic set of particles, relative to the smaller diameter."""
    from scipy.spatial import cKDTree

    x = np.asarray(positions, dtype=float)
    r = np.asarray(radii, dtype=float)
    pairs = cKDTree(x).query_pairs(2.0 * r.max(), output_type="ndarray")
    if not len(pairs):
        return 0.0
    i, j = pairs[:, 0], pairs[:, 1]
    ov = (r[i] + r[j] - np.linalg.norm(x[i] - x[j], axis=1)) / (2.0 * np.minimum(r[i], r[j]))
    return float(max(ov.max(), 0.0))


def _wave_coordinates(s, wave):
    """Cell coordinates t in which the (curved) cell sides are t_a = 0, and their s-gradients."""
    n, d = s.shape
    t = s.copy()
    grad = np.tile(np.eye(d), (n, 1, 1))  # grad[i, a, b] = dt_a / ds_b
    if wave is None:
        return t, grad
    sn, cs = np.sin(2 * np.pi * s), np.cos(2 * np.pi * s)
    for a in range(d):
        others = [b for b in range(d) if b != a]
        t[:, a] -= wave[a] * np.prod(sn[:, others], axis=1)
        for b in others:
            rest = [c for c in others if c != b]
            grad[:, a, b] = -wave[a] * 2 * np.pi * cs[:, b] * np.prod(sn[:, rest], axis=1)
    return t, grad


def granular_rve(packing, *, shape="cell", wave=None, circle_radius=None, density=1.0, info=None):
    """Cut a periodic packing into an RVE with its frame.

    Parameters
    ----------
    packing : Packing
    shape : {"cell", "circle"}
        ``"cell"``: the periodic cell (rectangle, cuboid or parallelepiped, with
        curved sides if ``wave`` is given); + faces are exact translates of the -
        faces and linked to them. ``"circle"`` (2D only): a circular RVE without
        periodicity, for D and S.
    wave : sequence of float, optional
        Curved sides: side ``a`` of the cell is the surface
        ``s_a = wave[a] * prod_{b != a} sin(2 pi s_b)`` in affine cell coordinates
        s (thesis 5.3.4), |wave[a]| < 1/(2 pi).
    circle_radius : float, optional
        Radius of the circle (default: the largest that keeps every particle once,
        half the shortest cell width minus the largest radius).
    density : float
        Particle density written to the data file.
    info : dict, optional
        Extra summary entries.

    Returns
    -------
    RVE
    """
    name = "granular_rve"
    d = packing.dimension
    base = {"builder": "granular", "shape": shape, "seed": packing.seed, "n_periodic": int(len(packing.radii)),
            "radii": [float(packing.radii.min()), float(packing.radii.max())],
            "packing_fraction": packing.packing_fraction}
    if packing.ellipses:
        ab = packing.semi_axes
        base.update({"grains": "ellipses", "semi_axes": [float(ab[:, 1].min()), float(ab[:, 0].max())],
                     "aspect_ratio": [float((ab[:, 0] / ab[:, 1]).min()), float((ab[:, 0] / ab[:, 1]).max())],
                     "void_ratio": 1.0 / packing.packing_fraction - 1.0})
    base.update(packing.info)
    base.update(info or {})
    if shape == "circle":
        if d != 2:
            raise SetupError(f"{name}: shape 'circle' is 2D only, got dimension {d}")
        return _circle_rve(packing, circle_radius, density, base)
    if shape != "cell":
        raise SetupError(f"{name}: shape must be 'cell' or 'circle', got {shape!r}")
    if wave is not None:
        wave = np.asarray(wave, dtype=float).reshape(-1)
        if wave.shape != (d,) or np.any(np.abs(wave) >= 1 / (2 * np.pi)):
            raise SetupError(f"{name}: wave must be {d} amplitudes with |a| < 1/(2 pi) = "
                             f"{1 / (2 * np.pi):.4f}, got {wave.tolist()}")
        base["wave"] = wave.tolist()
    cell = packing.cell
    inv = np.linalg.inv(cell[:d, :d])
    s = (packing.positions[:, :d] - packing.lo[:d]) @ inv
    s -= np.floor(s)
    t, grad = _wave_coordinates(s, wave)
    gx = np.einsum("kb,iab->iak", inv, grad)  # d t_a / d x_k
    tw = t - np.floor(t + 0.5)  # nearest boundary image at 0
    dist = np.abs(tw) / np.linalg.norm(gx, axis=2)
    r = packing.radii
    # half-width of each particle across each side (its radius, or an ellipse's support)
    extent = np.stack([packing.extent(gx[:, a] / np.linalg.norm(gx[:, a], axis=1)[:, None])
                       for a in range(d)], axis=1)
    faces = dist < extent
    # exactly one corner particle: the one nearest the cell corner
    ds = s - np.round(s)
    corner = int(np.argmin(np.linalg.norm(ds @ cell[:d, :d], axis=1)))
    for i in np.nonzero(np.all(faces, axis=1))[0]:
        if i != corner:
            faces[i, np.argmax(dist[i] / extent[i])] = False
    faces[corner] = True
    cut = cut_periodic(packing.positions, cell, faces, t, d)
    x = cut.positions
    if d == 2:
        x[:, 2] = 0.0
    radii = r[cut.source]
    fidx = np.nonzero(cut.frame)[0]
    facets = cell_surface(cut.t[fidx], d)
    area = area_vectors(x[fidx], facets)
    volume = enclosed_volume(x[fidx], facets, d)
    vcell = abs(np.linalg.det(cell[:d, :d]))
    if abs(volume - vcell) > 1e-9 * vcell:
        raise SetupError(f"{name}: the frame surface encloses {volume}, the periodic cell {vcell}")
    tags = fidx + 1
    links, unlinked = periodic_links(cut.t[fidx], tags)
    origin = np.zeros(3)
    origin[:d] = packing.lo[:d] + 0.5 * cell[:d, :d].sum(axis=0)
    fr = Frame(d, [RVEInfo(volume=volume, origin=tuple(origin), tag_range=(1, len(x)))], tags=tags,
               area=area, links=links, facets=tags[facets])
    n_face = {}
    for a, axis in enumerate("xyz"[:d]):
        for side, sign in ((0.0, "-"), (1.0, "+")):
            n_face[axis + sign] = int(np.count_nonzero(cut.t[fidx, a] == side))
    on = (cut.t[fidx] == 0.0) | (cut.t[fidx] == 1.0)
    base.update({
        "faces": n_face,
        "edge_atoms": int(np.count_nonzero(on.sum(axis=1) == 2)) if d == 3 else 0,
        "corner_atoms": int(np.count_nonzero(on.sum(axis=1) == d)),
        "unlinked_frame_atoms": int(len(unlinked)),
        "inverted_facets": _inverted_facets(x, facets, fidx, cut.t, d),
        "frame_gap_max": _frame_gap(x[fidx], radii[fidx], facets, radii.min()),
        "max_overlap_rve": _rve_overlap(packing, x, cut.source),
        "frame_offset": _frame_offset(dist, faces, packing),
    })
    return RVE(positions=x, dimension=d, frame=fr, cell=cell.copy(), radii=radii, density=density, info=base,
               **_shapes(packing, cut.source))


def _shapes(packing, source):
    """The RVE's ellipse shapes and orientations (copies keep their original's), or nothing for discs."""
    if not packing.ellipses:
        return {}
    return {"semi_axes": packing.semi_axes[source].copy(), "orientations": packing.orientations[source].copy()}


def _rve_overlap(packing, x, source):
    if not packing.ellipses:
        return max_overlap(x, packing.radii[source])
    from rvelab.ellipse_geometry import max_ellipse_overlap

    return max_ellipse_overlap(x, packing.semi_axes[source], packing.orientations[source])


def _frame_offset(dist, faces, packing):
    """Spread of the frame particles' centres about the cell sides they cross, in mean
    smallest half-widths: 0 would be centres on one straight line (thesis 5.2.2)."""
    half = packing.semi_axes[:, 1] if packing.ellipses else packing.radii
    spread = [np.std(dist[faces[:, a], a]) for a in range(faces.shape[1]) if faces[:, a].any()]
    return float(np.mean(spread) / np.mean(half))


def _frame_gap(x, r, facets, rmin):
    """Largest gap between neighbouring frame particles (along facet edges), in smallest diameters."""
    f = np.asarray(facets)
    edges = np.concatenate([f[:, [k, (k + 1) % f.shape[1]]] for k in range(f.shape[1])]) if f.shape[1] == 3 else f
    gap = np.linalg.norm(x[edges[:, 0]] - x[edges[:, 1]], axis=1) - r[edges[:, 0]] - r[edges[:, 1]]
    return float(max(gap.max(), 0.0) / (2.0 * rmin))


def _inverted_facets(x, facets, fidx, t, d):
    """Facets whose normal points into the cell (a folded frame surface), for the summary."""
    if d == 2:
        return 0
    p = x[fidx]
    n = np.cross(p[facets[:, 1]] - p[facets[:, 0]], p[facets[:, 2]] - p[facets[:, 0]])
    tf = t[fidx][facets]  # (F, 3 vertices, d)
    bad = 0
    for a in range(3):
        for side, sign in ((0.0, -1.0), (1.0, 1.0)):
            on = np.all(tf[:, :, a] == side, axis=1)
            normal = np.zeros(3)
            normal[a] = 1.0
            bad += int(np.count_nonzero(sign * n[on] @ normal < 0))
    return bad


def _circle_rve(packing, radius, density, base):
    name = "granular_rve"
    cell = packing.cell[:2, :2]
    widths = abs(np.linalg.det(cell)) / np.linalg.norm(cell, axis=1)
    rmax = packing.radii.max()
    rmax_allowed = 0.5 * widths.min() - rmax
    radius = rmax_allowed if radius is None else float(radius)
    if not 2 * rmax < radius <= rmax_allowed * (1 + 1e-12):
        raise SetupError(f"{name}: circle_radius must be in ({2 * rmax}, {rmax_allowed}] for this cell, "
                         f"got {radius}")
    centre = packing.lo[:2] + 0.5 * cell.sum(axis=0)
    s = (packing.positions[:, :2] - centre) @ np.linalg.inv(cell)
    s -= np.round(s)
    x2 = s @ cell
    rho = np.linalg.norm(x2, axis=1)
    r = packing.radii
    # half-width across the circle: the radius, or an ellipse's support along the radial direction
    radial = x2 / np.where(rho > 0, rho, 1.0)[:, None]
    extent = packing.extent(radial)
    frame = np.abs(rho - radius) < extent
    bulk = rho <= radius - extent
    fr_idx = np.nonzero(frame)[0]
    seg_local = star_polygon(x2[fr_idx], (0.0, 0.0))
    order = np.concatenate([np.nonzero(bulk)[0], fr_idx])
    x = np.zeros((len(order), 3))
    x[:, :2] = x2[order] + centre
    radii = r[order]
    nb = int(bulk.sum())
    tags = np.arange(nb, len(order)) + 1
    facets = tags[seg_local]
    area = area_vectors(x[tags - 1], seg_local)
    volume = enclosed_volume(x[tags - 1], seg_local, 2)
    v = (np.pi * np.prod(packing.semi_axes[order], axis=1) if packing.ellipses
         else particle_volumes(radii, 2))
    base.update({
        "frame_gap_max": _frame_gap(x[tags - 1], radii[tags - 1], seg_local, radii.min()),
        "circle_radius": float(radius),
        "packing_fraction_rve": float((v[:nb].sum() + 0.5 * v[nb:].sum()) / volume),
        "max_overlap_rve": _rve_overlap(packing, x, order),
        "frame_offset": float(np.std(rho[frame] - radius) / np.mean(packing.semi_axes[:, 1] if packing.ellipses
                                                                    else r)),
    })
    origin = (float(centre[0]), float(centre[1]), 0.0)
    fr = Frame(2, [RVEInfo(volume=volume, origin=origin, tag_range=(1, len(x)))], tags=tags, area=area,
               facets=facets)
    return RVE(positions=x, dimension=2, frame=fr, cell=None, radii=radii, density=density, info=base,
               **_shapes(packing, order))
