"""F in and outputs out for all RVEs of one rve fix, one call each.

An FE² step sets K deformation gradients and reads K stresses. Doing that
with ``fix_modify`` and ``extract_fix`` costs K commands and 31 K calls;
here each direction is a single call into the plugin (``rve_library.cpp``),
which copies numpy arrays straight into and out of the fix. A new F takes
effect at the start of the next ``run`` or ``minimize`` (with ``remap yes``
the RVE's atoms are mapped affinely then), exactly like ``fix_modify ID F``.
Under MPI every rank must make the same calls.
"""

import ctypes

import numpy as np

from rvelab.errors import SetupError
from rvelab.outputs import NOUT, RVEOutputs

_lib = None


def _plugin():
    global _lib
    if _lib is None:
        from rvelab.plugin import plugin_path

        # the plugin LAMMPS loaded: dlopen of the same path returns that handle
        lib = ctypes.CDLL(str(plugin_path()))
        lib.rvelab_last_error.restype = ctypes.c_char_p
        dptr = np.ctypeslib.ndpointer(dtype=np.float64, flags="C_CONTIGUOUS")
        lib.rvelab_fix_nrve.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.POINTER(ctypes.c_int)]
        lib.rvelab_fix_set_F.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_int, dptr]
        lib.rvelab_fix_outputs.argtypes = [ctypes.c_void_p, ctypes.c_char_p, dptr]
        lib.rvelab_fix_modes.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.POINTER(ctypes.c_int), dptr]
        lib.rvelab_last_modes.restype = ctypes.c_char_p
        lib.rvelab_fix_min_det.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.POINTER(ctypes.c_double)]
        _lib = lib
    return _lib


def _check(status, what):
    if status != 0:
        raise SetupError(f"{what}: {_plugin().rvelab_last_error().decode()}")


def rve_count(lmp, fix_id):
    """Number of RVEs K of rve fix ``fix_id``."""
    n = ctypes.c_int(0)
    _check(_plugin().rvelab_fix_nrve(lmp.lmp, fix_id.encode(), ctypes.byref(n)), f"fix {fix_id}")
    return n.value


def min_det(lmp, fix_id):
    """The smallest det F fix ``fix_id`` accepts (its ``min_det`` keyword; default 0.01)."""
    v = ctypes.c_double(0.0)
    _check(_plugin().rvelab_fix_min_det(lmp.lmp, fix_id.encode(), ctypes.byref(v)), f"fix {fix_id}")
    return v.value


def set_F(lmp, fix_id, F, first=0):
    """Set constant deformation gradients of RVEs ``first``, ``first + 1``, ... (0-based).

    Parameters
    ----------
    F : array_like, (3, 3) or (n, 3, 3)
        One F for all RVEs from ``first`` on, or one per RVE. Each needs
        det F >= the fix's min_det (default 0.01; always det F > 0), and
        F13 = F23 = F31 = F32 = 0, F33 = 1 in 2D. A refused F raises
        :class:`SetupError` with the fix's message (RVE, det F, the limit),
        and no RVE's F is changed.
    """
    F = np.asarray(F, dtype=np.float64)
    if F.shape == (3, 3):
        F = np.broadcast_to(F, (rve_count(lmp, fix_id) - first, 3, 3))
    if F.ndim != 3 or F.shape[1:] != (3, 3):
        raise SetupError(f"set_F(fix {fix_id}): F must have shape (3, 3) or (n, 3, 3), got {F.shape}")
    flat = np.ascontiguousarray(F.reshape(-1, 9))
    _check(_plugin().rvelab_fix_set_F(lmp.lmp, fix_id.encode(), int(first), len(flat), flat),
           f"set_F(fix {fix_id})")


def output_array(lmp, fix_id):
    """(K, 31) array of the outputs of every RVE (columns as in :mod:`rvelab.outputs`)."""
    out = np.empty((rve_count(lmp, fix_id), NOUT))
    _check(_plugin().rvelab_fix_outputs(lmp.lmp, fix_id.encode(), out), f"outputs(fix {fix_id})")
    return out


def rve_outputs(lmp, fix_id, rve=0):
    """:class:`~rvelab.outputs.RVEOutputs` of RVE ``rve`` (0-based) of fix ``fix_id``, in one call."""
    return RVEOutputs.from_row(output_array(lmp, fix_id)[rve])


def penalty_modes(lmp, fix_id):
    """The penalty modes the fix's stability guard checks, and its penalties (collective).

    Returns ``(modes, eps_f, eps_c)``: ``modes`` a list of ``(name, lam, rotational)``
    with ``omega^2 = eps lam`` (``eps`` = eps_c for a rotational mode, else
    eps_f; ``lam`` in the unit style's units, the force-to-acceleration factor
    included); ``eps_f`` and ``eps_c`` are None while the fix still has to choose
    them at its first run (then ``omega dt = 0.5`` for the stiffest mode).
    """
    n = ctypes.c_int(0)
    eps = np.zeros(2)
    lib = _plugin()
    _check(lib.rvelab_fix_modes(lmp.lmp, fix_id.encode(), ctypes.byref(n), eps), f"modes(fix {fix_id})")
    modes = []
    for line in lib.rvelab_last_modes().decode().splitlines():
        lam, rot, name = line.split(" ", 2)
        modes.append((name, float(lam), bool(int(rot))))
    return modes, (float(eps[0]) or None), (float(eps[1]) or None)
