"""Distributed-memory runs over MPI (mpi4py): the same solvers on P ranks.

- :mod:`~perifrac.parallel.comm`: the communicator the solvers reduce through; a no-op one
  in serial runs, which never import mpi4py;
- :mod:`~perifrac.parallel.decomposition`: recursive coordinate bisection balanced by bonds;
- :mod:`~perifrac.parallel.partition`: a rank's piece of the body, its own particles and the
  ghosts within a horizon of them, as a :class:`~perifrac.model.Model`;
- :mod:`~perifrac.parallel.halo`: the ghost displacement exchange, non-blocking messages;
  the solvers' step loops call it before every step of a rank.
"""
