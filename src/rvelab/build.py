"""RVE builders: particle configurations with their boundary frames.

Every builder returns an :class:`RVE`; ``RVE.write(dir)`` writes ``rve.data``,
``rve.frame`` and ``summary.json``. See ``doc/builders.md``.

* crystals: :func:`fcc_cube`, :func:`triangular_lattice`, :func:`crystal_block`;
* granular: :func:`periodic_packing` (discs, spheres), :func:`ellipse_packing`
  (2D ellipses; both made by LAMMPS) and :func:`granular_rve`;
* K copies of one RVE as islands for one fix: :func:`islands`;
* the thesis's setups: :func:`granular_setup`, :func:`crystal_setup`;
* ASE: :func:`to_ase`, :func:`from_ase`, :func:`periodic_crystal`;
* frame surfaces: :func:`area_vectors`, :func:`enclosed_volume`,
  :func:`cell_surface`, :func:`triangulate_face`, :func:`periodic_links`.
"""

from rvelab.builders.ase_io import from_ase, periodic_crystal, to_ase
from rvelab.builders.crystal import crystal_block, fcc_cube
from rvelab.builders.ellipses import ellipse_packing
from rvelab.builders.granular import Packing, granular_rve, max_overlap, periodic_packing
from rvelab.builders.islands import islands
from rvelab.builders.lattice2d import triangular_lattice
from rvelab.builders.periodic_cut import periodic_links
from rvelab.builders.rve import RVE
from rvelab.builders.surface import area_vectors, cell_surface, enclosed_volume, triangulate_face
from rvelab.builders.thesis import CRYSTAL, GRANULAR, counts_table, crystal_setup, granular_setup

__all__ = [
    "RVE",
    "Packing",
    "crystal_block",
    "fcc_cube",
    "triangular_lattice",
    "periodic_packing",
    "ellipse_packing",
    "granular_rve",
    "islands",
    "max_overlap",
    "granular_setup",
    "crystal_setup",
    "counts_table",
    "GRANULAR",
    "CRYSTAL",
    "to_ase",
    "from_ase",
    "periodic_crystal",
    "periodic_links",
    "area_vectors",
    "cell_surface",
    "enclosed_volume",
    "triangulate_face",
]
