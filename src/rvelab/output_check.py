"""What a run may write its result to: never one of its inputs, never a file that is not a result.

:func:`result_path` is called by :func:`rvelab.lifecycle.run_lifecycle` on every
rank before anything is made or written. ``--out`` is refused when it is a
folder, when it is (or is a hard or symbolic link to) the scene file or a file
the scene reads (``[build] data`` and ``frame``, ``[potential] file``,
``[load] table``), or when it exists and is not an rvelab result file (an
HDF5 file with the attributes every result carries). A symbolic link to a
result path is followed: the run writes the link's target (the result file
is written atomically, by renaming a finished copy over it, which would
otherwise replace the link by a regular file and leave the target as it was).
"""

import os
from pathlib import Path

from rvelab.errors import SetupError

#: the attributes every result file carries (rvelab.lifecycle.result_attributes)
RESULT_ATTRIBUTES = ("scene", "scene_sha256", "kind")


def result_path(scene, out):
    """The file a run of ``scene`` writes for ``--out`` ``out``: ``out`` itself, or the target of the
    symbolic link ``out`` is; raises :class:`SetupError` when the run must not write there."""
    out = Path(out)
    target = Path(os.path.realpath(out)) if out.is_symlink() else out
    link = f" (a link to {target})" if target != out else ""
    if target.is_dir():
        raise SetupError(f"scene {scene.path}: --out {out}{link} is a folder; give the result file's name, "
                         f"e.g. --out {out / (scene.name + '.h5')}")
    if not target.exists():
        return target
    for what, path in scene.input_files():
        if path.exists() and os.path.samefile(target, path):
            raise SetupError(f"scene {scene.path}: --out {out}{link} is {what} ({path}), which the run reads; "
                             f"writing the result there would destroy it: give another --out, "
                             f"e.g. results/{scene.name}.h5")
    if not is_result(target):
        raise SetupError(f"scene {scene.path}: --out {out}{link} exists and is not an rvelab result file; "
                         f"the run would replace it: remove it yourself or give another --out")
    return target


def is_result(path):
    """Whether ``path`` is an HDF5 file with the attributes of an rvelab result."""
    import h5py

    try:
        if not h5py.is_hdf5(path):
            return False
        with h5py.File(path, "r") as h5:
            return all(name in h5.attrs for name in RESULT_ATTRIBUTES)
    except OSError:
        return False
