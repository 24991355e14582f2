"""Discrete elastic moduli of an interior particle on the lattice, beside the continuum ones.

For a uniform small strain eps, bond stretch is s = xi.eps.xi / |xi|^2, and the PD energy
density of an interior particle is W = sum_j (1/4) c(|xi_j|) s_j^2 |xi_j| V_ij. Writing
W = (1/2) eps : C : eps gives the discrete stiffness

    C_abcd = (1/2) sum_j c_j V_ij xi_a xi_b xi_c xi_d / |xi_j|^3.

On a square or cubic lattice C has cubic symmetry: C11 = C_xxxx, C12 = C_xxyy, C66 = C_xyxy
(bond-based PD always gives C12 = C66). The continuum values are those of isotropic
elasticity with the Poisson's ratio of the dimension (plane stress reduced stiffness in 2D).
"""

from __future__ import annotations

import itertools

import numpy as np

from perifrac.bonds.volumes import HORIZON_TOLERANCE, reference_factors
from perifrac.material.constants import POISSON, micromodulus_constant, spatial_dim
from perifrac.material.kernels import Kernel


def lattice_offsets(horizon_factor: float, dim: int) -> np.ndarray:
    """Integer offsets (in units of dx) of the neighbours of an interior particle, (k, dim)."""
    r = int(np.ceil(horizon_factor))
    rng = range(-r, r + 1)
    offs = np.array([o for o in itertools.product(rng, repeat=dim) if any(o)], dtype=float)
    dist = np.linalg.norm(offs, axis=1)
    return offs[dist <= horizon_factor * (1.0 + HORIZON_TOLERANCE)]


def continuum_moduli(dimension: str, youngs_modulus: float) -> dict[str, float]:
    """C11, C12, C66 of isotropic elasticity (plane stress: the reduced stiffness), Pa."""
    nu = POISSON[dimension]
    e = youngs_modulus
    if dimension == "plane_stress":
        f = e / (1.0 - nu * nu)
        return {"C11": f, "C12": nu * f, "C66": 0.5 * (1.0 - nu) * f}
    lam = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
    mu = e / (2.0 * (1.0 + nu))
    return {"C11": lam + 2.0 * mu, "C12": lam, "C66": mu}


def interior_family(
    kernel: Kernel,
    dimension: str,
    horizon_factor: float,
    partial_volume: str,
    youngs_modulus: float,
    dx: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The bonds of an interior particle: offsets xi (k, d) m, lengths (k,) m, partial volumes
    V_ij (k,) m^d by the Eq. (21) rule on the reference lengths, micromoduli c (k,), with c0
    from the continuum energy match."""
    dim = spatial_dim(dimension)
    horizon = horizon_factor * dx
    xi = lattice_offsets(horizon_factor, dim) * dx
    length = np.linalg.norm(xi, axis=1)
    rule = "none" if partial_volume == "none" else "paper-reference"
    vol = dx**dim * reference_factors(length, horizon, dx, rule)
    c = micromodulus_constant(kernel, dimension, youngs_modulus, horizon) * kernel(
        np.minimum(length / horizon, 1.0)
    )
    return xi, length, vol, c


def discrete_moduli(
    kernel: Kernel,
    dimension: str,
    horizon_factor: float,
    partial_volume: str = "paper-reference",
    youngs_modulus: float = 1.0,
    dx: float = 1.0,
) -> dict[str, float]:
    """C11, C12, C66 of an interior particle, Pa, with c0 from the continuum energy match.

    ``partial_volume`` is the Eq. (21) rule at the reference configuration (``paper-current``
    and ``paper-reference`` coincide there).
    """
    xi, length, vol, c = interior_family(
        kernel, dimension, horizon_factor, partial_volume, youngs_modulus, dx
    )
    w = 0.5 * c * vol / length**3
    c11 = float(np.sum(w * xi[:, 0] ** 4))
    c12 = float(np.sum(w * xi[:, 0] ** 2 * xi[:, 1] ** 2))
    return {"C11": c11, "C12": c12, "C66": c12}


def bulk_energy_ratio(moduli: dict[str, float], reference: dict[str, float], dim: int) -> float:
    """W_discrete / W_continuum for a uniform isotropic strain: (C11 + (d-1) C12) ratio."""
    return (moduli["C11"] + (dim - 1) * moduli["C12"]) / (
        reference["C11"] + (dim - 1) * reference["C12"]
    )


def axial_modulus(moduli: dict[str, float], dim: int) -> float:
    """Young's modulus along a lattice axis under uniaxial stress, from cubic C11, C12, Pa.

    2D (plane stress): E_x = C11 - C12^2 / C11; 3D: E_x = (C11 - C12)(C11 + 2 C12)/(C11 + C12).
    """
    c11, c12 = moduli["C11"], moduli["C12"]
    if dim == 2:
        return c11 - c12 * c12 / c11
    return (c11 - c12) * (c11 + 2.0 * c12) / (c11 + c12)


def lattice_calibration(
    kernel: Kernel, dimension: str, horizon_factor: float, partial_volume: str
) -> float:
    """Factor on c0 that makes the lattice's axial modulus E_x equal the continuum's (E in
    plane stress and 3D, E / (1 - nu^2) in plane strain).

    The continuum energy match leaves the discrete lattice stiff or soft along its axes (at
    m = 3 with the quartic kernel and Eq. 21, E_x = 1.037 E in plane stress). Scaling c0 by
    E / E_x removes that; the shear modulus and the Poisson's ratio of the lattice stay as they
    are (a scalar cannot change the anisotropy).
    """
    dim = spatial_dim(dimension)
    moduli = discrete_moduli(kernel, dimension, horizon_factor, partial_volume)
    return axial_modulus(continuum_moduli(dimension, 1.0), dim) / axial_modulus(moduli, dim)


def discrete_fracture_energy(
    kernel: Kernel,
    dimension: str,
    horizon_factor: float,
    critical_stretch: float,
    partial_volume: str = "paper-reference",
    youngs_modulus: float = 1.0,
    dx: float = 1.0,
) -> float:
    """Energy of the bonds that cross a lattice plane, each at stretch s0, per unit area, J/m^2.

    The lattice's counterpart of the continuum integral behind Eq. (13): a crack along the
    plane between two lattice rows (normal to the last axis) breaks every bond across it, each
    holding w V_i V_ij = (1/2) c s0^2 |xi| V_i V_ij. A particle r rows below the plane
    (r = 1, 2, ...) owns the bonds whose offset crosses r - 1/2 rows, and there is one such
    particle per dx^(d-1) of the plane. c0 from the continuum energy match (Eq. 10/11).
    """
    dim = spatial_dim(dimension)
    xi, length, vol, c = interior_family(
        kernel, dimension, horizon_factor, partial_volume, youngs_modulus, dx
    )
    offs = xi / dx
    bond = 0.5 * c * critical_stretch**2 * length * vol * dx**dim  # J per bond
    rows = np.arange(1, int(np.ceil(horizon_factor)) + 2)
    crossing = offs[None, :, -1] > rows[:, None] - 0.5  # (rows, offsets)
    return float(np.sum(crossing * bond[None, :])) / dx ** (dim - 1)
