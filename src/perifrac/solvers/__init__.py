"""Solvers: one contract, ``solve(model, state, recorder, options)``, one run driver.

Each solver advances a :class:`~perifrac.solvers.state.State` and hands samples to the
recorder; the driver in :mod:`perifrac.run` turns them into outputs.
"""

from perifrac.solvers.damped import solve_damped
from perifrac.solvers.explicit import solve_explicit

SOLVERS = {"explicit": solve_explicit, "damped": solve_damped}

__all__ = ["SOLVERS", "solve_damped", "solve_explicit"]
