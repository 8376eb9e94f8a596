"""The communicator of an FE² run: mpi4py's COMM_WORLD under mpiexec, or a serial stand-in.

mpi4py is imported only when the run has more than one rank (``mpiexec -n N``
sets PMI_SIZE / the Hydra environment), so a serial run needs no mpi4py. The
MPI library of the mpich wheel is loaded before mpi4py so both use it.
"""

from rvelab.extras import require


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
    from rvelab.engine import launcher_rank_size, preload_mpi

    if launcher_rank_size()[1] <= 1:
        return SerialComm()

    preload_mpi()
    MPI = require("mpi4py.MPI", "an FE² run on several MPI ranks", "fe2")
    comm = MPI.COMM_WORLD
    return comm


def self_communicator(comm):
    """The communicator of one rank alone: MPI_COMM_SELF under MPI, None (the default) serially."""
    if isinstance(comm, SerialComm):
        return None
    MPI = require("mpi4py.MPI", "an FE² run on several MPI ranks", "fe2")

    return MPI.COMM_SELF
