"""The RVE built by a builder: positions, particle sizes, periodic cell and frame."""

from dataclasses import dataclass, field

import numpy as np

from rvelab.frame import Frame


@dataclass
class RVE:
    """A built RVE, ready to be written as a LAMMPS data file plus a frame file.

    Atom tags are 1..N in the order of ``positions``.

    Attributes
    ----------
    positions : (N, 3) float array
        Reference positions (length units; z = 0 in 2D).
    dimension : int
        2 or 3.
    frame : Frame
        Frame atoms (area vectors for S), periodic links (P) and the closed frame
        surface (Facets).
    cell : (3, 3) float array or None
        Lattice vectors P_alpha of the periodic cell as rows (2D: third row e_z);
        None for a frame without periodicity (circular RVE).
    radii : (N,) float array or None
        Particle radii (granular RVEs, written as ``atom_style sphere``); None for
        point atoms (crystals, ``atom_style atomic``).
    density : float
        Particle density for ``atom_style sphere`` (mass/volume, in 2D mass/area).
    mass : float
        Atom mass for ``atom_style atomic``.
    info : dict
        What the builder made and from which parameters; merged into the summary.
    semi_axes : (N, 2) float array or None
        2D ellipses: principal radii (a, b), a >= b, with ``radii`` = a (the
        bounding radius); written as ``atom_style bpm/sphere`` with an
        ``Ellipses`` section (:mod:`rvelab.particle_kinds`). None otherwise.
    orientations : (N,) float array or None
        Ellipses: angle of the a axis against x (radians).
    """

    positions: np.ndarray
    dimension: int
    frame: Frame
    cell: np.ndarray = None
    radii: np.ndarray = None
    density: float = 1.0
    mass: float = 1.0
    info: dict = field(default_factory=dict)
    semi_axes: np.ndarray = None
    orientations: np.ndarray = None

    @property
    def particles(self):
        """The particle kind: "atom", "sphere" or "ellipse" (:mod:`rvelab.particle_kinds`)."""
        if self.semi_axes is not None:
            return "ellipse"
        return "atom" if self.radii is None else "sphere"

    @property
    def natoms(self):
        return len(self.positions)

    @property
    def volume(self):
        """Reference volume |V| (area in 2D) of the frame surface."""
        return self.frame.rves[0].volume

    def summary(self):
        """Counts and parameters of the RVE, as written to ``summary.json``."""
        from rvelab.builders.write import summary

        return summary(self)

    def write_data(self, path, mass=None, comment=None):
        """Write the LAMMPS data file (``atom_style sphere`` with radii, else ``atomic``).

        ``mass`` (crystals) overrides :attr:`mass` for this file.
        """
        from dataclasses import replace

        from rvelab.builders.write import write_data

        write_data(self if mass is None else replace(self, mass=float(mass)), path, comment=comment)

    def write(self, out):
        """Write ``rve.data``, ``rve.frame``, ``summary.json`` (and ``counted_once.lammps``) into ``out``."""
        from rvelab.builders.write import write_rve

        return write_rve(self, out)
