"""The communicator of an FE² run: mpi4py's COMM_WORLD under mpiexec, or a serial stand-in.

mpi4py is imported only when the run has more than one rank (``mpiexec -n N``
sets PMI_SIZE / the Hydra environment), so a serial run needs no mpi4py. The
MPI library of the mpich wheel is loaded before mpi4py so both use it.
"""

import time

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



class PatientComm:
    """An MPI communicator whose collectives wait for the other ranks asleep.

    MPICH waits in a collective by polling, which keeps a core busy: a rank
    that has finished its RVEs (or waits while rank 0 builds the reference)
    would take the core another rank, or another job, needs. Each collective
    here first waits in a non-blocking barrier, testing it between naps that
    double from ``first_nap`` to ``longest_nap`` seconds (a short wait costs
    little latency, a long one little CPU), then runs with every rank present.
    """

    def __init__(self, comm, first_nap=2e-5, longest_nap=2e-3):
        self.comm, self.first_nap, self.longest_nap = comm, first_nap, longest_nap
        self.rank, self.size = comm.Get_rank(), comm.Get_size()

    def _arrive(self):
        request, nap = self.comm.Ibarrier(), self.first_nap
        while not request.Test():
            time.sleep(nap)
            nap = min(2 * nap, self.longest_nap)

    def allgather(self, value):
        self._arrive()
        return self.comm.allgather(value)

    def gather(self, value, root=0):
        self._arrive()
        return self.comm.gather(value, root=root)

    def bcast(self, value, root=0):
        self._arrive()
        return self.comm.bcast(value, root=root)

    def allreduce(self, value):
        self._arrive()
        return self.comm.allreduce(value)

    def barrier(self):
        self._arrive()

    def Abort(self, code=1):
        self.comm.Abort(code)


def world():
    """COMM_WORLD (as a :class:`PatientComm`) if this process is one of several MPI ranks,
    else :class:`SerialComm`."""
    from rvelab.engine import launcher_rank_size, preload_mpi

    if launcher_rank_size()[1] <= 1:
        return SerialComm()

    preload_mpi()
    MPI = require("mpi4py.MPI", "an FE² run on several MPI ranks", "fe2")
    return PatientComm(MPI.COMM_WORLD)


def self_communicator(comm):
    """The communicator of one rank alone: MPI_COMM_SELF under MPI, None (the default) serially."""
    if isinstance(comm, SerialComm):
        return None
    MPI = require("mpi4py.MPI", "an FE² run on several MPI ranks", "fe2")

    return MPI.COMM_SELF
