"""Micro-modulus constant c0 and critical stretch s0, per dimension (docs/theory.md section 1).

c0 matches the PD strain energy density of a uniform isotropic stretch s to the classical one
(the bond-based model fixes Poisson's ratio,
:data:`perifrac.material.bond_based.POISSON`):

- 2D: W_pd = (1/4) int_0^delta c(xi) s^2 xi (2 pi xi) dxi, per unit thickness;
- 3D: W_pd = (1/4) int_0^delta c(xi) s^2 xi (4 pi xi^2) dxi;
- classical: plane stress E s^2 / (1 - nu), plane strain E s^2 / ((1 + nu)(1 - 2 nu)),
  3D 3 E s^2 / (2 (1 - 2 nu)).

The critical stretch from the fracture energy G0 is the work to break all bonds crossing a
unit crack area: 2D G0 = s0^2 int_0^delta c xi^3 dxi, 3D G0 = (pi/2) s0^2 int_0^delta c xi^4 dxi.
"""

from __future__ import annotations

import math

from scipy.integrate import quad

from perifrac.material.bond_based import POISSON
from perifrac.material.kernels import Kernel

DIMENSIONS = tuple(POISSON)


def spatial_dim(dimension: str) -> int:
    """Number of coordinates: 2 for the plane models, 3 for ``3d``."""
    return 3 if dimension == "3d" else 2


def classical_energy_factor(dimension: str, youngs_modulus: float) -> float:
    """Classical strain energy density of a uniform isotropic strain s, divided by s^2 (Pa)."""
    nu = POISSON[dimension]
    e = youngs_modulus
    if dimension == "plane_stress":
        return e / (1.0 - nu)
    if dimension == "plane_strain":
        return e / ((1.0 + nu) * (1.0 - 2.0 * nu))
    return 3.0 * e / (2.0 * (1.0 - 2.0 * nu))


def _moment(kernel: Kernel, power: int) -> float:
    """int_0^1 g(x) x^power dx."""
    value, _ = quad(lambda x: float(kernel(x)) * x**power, 0.0, 1.0, epsabs=0.0, epsrel=1e-13)
    return value


def pd_energy_factor(kernel: Kernel, dimension: str, horizon: float) -> float:
    """PD energy density of a uniform stretch s for c0 = 1, divided by s^2."""
    if spatial_dim(dimension) == 2:
        return 0.5 * math.pi * horizon**3 * _moment(kernel, 2)
    return math.pi * horizon**4 * _moment(kernel, 3)


def micromodulus_constant(
    kernel: Kernel, dimension: str, youngs_modulus: float, horizon: float
) -> float:
    """c0 from the energy match, per unit thickness in 2D.

    Returns
    -------
    float
        c0 in N/m^6 (3D) or N/m^5 per unit thickness (2D); divide a 2D value by the
        thickness to get a force density per unit volume.
    """
    return classical_energy_factor(dimension, youngs_modulus) / pd_energy_factor(
        kernel, dimension, horizon
    )


def _energy_s0(kernel: Kernel, dimension: str, c0: float, horizon: float, g0: float) -> float:
    if spatial_dim(dimension) == 2:
        work = c0 * horizon**4 * _moment(kernel, 3)
    else:
        work = 0.5 * math.pi * c0 * horizon**5 * _moment(kernel, 4)
    return math.sqrt(g0 / work)


def _paper_s0(kernel: Kernel, youngs_modulus: float, horizon: float, g0: float) -> float:
    # the paper's factor 960 / (120 pi - 133) of Eq. (13) and (14)
    denom = 120.0 * math.pi - 133.0
    if kernel.name == "constant":
        c0 = 9.0 * youngs_modulus / (math.pi * horizon**3)  # paper Eq. (10)
        return math.sqrt(960.0 * g0 / (denom * c0 * horizon**4))  # paper Eq. (13)
    if kernel.name == "quartic":
        return math.sqrt(1024.0 * math.pi * g0 / (7.0 * denom * youngs_modulus * horizon))  # (14)
    raise ValueError(
        f"the paper gives s0 only for the constant and quartic kernels, not {kernel.name!r}"
    )


CRITICAL_STRETCH_SOURCES = ("paper", "energy", "strength", "value")


def critical_stretch(
    source: str,
    *,
    kernel: Kernel,
    dimension: str,
    youngs_modulus: float,
    horizon: float,
    fracture_energy: float | None = None,
    tensile_strength: float | None = None,
    value: float | None = None,
) -> float:
    """Critical stretch s0 (dimensionless) from the named source.

    Parameters
    ----------
    source
        ``paper`` (Eq. 13 or 14 by kernel, plane models only), ``energy`` (the exact
        integral, any kernel and dimension), ``strength`` (ft / E) or ``value``.
    fracture_energy
        G0 in J/m^2, for ``paper`` and ``energy``.
    tensile_strength
        ft in Pa, for ``strength``.
    value
        s0 itself, for ``value``.
    """
    if source == "value":
        return float(value)
    if source == "strength":
        return tensile_strength / youngs_modulus
    if source == "paper":
        if spatial_dim(dimension) != 2:
            raise ValueError("critical stretch 'paper' (Eq. 13/14) is 2D only; use 'energy'")
        return _paper_s0(kernel, youngs_modulus, horizon, fracture_energy)
    if source == "energy":
        c0 = micromodulus_constant(kernel, dimension, youngs_modulus, horizon)
        return _energy_s0(kernel, dimension, c0, horizon, fracture_energy)
    raise ValueError(
        f"unknown critical stretch source {source!r}; known: {CRITICAL_STRETCH_SOURCES}"
    )
