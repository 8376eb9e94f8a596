"""HDF5 result files: one file per run, one group per constraint, written a load step at a time, atomically.

A load step is in the file completely or not at all. Every change goes into
a transaction (:meth:`ResultFile.step`): the committed file is copied to
``<file>.new``, the step is written there, the copy is flushed to disk and
renamed over the file (``os.replace``, atomic on POSIX). A signal, SIGKILL or
a full disk at any moment leaves the last committed file as it was (and at
most a stale ``.new``, removed by the next run); a reader never sees
datasets of different lengths. The file is created the same way, so it is
valid from the moment it exists.

The copy costs the file size per load step: well below a load step's
computation for the result files of this project (kilobytes to tens of
megabytes; benchmarks/README.md has the measured share).
"""

import contextlib
import json
import os
import shutil

import h5py
import numpy as np

from rvelab.errors import RVEError, SetupError


def _fsync(path):
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


_faults_seen = {}


def _fault(point):
    """Fault injection for the tests: ``RVELAB_FAULT=<point>:<n>`` SIGKILLs the process the n-th time
    it reaches that write boundary (``mid-append``, ``before-close``, ``before-rename``)."""
    spec = os.environ.get("RVELAB_FAULT")
    if not spec:
        return
    name, _, n = spec.partition(":")
    if name == point:
        _faults_seen[point] = _faults_seen.get(point, 0) + 1
        if _faults_seen[point] == int(n or 1):
            os.kill(os.getpid(), 9)


class ResultFile:
    """Per-step records of one run, committed a step at a time.

    Parameters
    ----------
    path : str or Path
        The result file: created (replacing an old one) or, with ``resume=True``, continued.
    attrs : dict
        Run-level metadata (units, scene, versions) stored as file attributes
        when the file is created; non-scalar values are stored as JSON text.
    resume : bool
        Continue an existing file: its groups are cut to their last complete
        step (a file written by an earlier version may hold a partial one).
    """

    def __init__(self, path, attrs=None, resume=False):
        self.path = str(path)
        self._pending = None
        if resume:
            self._check_readable()
            self._make_consistent()
            return
        self._remove_stale()
        with self.step(new=True) as h5:
            for key, value in (attrs or {}).items():
                h5.attrs[key] = value if isinstance(value, (str, int, float)) else json.dumps(value)

    # -- reading ----------------------------------------------------------------------
    def _check_readable(self):
        try:
            with h5py.File(self.path, "r"):
                pass
        except OSError as err:
            raise SetupError(f"--resume: {self.path} is not a readable result file ({err}); "
                             f"start the run anew without --resume (the file is left as it is)") from None

    @contextlib.contextmanager
    def _reader(self):
        if self._pending is not None:
            yield self._pending
        else:
            with h5py.File(self.path, "r") as h5:
                yield h5

    @staticmethod
    def _row_datasets(group):
        """The per-step datasets of a group (made by :meth:`append`: growable along the step axis)."""
        return [ds for ds in group.values()
                if isinstance(ds, h5py.Dataset) and ds.shape and ds.maxshape[0] is None]

    def rows(self, group):
        """Number of completed steps recorded in ``group`` (0 if it does not exist)."""
        with self._reader() as h5:
            if group not in h5:
                return 0
            lengths = [ds.shape[0] for ds in self._row_datasets(h5[group])]
            return min(lengths) if lengths else 0

    def read(self, group, name, rows=None):
        """The first ``rows`` rows (all if None) of dataset ``group/name``, or None if it is absent."""
        with self._reader() as h5:
            if group not in h5 or name not in h5[group]:
                return None
            ds = h5[group][name]
            return ds[:] if rows is None else ds[:rows]

    @property
    def attrs(self):
        """The file attributes as a dict."""
        with self._reader() as h5:
            return dict(h5.attrs)

    # -- writing ----------------------------------------------------------------------
    def _remove_stale(self):
        if os.path.exists(self.path + ".new"):
            os.unlink(self.path + ".new")

    @contextlib.contextmanager
    def step(self, new=False):
        """A transaction: yields the :class:`h5py.File` of the next version; committed on exit.

        Nested calls join the open transaction. An exception (a signal, a full
        disk) abandons it: the committed file stays as it was.
        """
        if self._pending is not None:
            yield self._pending
            return
        tmp = self.path + ".new"
        try:
            if new:
                h5 = h5py.File(tmp, "w")
            else:
                shutil.copyfile(self.path, tmp)
                h5 = h5py.File(tmp, "a")
        except OSError as err:
            self._abandon(None, tmp)
            raise self._write_error(err) from None
        self._pending = h5
        try:
            yield h5
            _fault("before-close")
            h5.close()
            _fsync(tmp)
            _fault("before-rename")
            os.replace(tmp, self.path)
            _fsync(os.path.dirname(os.path.abspath(self.path)))
        except OSError as err:
            self._abandon(h5, tmp)
            raise self._write_error(err) from None
        except BaseException:
            self._abandon(h5, tmp)
            raise
        finally:
            self._pending = None

    def _write_error(self, err):
        return RVEError(f"cannot write the result file {self.path}: {err.strerror or err}; it holds the load "
                        f"steps completed before this one (continue with --resume once the cause is fixed)")

    @staticmethod
    def _abandon(h5, tmp):
        with contextlib.suppress(Exception):
            if h5 is not None:
                h5.close()
        with contextlib.suppress(OSError):
            os.unlink(tmp)

    def set_attrs(self, attrs):
        """Replace file attributes (e.g. the scene of a resumed run whose changes were allowed)."""
        with self.step() as h5:
            for key, value in attrs.items():
                h5.attrs[key] = value if isinstance(value, (str, int, float)) else json.dumps(value)

    def put(self, name, array):
        """Store one whole array (e.g. a relaxation history) under ``name``, replacing it."""
        with self.step() as h5:
            if name in h5:
                del h5[name]
            h5.create_dataset(name, data=np.asarray(array, dtype=float))

    def append(self, group, record):
        """Append one step: ``record`` maps dataset names to scalars or arrays.

        A name new to a group that already has steps (a quantity a later version records, in a
        resumed file) gets NaN in the earlier rows, so every dataset keeps the group's length.
        """
        with self.step() as h5:
            g = h5.require_group(group)
            before = max((ds.shape[0] for ds in self._row_datasets(g)), default=0)
            for i, (name, value) in enumerate(record.items()):
                value = np.asarray(value, dtype=float)
                if name not in g:
                    g.create_dataset(name, shape=(before,) + value.shape, maxshape=(None,) + value.shape,
                                     dtype=float, chunks=True, fillvalue=np.nan)
                ds = g[name]
                ds.resize(ds.shape[0] + 1, axis=0)
                ds[-1] = value
                if i == 0:
                    _fault("mid-append")

    def truncate(self, group, rows):
        """Keep only the first ``rows`` steps of ``group`` (a resumed run drops steps past its checkpoint)."""
        with self.step() as h5:
            if group not in h5:
                return
            for ds in self._row_datasets(h5[group]):
                if ds.shape[0] > rows:
                    ds.resize(rows, axis=0)

    def _make_consistent(self):
        """Cut every group to its shortest dataset (files written before steps were atomic)."""
        with h5py.File(self.path, "r") as h5:
            ragged = [name for name, g in h5.items() if isinstance(g, h5py.Group)
                      and len({ds.shape[0] for ds in self._row_datasets(g)}) > 1]
        for name in ragged:
            self.truncate(name, self.rows(name))

    def close(self):
        """Nothing stays open between steps; kept for the ``with`` statement."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
