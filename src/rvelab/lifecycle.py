"""The life of one run, shared by scene runs (:mod:`rvelab.driver`) and FE² runs (:mod:`rvelab.fe2.solver`).

A run takes a validated scene and a result file; :func:`run_lifecycle` is the
frame around its work:

* the output is not one of the scene's inputs nor a file that is not a result
  (:func:`rvelab.output_check.result_path`; a symbolic link writes its target);
* the run takes its output for itself (:class:`rvelab.output_lock.OutputLock`)
  before touching it; a second run on it is refused, naming the first;
* the result file's folder and the run's work folder (``<out>.work``) exist,
  and ``--resume`` finds the result file it continues, written by the same
  scene (:func:`rvelab.resume_check.check_resume`);
* SIGTERM stops the run like Ctrl-C. The handler raises KeyboardInterrupt and
  also records the signal, and :func:`check_interrupt` raises again at the
  next safe point (every LAMMPS command of a :class:`~rvelab.lammps_rve.LammpsRVE`,
  every load step), so a signal that arrives inside a callback that swallows
  exceptions is still honoured. A run may defer the first signal to its own
  safe points instead (:func:`deferred_interrupts`: an FE² load step
  checkpoints the macro iteration it has reached and then stops). The run ends with :class:`Interrupted`, whose
  message names the scene and the file that holds the completed steps; the
  previous handlers come back afterwards. Result files are written a load
  step at a time, atomically (:mod:`rvelab.results`), so an interrupt at any
  moment loses at most the step in progress;
* an OS error (a read-only folder, a full disk) ends the run with a message
  naming the file instead of a traceback;
* :func:`result_attributes` are the file attributes every result carries
  (scene name, text and hash, kind, versions of rvelab, LAMMPS and h5py);
* :class:`Progress` prints the progress lines (on MPI rank 0 only).
"""

import contextlib
import importlib.metadata as md
import time
from dataclasses import dataclass
from pathlib import Path

import rvelab
from rvelab import signals
from rvelab.durations import minutes_seconds
from rvelab.errors import RVEError, SetupError
from rvelab.output_check import result_path
from rvelab.output_lock import OutputLock
# the signal state lives on the ground floor (rvelab.signals); these names stay importable from here
from rvelab.signals import check_interrupt, deferred_interrupts, interrupt_pending  # noqa: F401
from rvelab.resume_check import check_resume, scene_hash

#: the pressure unit of each LAMMPS unit style, as stored with the stresses
STRESS_UNIT = {"lj": "lj pressure", "metal": "bar", "real": "atm", "si": "Pa"}


class Interrupted(RVEError):
    """The run was stopped by a signal; the result file holds the completed steps."""


@dataclass
class RunPaths:
    """Where a run writes: the HDF5 result file and its work folder (restart files, RVE files)."""

    out: Path
    work: Path
    allowed: list = None  # scene changes a resume accepted (--allow-changes)


def result_attributes(scene, **extra):
    """The file attributes of a run of ``scene``: its name, text and kind, the versions, and ``extra``."""
    import h5py

    attrs = {"scene_name": scene.name, "scene": scene.text, "scene_sha256": scene_hash(scene.text),
             "kind": scene.kind, "enforce_default": scene.enforce_default,
             "rvelab_version": rvelab.__version__, "lammps_version": md.version("lammps"),
             "h5py_version": h5py.__version__, **_numeric_versions()}
    attrs.update(extra)
    return attrs


def _numeric_versions():
    """The versions of the numerical libraries a run's numbers may depend on, where installed, and
    the processor: a frictional packing amplifies a round-off difference, so runs of one scene
    agree bit for bit only under the same ones."""
    import platform

    cpu = platform.processor()
    try:  # Linux names the model only here
        cpu = next(line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    versions = {"platform": f"{platform.machine()} {cpu}".strip()}
    for dist in ("numpy", "scipy", "scikit-fem"):
        try:
            versions[f"{dist.replace('-', '_')}_version"] = md.version(dist)
        except md.PackageNotFoundError:
            pass
    return versions


@contextlib.contextmanager
def run_lifecycle(scene, out, resume=False, rank=0, barrier=None, allow_changes=False):
    """Own the output, prepare the run's paths and stop it cleanly on SIGTERM or Ctrl-C; yields :class:`RunPaths`.

    ``rank`` and ``barrier`` (a callable) let one MPI rank take the output and
    make the folders while the others wait. ``allow_changes``: resume a file
    written by a scene that differs in what cannot alter completed steps.
    """
    out = result_path(scene, out)  # never an input, never a file that is not a result; a link's target
    paths = RunPaths(out=out, work=out.with_suffix(".work"))
    lock = OutputLock(out)
    with signals.handled():
        try:
            if rank == 0:
                _make_folder(out.parent)
                lock.acquire()
                if resume:
                    paths.allowed = _check_resumable(scene, out, allow_changes)
                _make_folder(paths.work)
            if barrier is not None:
                barrier()
            yield paths
        except KeyboardInterrupt:
            raise _interrupted(scene, out) from None
        except Exception as err:
            if signals.interrupt_pending():  # the signal's KeyboardInterrupt came wrapped (ctypes.ArgumentError)
                raise _interrupted(scene, out) from None
            if isinstance(err, OSError):
                where = err.filename or out
                raise RVEError(f"scene {scene.name}: {where}: {err.strerror or err}; the load steps completed "
                               f"before are in {out}") from None
            raise
        finally:
            lock.release()


def _interrupted(scene, out):
    held = (f"{out} holds the completed load steps, continue with --resume" if out.exists()
            else f"no load step was completed, so nothing was written to {out}")
    return Interrupted(f"scene {scene.name}: interrupted; {held}")


def _make_folder(path):
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise SetupError(f"cannot make the folder {path}: {err.strerror}") from None


def _check_resumable(scene, out, allow_changes):
    """The file to resume exists, is readable and was written by this scene."""
    import h5py

    if not out.exists():
        raise SetupError(f"scene {scene.path}: --resume needs the result file {out}, which does not exist")
    try:
        with h5py.File(out, "r") as h5:
            attrs = dict(h5.attrs)
            done = {name: g["F"].shape[0] for name, g in h5.items() if isinstance(g, h5py.Group) and "F" in g}
    except OSError as err:
        raise SetupError(f"--resume: {out} is not a readable result file ({err}); start the run anew "
                         f"without --resume (the file is left as it is)") from None
    return check_resume(scene, attrs, max(done.values(), default=0), allow_changes,
                        started={name for name, n in done.items() if n})


def record_resumed_scene(res, scene, paths):
    """After a resume that accepted changes: the file's scene becomes today's, the old ones are kept."""
    if not paths.allowed:
        return
    import json

    attrs = res.attrs
    history = json.loads(attrs.get("scene_history", "[]"))
    history.append({"scene": attrs.get("scene", ""), "scene_sha256": attrs.get("scene_sha256", ""),
                    "rvelab_version": attrs.get("rvelab_version", "")})
    res.set_attrs({"scene": scene.text, "scene_sha256": scene_hash(scene.text),
                   "rvelab_version": rvelab.__version__, "scene_history": json.dumps(history)})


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
        return minutes_seconds(elapsed / (k + 1 - self._first) * (total - k - 1))

    def __call__(self, line):
        self.say(line)
