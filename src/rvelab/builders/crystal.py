"""Crystal RVEs: lattice blocks whose frame is the layer of surface atoms."""

from dataclasses import dataclass

import numpy as np

from rvelab.errors import SetupError
from rvelab.frame import Frame, RVEInfo


@dataclass
class CrystalRVE:
    """Positions of a crystal RVE and its frame.

    Attributes
    ----------
    positions : (N, 3) float array
        Reference positions (length units of the lattice constant).
    cell : (3,) float array
        Edge lengths of the cuboid RVE.
    frame : Frame
        Frame atoms are the atoms on the cuboid's faces; tags are 1..N in
        the order of ``positions``.
    """

    positions: np.ndarray
    cell: np.ndarray
    frame: Frame

    def write_data(self, path, mass=1.0, comment="rvelab crystal RVE"):
        """Write a LAMMPS data file (atom_style atomic, one atom type)."""
        lo = self.positions.min(axis=0)
        hi = self.positions.max(axis=0)
        pad = 0.05 * float(self.cell.max())  # room inside the box; shrink-wrapping resizes it
        lines = [comment, "", f"{len(self.positions)} atoms", "1 atom types", ""]
        for d, name in enumerate("xyz"):
            lines.append(f"{float(lo[d] - pad)!r} {float(hi[d] + pad)!r} {name}lo {name}hi")
        lines += ["", "Masses", "", f"1 {float(mass)!r}", "", "Atoms # atomic", ""]
        lines += [f"{i + 1} 1 " + " ".join(repr(float(c)) for c in p) for i, p in enumerate(self.positions)]
        with open(path, "w") as fh:
            fh.write("\n".join(lines) + "\n")


def fcc_cube(n, a):
    """fcc cube of ``n``^3 unit cells including the far faces.

    Every lattice point with ``0 <= x, y, z <= n a`` is an atom, so the cube
    has (n+1)^3 + 3 n^2 (n+1) atoms (n = 10: 4631, with 1202 on the surface).
    The RVE origin is the cube centre, its volume (n a)^3.

    Parameters
    ----------
    n : int
        Unit cells per edge, >= 1.
    a : float
        Lattice constant (length units).
    """
    if int(n) != n or n < 1:
        raise SetupError(f"fcc_cube: n must be an integer >= 1, got {n}")
    if not a > 0:
        raise SetupError(f"fcc_cube: lattice constant a must be > 0, got {a}")
    n = int(n)
    basis = np.array([[0, 0, 0], [0, 1, 1], [1, 0, 1], [1, 1, 0]]) / 2.0
    cells = np.stack(np.meshgrid(*[np.arange(n + 1)] * 3, indexing="ij"), -1).reshape(-1, 3)
    pts = (cells[:, None, :] + basis[None, :, :]).reshape(-1, 3)
    pts = pts[np.all(pts <= n + 1e-9, axis=1)]
    pts = pts[np.lexsort((pts[:, 0], pts[:, 1], pts[:, 2]))]
    on_face = np.any((pts < 1e-9) | (pts > n - 1e-9), axis=1)
    positions = pts * a
    tags = np.nonzero(on_face)[0] + 1
    length = n * a
    frame = Frame(
        dimension=3,
        rves=[RVEInfo(volume=length**3, origin=(length / 2,) * 3, tag_range=(1, len(pts)))],
        tags=tags,
    )
    return CrystalRVE(positions=positions, cell=np.full(3, length), frame=frame)
