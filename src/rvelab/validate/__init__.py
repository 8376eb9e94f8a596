"""Validation of rvelab against independent references (``rvelab validate``).

One concern per module: :mod:`~rvelab.validate.calculators` (LAMMPS vs ASE
calculators), :mod:`~rvelab.validate.cauchy_born` (RVE stress vs the periodic
cell), :mod:`~rvelab.validate.elastic` (elastic constants),
:mod:`~rvelab.validate.bounds` (D >= P >= S),
:mod:`~rvelab.validate.granular_peer` (the P-frame RVE against a periodic LAMMPS
packing under ``fix deform``), :mod:`~rvelab.validate.runtime` (error against
run time), the crystal ones on the shared
:mod:`~rvelab.validate.study` of :class:`~rvelab.validate.crystal_rve.CrystalRVE`
runs; :mod:`~rvelab.validate.report` holds the table rows. ASE is imported only
inside the functions that use it.
"""

from rvelab.validate.crystal_rve import CrystalRVE
from rvelab.validate.report import Row, Table
from rvelab.validate.runner import run_validation

__all__ = ["run_validation", "CrystalRVE", "Row", "Table"]
