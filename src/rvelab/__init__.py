"""rvelab: homogenized response of particle RVEs under boundary-frame constraints.

The frame constraints are LAMMPS fix styles (``rve/linear``, ...) in a plugin
that LAMMPS loads automatically; Python builds RVEs, drives them and stores
results. Importing rvelab imports neither LAMMPS nor anything heavy: the
``lammps`` package itself imports :mod:`rvelab.plugin` to find the plugin.
"""

import os
from importlib import import_module

# LAMMPS does the heavy work; numpy's OpenBLAS threads would otherwise spin on the
# cores LAMMPS runs on after every small matrix product (set it yourself to override)
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

__version__ = "0.1.0"

__all__ = [
    "LammpsRVE",
    "StabilityLimit",
    "lammps_instance",
    "Frame",
    "RVEError",
    "SetupError",
    "ConvergenceError",
    "StabilityError",
    "RVEWarning",
    "ContactLossWarning",
    "RVEOutputs",
    "rve_outputs",
    "__version__",
]

_LAZY = {
    "LammpsRVE": "rvelab.lammps_rve",
    "StabilityLimit": "rvelab.lammps_rve",
    "lammps_instance": "rvelab.engine",
    "Frame": "rvelab.frame",
    "RVEError": "rvelab.errors",
    "SetupError": "rvelab.errors",
    "ConvergenceError": "rvelab.errors",
    "StabilityError": "rvelab.errors",
    "RVEWarning": "rvelab.errors",
    "ContactLossWarning": "rvelab.errors",
    "RVEOutputs": "rvelab.outputs",
    "rve_outputs": "rvelab.library",
}


def __getattr__(name):
    if name in _LAZY:
        return getattr(import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'rvelab' has no attribute {name!r}")
