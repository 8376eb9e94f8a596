"""Load paths: the sequence of deformation gradients F, one per load step.

Every path starts after the reference (F = 1, not listed) and is returned as
an (n, 3, 3) array. In 2D only the in-plane block changes.

* ``compression_shear`` (thesis 5.7, 2D; also 3D): equal compression of the
  in-plane axes (2D) or of axis 1 (3D) to ``compression`` in
  ``compression_steps``, then simple shear F_ij (``shear_component``) to
  ``shear`` in ``shear_steps`` with the compression held;
* ``triaxial_shear`` (thesis 5.9): F = 1 - c 1 to c = ``compression``, then
  simple shear F_13 to ``shear``;
* ``sawtooth`` (thesis 5.3.2): compression as in ``compression_shear``, then
  ``cycles`` shear cycles 0 -> ``amplitude`` -> 0, ``steps_per_ramp`` steps each way;
* ``table``: F from a text file, 9 numbers per line (row-major), ``#`` comments.
"""

from pathlib import Path

import numpy as np

from rvelab.errors import SetupError


def build_path(load, dimension, scene_path="<scene>", resolve=Path):
    """(n, 3, 3) deformation gradients of the ``[load]`` section of a scene."""
    kind = load["path"]
    if kind == "table":
        return _table(resolve(load["table"]), dimension, scene_path)
    nc = load["compression_steps"]
    if nc < 1:
        raise SetupError(f"scene {scene_path}: [load] {kind} needs compression_steps >= 1, got {nc}")
    if kind == "triaxial_shear":
        comp = [np.eye(3) * (1 - load["compression"] * s) for s in _ramp(nc)]
        if dimension == 2:
            for f in comp:
                f[2, 2] = 1.0
        i, j = (0, 2) if dimension == 3 else (0, 1)
    else:
        axes = [0, 1] if dimension == 2 else [0]
        comp = []
        for s in _ramp(nc):
            f = np.eye(3)
            for a in axes:
                f[a, a] = 1 - load["compression"] * s
            comp.append(f)
        i, j = (c - 1 for c in load["shear_component"])
    if not (0 <= i < dimension and 0 <= j < dimension and i != j):
        raise SetupError(f"scene {scene_path}: [load] shear_component must be two different axes "
                         f"1..{dimension}, got {load['shear_component']}")
    held = comp[-1]
    if kind == "sawtooth":
        n, amp = load["steps_per_ramp"], load["amplitude"]
        if n < 1 or load["cycles"] < 1:
            raise SetupError(f"scene {scene_path}: [load] sawtooth needs cycles >= 1 and "
                             f"steps_per_ramp >= 1")
        gamma = np.concatenate([np.concatenate([_ramp(n), _ramp(n)[::-1][1:], [0.0]])
                                for _ in range(load["cycles"])]) * amp
    else:
        if load["shear_steps"] < 1:
            raise SetupError(f"scene {scene_path}: [load] {kind} needs shear_steps >= 1")
        gamma = _ramp(load["shear_steps"]) * load["shear"]
    shear = []
    for g in gamma:
        f = held.copy()
        f[i, j] = g
        shear.append(f)
    return np.array(comp + shear)


def _ramp(n):
    return np.arange(1, n + 1) / n


def _table(path, dimension, scene_path):
    try:
        rows = np.loadtxt(path, comments="#", ndmin=2)
    except OSError as err:
        raise SetupError(f"scene {scene_path}: [load] table {path}: {err}") from None
    if rows.shape[1] != 9:
        raise SetupError(f"scene {scene_path}: [load] table {path} needs 9 numbers per line "
                         f"(F11 F12 ... F33), got {rows.shape[1]}")
    fs = rows.reshape(-1, 3, 3)
    for n, f in enumerate(fs):
        if not np.linalg.det(f) > 0:
            raise SetupError(f"scene {scene_path}: [load] table {path} row {n + 1}: det F must be > 0, "
                             f"got {np.linalg.det(f):.6g}")
        if dimension == 2 and (np.any(f[2, :2] != 0) or np.any(f[:2, 2] != 0) or f[2, 2] != 1):
            raise SetupError(f"scene {scene_path}: [load] table {path} row {n + 1}: in 2D F13, F23, "
                             f"F31, F32 must be 0 and F33 = 1")
    return fs
