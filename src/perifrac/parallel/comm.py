"""Communicators: how a run reduces across ranks, and how it finds out it runs on several.

A serial run reduces through :data:`SERIAL`, whose reductions return their argument; it
never imports mpi4py (it is :mod:`perifrac.serial`'s, re-exported here, so that the model
layer below can name it). Under ``mpiexec -n P`` with P > 1, :func:`world` wraps
``MPI.COMM_WORLD``. Sums gather every rank's partial and add them in rank order on every
rank, so all ranks get the same bits and take the same branches.
"""

from __future__ import annotations

import os
import warnings

import numpy as np

from perifrac.serial import SERIAL as SERIAL
from perifrac.serial import SerialComm as SerialComm

#: environment variables in which MPI launchers publish the world size: MPICH / Intel MPI
#: (Hydra, PMI), Open MPI, PMIx launchers, MVAPICH
SIZE_VARIABLES = ("PMI_SIZE", "OMPI_COMM_WORLD_SIZE", "PMIX_SIZE", "MV2_COMM_WORLD_SIZE")


#: how long a failing rank waits for the others to fail too before it aborts them all, s
#: (a failure every rank meets, e.g. a refused case, takes them all there within ms)
FAILURE_WAIT = 5.0

#: how long a rank that failed alone waits, its message flushed, before it aborts the run, s.
#: MPI_Abort has the launcher kill every rank, and Hydra's proxy may be killed before it has
#: forwarded the rank's last stderr: CI once saw the message lost (stderr empty, status 1)
#: on a loaded 2-core machine. The grace lets the proxy drain the pipe first.
ABORT_GRACE = 1.0


class MpiComm:
    """A wrapped mpi4py communicator with deterministic reductions.

    Parameters
    ----------
    comm
        An ``mpi4py.MPI.Comm``.
    """

    def __init__(self, comm):
        from mpi4py import MPI

        self.MPI = MPI
        self.raw = comm
        self.rank = comm.Get_rank()
        self.size = comm.Get_size()
        # failures meet on a communicator of their own, so that a rank that failed alone
        # never enters a collective that the others are waiting in on ``comm``
        self._failures = comm.Dup()

    def _gathered(self, value) -> np.ndarray:
        """Every rank's value, stacked in rank order, shape (P, ...)."""
        arr = np.array(value, dtype=np.float64)  # a copy, contiguous, 0-d kept
        out = np.empty((self.size, *arr.shape))
        self.raw.Allgather(arr, out)
        return out

    def sum(self, value):
        """Sum over ranks, added in rank order: the same bits on every rank."""
        parts = self._gathered(value)
        total = parts[0].copy()
        for p in parts[1:]:
            total += p
        if np.ndim(value) == 0:
            return int(total) if isinstance(value, (int, np.integer)) else float(total)
        return total

    def max(self, value):
        out = self._gathered(value).max(axis=0)
        return float(out) if np.ndim(value) == 0 else out

    def min(self, value):
        out = self._gathered(value).min(axis=0)
        return float(out) if np.ndim(value) == 0 else out

    def any(self, flag) -> bool:
        return bool(self.raw.allreduce(bool(flag), op=self.MPI.LOR))

    def sum_limbs(self, acc: np.ndarray) -> None:
        """Add int64 arrays over ranks, in place: integer sums, exact in any order."""
        self.raw.Allreduce(self.MPI.IN_PLACE, acc, op=self.MPI.SUM)

    def concat(self, values: list) -> list:
        """Every rank's list, joined in rank order, on every rank."""
        return [v for part in self.raw.allgather(list(values)) for v in part]

    def gather(self, obj) -> list | None:
        """Every rank's object on rank 0 (in rank order); None elsewhere."""
        return self.raw.gather(obj, root=0)

    def bcast(self, obj):
        return self.raw.bcast(obj, root=0)

    def barrier(self) -> None:
        self.raw.Barrier()

    def all_failed(self, timeout: float) -> bool:
        """Whether every rank reached a failure within ``timeout`` seconds of this one.

        Each failing rank enters a non-blocking barrier on a communicator used for nothing
        else; it completes only when all ranks failed (then they can exit alike, the error
        printed by rank 0). A rank that failed alone sees it time out while the others wait
        in a collective of the run: it must :meth:`abort` them.
        """
        import time

        request = self._failures.Ibarrier()
        end = time.monotonic() + timeout
        while not request.Test():
            if time.monotonic() > end:
                return False
            time.sleep(0.01)
        return True

    def abort(self, code: int) -> None:
        """End every rank of the run now, with exit status ``code``."""
        import sys
        import time

        sys.stdout.flush()
        sys.stderr.flush()
        time.sleep(ABORT_GRACE)
        self.raw.Abort(code)


class LaunchWarning(RuntimeWarning):
    """The environment announces an MPI job of several ranks, but MPI sees one: the run is
    serial (:func:`world`)."""


def _announced() -> tuple[str, int] | None:
    """The variable of :data:`SIZE_VARIABLES` that announces the world size, and the size."""
    for name in SIZE_VARIABLES:
        value = os.environ.get(name)
        if value and value.isascii() and value.isdigit():
            return name, int(value)
    return None


def launched_size() -> int:
    """World size that an MPI launcher announced in the environment (1 when none did)."""
    announced = _announced()
    return 1 if announced is None else announced[1]


_WORLD = None


def world():
    """The communicator of this process: :data:`SERIAL` unless an MPI launcher started more
    than one rank, and then ``MPI.COMM_WORLD`` (mpi4py is imported only then).

    Where the environment announces several ranks (:data:`SIZE_VARIABLES`) but MPI sees one
    (``PMI_SIZE=2`` set by hand, no launcher), the run is serial and a
    :class:`LaunchWarning` says so.

    Raises
    ------
    RuntimeError
        Launched on several ranks without mpi4py installed.
    """
    global _WORLD
    if _WORLD is not None:
        return _WORLD
    if launched_size() <= 1:
        _WORLD = SERIAL
        return _WORLD
    try:
        from mpi4py import MPI
    except ImportError:
        raise RuntimeError(
            f"launched on {launched_size()} MPI ranks, but mpi4py is not installed "
            "(pip install 'perifrac[mpi]')"
        ) from None
    comm = MpiComm(MPI.COMM_WORLD)
    _WORLD = comm if comm.size > 1 else SERIAL
    if comm.size == 1:
        name, size = _announced()
        warnings.warn(
            f"{name}={size} announces an MPI job of {size} ranks, but MPI sees this process "
            "alone (started without the launcher, e.g. mpiexec, or under an MPI other than "
            "mpi4py's): the run is serial",
            LaunchWarning,
            stacklevel=2,
        )
    return _WORLD


def threads_per_rank(comm) -> int:
    """Numba threads for each rank by default: the cores of a node shared among the ranks
    on it (``mpiexec -n 2`` on 2 cores: 1 thread each)."""
    local = comm.raw.Split_type(comm.MPI.COMM_TYPE_SHARED).Get_size()
    return max(1, (os.cpu_count() or 1) // local)
