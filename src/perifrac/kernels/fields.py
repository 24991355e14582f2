"""Per-particle field estimates for output: damage, strain and stress.

Strain comes from the nonlocal deformation gradient (:func:`deformation_gradient`), as
eps = (F + F^T) / 2 - I. The stress of the frames is the bond-force stress
(:func:`bond_stress`), the discrete form of Lehoucq and Silling's peridynamic stress, which
the forces carry: summed over a column of particles it gives the force across the column's
plane. :func:`stress_field` (isotropic Hooke's law on the fitted strain, with the material's
Poisson's ratio, :attr:`perifrac.material.interface.Material.poisson`) is what the frames
had before issue 32; it is kept for the tests that compare the two.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from perifrac.kernels.forces import damage, deformation_gradient
from perifrac.material.interface import first_pass, particle_force
from perifrac.material.scratch import stored_term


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


def bond_stress(x, u, bonds, state, law, scratch) -> np.ndarray:
    """The bond-force (virial) stress of every particle, shape (n, d, d), Pa:

        sigma_i = 1/2 sum_j f_ij (x) xi_ij,

    with f_ij the force density that particle i gets from its bond to j (N/m^3; the V_j
    factor is in it) and xi_ij = x_j - x_i the bond in the reference configuration: the
    first Piola stress of the forces, tension positive. It is the discrete form of Lehoucq
    and Silling's peridynamic stress (J. Elasticity 93, 2008) for pairwise forces, and its
    first-row sum over one column of particles (V_i sigma_i . n over the column, divided by
    the column's width) is the force that the bonds carry across the column's plane, for
    any material whose force is a sum of pair terms (bond-based; LPS, whose pair terms are
    t_ij - t_ji). It reads each bond's force from the material's own force loop (the terms
    :func:`~perifrac.material.scratch.store_terms` leaves in the scratch row), so it holds
    for every force law and damage model without a line of its own. ``law``, ``scratch``:
    as :func:`perifrac.kernels.forces.internal_force` takes them; no bond breaks.
    """
    params, damage_model, memory = law
    out = np.zeros((x.shape[0], x.shape[1], x.shape[1]))
    _bond_stress(x, u, bonds, state.copy(), params, damage_model, memory, out, scratch)
    return out


@nb.njit(parallel=True, cache=True)
def _bond_stress(x, u, bonds, state, params, damage_model, memory, out, scratch):
    n, d = x.shape
    xf = x.reshape(-1)
    uf = u.reshape(-1)
    first_pass(params, damage_model, bonds, state, xf, uf, d)
    indptr = bonds.indptr
    indices = bonds.indices
    for i in nb.prange(n):
        t = nb.get_thread_id()
        particle_force(params, damage_model, bonds, state, memory, i, xf, uf, d, 0, scratch, t)
        k0 = indptr[i]
        row = np.uint64(indptr[i + 1] - k0)
        for m in range(indptr[i + 1] - k0):
            j = indices[k0 + m]
            for a in range(d):
                fa = 0.5 * stored_term(scratch, np.uint64(t), np.uint64(m), row, a)
                for b in range(d):
                    out[i, a, b] += fa * (x[j, b] - x[i, b])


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
