"""Effective calculation field (partial volume), paper Eq. (21).

With r = dx / 2 on a lattice (off one, each neighbour's equivalent radius r_j,
:func:`perifrac.geometry.imported.equivalent_radius`) and a bond length l:

- V_ij = V                               for l <= delta - r
- V_ij = ((delta - l) / (2 r) + 1/2) V    for delta - r < l <= delta
- V_ij = 0                               beyond delta

``paper-current`` evaluates it on the current length |xi + eta| every step (the default and
the paper's rule), ``paper-reference`` on |xi| once, and ``none`` uses V_ij = V in the horizon.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from perifrac.choices import PARTIAL_VOLUME_RULES as PARTIAL_VOLUME_RULES

#: kernel codes for the rules (internal; the public API uses the names above)
RULE_CODE = {"paper-current": 2, "paper-reference": 1, "none": 0}

#: relative round-off allowed on lattice distances equal to the horizon, e.g. |xi| = 3 dx
HORIZON_TOLERANCE = 1e-9


@nb.njit(inline="always", cache=True)
def volume_factor(length: float, horizon: float, half_dx: float) -> float:
    """V_ij / V of Eq. (21) for a bond of the given length (m)."""
    if length <= horizon - half_dx:
        return 1.0
    if length <= horizon * (1.0 + HORIZON_TOLERANCE):
        return min(1.0, (horizon - length) / (2.0 * half_dx) + 0.5)
    return 0.0


def current_factors(ell: np.ndarray, horizon: float, dx: float) -> np.ndarray:
    """:func:`volume_factor` of the current lengths ``ell`` (shape (nb,), m), elementwise in
    numpy (the homogeneous calibrations of :mod:`perifrac.material.softening`)."""
    half = 0.5 * dx
    inner = np.minimum(1.0, (horizon - ell) / (2.0 * half) + 0.5)
    out = np.where(ell <= horizon * (1.0 + HORIZON_TOLERANCE), inner, 0.0)
    return np.where(ell <= horizon - half, 1.0, out)


def reference_factors(
    lengths: np.ndarray,
    horizon: float,
    dx: float,
    rule: str,
    radii: np.ndarray | None = None,
) -> np.ndarray:
    """V_ij / V_j on the reference lengths (shape (nb,), m), for rules fixed at set-up.

    ``paper-current`` returns the reference-configuration value too; it is what damage
    (Eq. 5) weighs bonds by. ``radii`` (shape (nb,), m) are the neighbours' r_j off a
    lattice; None takes r = dx / 2, the lattice's Eq. (21).
    """
    if rule == "none":
        return np.ones_like(lengths)
    half = 0.5 * dx if radii is None else radii
    out = np.ones_like(lengths)
    edge = lengths > horizon - half
    r = half if radii is None else radii[edge]
    out[edge] = np.minimum(1.0, (horizon - lengths[edge]) / (2.0 * r) + 0.5)
    out[lengths > horizon * (1.0 + HORIZON_TOLERANCE)] = 0.0
    return out
