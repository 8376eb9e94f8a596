"""The state a load step's macro iteration changes, handed explicitly to the scheme's strategy.

:class:`MacroState` holds the relaxation state of the mesh (displacements,
velocities, damping and step: :class:`rvelab.fe2.dynamic_relaxation.DRState`)
and the sampling points' deformation gradients and first Piola-Kirchhoff
stresses, at the last iteration and at the converged state the load step
started from. The strategies of :mod:`rvelab.fe2.macro_update` read and change
this object and the RVE farm, nothing else of the run.
"""

from dataclasses import dataclass

import numpy as np

from rvelab.fe2.dynamic_relaxation import DRState


@dataclass
class MacroState:
    """The mesh's relaxation state and the sampling points' F and P, at the last iteration and at the
    start of the load step."""

    dr: DRState  # the mesh: displacements d, velocities v, damping, step
    F_last: np.ndarray = None  # (npoints, 3, 3) F at the sampling points at the last iteration
    P_last: np.ndarray = None  # (npoints, 3, 3) the RVEs' first Piola-Kirchhoff stresses under F_last
    F_start: np.ndarray = None  # F of the converged state the current load step started from
    P_start: np.ndarray = None

    def begin_step(self):
        """The last state (converged) becomes the start of the next load step."""
        self.F_start, self.P_start = self.F_last, self.P_last

    def observe(self, F, P):
        """The sampling points' F and the RVEs' P of the current iteration."""
        self.F_last, self.P_last = F, P
