"""One exception hierarchy for rvelab.

Messages carry the offending value and what was being done (fix, scene,
load step); LAMMPS errors raised inside a LAMMPS command are re-raised as
:class:`SetupError` or :class:`RVEError` with the LAMMPS text kept.
"""


class RVEError(RuntimeError):
    """Base class of all rvelab errors."""


class SetupError(RVEError):
    """Bad input: a frame, a scene, an argument or an installation problem."""


class ConvergenceError(RVEError):
    """A relaxation or sampling did not reach its tolerance."""


class StabilityError(RVEError):
    """An explicit integration would be unstable (time step too large for a stiffness)."""


class RVEWarning(UserWarning):
    """Base class of rvelab's warnings: the run goes on, but a result needs care."""


class ContactLossWarning(RVEWarning):
    """Frame particles of a granular RVE lost all their contacts in a load step."""
