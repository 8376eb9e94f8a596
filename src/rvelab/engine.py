"""LAMMPS instances with the rvelab plugin ready.

The lammps wheel's ``liblammps.so`` needs ``libmpi.so.12`` from the mpich
wheel, which is not on the loader path; it is preloaded here with
``RTLD_GLOBAL`` before the first instance, so nobody sets ``LD_LIBRARY_PATH``.
"""

import contextlib
import ctypes
import importlib.metadata as md
import os
import re

import numpy as np

from rvelab.errors import SetupError
from rvelab.plugin import build_info, plugin_path

_mpi_handle = None
_default_comm = None  # communicator of instances created without one (None: MPI_COMM_WORLD)


def launcher_rank_size():
    """(rank, size) of this process as the MPI launcher (mpiexec) set them; (0, 1) without one.

    Read from the environment (Hydra's PMI_RANK/PMI_SIZE, Open MPI's
    OMPI_COMM_WORLD_*), so nothing of MPI is loaded to find out.
    """
    env = os.environ
    rank = int(env.get("PMI_RANK", env.get("OMPI_COMM_WORLD_RANK", "0")))
    size = int(env.get("PMI_SIZE", env.get("OMPI_COMM_WORLD_SIZE", "1")))
    return rank, size


def mpi_library_path() -> str:
    """Path of ``libmpi.so.12`` shipped by the mpich wheel."""
    try:
        files = md.files("mpich") or []
    except md.PackageNotFoundError as exc:
        raise SetupError("the mpich wheel is not installed: pip install 'lammps[mpi]'") from exc
    for f in files:
        if f.name == "libmpi.so.12":
            return str(f.locate().resolve())
    raise SetupError("libmpi.so.12 not found among the files of the mpich wheel")


def preload_mpi() -> None:
    """Load the MPI library globally (once), so liblammps.so resolves against it."""
    global _mpi_handle
    if _mpi_handle is None:
        _mpi_handle = ctypes.CDLL(mpi_library_path(), mode=ctypes.RTLD_GLOBAL)


def potentials_dir() -> str:
    """The potential files shipped with the lammps wheel (``share/lammps/potentials``)."""
    import importlib.util

    spec = importlib.util.find_spec("lammps")
    return os.path.join(list(spec.submodule_search_locations)[0], "share", "lammps", "potentials")


def lammps_instance(args=(), *, threads=1, screen=False, log=None, comm=None):
    """Create a :class:`lammps.lammps` instance that offers the rve fix styles.

    Parameters
    ----------
    args : sequence of str
        Extra LAMMPS command-line arguments (``-var name value`` ...).
    threads : int
        OpenMP threads per MPI rank; above 1 the ``/omp`` styles are used
        (``-pk omp N -sf omp``).
    screen : bool
        Keep LAMMPS screen output (default: ``-screen none``).
    log : str or None
        Log file name (default: ``-log none``).
    comm : mpi4py communicator or None
        Communicator for the instance; default is MPI_COMM_WORLD, or the one set
        by :func:`default_communicator`.

    Returns
    -------
    lammps.lammps
    """
    if int(threads) < 1:
        raise SetupError(f"lammps_instance: threads must be >= 1, got {threads}")
    preload_mpi()
    os.environ["OMP_NUM_THREADS"] = str(int(threads))
    # potential files named without a path (Cu_mishin1.eam.alloy) come from the wheel
    os.environ.setdefault("LAMMPS_POTENTIALS", potentials_dir())
    import lammps  # after the MPI preload; its import also sets LAMMPS_PLUGIN_PATH

    cmd = ["-nocite", "-log", log or "none"]
    if not screen:
        cmd += ["-screen", "none"]
    if int(threads) > 1:
        cmd += ["-pk", "omp", str(int(threads)), "-sf", "omp"]
    cmd += [str(a) for a in args]
    lmp = lammps.lammps(cmdargs=cmd, comm=comm if comm is not None else _default_comm)

    want = build_info()["lammps_version_num"]
    if lmp.version() != want:
        have = lmp.version()
        lmp.close()
        raise SetupError(
            f"rvelab's plugin was built for LAMMPS {want} but the lammps package is {have}; "
            "reinstall rvelab in this environment so the plugin is rebuilt"
        )
    if not lmp.has_style("fix", "rve/linear"):
        # not auto-loaded (rvelab not registered as an entry point): load explicitly
        lmp.command(f"plugin load {plugin_path()}")
    return lmp


@contextlib.contextmanager
def default_communicator(comm):
    """Instances created inside (by builders that take no communicator) use ``comm``:
    MPI_COMM_SELF lets one rank of an MPI run build alone while the others wait."""
    global _default_comm
    previous, _default_comm = _default_comm, comm
    try:
        yield
    finally:
        _default_comm = previous


def commands(lmp, lines, where=""):
    """Run LAMMPS commands; a LAMMPS error becomes :class:`SetupError` naming ``where``."""
    if isinstance(lines, str):
        lines = lines.splitlines()
    for line in lines:
        if not line.strip():
            continue
        try:
            lmp.command(line)
        except Exception as exc:  # the lammps module raises plain Exception
            prefix = f"{where}: " if where else ""
            raise SetupError(f"{prefix}LAMMPS command '{line.strip()}' failed: {exc}") from exc


#: names LAMMPS gathers with lammps_gather rather than lammps_gather_atoms: computes, fixes, custom properties
_GATHER_PREFIXED = re.compile(r"^(c|f|d|i|d2|i2)_")


def gather_by_id(lmp, name, count=1, integer=False):
    """Per-atom ``name`` of every atom in the order of the atom IDs, a numpy copy the same on every rank:
    (N, count), or (N,) for ``count`` 1.

    Atom properties ("x", "v", "radius", "quat", "type", ...) and the prefixed names of
    ``lammps_gather`` ("c_ID", "f_ID", "d_name", "d2_name", ...). LAMMPS needs an atom map and
    IDs 1..N for it (``atom_modify map array``).
    """
    n = lmp.get_natoms()
    fetch = lmp.gather if _GATHER_PREFIXED.match(name) else lmp.gather_atoms
    a = np.ctypeslib.as_array(fetch(name, 0 if integer else 1, count), shape=(n * count,))
    return (a.reshape(n, count) if count > 1 else a).copy()


def scatter_by_id(lmp, name, values):
    """Set the per-atom floating-point ``name`` of every atom from ``values`` ((N, count) or (N,)), by atom ID."""
    values = np.ascontiguousarray(values, dtype=float).reshape(-1)
    lmp.scatter_atoms(name, 1, values.size // lmp.get_natoms(), np.ctypeslib.as_ctypes(values))


class OwnsLammps:
    """Mixin: ``self.lmp`` is closed by :meth:`close` or at the end of a ``with`` block."""

    lmp = None

    def close(self):
        """Close the LAMMPS instance (also at the end of a ``with`` block)."""
        if self.lmp is not None:
            self.lmp.close()
            self.lmp = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
