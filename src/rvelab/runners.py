"""Which function runs a scene of each kind, and which plots a result file of each kind.

Kept apart from the command line so that other drivers (``rvelab thesis``) use
the same table without importing it.
"""

from importlib import import_module

#: scene kind -> (module, function) that runs it: ``f(scene, out, resume=..., progress=...)``
RUNNERS = {
    "granular": ("rvelab.driver", "run_scene"),
    "atomistic": ("rvelab.driver", "run_scene"),
    "fe2": ("rvelab.fe2.solver", "run_fe2"),
    "gravity": ("rvelab.gravity", "run_gravity"),
}

#: result kind -> (module, function) of its overview plot ``f(result, png) -> png``; others: the default
PLOTS = {"fe2": ("rvelab.fe2.plot", "plot_fe2"), "gravity": ("rvelab.plot_grains", "plot_gravity")}
DEFAULT_PLOT = ("rvelab.plot", "plot_result")


def function(entry):
    """The function a (module, name) entry of :data:`RUNNERS` or :data:`PLOTS` names."""
    module, name = entry
    return getattr(import_module(module), name)


def runner(kind):
    """The function that runs a scene of ``kind``."""
    return function(RUNNERS[kind])
