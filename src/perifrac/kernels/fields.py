"""Per-particle field estimates for output: damage, strain and stress.

Strain comes from the nonlocal deformation gradient (:func:`deformation_gradient`), as
eps = (F + F^T) / 2 - I, and stress from isotropic Hooke's law with the material's Poisson's
ratio (:attr:`perifrac.material.interface.Material.poisson`).
"""

from __future__ import annotations

import numpy as np

from perifrac.kernels.forces import damage, deformation_gradient


def damage_field(
    indptr: np.ndarray,
    bond_state: np.ndarray,
    vfac: np.ndarray,
    bond_damage: np.ndarray | None = None,
) -> np.ndarray:
    """Damage of every particle, paper Eq. (5), shape (n,), in [0, 1]; ``vfac`` holds the
    partial-volume factors V_ij / V, shape (nb,).

    With ``bond_damage`` (D per bond entry, (nb,), 1 where broken: a softening law's,
    :meth:`perifrac.damage.softening.Softening.bond_damage`) each bond counts by its D, so
    that partial damage shows: phi_i = sum_j D_ij V_ij / sum_j V_ij; without, D is 1 on the
    broken bonds and 0 elsewhere, Eq. (5) itself.
    """
    out = np.empty(indptr.size - 1)
    if bond_damage is None:
        damage(indptr, bond_state, vfac, out)
        return out
    rows = np.repeat(np.arange(out.size), np.diff(indptr))
    w = vfac.astype(np.float64)
    total = np.bincount(rows, weights=w, minlength=out.size)
    lost = np.bincount(rows, weights=w * bond_damage, minlength=out.size)
    np.divide(lost, total, out=out, where=total > 0.0)
    out[total <= 0.0] = 0.0
    return out


def strain_field(x, u, indptr, indices, vfac, bond_state) -> np.ndarray:
    """Small-strain tensor per particle, shape (n, d, d), dimensionless."""
    n, d = x.shape
    grad = np.empty((n, d, d))
    deformation_gradient(x, u, indptr, indices, vfac, bond_state, grad)
    return 0.5 * (grad + grad.transpose(0, 2, 1)) - np.eye(d)


def stress_field(
    strain: np.ndarray, youngs_modulus: float, poisson: float, dimension: str
) -> np.ndarray:
    """Cauchy stress from isotropic Hooke's law, shape (n, d, d), Pa.

    Plane stress uses sigma = E/(1 - nu^2) [(1 - nu) eps + nu tr(eps) I]; plane strain and 3D use
    sigma = lambda tr(eps) I + 2 mu eps.
    """
    d = strain.shape[1]
    tr = np.trace(strain, axis1=1, axis2=2)[:, None, None]
    eye = np.eye(d)
    e, nu = youngs_modulus, poisson
    if dimension == "plane_stress":
        return e / (1.0 - nu * nu) * ((1.0 - nu) * strain + nu * tr * eye)
    lam = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
    mu = e / (2.0 * (1.0 + nu))
    return lam * tr * eye + 2.0 * mu * strain


def von_mises(stress: np.ndarray, poisson: float, dimension: str) -> np.ndarray:
    """Von Mises equivalent stress, shape (n,), Pa (sigma_zz from the plane assumption)."""
    s = stress
    if s.shape[1] == 3:
        sxx, syy, szz = s[:, 0, 0], s[:, 1, 1], s[:, 2, 2]
        sxy, syz, sxz = s[:, 0, 1], s[:, 1, 2], s[:, 0, 2]
    else:
        sxx, syy, sxy = s[:, 0, 0], s[:, 1, 1], s[:, 0, 1]
        szz = np.zeros_like(sxx) if dimension == "plane_stress" else poisson * (sxx + syy)
        syz = sxz = np.zeros_like(sxx)
    return np.sqrt(
        0.5 * ((sxx - syy) ** 2 + (syy - szz) ** 2 + (szz - sxx) ** 2)
        + 3.0 * (sxy**2 + syz**2 + sxz**2)
    )
