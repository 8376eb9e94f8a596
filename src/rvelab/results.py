"""HDF5 result files: one file per run, one group per constraint.

Each load step appends one row to every dataset of its group, and the file
is flushed after each step, so an interrupted run leaves the completed steps
readable on disk.
"""

import json

import h5py
import numpy as np

import rvelab


class ResultFile:
    """Append-only per-step records of one run.

    Parameters
    ----------
    path : str
        File to create (overwritten), or to continue with ``resume=True``.
    attrs : dict
        Run-level metadata (units, scene, versions) stored as file attributes;
        non-scalar values are stored as JSON text. Not rewritten on resume.
    resume : bool
        Open an existing file and append to it.
    """

    def __init__(self, path, attrs=None, resume=False):
        self.path = str(path)
        self._h5 = h5py.File(self.path, "a" if resume else "w")
        if resume:
            return
        self._h5.attrs["rvelab_version"] = rvelab.__version__
        for key, value in (attrs or {}).items():
            self._h5.attrs[key] = value if isinstance(value, (str, int, float)) else json.dumps(value)

    def rows(self, group):
        """Number of completed steps recorded in ``group`` (0 if it does not exist)."""
        if group not in self._h5 or "F" not in self._h5[group]:
            return 0
        return self._h5[group]["F"].shape[0]

    def read(self, group, name, rows=None):
        """The first ``rows`` rows (all if None) of dataset ``group/name``, or None if it is absent."""
        if group not in self._h5 or name not in self._h5[group]:
            return None
        ds = self._h5[group][name]
        return ds[:] if rows is None else ds[:rows]

    def put(self, name, array):
        """Store one whole array (e.g. a relaxation history) under ``name``, replacing it."""
        if name in self._h5:
            del self._h5[name]
        self._h5.create_dataset(name, data=np.asarray(array, dtype=float))

    def append(self, group, record):
        """Append one step: ``record`` maps dataset names to scalars or arrays."""
        g = self._h5.require_group(group)
        for name, value in record.items():
            value = np.asarray(value, dtype=float)
            if name not in g:
                g.create_dataset(name, shape=(0,) + value.shape, maxshape=(None,) + value.shape,
                                 dtype=float, chunks=True)
            ds = g[name]
            ds.resize(ds.shape[0] + 1, axis=0)
            ds[-1] = value
        self._h5.flush()

    def truncate(self, group, rows):
        """Keep only the first ``rows`` steps of ``group`` (a resumed run drops steps past its checkpoint)."""
        if group not in self._h5:
            return
        for ds in self._h5[group].values():
            if isinstance(ds, h5py.Dataset) and ds.shape and ds.shape[0] > rows:
                ds.resize(rows, axis=0)
        self._h5.flush()

    @property
    def h5(self):
        """The open :class:`h5py.File`, for whole-group writes (checkpoints)."""
        return self._h5

    def close(self):
        self._h5.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
