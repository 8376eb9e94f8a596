"""RVE builders: particle configurations with their boundary frames.

Crystals (:func:`fcc_cube`, :func:`triangular_lattice`, :func:`crystal_block`),
granular packings made periodic in LAMMPS and cut into RVEs, conversion to and
from ASE, and the frame-surface tools (:func:`area_vectors`,
:func:`enclosed_volume`, :func:`cell_surface`). Every builder returns an
:class:`RVE`; ``RVE.write(dir)`` writes ``rve.data``, ``rve.frame`` and
``summary.json``. See ``doc/builders.md``.
"""

from rvelab.builders.crystal import CrystalRVE, crystal_block, fcc_cube
from rvelab.builders.periodic_cut import periodic_links
from rvelab.builders.rve import RVE
from rvelab.builders.surface import area_vectors, cell_surface, enclosed_volume, triangulate_face

__all__ = [
    "RVE",
    "CrystalRVE",
    "crystal_block",
    "fcc_cube",
    "periodic_links",
    "area_vectors",
    "cell_surface",
    "enclosed_volume",
    "triangulate_face",
]
