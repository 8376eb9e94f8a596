"""The communicator of an FE² run: mpi4py's COMM_WORLD under mpiexec, or a serial stand-in.

mpi4py is imported only when the run has more than one rank (``mpiexec -n N``
sets PMI_SIZE / the Hydra environment), so a serial run needs no mpi4py. The
MPI library of the mpich wheel is loaded before mpi4py so both use it.
"""

import os


class SerialComm:
    """The few collective operations the farm uses, for one process."""

    rank, size = 0, 1

    def allgather(self, value):
        return [value]

    def gather(self, value, root=0):
        return [value]

    def bcast(self, value, root=0):
        return value

    def allreduce(self, value):
        return value

    def barrier(self):
        pass



def world():
    """COMM_WORLD if this process is one of several MPI ranks, else :class:`SerialComm`."""
    size = int(os.environ.get("PMI_SIZE", os.environ.get("OMPI_COMM_WORLD_SIZE", "1")))
    if size <= 1:
        return SerialComm()
    from rvelab.engine import preload_mpi

    preload_mpi()
    try:
        from mpi4py import MPI
    except ImportError as exc:
        from rvelab.errors import SetupError

        raise SetupError("an FE² run on several MPI ranks needs mpi4py: pip install 'rvelab[fe2]'") from exc
    comm = MPI.COMM_WORLD
    return comm


def self_communicator(comm):
    """The communicator of one rank alone: MPI_COMM_SELF under MPI, None (the default) serially."""
    if isinstance(comm, SerialComm):
        return None
    from mpi4py import MPI

    return MPI.COMM_SELF
