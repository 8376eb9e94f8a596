"""A resumed scene equals the uninterrupted run bit for bit, in every dataset.

The cases are those a restart file alone got wrong: the 2D granular quick
scene under S (the shrink-wrap margin of the box, restored by the rve fixes)
and the MD quick scene (the Langevin random stream, restarted per load step).
"""

from pathlib import Path

import h5py
import numpy as np
import pytest

from rvelab.driver import run_scene
from rvelab.lifecycle import Interrupted
from rvelab.scene import load_scene

SCENES = Path(__file__).resolve().parents[1] / "inputs" / "scenes"


def datasets(path):
    out = {}
    with h5py.File(path) as h5:
        h5.visititems(lambda name, obj: out.__setitem__(name, obj[()]) if isinstance(obj, h5py.Dataset) else None)
    return {k: v for k, v in out.items() if not k.endswith("wall_time")}


@pytest.mark.parametrize("scene_file, stop", [("granular-2d-quick.toml", "[S] load step 0/"),
                                              ("cu-md-quick.toml", "[D] load step 0/")])
def test_resume_is_bit_identical(tmp_path, scene_file, stop):
    scene = load_scene(SCENES / scene_file)
    whole = run_scene(scene, tmp_path / "whole.h5", progress=lambda line: None)

    def interrupt(line):
        if line.startswith(stop):
            raise KeyboardInterrupt

    part = tmp_path / "part.h5"
    with pytest.raises(Interrupted):
        run_scene(scene, part, progress=interrupt)
    run_scene(scene, part, resume=True, progress=lambda line: None)
    a, b = datasets(whole), datasets(part)
    assert a.keys() == b.keys()
    differ = [k for k in a if not np.array_equal(a[k], b[k])]
    assert not differ, differ
