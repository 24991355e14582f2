"""Solvers: explicit dynamics, and three quasi-static solvers, behind one contract.

Every solver keeps the :class:`~perifrac.solvers.interface.Solver` protocol and is registered
by its ``solver.type`` in :mod:`perifrac.solvers.registry`. The quasi-static ones share
:class:`~perifrac.solvers.quasi_static.QuasiStaticSolver`, whose ``equilibrate(state, lam,
recorder, cap) -> Outcome`` and ``increment_bound(state)`` the loading procedures of
:mod:`perifrac.loading` drive; the run driver in :mod:`perifrac.run` turns what the recorder
collected into outputs.
"""

from perifrac.solvers.adr import AdaptiveRelaxation
from perifrac.solvers.damped import DampedRelaxation
from perifrac.solvers.explicit import ExplicitDynamics
from perifrac.solvers.registry import SOLVERS, solver_class
from perifrac.solvers.static import StaticSolve

__all__ = [
    "SOLVERS",
    "AdaptiveRelaxation",
    "DampedRelaxation",
    "ExplicitDynamics",
    "StaticSolve",
    "solver_class",
]
