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
        File to create (overwritten).
    attrs : dict
        Run-level metadata (units, scene, versions) stored as file attributes;
        non-scalar values are stored as JSON text.
    """

    def __init__(self, path, attrs=None):
        self.path = str(path)
        self._h5 = h5py.File(self.path, "w")
        self._h5.attrs["rvelab_version"] = rvelab.__version__
        for key, value in (attrs or {}).items():
            self._h5.attrs[key] = value if isinstance(value, (str, int, float)) else json.dumps(value)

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

    def close(self):
        self._h5.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
