"""The life of one run, shared by scene runs (:mod:`rvelab.driver`) and FE² runs (:mod:`rvelab.fe2.solver`).

A run takes a validated scene and a result file; :func:`run_lifecycle` is the
frame around its work:

* the result file's folder and the run's work folder (``<out>.work``) exist,
  and ``--resume`` finds the result file it continues;
* SIGTERM stops the run like Ctrl-C, between LAMMPS commands; either ends it
  with :class:`Interrupted`, whose message names the scene and the file that
  holds the completed steps; the previous handler comes back afterwards;
* :func:`result_attributes` are the file attributes every result carries
  (scene name and text, kind, versions of rvelab, LAMMPS and h5py);
* :class:`Progress` prints the progress lines (on MPI rank 0 only).
"""

import contextlib
import importlib.metadata as md
import signal
import time
from dataclasses import dataclass
from pathlib import Path

import rvelab
from rvelab.errors import RVEError, SetupError

#: the pressure unit of each LAMMPS unit style, as stored with the stresses
STRESS_UNIT = {"lj": "lj pressure", "metal": "bar", "real": "atm", "si": "Pa"}


class Interrupted(RVEError):
    """The run was stopped by a signal; the result file holds the completed steps."""


@dataclass
class RunPaths:
    """Where a run writes: the HDF5 result file and its work folder (restart files, RVE files)."""

    out: Path
    work: Path


def result_attributes(scene, **extra):
    """The file attributes of a run of ``scene``: its name, text and kind, the versions, and ``extra``."""
    import h5py

    attrs = {"scene_name": scene.name, "scene": scene.text, "kind": scene.kind,
             "rvelab_version": rvelab.__version__, "lammps_version": md.version("lammps"),
             "h5py_version": h5py.__version__}
    attrs.update(extra)
    return attrs


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt


@contextlib.contextmanager
def run_lifecycle(scene, out, resume=False, rank=0, barrier=None):
    """Prepare the run's paths and stop it cleanly on SIGTERM or Ctrl-C; yields :class:`RunPaths`.

    ``rank`` and ``barrier`` (a callable) let one MPI rank make the folders
    while the others wait.
    """
    out = Path(out)
    paths = RunPaths(out=out, work=out.with_suffix(".work"))
    if resume and not out.exists():
        raise SetupError(f"scene {scene.path}: --resume needs the result file {out}, which does not exist")
    if rank == 0:
        out.parent.mkdir(parents=True, exist_ok=True)
        paths.work.mkdir(parents=True, exist_ok=True)
    if barrier is not None:
        barrier()
    previous = signal.signal(signal.SIGTERM, _raise_interrupt)
    try:
        yield paths
    except KeyboardInterrupt:
        raise Interrupted(f"scene {scene.name}: interrupted; {out} holds the completed load steps, "
                          f"continue with --resume") from None
    finally:
        signal.signal(signal.SIGTERM, previous)


def clock(seconds):
    """``12m05s``."""
    m, s = divmod(int(seconds), 60)
    return f"{m}m{s:02d}s"


class Progress:
    """Progress lines of a run, with an estimate of the time left; silent off rank 0."""

    def __init__(self, say=print, rank=0):
        self.say = say if rank == 0 else (lambda *a, **k: None)
        self._t0 = None
        self._first = 0

    def start(self, first):
        """The load loop starts at step ``first`` (steps before it were done by an earlier run)."""
        self._t0, self._first = time.perf_counter(), int(first)

    def eta(self, k, total):
        """Estimated time left after finishing step ``k`` of ``total`` (0-based), as ``12m05s``."""
        elapsed = time.perf_counter() - self._t0
        return clock(elapsed / (k + 1 - self._first) * (total - k - 1))

    def __call__(self, line):
        self.say(line)
