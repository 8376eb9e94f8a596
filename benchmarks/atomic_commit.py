"""Cost of the atomic load steps: time spent committing result files against the whole run.

Every load step copies the committed result file, writes the step into the
copy, flushes it to disk and renames it over the file (rvelab.results). This
script runs scenes through the real drivers with ResultFile.step timed, and
prints per scene: load steps, result file size, total commit time, run time
and the commit share (the issue's bound: at most 5 % of a load step).

    .venv/bin/python benchmarks/atomic_commit.py [--scenes default-quick fe2-square-quick] [--out DIR]
"""

import argparse
import contextlib
import tempfile
import time
from pathlib import Path

from rvelab import results
from rvelab.cli import default_scene
from rvelab.runners import RUNNERS, function as _function
from rvelab.scene import load_scene

SCENES = Path(__file__).resolve().parents[1] / "inputs" / "scenes"


def scene_file(name):
    return default_scene(quick=True) if name == "default-quick" else SCENES / f"{name}.toml"


def timed_commits():
    """Patch ResultFile.step to add up its time; returns the list the totals go to."""
    spent = []
    original = results.ResultFile.step

    @contextlib.contextmanager
    def step(self, new=False):
        outer = self._pending is None
        t0 = time.perf_counter()
        with original(self, new) as h5:
            t1 = time.perf_counter()
            yield h5
            t2 = time.perf_counter()
        if outer:
            spent.append((t1 - t0) + (time.perf_counter() - t2))  # copy + open, then close + fsync + rename

    results.ResultFile.step = step
    return spent


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", nargs="+", default=["default-quick", "fe2-square-quick"])
    parser.add_argument("--out", help="folder for the result files (default: a temporary one)")
    args = parser.parse_args()
    work = Path(args.out or tempfile.mkdtemp(prefix="rvelab-commit-"))
    spent = timed_commits()
    print(f"{'scene':20}{'commits':>9}{'file MB':>9}{'commit s':>10}{'run s':>9}{'share':>8}")
    for name in args.scenes:
        scene = load_scene(scene_file(name))
        out = work / f"{name}.h5"
        spent.clear()
        t0 = time.perf_counter()
        _function(RUNNERS[scene.kind])(scene, out, progress=lambda line: None)
        wall = time.perf_counter() - t0
        size = out.stat().st_size / 1e6
        print(f"{name:20}{len(spent):9d}{size:9.2f}{sum(spent):10.3f}{wall:9.1f}{sum(spent) / wall:8.2%}")


if __name__ == "__main__":
    main()
