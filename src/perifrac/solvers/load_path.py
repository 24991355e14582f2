"""The load factor lambda(t) of explicit dynamics, and its time integral, step by step.

The central-difference kernel takes, for each stretch of steps, the load factors
lambda(t_k) and their integrals Lambda(t_k) = int_0^t_k lambda(s) ds at the steps'
times t_k = k dt (:class:`~perifrac.kernels.forces.Schedule`); this module computes them:

- :class:`Ramp`: lambda = min(lam0 + rate t, lam_max), the ``constant`` and ``ramp`` types of
  ``solver.load_factor``. It is evaluated as ``lam0 + rate * k * dt`` in that order, the
  operations the kernel did itself before it took arrays, so its bits are unchanged;
- :class:`Table`: piecewise linear between the points (t_j, lambda_j) of
  ``solver.load_factor.points``, constant before the first point and after the last.

Lambda is what a velocity condition needs (:mod:`perifrac.conditions`): a set driven at a
velocity v scaled by lambda is at u = u0 + v Lambda(t). Each Lambda is the exact integral of
the piecewise-linear (or ramp) lambda, in closed form at t, not summed step by step, so no
round-off accumulates: at lambda = 1, Lambda(t_k) = k dt, and u = v t within one rounding.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from perifrac.schema import LoadFactor


class Ramp:
    """lambda(t) = min(lam0 + rate t, lam_max): a constant (rate 0) or a capped ramp."""

    def __init__(self, lam0: float, rate: float = 0.0, lam_max: float = math.inf):
        self.lam0 = lam0
        self.rate = rate
        self.lam_max = lam_max

    def factors(self, steps: np.ndarray, dt: float) -> np.ndarray:
        """lambda at the times ``steps * dt``, shape of ``steps`` (int64 step numbers)."""
        return np.minimum(self.lam0 + self.rate * steps * dt, self.lam_max)

    def integrals(self, steps: np.ndarray, dt: float) -> np.ndarray:
        """Lambda(t) = int_0^t lambda ds at the times ``steps * dt``, s."""
        t = steps * dt
        lam0, rate, top = self.lam0, self.rate, self.lam_max
        if lam0 >= top:
            return top * t
        if rate == 0.0:
            return lam0 * t
        reach = (top - lam0) / rate  # lambda reaches the cap here (inf: never)
        rising = np.minimum(t, reach)
        out = lam0 * rising + 0.5 * rate * rising * rising
        if math.isfinite(reach):
            out = out + top * np.maximum(t - reach, 0.0)
        return out


class Table:
    """lambda(t) piecewise linear through ``points`` (t_j, lambda_j), t_j strictly increasing
    (the schema checks it): lambda_0 before t_0 and lambda_last after the last point."""

    def __init__(self, points: list[list[float]]):
        pts = np.asarray(points, dtype=float)
        self.times = pts[:, 0]
        self.values = pts[:, 1]
        # Lambda at each point: lambda_0 t_0 before the first, then the trapezoids
        trapezoids = 0.5 * np.diff(self.times) * (self.values[1:] + self.values[:-1])
        self.areas = self.values[0] * self.times[0] + np.concatenate(
            ([0.0], np.cumsum(trapezoids))
        )

    def factors(self, steps: np.ndarray, dt: float) -> np.ndarray:
        """lambda at the times ``steps * dt``, shape of ``steps``."""
        return np.interp(steps * dt, self.times, self.values)

    def integrals(self, steps: np.ndarray, dt: float) -> np.ndarray:
        """Lambda(t) = int_0^t lambda ds at the times ``steps * dt``, s: exact for the
        piecewise-linear lambda (the area up to the segment's start plus its trapezoid)."""
        t = np.asarray(steps * dt, dtype=float)
        lam = np.interp(t, self.times, self.values)
        j = np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, self.times.size - 1)
        before = t < self.times[0]
        start = np.where(before, 0.0, self.times[j])
        lam_start = np.where(before, self.values[0], self.values[j])
        area = np.where(before, 0.0, self.areas[j])
        return area + 0.5 * (t - start) * (lam_start + lam)


def load_path(spec: LoadFactor) -> Ramp | Table:
    """The path of a case's ``solver.load_factor``."""
    if spec.type == "table":
        return Table(spec.points)
    return Ramp(*spec.coefficients())
