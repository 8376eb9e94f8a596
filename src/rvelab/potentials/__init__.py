"""Analytic embedded-atom potentials of the thesis, written as LAMMPS ``eam/alloy`` tables.

* :mod:`~rvelab.potentials.forms`: Sutton–Chen (Table 3 metals) and Huang et
  al.'s EAM (the thesis's Al sets) in closed form.
* :mod:`~rvelab.potentials.setfl`: the setfl writer.
* :mod:`~rvelab.potentials.direct`: energy, forces and virial over all pairs
  in numpy, the independent check of the tables.
* :mod:`~rvelab.potentials.lattice`: perfect-lattice sums (zero-pressure
  lattice constant, cohesive energy, elastic constants).
"""

from rvelab.potentials.direct import evaluate_direct
from rvelab.potentials.forms import HUANG_EAM, SUTTON_CHEN, HuangEAM, SuttonChen, analytic_form
from rvelab.potentials.lattice import LatticeProperties, LatticeSum
from rvelab.potentials.setfl import table_name, write_setfl

__all__ = ["HUANG_EAM", "SUTTON_CHEN", "HuangEAM", "LatticeProperties", "LatticeSum", "SuttonChen",
           "analytic_form", "evaluate_direct", "table_name", "write_setfl"]
