"""Solvers: explicit dynamics, and three quasi-static solvers with one contract.

A quasi-static solver is a class built from ``(model, state)`` with
``equilibrate(state, lam, recorder, cap) -> Outcome`` and ``increment_bound(state)``; the
loading procedures of :mod:`perifrac.loading` drive it, and the run driver in
:mod:`perifrac.run` turns what the recorder collected into outputs.
"""

from perifrac.solvers.adr import AdaptiveRelaxation
from perifrac.solvers.damped import DampedRelaxation
from perifrac.solvers.explicit import solve_explicit
from perifrac.solvers.static import StaticSolve

QUASI_STATIC = {"damped": DampedRelaxation, "adr": AdaptiveRelaxation, "static": StaticSolve}

__all__ = [
    "QUASI_STATIC",
    "AdaptiveRelaxation",
    "DampedRelaxation",
    "StaticSolve",
    "solve_explicit",
]
