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
* ``proportional`` (thesis 10.1.1, 10.2.4): F = 1 + (k / ``steps``) (``final`` - 1),
  k = 1 .. ``steps``, every component ramped together (``final``: 9 numbers,
  row-major);
* ``table``: F from a text file, 9 numbers per line (row-major), ``#`` comments.

:func:`count_steps` counts a path's load steps without building it (so a
scene can be refused before a huge path is made), :func:`check_increments`
holds every step of a path to the stretch limit of
:func:`rvelab.stability.check_deformation` and names the keys to change.
"""

import math
from pathlib import Path

import numpy as np

from rvelab.errors import SetupError, StabilityError


def count_steps(load, scene_path="<scene>", resolve=Path):
    """Load steps of the ``[load]`` section (F = 1 not counted), without building the path.

    A table is read (and checked) for it.
    """
    kind = load["path"]
    if kind == "table":
        return len(read_table(resolve(load["table"]), scene_path)[0])
    if kind == "sawtooth":
        return load["compression_steps"] + load["cycles"] * 2 * load["steps_per_ramp"]
    if kind == "proportional":
        return load["steps"]
    return load["compression_steps"] + load["shear_steps"]


def path_from_rest(load, dimension, scene_path="<scene>", resolve=Path):
    """(n + 1, 3, 3): F = 1 (load step 0, the relaxed start), then :func:`build_path`'s n load steps."""
    return np.concatenate([np.eye(3)[None], build_path(load, dimension, scene_path, resolve)])


def build_path(load, dimension, scene_path="<scene>", resolve=Path):
    """(n, 3, 3) deformation gradients of the ``[load]`` section of a scene."""
    try:
        return _build_path(load, dimension, scene_path, resolve)
    except MemoryError:
        raise SetupError(f"scene {scene_path}: [load] {load['path']}: its {count_steps(load, scene_path, resolve)} "
                         f"load steps do not fit in memory; use fewer") from None


def _build_path(load, dimension, scene_path, resolve):
    kind = load["path"]
    if kind == "table":
        return _table(resolve(load["table"]), dimension, scene_path)
    if kind == "proportional":
        return _proportional(load, dimension, scene_path)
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
        i, j = _shear_axes(load["shear_component"], dimension, scene_path)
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


def _proportional(load, dimension, scene_path):
    """F_k = 1 + (k / steps) (final - 1): every component of ``final`` ramped together."""
    where = f"scene {scene_path}: [load] proportional"
    final = np.asarray(load["final"], dtype=float)
    if final.shape != (9,) or not np.all(np.isfinite(final)):
        raise SetupError(f"{where}: final must be 9 finite numbers F11 F12 ... F33, got {load['final']}")
    if load["steps"] < 1:
        raise SetupError(f"{where}: needs steps >= 1, got {load['steps']}")
    final = final.reshape(3, 3)
    if dimension == 2 and (np.any(final[2, :2] != 0) or np.any(final[:2, 2] != 0) or final[2, 2] != 1):
        raise SetupError(f"{where}: in 2D final's F13, F23, F31, F32 must be 0 and F33 = 1, got {load['final']}")
    path = np.array([np.eye(3) + t * (final - np.eye(3)) for t in _ramp(load["steps"])])
    dets = np.linalg.det(path)
    if not np.all(dets > 0):
        k = int(np.flatnonzero(~(dets > 0))[0])
        raise SetupError(f"{where}: det F must stay > 0 along the path, got {dets[k]:.6g} at load step {k + 1}")
    return path


def _shear_axes(component, dimension, scene_path):
    """0-based (i, j) of ``shear_component``: two different integers in 1..dimension."""
    ok = (isinstance(component, (list, tuple)) and len(component) == 2
          and all(isinstance(c, int) and not isinstance(c, bool) for c in component))
    if ok:
        i, j = (c - 1 for c in component)
        ok = 0 <= i < dimension and 0 <= j < dimension and i != j
    if not ok:
        raise SetupError(f"scene {scene_path}: [load] shear_component must be two different axes "
                         f"1..{dimension}, got {component}")
    return i, j


def _ramp(n):
    return np.arange(1, n + 1) / n


def read_table(path, scene_path="<scene>"):
    """The rows of a ``[load] table`` file: (n, 9) finite numbers and the line number of each row.

    Refuses, naming the file and the line: a file that cannot be read or is
    not text, a line without exactly 9 numbers, a word that is not a number,
    ``nan`` or ``inf``, and a table without rows.
    """
    where = f"scene {scene_path}: [load] table {path}"
    try:
        raw = Path(path).read_bytes()
    except OSError as err:
        raise SetupError(f"{where}: cannot read it ({err.strerror})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        text = None
    if text is None or "\0" in text:
        raise SetupError(f"{where}: not a text file (it needs 9 numbers per line, F11 F12 ... F33)")
    rows, lines = [], []
    for number, line in enumerate(text.splitlines(), start=1):
        words = line.split("#", 1)[0].split()
        if not words:
            continue
        if len(words) != 9:
            raise SetupError(f"{where} line {number}: needs 9 numbers per line (F11 F12 ... F33), "
                             f"got {len(words)}")
        try:
            values = [float(w) for w in words]
        except ValueError:
            bad = next(w for w in words if not _is_float(w))
            raise SetupError(f"{where} line {number}: {bad!r} is not a number") from None
        if not all(math.isfinite(v) for v in values):
            raise SetupError(f"{where} line {number}: F must be finite, got {' '.join(words)}")
        rows.append(values)
        lines.append(number)
    if not rows:
        raise SetupError(f"{where}: no rows (it needs 9 numbers per line, F11 F12 ... F33)")
    return np.array(rows), lines


def _is_float(word):
    try:
        float(word)
    except ValueError:
        return False
    return True


def _table(path, dimension, scene_path):
    rows, lines = read_table(path, scene_path)
    fs = rows.reshape(-1, 3, 3)
    for n, f in enumerate(fs):
        with np.errstate(over="ignore", invalid="ignore"):  # 1e308 entries: say so, not numpy's warning
            det = np.linalg.det(f)
        if not np.isfinite(det):
            raise SetupError(f"scene {scene_path}: [load] table {path} row {n + 1}: F's entries (largest "
                             f"{np.abs(f).max():.6g}) give no finite det F; a deformation gradient's entries "
                             f"are of order 1 (line {lines[n]})")
        if not det > 0:
            raise SetupError(f"scene {scene_path}: [load] table {path} row {n + 1}: det F must be > 0, "
                             f"got {det:.6g} (line {lines[n]})")
        if dimension == 2 and (np.any(f[2, :2] != 0) or np.any(f[:2, 2] != 0) or f[2, 2] != 1):
            raise SetupError(f"scene {scene_path}: [load] table {path} row {n + 1}: in 2D F13, F23, "
                             f"F31, F32 must be 0 and F33 = 1 (line {lines[n]})")
    return fs


def check_increments(path, load, scene_path="<scene>", resolve=Path):
    """Hold every increment ``F_k F_(k-1)^-1`` of ``path`` (F = 1 first) to the stretch limit.

    The limit is :func:`rvelab.stability.check_deformation`'s (principal
    stretches within 0.5 and 2), which the drivers enforce; the message names
    the load step and the ``[load]`` keys that set it. Returns the smallest and
    largest principal stretch of any increment.
    """
    from rvelab.stability import check_deformation

    if len(path) < 2:
        return 1.0, 1.0
    inc = path[1:] @ np.linalg.inv(path[:-1])
    s = np.linalg.svd(inc, compute_uv=False)  # all steps at once; the first bad one is named below
    bad = ~np.all(np.isfinite(inc), axis=(1, 2)) | ~(np.linalg.det(inc) > 0) | (s.min(axis=1) < 0.5) | (
        s.max(axis=1) > 2.0)
    for k in np.flatnonzero(bad)[:1] + 1:
        where = f"scene {scene_path}: [load] load step {k} (the increment from step {k - 1})"
        try:
            check_deformation(inc[k - 1], where=where)
        except StabilityError as err:
            raise SetupError(f"{err}: {_step_keys(load, k)}") from None
    return float(s.min()), float(s.max())


def _step_keys(load, k):
    """Which keys set load step ``k`` (1-based) of a path, and what to change."""
    kind = load["path"]
    if kind == "table":
        return f"it is row {k} of [load] table {load['table']}; add rows in between"
    if kind == "proportional":
        return f"a step of [load] final = {load['final']} in steps = {load['steps']}; raise steps"
    nc = load["compression_steps"]
    if k <= nc:
        return (f"a compression step ([load] compression = {load['compression']:g} in "
                f"compression_steps = {nc}); keep compression below 1 or raise compression_steps")
    if kind == "sawtooth":
        return (f"a shear step ([load] amplitude = {load['amplitude']:g} in steps_per_ramp = "
                f"{load['steps_per_ramp']}); raise steps_per_ramp")
    return (f"a shear step ([load] shear = {load['shear']:g} in shear_steps = {load['shear_steps']}); "
            f"raise shear_steps")
