"""Run an FE² scene with a real SIGTERM sent to rank 1 alone, at the end of macro iteration 2 of
load step 2 (rank 0 gets none). Run as a script under mpiexec:

    mpiexec -n 2 python fe2_signal_rank.py SCENE.toml OUT.h5

Exits 130 with rvelab's message when the run stopped as it should (every rank at one iteration).
"""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from rvelab.fe2.solver import FE2Run, run_fe2  # noqa: E402
from rvelab.lifecycle import Interrupted  # noqa: E402
from rvelab.scene import load_scene  # noqa: E402
from test_fe2_in_step import signal_after  # noqa: E402


def main(scene, out):
    with pytest.MonkeyPatch.context() as mp:
        signal_after(FE2Run, mp, step=2, iteration=2, rank=1)
        try:
            run_fe2(load_scene(scene), out, progress=lambda line: print(line, flush=True))
        except Interrupted as err:
            print(f"rvelab: {err}", file=sys.stderr)
            return 130
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:3]))
