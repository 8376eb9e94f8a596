"""Small LAMMPS systems shared by the tests, built with real LAMMPS commands."""

import numpy as np

from rvelab.frame import Frame, RVEInfo

CU_LATTICE = 3.615  # Angstrom, Cu_mishin1 equilibrium lattice constant
CU_MASS = 63.546


def lj_cube(lmp, cells=3, style="atomic", density=0.9, sort=True, pair="lj/cut 2.5"):
    """An fcc block of cells^3 LJ unit cells including its far faces, in a shrink-wrapped box.

    The box is split among ranks along x only, so frame atoms of both x faces sit on
    different ranks and atoms migrate between them.
    """
    lmp.commands_string(f"""
        units lj
        processors * 1 1
        atom_style {style}
        atom_modify map array {'' if sort else 'sort 0 0.0'}
        boundary s s s
        lattice fcc {density}
        region box block -1 {cells + 1} -1 {cells + 1} -1 {cells + 1}
        region cube block -0.01 {cells + 0.01} -0.01 {cells + 0.01} -0.01 {cells + 0.01}
        create_box 1 box
        create_atoms 1 region cube
        pair_style {pair}
        pair_coeff 1 1 1.0 1.0
        neighbor 0.3 bin
    """)
    if style == "sphere":
        # diameter 1, mass 1
        lmp.command(f"set type 1 diameter 1.0 density {6.0 / np.pi!r}")
    else:
        lmp.command("mass 1 1.0")


def lj_triangular(lmp, nx=8, ny=7, a=1.1225, style="atomic"):
    """A 2D triangular LJ lattice patch of nx x ny atoms (rows shifted by a/2)."""
    pts = [((i + 0.5 * (j % 2)) * a, j * a * np.sqrt(3) / 2) for j in range(ny) for i in range(nx)]
    lmp.commands_string(f"""
        units lj
        dimension 2
        atom_style {style}
        atom_modify map array
        boundary s s p
        region box block -2 {nx * a + 2} -2 {ny * a + 2} -0.5 0.5
        create_box 1 box
        pair_style lj/cut 2.5
        pair_coeff 1 1 1.0 1.0
        neighbor 0.3 bin
    """)
    for x, y in pts:
        lmp.command(f"create_atoms 1 single {float(x)!r} {float(y)!r} 0.0")
    if style == "sphere":
        lmp.command(f"set type 1 diameter 1.0 density {4.0 / np.pi!r}")
    else:
        lmp.command("mass 1 1.0")


def positions_by_tag(lmp):
    """(tags, unwrapped positions) of all atoms, sorted by tag (works on any number of ranks)."""
    natoms = lmp.get_natoms()
    x = np.ctypeslib.as_array(lmp.gather_atoms("x", 1, 3), shape=(natoms * 3,)).reshape(natoms, 3)
    tags = np.arange(1, natoms + 1)
    return tags, x.copy()


def surface_frame(lmp, path, tol=1e-6):
    """Frame file whose frame atoms are those on the faces of the atoms' bounding box."""
    tags, x = positions_by_tag(lmp)
    dim = lmp.extract_setting("dimension")
    lo, hi = x[:, :dim].min(axis=0), x[:, :dim].max(axis=0)
    on = np.any((x[:, :dim] < lo + tol) | (x[:, :dim] > hi - tol), axis=1)
    origin = np.zeros(3)
    origin[:dim] = 0.5 * (lo + hi)
    frame = Frame(dim, [RVEInfo(float(np.prod(hi - lo)), tuple(origin), (1, len(tags)))], tags[on])
    if lmp.extract_setting("world_rank") == 0:  # the fix reads the file on rank 0
        frame.write(path)
    return frame, x



def lj_islands(lmp, offsets, cells=2, style="atomic", density=0.9):
    """fcc LJ blocks of cells^3 unit cells, one per offset (in lattice units), in one box.

    Blocks are created one after the other, so each holds a contiguous tag range.
    """
    span = np.array(offsets, dtype=float)
    lo, hi = span.min(axis=0) - 2, span.max(axis=0) + cells + 2
    lmp.commands_string(f"""
        units lj
        processors * 1 1
        atom_style {style}
        atom_modify map array
        boundary s s s
        lattice fcc {density}
        region box block {lo[0]} {hi[0]} {lo[1]} {hi[1]} {lo[2]} {hi[2]}
        create_box 1 box
        pair_style lj/cut 2.5
        pair_coeff 1 1 1.0 1.0
        neighbor 0.3 bin
    """)
    ranges, first = [], 1
    for k, o in enumerate(offsets):
        b = [f"{o[d] - 0.01} {o[d] + cells + 0.01}" for d in range(3)]
        lmp.command(f"region island{k} block {' '.join(b)}")
        lmp.command(f"create_atoms 1 region island{k}")
        ranges.append((first, lmp.get_natoms()))
        first = lmp.get_natoms() + 1
    if style == "sphere":
        lmp.command(f"set type 1 diameter 1.0 density {6.0 / np.pi!r}")
    else:
        lmp.command("mass 1 1.0")
    return ranges


def fcc_box_frame(lmp, path, a, periodic=True, tag_ranges=None):
    """Frame of fcc blocks (lattice constant a): surface atoms, P links, S facets and area vectors.

    One RVE per tag range (default: all atoms). Lattice sites are found by
    rounding the current positions (which may be relaxed, so a only has to
    give the number of cells) to half cells; facets and area vectors use the
    current positions, so a fix defined now sees sum X (x) A = |V| 1 exactly.
    """
    tags, x = positions_by_tag(lmp)
    if tag_ranges is None:
        tag_ranges = [(1, len(tags))]
    rves, ftags, frve, area, links, facets, facet_rve = [], [], [], [], [], [], []
    for k, (t0, t1) in enumerate(tag_ranges):
        block = _fcc_block_frame(tags[t0 - 1 : t1], x[t0 - 1 : t1], a)
        rves.append(RVEInfo(block["volume"], tuple(block["centre"]), (t0, t1)))
        ftags.append(block["tags"])
        frve.append(np.full(len(block["tags"]), k))
        area.append(block["area"])
        links += block["links"]
        facets.append(block["facets"])
        facet_rve.append(np.full(len(block["facets"]), k))
    frame = Frame(3, rves, np.concatenate(ftags), rve=np.concatenate(frve), area=np.concatenate(area),
                  links=links if periodic else np.zeros((0, 2)), facets=np.concatenate(facets),
                  facet_rve=np.concatenate(facet_rve))
    if lmp.extract_setting("world_rank") == 0:
        frame.write(path)
    return frame, x


def _fcc_block_frame(tags, x, a, tol=0.3):
    """Frame of one (possibly relaxed) fcc block, meshed in its lattice coordinates."""
    from rvelab.builders.periodic_cut import periodic_links
    from rvelab.builders.surface import area_vectors, cell_surface, enclosed_volume

    lo, span = x.min(axis=0), np.ptp(x, axis=0)
    cells = np.rint(span / a)
    half = 2 * cells * (x - lo) / span  # in half cells of the (relaxed) block
    assert np.abs(half - np.rint(half)).max() < tol, "positions too far from the fcc lattice"
    t = np.rint(half) / (2 * cells)  # lattice cell coordinates, exactly 0 or 1 on the faces
    on = np.any((t == 0.0) | (t == 1.0), axis=1)
    facets = cell_surface(t[on], 3)
    links, _ = periodic_links(t[on], tags[on])
    centre = x.mean(axis=0)
    return {"tags": tags[on], "area": area_vectors(x[on], facets), "links": links.tolist(),
            "facets": tags[on][facets], "volume": float(enclosed_volume(x[on] - centre, facets, 3)),
            "centre": centre}
