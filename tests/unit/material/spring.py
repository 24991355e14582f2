"""A material of the tests' own: the linearised bond-based spring, f = c0 V_j (n . eta) /
|xi| n on n = xi / |xi| (the paper's Eq. 3 linearised about the reference configuration, with
the constant kernel), judged by the critical stretch. It supplies no tangent, so the static
solver takes its finite-difference one. It is what a new material costs: this file, whose
last line registers it as ``material.model: spring``."""

import math
from dataclasses import dataclass
from typing import Literal, NamedTuple

import numba as nb
import numpy as np
from numba import types
from numba.extending import overload

from perifrac.bonds.arrays import BROKEN
from perifrac.build.materials.base import MaterialFactory
from perifrac.build.registry import register_material
from perifrac.damage.critical_stretch import CriticalStretch
from perifrac.damage.interface import DamageModel, bond_fails, damaged_coef
from perifrac.material.bond_based import POISSON, gershgorin_density
from perifrac.material.constants import critical_stretch, micromodulus_constant
from perifrac.material.defaults import MaterialDefaults
from perifrac.material.interface import first_pass, particle_force
from perifrac.material.kernels import get_kernel
from perifrac.schema import MaterialSpec


class SpringParams(NamedTuple):
    c0: float  # N/m^6 (2D: per unit thickness), the constant kernel's, docs/theory.md section 1


@nb.njit(inline="always", cache=True)
def _force(params, damage, bonds, state, memory, i, xf, uf, d, allow_break):
    f = np.zeros(3)
    broke = 0
    for k in range(bonds.indptr[i], bonds.indptr[i + 1]):
        st, j, lref = state[k], bonds.indices[k], bonds.length[k]
        xi, eta = np.zeros(3), np.zeros(3)
        for a in range(d):
            xi[a] = xf[d * j + a] - xf[d * i + a]
            eta[a] = uf[d * j + a] - uf[d * i + a]
        ell = np.sqrt(np.sum((xi + eta) ** 2))
        dl2, den = ell * ell - lref * lref, lref * (ell + lref)
        brk = bond_fails(damage, memory, st, k, dl2, den, allow_break)
        broke += brk
        state[k] = BROKEN if brk else st
        coef = params.c0 * bonds.cv[k] * np.sum(xi * eta) / lref**3
        f += (
            0.0 if (st == BROKEN) | brk else damaged_coef(damage, memory, k, dl2, den, coef)
        ) * xi
    return f[0], f[1], f[2], broke


@overload(particle_force, inline="always")
def _spring_force(params, damage, bonds, state, memory, i, xf, uf, d, allow_break, scratch, t):
    if isinstance(params, types.BaseNamedTuple) and params.instance_class is SpringParams:

        def impl(params, damage, bonds, state, memory, i, xf, uf, d, allow_break, scratch, t):
            return _force(params, damage, bonds, state, memory, i, xf, uf, d, allow_break)

        return impl
    return None


@overload(first_pass, inline="always")
def _no_first_pass(params, damage, bonds, state, xf, uf, d):
    if isinstance(params, types.BaseNamedTuple) and params.instance_class is SpringParams:
        return lambda params, damage, bonds, state, xf, uf, d: None
    return None


@dataclass(frozen=True, eq=False)
class Spring(MaterialDefaults):
    dimension: str
    youngs_modulus: float  # Pa
    c0: float  # N/m^6, the constant kernel's micro-modulus constant
    damage: DamageModel
    volume: float  # m^3, the lattice's particle volume
    model = "spring"
    scratch_per_entry = 0  # the loop sums in order itself
    additive_stiffness = True  # one term per bond entry

    params = property(lambda self: SpringParams(self.c0))
    poisson = property(lambda self: POISSON[self.dimension])  # bond-based, linearised
    contact_modulus = property(lambda self: self.c0)

    def bond_constants(self, lengths, vectors, volumes=None, radii=None):
        cv = np.full(lengths.size, self.volume) if volumes is None else np.asarray(volumes)
        return cv, np.ones(lengths.size, dtype=np.float32)  # V_j; no partial volumes

    def stability_sum(self, bonds, out):
        rows = np.repeat(np.arange(out.size), np.diff(bonds.indptr))
        out[:] = np.bincount(rows, self.c0 * bonds.cv / bonds.length, minlength=out.size)

    def gershgorin_density(self, x, bonds, out):
        b = bonds
        gershgorin_density(x, b.indptr, b.indices, b.length, self.c0 * b.cv, out)

    def strain_energy_density(self, x, u, bonds, state, out, history=None):
        rows = np.repeat(np.arange(out.size), np.diff(bonds.indptr))
        xi = x[bonds.indices] - x[rows]
        e = np.sum(xi * (u[bonds.indices] - u[rows]), axis=1) / bonds.length
        w = np.where(state == BROKEN, 0.0, 0.25 * self.c0 * bonds.cv * e * e / bonds.length)
        out[:] = np.bincount(rows, w, minlength=out.size)


class SpringSpec(MaterialSpec):
    model: Literal["spring"]


class SpringFactory(MaterialFactory):
    schema = SpringSpec

    def build(self, case, horizon, volume):
        m, kernel = case.material, get_kernel("constant")
        c0 = micromodulus_constant(kernel, case.dimension, m.youngs_modulus, horizon)
        cs = m.critical_stretch
        s0 = math.inf if cs.source == "none" else critical_stretch(
            cs.source, kernel=kernel, dimension=case.dimension, youngs_modulus=m.youngs_modulus,
            horizon=horizon, fracture_energy=m.fracture_energy,
            tensile_strength=m.tensile_strength, value=cs.value)  # fmt: skip
        thickness = case.geometry.thickness if case.dim == 2 else 1.0
        damage = CriticalStretch(s0)
        return Spring(case.dimension, m.youngs_modulus, c0 / thickness, damage, volume)


register_material("spring", SpringSpec, SpringFactory())
