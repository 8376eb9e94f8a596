"""Optional dependencies: import one, or say in one line which extra installs it.

rvelab's core install (``pip install rvelab``) runs scenes, writes HDF5 results
and plots them. ASE (validation, ASE structures in and out), scikit-fem (FE²),
mpi4py (FE² on several MPI ranks) and MDAnalysis (structure analysis of atomistic
dumps) are extras; ``rvelab[all]`` has them all.
"""

from importlib import import_module

from rvelab.errors import SetupError

#: extra -> what it installs (kept in step with pyproject.toml)
EXTRAS = {
    "ase": "ase",
    "fe2": "scikit-fem, mpi4py, meshio, threadpoolctl",
    "md": "MDAnalysis",
    "all": "every extra",
}


class MissingExtra(SetupError):
    """An optional feature was asked for whose extra is not installed."""


def require(module, feature, extra):
    """Import ``module`` for ``feature``, or raise :class:`MissingExtra` naming ``extra``.

    >>> skfem = require("skfem", "FE²", "fe2")   # doctest: +SKIP
    """
    try:
        return import_module(module)
    except ImportError as exc:
        if exc.name is not None and exc.name.split(".")[0] != module.split(".")[0]:
            raise  # the package is there but something it needs is broken: show that
        raise MissingExtra(f"{feature} needs the '{extra}' extra: pip install 'rvelab[{extra}]'") from None
