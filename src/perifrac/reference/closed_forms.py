"""Closed-form references of the paper's examples (docs/theory.md section 4)."""

from __future__ import annotations

import math


def timoshenko_tip_deflection(
    force: float,
    length: float,
    height: float,
    youngs_modulus: float,
    poisson: float,
    thickness: float = 1.0,
    shear_correction: float = 2.0 / 3.0,
) -> float:
    """Tip deflection of a cantilever with shear, paper Eq. (26), m.

    uy(L) = F (L^3 / (3 E I) + L / (kappa G A)), I = t H^3 / 12, A = t H, G = E / (2 (1 + nu)),
    kappa = 2/3 as in the paper.
    """
    inertia = thickness * height**3 / 12.0
    area = thickness * height
    shear = youngs_modulus / (2.0 * (1.0 + poisson))
    return force * (
        length**3 / (3.0 * youngs_modulus * inertia) + length / (shear_correction * shear * area)
    )


def cantilever_failure_load(
    tensile_strength: float, length: float, height: float, thickness: float = 1.0
) -> float:
    """Tip load at which the clamp's top fibre reaches ft, paper Eq. (27): ft t H^2 / (6 L), N."""
    return tensile_strength * thickness * height**2 / (6.0 * length)


def mode1_critical_stress(
    youngs_modulus: float,
    fracture_energy: float,
    crack_length: float,
    geometry_factor: float = 2.84,
) -> float:
    """Remote stress at which K_I reaches sqrt(E G0), paper Eq. (28)-(30), Pa.

    K_I = W sigma sqrt(pi a) with W = 2.84 for the paper's plate (Eq. 29).
    """
    return math.sqrt(youngs_modulus * fracture_energy / (math.pi * crack_length)) / geometry_factor


def edge_crack_factor(relative_depth: float) -> float:
    """Geometry factor F = K_I / (sigma sqrt(pi a)) of a single edge crack of depth a in a long
    strip of width b under uniform tension, a / b = ``relative_depth`` (Tada, Paris and Irwin,
    The Stress Analysis of Cracks Handbook, 1973; quoted to 0.5 % for any a / b). At a / b = 0.5
    it gives 2.83, the paper's W = 2.84.
    """
    r = relative_depth
    x = 0.5 * math.pi * r
    return (
        math.sqrt(math.tan(x) / x)
        * (0.752 + 2.02 * r + 0.37 * (1.0 - math.sin(x)) ** 3)
        / math.cos(x)
    )


def mode2_kink_angle() -> float:
    """Kink angle of a pure mode II crack by maximum circumferential stress, paper Eq. (31), deg.

    theta = 2 arctan((1 - sqrt(1 + 8 (K_I/K_II)^2)) / (4 K_I/K_II)) -> -2 arctan(1/sqrt(2)) for
    K_I = 0, i.e. -70.53 deg.
    """
    return -math.degrees(2.0 * math.atan(1.0 / math.sqrt(2.0)))


def senb_geometry_factor(relative_depth: float) -> float:
    """f(a / W) of a single-edge-notched beam in three-point bending with span S = 4 W, in
    K_I = P S / (B W^(3/2)) f(a / W) (ASTM E399, Annex A3; Srawley 1976, quoted to 0.5 % for
    0 <= a / W <= 1). At a / W = 0.5 it gives 2.66.
    """
    x = relative_depth
    return (
        3.0
        * math.sqrt(x)
        * (1.99 - x * (1.0 - x) * (2.15 - 3.93 * x + 2.7 * x * x))
        / (2.0 * (1.0 + 2.0 * x) * (1.0 - x) ** 1.5)
    )


def senb_critical_load(
    youngs_modulus: float,
    fracture_energy: float,
    width: float,
    span: float,
    crack_length: float,
    thickness: float = 1.0,
) -> float:
    """Load P at which the SENB's K_I reaches sqrt(E G0) (plane stress), N:
    P = sqrt(E G0) B W^(3/2) / (S f(a / W)), with f of :func:`senb_geometry_factor`."""
    toughness = math.sqrt(youngs_modulus * fracture_energy)
    f = senb_geometry_factor(crack_length / width)
    return toughness * thickness * width**1.5 / (span * f)


def brazilian_tension(force: float, diameter: float, thickness: float) -> float:
    """The split tensile stress at the centre of a disc under two opposite point loads,
    sigma = 2 P / (pi D t), Pa (Timoshenko and Goodier, Theory of Elasticity, section 41).

    Parameters
    ----------
    force
        The diametral load P, N.
    diameter, thickness
        D and t, m.
    """
    return 2.0 * force / (math.pi * diameter * thickness)


def hondros_diameter(relative_radius: float, half_angle: float) -> tuple[float, float]:
    """Hoop and radial stress along the loaded diameter of a disc pressed by a uniform radial
    pressure over two opposite arcs of 2 alpha, each over :func:`brazilian_tension` of the
    total load P (Hondros 1959, Aust. J. Appl. Sci. 10, 243-268, Eq. 11 and 12).

    With rho = r / R and A = (1 - rho^2) sin 2 alpha / (1 - 2 rho^2 cos 2 alpha + rho^4),
    B = arctan((1 + rho^2) / (1 - rho^2) tan alpha): sigma_theta = (A - B) / alpha and
    sigma_r = -(A + B) / alpha; at the centre sin 2 alpha / alpha - 1 and
    -(sin 2 alpha / alpha + 1), which tend to 1 and -3, the point-load values, as alpha -> 0.

    Parameters
    ----------
    relative_radius
        rho = r / R, 0 <= rho < 1.
    half_angle
        alpha, rad.

    Returns
    -------
    tuple[float, float]
        (sigma_theta, sigma_r) / (2 P / (pi D t)).
    """
    rho2 = relative_radius**2
    a = (1.0 - rho2) * math.sin(2.0 * half_angle)
    a /= 1.0 - 2.0 * rho2 * math.cos(2.0 * half_angle) + rho2**2
    b = math.atan((1.0 + rho2) / (1.0 - rho2) * math.tan(half_angle))
    return (a - b) / half_angle, -(a + b) / half_angle


def hondros_strain_peak(half_angle: float, poisson: float) -> tuple[float, float]:
    """The largest hoop strain along the loaded diameter of :func:`hondros_diameter`'s disc,
    (sigma_theta - nu sigma_r) E / sigma in plane stress, and the rho = r / R where it lies
    (found on a grid of steps 1e-3 in rho, up to 0.999).

    A maximum-strain criterion (bond-based PD's s0 = ft / E) breaks the disc first there, at
    sigma = ft / peak; the split tensile stress sigma_theta itself peaks at the centre.
    """
    best = (-math.inf, 0.0)
    for k in range(1000):
        rho = k * 1.0e-3
        theta, radial = hondros_diameter(rho, half_angle)
        best = max(best, (theta - poisson * radial, rho))
    return best
