"""Small LAMMPS systems shared by the tests, built with real LAMMPS commands."""

import numpy as np

from rvelab.frame import Frame, RVEInfo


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



def _fcc_face_facets(ij, nx, ny):
    """Triangles of an fcc cube face: 4 per cell, around the cell's face-centre atom.

    ``ij`` maps doubled in-face lattice coordinates (2i, 2j) to atom indices.
    """
    tris = []
    for i in range(0, 2 * nx, 2):
        for j in range(0, 2 * ny, 2):
            c = ij[(i + 1, j + 1)]
            ring = [ij[(i, j)], ij[(i + 2, j)], ij[(i + 2, j + 2)], ij[(i, j + 2)]]
            tris += [[c, ring[k], ring[(k + 1) % 4]] for k in range(4)]
    return tris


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
    lo, span = x.min(axis=0), np.ptp(x, axis=0)
    half = 2 * np.rint(span / a) * (x - lo) / span  # in half cells of the (relaxed) block
    s = np.rint(half).astype(int)
    assert np.abs(half - s).max() < tol, "positions too far from the fcc lattice"
    n = s.max(axis=0)
    on = np.any((s == 0) | (s == n), axis=1)
    site = {tuple(p): i for i, p in enumerate(s)}
    # P: every site with a coordinate on a far face is linked to its copy on the near faces
    links = []
    for i in np.nonzero(on)[0]:
        far = s[i] == n
        if far.any():
            links.append([tags[site[tuple(np.where(far, 0, s[i]))]], tags[i]])
    # S: closed surface of the six faces, outward
    facets = []
    centre = x.mean(axis=0)
    for axis in range(3):
        u, v = [d for d in range(3) if d != axis]
        for side in (0, n[axis]):
            ij = {(p[u], p[v]): i for i, p in enumerate(s) if p[axis] == side}
            for t in _fcc_face_facets(ij, n[u] // 2, n[v] // 2):
                nrm = np.cross(x[t[1]] - x[t[0]], x[t[2]] - x[t[0]])
                if np.dot(nrm, x[t[0]] - centre) < 0:
                    t = [t[0], t[2], t[1]]
                facets.append(t)
    facets = np.array(facets)
    area = np.zeros((len(x), 3))
    for t in facets:
        area[t] += 0.5 * np.cross(x[t[1]] - x[t[0]], x[t[2]] - x[t[0]]) / 3.0
    vol = np.einsum("fi,fi->f", x[facets[:, 0]] - centre,
                    np.cross(x[facets[:, 1]] - centre, x[facets[:, 2]] - centre)).sum() / 6.0
    return {"tags": tags[on], "area": area[on], "links": links, "facets": tags[facets],
            "volume": float(vol), "centre": centre}
