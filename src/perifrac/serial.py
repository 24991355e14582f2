"""The serial communicator: one process, every reduction the identity.

A :class:`~perifrac.model.Model` reduces through :data:`SERIAL` unless a rank's
:class:`~perifrac.parallel.partition.LocalModel` hands it an MPI one
(:mod:`perifrac.parallel.comm`, which re-exports both names). It lives below the model layer
so that the model imports nothing of the parallel layer above it (``docs/architecture.md``).
"""

from __future__ import annotations

import numpy as np


class SerialComm:
    """One process: every reduction is the identity."""

    rank = 0
    size = 1

    def sum(self, value):
        return value

    def max(self, value):
        return value

    def min(self, value):
        return value

    def any(self, flag) -> bool:
        return bool(flag)

    def concat(self, values: list) -> list:
        return list(values)

    def sum_limbs(self, acc: np.ndarray) -> None:
        pass

    def gather(self, obj) -> list | None:
        return [obj]

    def bcast(self, obj):
        return obj

    def barrier(self) -> None:
        pass

    def all_failed(self, timeout: float) -> bool:
        return True

    def abort(self, code: int) -> None:
        raise SystemExit(code)


SERIAL = SerialComm()
