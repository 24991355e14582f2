"""The ghost exchange: each step, every rank sends the displacements of its particles that
other ranks hold as ghosts, and receives those of its own ghosts.

The plan is built once from the bonds. A bond i-j with i owned here and j owned by rank q
makes j a ghost here and i a ghost on q, so both sides know what to send and receive without
asking: rank r sends to q its particles with a bond to one of q's, and both sides order them
by global index. Ghosts are numbered by owner rank, then global index, so the displacements
from rank q land in one contiguous block of rows and are received in place.

Messages are non-blocking (``Irecv`` into the ghost rows, ``Isend`` from a packed buffer,
``Waitall``), one pair per neighbour rank per exchange, on numpy buffers (mpi4py's
upper-case methods, no pickling).
"""

from __future__ import annotations

import numpy as np

#: message tag of the ghost displacement exchange
TAG_GHOSTS = 7


class Halo:
    """The exchange plan of one rank.

    Parameters
    ----------
    comm
        :class:`~perifrac.parallel.comm.MpiComm`.
    neighbours
        Ranks this one exchanges with, ascending.
    send
        Per neighbour, the local rows (owned particles) it needs, each shape (k,), int64.
    recv
        Per neighbour, the (start, stop) rows of its ghosts here.
    dim
        d, the components per particle of the displacements (other row shapes get their
        send buffers on first use).
    """

    def __init__(self, comm, neighbours: list[int], send: list[np.ndarray], recv, dim: int):
        self.comm = comm
        self.neighbours = list(neighbours)
        self.send = [np.ascontiguousarray(s, dtype=np.int64) for s in send]
        self.recv = [(int(a), int(b)) for a, b in recv]
        self.buffers = {(dim,): [np.empty((s.size, dim)) for s in self.send]}
        self.exchanges = 0

    @property
    def messages(self) -> int:
        """Messages this rank sends per exchange."""
        return len(self.neighbours)

    @property
    def sent_rows(self) -> int:
        """Particles this rank sends per exchange."""
        return int(sum(s.size for s in self.send))

    @property
    def ghost_rows(self) -> int:
        """Particles this rank receives per exchange (its ghosts)."""
        return int(sum(b - a for a, b in self.recv))

    def start(self, u: np.ndarray) -> list:
        """Post the receives into the ghost rows of ``u`` (shape (n, d), or (n,) for one value
        per particle such as LPS's dilatation; C-contiguous) and the sends of the owned rows
        others need; returns the requests to :meth:`finish`."""
        raw = self.comm.raw
        reqs = []
        for q, (a, b) in zip(self.neighbours, self.recv, strict=True):
            reqs.append(raw.Irecv(u[a:b], source=q, tag=TAG_GHOSTS))
        tail = u.shape[1:]
        if tail not in self.buffers:  # a send buffer per row shape, made once
            self.buffers[tail] = [np.empty((s.size, *tail)) for s in self.send]
        for q, rows, buf in zip(self.neighbours, self.send, self.buffers[tail], strict=True):
            np.take(u, rows, axis=0, out=buf)
            reqs.append(raw.Isend(buf, dest=q, tag=TAG_GHOSTS))
        return reqs

    def finish(self, reqs: list) -> None:
        """Wait for the messages of :meth:`start`."""
        self.comm.MPI.Request.Waitall(reqs)
        self.exchanges += 1

    def exchange(self, u: np.ndarray) -> None:
        """Refresh the ghost rows of ``u`` from their owners."""
        self.finish(self.start(u))
