"""The physical inputs of a case and their plausible ranges: what a derived quantity that is
not finite (the micro-modulus c0, the bond stiffness, the stable time step) is blamed on.

The schema takes any positive finite E, density, thickness and dx (unit tests use E = 2 Pa);
a product or quotient of such inputs can still overflow or underflow (E = 1e308 Pa gives
c0 = inf, a thickness of 1e-300 m a c0 of inf per unit thickness). :func:`refuse_derived`
then names the input farthest outside its range below, not the solver key that meets the
NaN later (``solver.safety``).
"""

from __future__ import annotations

import math

from perifrac.errors import CaseError
from perifrac.schema import Case

#: (key, unit, low, high) of each physical input, SI: E from soft gels (1 kPa) to diamond
#: (1.05e12 Pa, rounded up); density from aerogels (about 1 kg/m^3) to osmium (22590
#: kg/m^3, rounded up); a thickness and a spacing from a nanometre (below it a continuum
#: model means nothing) to a kilometre
RANGES = (
    ("material.youngs_modulus", "Pa", 1.0e3, 1.2e12),
    ("material.density", "kg/m^3", 1.0, 2.3e4),
    ("geometry.thickness", "m", 1.0e-9, 1.0e3),
    ("discretization.dx", "m", 1.0e-9, 1.0e3),
)


def inputs(case: Case) -> dict[str, float]:
    """The physical inputs of ``case`` by key (the thickness in 2D only)."""
    out = {
        "material.youngs_modulus": case.material.youngs_modulus,
        "material.density": case.material.density,
        "discretization.dx": case.discretization.dx,
    }
    if case.dim == 2:
        out["geometry.thickness"] = case.geometry.thickness
    return out


def _decades_out(value: float, low: float, high: float) -> float:
    """How many decades ``value`` lies outside [low, high]; 0 inside."""
    return max(math.log10(low / value), math.log10(value / high), 0.0)


def refuse_derived(case: Case, what: str) -> CaseError:
    """The error for a derived quantity that is not finite and positive: ``what`` (e.g.
    ``"the micro-modulus c0 = inf"``), blamed on the input farthest outside its range of
    :data:`RANGES`, or on all of them where each is in range."""
    given = inputs(case)
    worst, out = None, 0.0
    for key, unit, low, high in RANGES:
        if key in given and _decades_out(given[key], low, high) > out:
            worst, out = (key, unit, low, high), _decades_out(given[key], low, high)
    if worst is not None:
        key, unit, low, high = worst
        return CaseError(
            key,
            given[key],
            f"gives {what}: outside the plausible range {low:g} to {high:g} {unit} "
            "(perifrac takes SI units)",
        )
    listed = ", ".join(f"{k.rsplit('.', 1)[1]} = {v:g}" for k, v in given.items())
    return CaseError(
        "material.youngs_modulus",
        given["material.youngs_modulus"],
        f"gives {what} ({listed}): the inputs do not make a finite model",
    )


def finite_positive(x: float) -> bool:
    """Whether ``x`` is a finite number above 0 (NaN is not)."""
    return math.isfinite(x) and x > 0.0
