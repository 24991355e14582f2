"""Surface correction of the micro-moduli by the energy method.

A particle within a horizon of a free surface (a pre-crack face included) misses part of its
family, so under a uniform strain it stores less energy than a particle in the bulk: a PD body
is softer near its surfaces. The energy method (Madenci and Oterkus, *Peridynamic Theory and
Its Applications*, 2014, ch. 4; one of the corrections compared by Le and Bobaru, Comput.
Mech. 61, 2018, 499-518) stiffens the bonds there:

- for each axis a, the uniaxial strain eps_aa = e (u_a = e x_a) stretches a bond of direction
  n by s = e n_a^2, and particle i stores W_i^a = (1/4) sum_j c_ij s^2 |xi_ij| V_ij;
- the particle's factor is g_i^a = W_bulk^a / W_i^a, with W_bulk^a the value of an interior
  particle of the same lattice (:func:`perifrac.material.calibration.interior_family`), so a
  full family has g = 1 and the bulk keeps the energy match (and any lattice calibration);
- a bond's factor is G_ij = [sum_a (n_a / gbar_a)^2]^(-1/2), gbar_a = (g_i^a + g_j^a) / 2, an
  ellipse in the bond's direction. It is symmetric in i and j, so Newton's third law holds.

The factors are fixed on the reference configuration, with the reference partial volumes of
Eq. (21). c0 and the thickness cancel in g, so the weights below leave them out.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from perifrac.bonds.volumes import reference_factors
from perifrac.choices import SURFACE_CORRECTIONS as SURFACE_CORRECTIONS  # the rules
from perifrac.material.calibration import lattice_offsets
from perifrac.material.kernels import Kernel

if TYPE_CHECKING:
    from perifrac.bonds.search import BondFamily
    from perifrac.material.bond_based import BondBased


def _weights(kernel: Kernel, ratio: np.ndarray, vfac: np.ndarray, unit: np.ndarray) -> np.ndarray:
    """c(|xi|) / c0 * V_ij / V * |xi| / delta * n_a^4 of each bond entry, shape (nb, d):
    proportional to the energy the bond stores under eps_aa (c0, V, e and delta cancel in g)."""
    return (kernel(np.minimum(ratio, 1.0)) * vfac * ratio)[:, None] * unit**4


def bulk_energy(kernel: Kernel, dim: int, horizon_factor: float, rule: str) -> np.ndarray:
    """W_bulk^a in the units of :func:`particle_energy`: an interior particle's sum, (d,)."""
    offs = lattice_offsets(horizon_factor, dim)
    length = np.linalg.norm(offs, axis=1)
    vfac = reference_factors(length, horizon_factor, 1.0, rule)
    return _weights(kernel, length / horizon_factor, vfac, offs / length[:, None]).sum(axis=0)


def bond_directions(
    points: np.ndarray, rows: np.ndarray, indices: np.ndarray, lengths: np.ndarray
) -> np.ndarray:
    """Unit reference direction n of each bond entry rows[k] -> indices[k], shape (nb, d).

    ``points`` (n, d) m; ``lengths`` (nb,) m are the reference |xi|.
    """  # fmt: skip
    return (points[indices] - points[rows]) / lengths[:, None]


def particle_energy(
    rows: np.ndarray,
    unit: np.ndarray,
    lengths: np.ndarray,
    vfac: np.ndarray,
    horizon: float,
    kernel: Kernel,
    n: int,
) -> np.ndarray:
    """W_i^a of each of the ``n`` particles up to a common constant, shape (n, d).

    Per bond entry: owning particle ``rows`` (nb,), direction ``unit`` (nb, d), reference
    ``lengths`` (nb,) m and partial-volume factors ``vfac`` (nb,). Rows without bonds (an
    isolated particle, or a ghost of a parallel run) get zero.
    """
    w = _weights(kernel, lengths / horizon, vfac.astype(float), unit)
    return np.stack([np.bincount(rows, w[:, a], minlength=n) for a in range(unit.shape[1])], 1)


def particle_factors(energy: np.ndarray, bulk: np.ndarray) -> np.ndarray:
    """g_i^a = W_bulk^a / W_i^a, shape (n, d); 1 where a row has no bonds."""
    g = np.ones_like(energy)
    has = energy > 0.0
    np.divide(np.broadcast_to(bulk, energy.shape), energy, out=g, where=has)
    return g


def bond_factors(
    rows: np.ndarray, indices: np.ndarray, unit: np.ndarray, factors: np.ndarray
) -> np.ndarray:
    """G_ij of every bond entry rows[k] -> indices[k] of direction ``unit`` (nb, d), from the
    particle factors g (n, d), shape (nb,)."""
    gbar = 0.5 * (factors[rows] + factors[indices])
    return 1.0 / np.sqrt(np.sum((unit / gbar) ** 2, axis=1))


def surface_factors(
    material: BondBased,
    horizon_factor: float,
    points: np.ndarray,
    bonds: BondFamily,
    exchange=None,
) -> np.ndarray:
    """G_ij of each bond entry of ``bonds`` (rows at ``points``, (n, d) m), shape (nb,), by
    which ``material.surface_correction: energy`` scales the bond-based ``material``'s cv;
    ``horizon_factor`` is m = delta / dx.

    On a rank of a parallel run only the owned rows have bonds: ``exchange`` (the halo's)
    then fills the ghosts' factors from their owners before the bonds take the mean of their
    two ends.
    """
    pv = material.partial_volume
    rule = "none" if pv == "none" else "paper-reference"  # the two coincide at set-up
    vfac = reference_factors(bonds.lengths, material.horizon, material.dx, pv)
    rows = bonds.rows()
    unit = bond_directions(points, rows, bonds.indices, bonds.lengths)
    kernel = material.kernel
    energy = particle_energy(
        rows, unit, bonds.lengths, vfac, material.horizon, kernel, points.shape[0]
    )
    bulk = bulk_energy(kernel, points.shape[1], horizon_factor, rule)
    g = particle_factors(energy, bulk)  # (n, d), C-contiguous as the halo needs
    if exchange is not None:
        exchange(g)
    return bond_factors(rows, bonds.indices, unit, g)
