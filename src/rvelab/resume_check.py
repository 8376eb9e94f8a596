"""``--resume`` checks what it resumes: the scene (and code) that wrote the file against today's.

The result file stores the scene's full text, its SHA-256 and the versions
of rvelab and LAMMPS (:func:`rvelab.lifecycle.result_attributes`). A resume
compares the stored scene with the given one key by key, after validation
(so comments, layout and defaults written out make no difference):

* ``[scene] description``, ``max_hours`` and ``max_memory_gb`` may always change;
* with ``allow_changes``: ``[output]`` keys, the versions, a ``[load]``
  path whose completed load steps are unchanged (steps appended at the end),
  and ``[constraints] penalty_<C>`` of a constraint with no completed step
  (one refused at its setup, :mod:`rvelab.driver`);
* anything else is refused with the keys that differ.

A stored scene that does not say ``[constraints] enforce`` is compared with
the default of the run that wrote it (the file's ``enforce_default``; a file
from before the key existed ran the penalty, the only enforcement then).
"""

import hashlib
import tomllib

import numpy as np

from rvelab.errors import SetupError

#: keys that cannot alter a completed step
ALWAYS = {("scene", "description"), ("scene", "max_hours"), ("scene", "max_memory_gb")}
#: sections whose keys may change with allow_changes
HARMLESS_SECTIONS = {"output"}


def scene_hash(text):
    """SHA-256 of a scene's text."""
    return hashlib.sha256(text.encode()).hexdigest()


def _flat(sections):
    return {(name, key): value for name, keys in sections.items() for key, value in keys.items()}


def differences(old, new):
    """``[(section, key, old value, new value)]`` between two validated scenes' sections."""
    a, b = _flat(old), _flat(new)
    missing = object()
    return [(s, k, a.get((s, k), missing), b.get((s, k), missing)) for s, k in sorted(set(a) | set(b))
            if a.get((s, k), missing) != b.get((s, k), missing)]


def _show(value):
    return "(absent)" if not isinstance(value, (int, float, str, list, bool)) else repr(value)


def completed_path_change(old_scene, new_scene, rows):
    """None if the first ``rows`` F of both scenes' load paths are identical (only steps appended), else
    what changed in them, in words."""
    from rvelab.loadpath import build_path

    dim = new_scene["build"]["dimension"] if new_scene["build"]["builder"] == "granular" else 3
    try:
        a = build_path(old_scene["load"], dim, old_scene.path, old_scene.resolve)
        b = build_path(new_scene["load"], dim, new_scene.path, new_scene.resolve)
    except SetupError as err:
        return f"the new load path is not valid ({err})"
    done = max(rows - 1, 0)  # row 0 is the reference F = 1
    if len(b) < done:
        return f"the new load path has {len(b)} load steps, fewer than the {done} completed"
    for k in range(done):
        if not np.array_equal(a[k], b[k]):
            i, j = np.unravel_index(np.argmax(np.abs(a[k] - b[k])), a[k].shape)
            was, now = float(a[k][i, j]), float(b[k][i, j])
            return (f"completed load step {k + 1} would change: its F{i + 1}{j + 1} is {was!r} in the file and "
                    f"{now!r} now (a step's increment is the total over the steps, so append steps whose "
                    f"increment is bitwise the same)")
    return None


def _not_started_penalty(section, key, started):
    """``[constraints] penalty_<C>`` of a constraint without a completed step: it alters none."""
    return (started is not None and section == "constraints" and key.startswith("penalty_")
            and key.removeprefix("penalty_") not in started)


def check_resume(scene, attrs, rows, allow_changes=False, started=None):
    """Refuse resuming a file written by another scene (or code version), naming what differs.

    ``attrs`` are the result file's attributes, ``rows`` the most steps any of
    its groups completed, ``started`` the groups with a completed step (None:
    every group). Returns the differences that were allowed.
    """
    text = attrs.get("scene")
    if not isinstance(text, str) or not text:
        raise SetupError(f"--resume: the result file records no scene; it was not written by 'rvelab run' "
                         f"of scene {scene.path}")
    try:
        raw = tomllib.loads(text)
        if isinstance(raw.get("constraints"), dict):
            raw["constraints"].setdefault("enforce", str(attrs.get("enforce_default", "penalty")))
        old = scene.stored(raw, text)
    except (SetupError, tomllib.TOMLDecodeError) as err:
        raise SetupError(f"--resume: the scene stored in the result file is not valid today ({err}); "
                         f"start the run anew") from None
    refused, allowed, why = [], [], []
    path_change = None
    if allow_changes and scene.kind != "fe2" and old.sections.get("load") != scene.sections.get("load"):
        path_change = completed_path_change(old, scene, rows)
        if path_change:
            why.append(path_change)
    for s, k, a, b in differences(old.sections, scene.sections):
        if (s, k) in ALWAYS:
            allowed.append((s, k, a, b))
        elif allow_changes and (s in HARMLESS_SECTIONS
                                or (s == "load" and scene.kind != "fe2" and path_change is None)
                                or _not_started_penalty(s, k, started)):
            allowed.append((s, k, a, b))
        else:
            refused.append((s, k, a, b))
    import rvelab

    versions = [(key, attrs.get(key), now) for key, now in (("rvelab_version", rvelab.__version__),)
                if attrs.get(key) not in (None, now)]
    if versions and not allow_changes:
        refused += [("code", key, a, b) for key, a, b in versions]
    if refused:
        lines = "; ".join(f"[{s}] {k}: {_show(a)} in the file, {_show(b)} now" for s, k, a, b in refused)
        hint = ("" if allow_changes else
                " (--allow-changes accepts changes that cannot alter completed steps: [output] keys, load "
                "steps appended at the end of the path, the penalty of a constraint not yet run, another code "
                "version)")
        cause = "".join(f" ({w})" for w in why)
        raise SetupError(f"--resume: scene {scene.path} differs from the one that wrote the result file: "
                         f"{lines}{cause}. Resume with the scene as it was, or start anew without --resume{hint}")
    return allowed
