"""Small LAMMPS systems shared by the tests, built with real LAMMPS commands."""

import numpy as np

from rvelab.frame import Frame, RVEInfo


def lj_cube(lmp, cells=3, style="atomic", density=0.9, sort=True):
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
        pair_style lj/cut 2.5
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

