"""The paper's bond-based model (Eq. 3, 4, 6, 21): the first :mod:`material interface
<perifrac.material.interface>` implementation.

The pairwise force f = c(|xi|) s V_ij y / |y| acts along the deformed bond y = xi + eta with
the stretch s = (|y| - |xi|) / |xi| (paper Eq. 3, 4); the material's damage model
(:mod:`perifrac.damage`) judges each bond in the force loop, by default the paper's rule: a
bond breaks for good once s >= s0 (Eq. 6). Its Poisson's ratio is fixed by the dimension
(:data:`POISSON`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import NamedTuple

import numba as nb
import numpy as np
from numba import types
from numba.extending import overload

from perifrac.bonds.arrays import BROKEN, BondArrays
from perifrac.bonds.codes import bond_codes
from perifrac.bonds.volumes import RULE_CODE, current_factors, reference_factors, volume_factor
from perifrac.damage.interface import DamageModel, bond_fails, damaged_coef
from perifrac.material.defaults import MaterialDefaults
from perifrac.material.interface import first_pass, particle_force
from perifrac.material.kernels import Kernel
from perifrac.material.scratch import TERMS_PER_ENTRY, store_terms, sum_terms

#: Poisson's ratio implied by bond-based PD, per dimension (docs/theory.md section 1).
POISSON = {"plane_stress": 1.0 / 3.0, "plane_strain": 0.25, "3d": 0.25}


class BondParams(NamedTuple):
    """The bond-based model's scalars in the force kernels; its type selects the bond law.

    Attributes
    ----------
    horizon
        delta, m.
    half_dx
        Half the lattice spacing, m (Eq. 21's r).
    current_rule
        Whether Eq. (21) is evaluated on the current bond length every step.
    code, length_table, cv_table
        The bond constants as byte codes into tables (:mod:`perifrac.bonds.codes`): entry k's
        |xi| is ``length_table[code[k]]`` and its c V ``cv_table[code[k]]``, the arrays'
        values bit for bit; None each where the model has none (the loop then reads the
        arrays).
    """

    horizon: float
    half_dx: float
    current_rule: bool
    code: np.ndarray | None = None
    length_table: np.ndarray | None = None
    cv_table: np.ndarray | None = None


@nb.njit(inline="always", cache=True)
def _bond(x, u, i, j, d):
    """Deformed bond vector y = xi + eta and the term 2 xi.eta + eta.eta (= l^2 - |xi|^2)."""
    xi0 = x[j, 0] - x[i, 0]
    xi1 = x[j, 1] - x[i, 1]
    et0 = u[j, 0] - u[i, 0]
    et1 = u[j, 1] - u[i, 1]
    xi2 = 0.0
    et2 = 0.0
    if d == 3:
        xi2 = x[j, 2] - x[i, 2]
        et2 = u[j, 2] - u[i, 2]
    y0 = xi0 + et0
    y1 = xi1 + et1
    y2 = xi2 + et2
    dl2 = (2.0 * xi0 + et0) * et0 + (2.0 * xi1 + et1) * et1 + (2.0 * xi2 + et2) * et2
    return y0, y1, y2, dl2


def coded_value(code, table, values, k):
    """Entry k's constant: ``table[code[k]]`` where the model has byte codes, else
    ``values[k]``; a stub for Numba (overloaded below) that picks by the type of ``code``."""
    raise NotImplementedError("coded_value is called only from Numba-compiled code")


@overload(coded_value, inline="always")
def _overload_coded_value(code, table, values, k):
    if isinstance(code, (types.NoneType, types.Omitted)):
        return lambda code, table, values, k: values[k]
    return lambda code, table, values, k: table[code[k]]


@nb.njit(inline="always", cache=True)
def _particle_force_d(params, damage, bonds, state, memory, i, xf, uf, d, allow_break, scratch, t):
    """:func:`~perifrac.material.interface.particle_force` for a dimension d that is a
    constant once inlined, for :class:`BondParams` whatever their damage model.

    The loop over the entries is branch-free, with unsigned indices (Numba then skips the
    negative-index wrap-around), no tuple-valued helper and no bool argument (Numba's alias
    analysis would take either for an alias and drop the parallel loop's no-alias
    attributes; ``allow_break`` is an int for that reason): so LLVM vectorises it, x_j and
    u_j gathered. The bundles' fields are read into locals first.
    Its terms go to this thread's scratch row and are summed afterwards in entry order
    (:mod:`perifrac.material.scratch`), so the force is the one of a plain serial loop, bit
    for bit, whatever the vector width. The damage model says whether each entry fails
    (:func:`~perifrac.damage.interface.bond_fails`), which the loop stores in the same pass
    (a select and a byte store, no branch), and scales the coefficient of an entry not
    broken (:func:`~perifrac.damage.interface.damaged_coef`).
    """
    indptr = bonds.indptr
    indices = bonds.indices
    length = bonds.length
    cv = bonds.cv
    horizon = params.horizon
    half_dx = params.half_dx
    current_rule = params.current_rule
    code = params.code
    length_table = params.length_table
    cv_table = params.cv_table
    ud = np.uint64(d)
    one = np.uint64(1)
    two = np.uint64(2)
    p = ud * np.uint64(i)
    k0 = np.uint64(indptr[i])
    k1 = np.uint64(indptr[i + 1])
    row = k1 - k0
    t = np.uint64(t)
    broke = 0
    for k in range(k0, k1):
        st = state[k]
        q = ud * np.uint64(indices[k])
        xi0 = xf[q] - xf[p]
        xi1 = xf[q + one] - xf[p + one]
        et0 = uf[q] - uf[p]
        et1 = uf[q + one] - uf[p + one]
        y0 = xi0 + et0
        y1 = xi1 + et1
        y2 = 0.0
        # dl2 = 2 xi.eta + eta.eta = l^2 - |xi|^2; in 2D no zero third terms are added
        dl2 = (2.0 * xi0 + et0) * et0 + (2.0 * xi1 + et1) * et1
        if d == 3:
            xi2 = xf[q + two] - xf[p + two]
            et2 = uf[q + two] - uf[p + two]
            y2 = xi2 + et2
            dl2 += (2.0 * xi2 + et2) * et2
            ell = math.sqrt(y0 * y0 + y1 * y1 + y2 * y2)
        else:
            ell = math.sqrt(y0 * y0 + y1 * y1)
        lref = coded_value(code, length_table, length, k)
        # s = (l - |xi|) / |xi| = dl2 / den, without cancellation, paper Eq. (4)
        den = lref * (ell + lref)
        brk = bond_fails(damage, memory, st, k, dl2, den, allow_break)  # brittle: paper Eq. (6)
        broke += brk
        state[k] = BROKEN if brk else st  # broken for good
        coef = coded_value(code, cv_table, cv, k) * dl2 / (den * ell)
        if current_rule:
            coef *= volume_factor(ell, horizon, half_dx)
        coef = 0.0 if (st == BROKEN) | brk else damaged_coef(damage, memory, k, dl2, den, coef)
        store_terms(scratch, t, k - k0, row, coef, y0, y1, y2, d)
    f0, f1, f2 = sum_terms(scratch, t, row, d)
    return f0, f1, f2, broke


@nb.njit(inline="always", cache=True)
def bond_force(params, damage, bonds, state, memory, i, xf, uf, d, allow_break, scratch, t):
    """The bond-based :func:`~perifrac.material.interface.particle_force`, d made a
    constant for each branch."""
    if d == 2:
        f0, f1, f2, broke = _particle_force_d(
            params, damage, bonds, state, memory, i, xf, uf, 2, allow_break, scratch, t
        )
    else:
        f0, f1, f2, broke = _particle_force_d(
            params, damage, bonds, state, memory, i, xf, uf, 3, allow_break, scratch, t
        )
    return f0, f1, f2, broke


@overload(particle_force, inline="always")
def _overload_particle_force(
    params, damage, bonds, state, memory, i, xf, uf, d, allow_break, scratch, t
):
    """The bond law for :class:`BondParams`; other parameter types are left to others."""
    if isinstance(params, types.BaseNamedTuple) and params.instance_class is BondParams:

        def impl(params, damage, bonds, state, memory, i, xf, uf, d, allow_break, scratch, t):
            return bond_force(
                params, damage, bonds, state, memory, i, xf, uf, d, allow_break, scratch, t
            )

        return impl
    return None


@overload(first_pass, inline="always")
def _overload_first_pass(params, damage, bonds, state, xf, uf, d):
    """No first pass for :class:`BondParams`: the body is empty and compiles away."""
    if isinstance(params, types.BaseNamedTuple) and params.instance_class is BondParams:

        def impl(params, damage, bonds, state, xf, uf, d):
            return None

        return impl
    return None


@nb.njit(inline="always", cache=True)
def _cv_ref(cv, vfac, current_rule, k):
    """c V_ij of entry k at the reference configuration."""
    return cv[k] * vfac[k] if current_rule else cv[k]


@nb.njit(parallel=True, cache=True)
def stiffness_sum(indptr, length, cv, vfac, current_rule, out):
    """sum_j V_ij c_j / |xi_j| per particle (N/m^4), the Silling-Askari stability sum."""
    n = indptr.size - 1
    for i in nb.prange(n):
        acc = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            acc += _cv_ref(cv, vfac, current_rule, k) / length[k]
        out[i] = acc


@nb.njit(parallel=True, cache=True)
def strain_energy_density(
    x, u, indptr, indices, length, cv, vfac, current_rule, state, out, secant=None
):
    """W_i = sum_j (1/4) c g s^2 |xi| V_ij (J/m^3) on intact bonds, shape (n,); g = 1, or
    the entry's ``secant`` factor (nb,) of a softening law where it is stretched (s > 0):
    the elastic energy of a bond on its secant.

    Uses the reference partial volumes, the potential of the ``paper-reference`` and ``none``
    rules; under ``paper-current`` the bond force has no exact potential.
    """
    n, d = x.shape
    for i in nb.prange(n):
        acc = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            if state[k] == BROKEN:
                continue
            y0, y1, y2, dl2 = _bond(x, u, i, indices[k], d)
            ell = math.sqrt(y0 * y0 + y1 * y1 + y2 * y2)
            s = dl2 / (length[k] * (ell + length[k]))
            term = 0.25 * _cv_ref(cv, vfac, current_rule, k) * s * s * length[k]
            if secant is not None and s > 0.0:
                term *= secant[k]
            acc += term
        out[i] = acc


@nb.njit(parallel=True, cache=True)
def gershgorin_density(x, indptr, indices, length, cv, out):
    """Lambda_ia = (1/4) sum over the row (i, a) of |K|, fictitious step 1 (Kilic-Madenci).

    Bond stiffness k = c V / |xi| on the block e e^T, which enters the diagonal block of i and
    the off-diagonal block (i, j): the row sum is at most 2 sum_j k |e_a| (|e_x| + |e_y| ...).
    """
    n, d = x.shape
    for i in nb.prange(n):
        for a in range(d):
            out[i, a] = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            stiff = cv[k] / length[k]
            l1 = 0.0
            for b in range(d):
                l1 += abs(x[j, b] - x[i, b]) / length[k]
            for a in range(d):
                out[i, a] += 0.25 * 2.0 * stiff * abs(x[j, a] - x[i, a]) / length[k] * l1
        for a in range(d):
            if out[i, a] == 0.0:
                out[i, a] = 1.0  # an isolated particle: any positive mass


@nb.njit(parallel=True, cache=True)
def _row_counts(indptr, state, out):
    n = indptr.size - 1
    for i in nb.prange(n):
        c = 0
        for k in range(indptr[i], indptr[i + 1]):
            if state[k] != BROKEN:
                c += 1
        out[i] = c


@nb.njit(parallel=True, cache=True)
def _fill(x, indptr, indices, length, coef, state, offsets, rows, cols, vals):
    """The blocks of :func:`stiffness_coo`; ``coef`` is each entry's c V_ij (reference
    partial volumes) times its scale."""
    n, d = x.shape
    dd = d * d
    for i in nb.prange(n):
        pos = offsets[i]
        diag = np.zeros((d, d))
        q = pos + dd  # the diagonal block goes first
        for k in range(indptr[i], indptr[i + 1]):
            if state[k] == BROKEN:
                continue
            j = indices[k]
            stiff = coef[k] / length[k]
            for a in range(d):
                ea = (x[j, a] - x[i, a]) / length[k]
                for b in range(d):
                    eb = (x[j, b] - x[i, b]) / length[k]
                    val = stiff * ea * eb
                    diag[a, b] += val
                    rows[q] = i * d + a
                    cols[q] = j * d + b
                    vals[q] = -val
                    q += 1
        for a in range(d):
            for b in range(d):
                rows[pos] = i * d + a
                cols[pos] = i * d + b
                vals[pos] = diag[a, b]
                pos += 1


def stiffness_coo(
    x: np.ndarray,
    indptr: np.ndarray,
    indices: np.ndarray,
    length: np.ndarray,
    cv: np.ndarray,
    vfac: np.ndarray,
    current_rule: bool,
    state: np.ndarray,
    scale: np.ndarray | None = None,
):
    """(rows, cols, vals) of A = -dL/du at the reference configuration, intact bonds only,
    each entry's bond stiffness times ``scale`` (nb,) where given (a softening law's secant).

    Linearising the bond force (paper Eq. 3) about the reference configuration, bond i-j adds
    k e e^T (k = c V_ij / |xi|, e = xi / |xi|) to the block (i, j) and -k e e^T to the block
    (i, i) of L = dF/du. A = -L is symmetric positive semi-definite: per particle one
    diagonal block summed over its intact bonds, and one block per intact bond entry, so
    there are no duplicate triplets.

    ``cv``, ``vfac`` and ``current_rule`` are the model's: the bond stiffness uses the
    reference partial volumes (``cv * vfac`` under ``paper-current``).

    Returns
    -------
    tuple of np.ndarray
        int32 row and column indices and float64 values, each shape (nnz,), N/m^5 (force
        density per displacement).
    """
    n, d = x.shape
    counts = np.empty(n, dtype=np.int64)
    _row_counts(indptr, state, counts)
    per = (counts + 1) * d * d
    offsets = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(per, out=offsets[1:])
    nnz = int(offsets[-1])
    rows = np.empty(nnz, dtype=np.int32)
    cols = np.empty(nnz, dtype=np.int32)
    vals = np.empty(nnz, dtype=np.float64)
    coef = cv * vfac if current_rule else cv  # c V_ij at the reference (_cv_ref), then scaled
    if scale is not None:
        coef = coef * scale
    _fill(x, indptr, indices, length, np.ascontiguousarray(coef, dtype=np.float64), state,
          offsets, rows, cols, vals)  # fmt: skip
    return rows, cols, vals


def entry_stiffness_coo(
    x: np.ndarray,
    owners: np.ndarray,
    bonds: BondArrays,
    current_rule: bool,
    entries: np.ndarray,
    scale: np.ndarray,
):
    """(rows, cols, vals) of the part of :func:`stiffness_coo` that the bond ``entries``
    (indices into the entry arrays, sorted) carry, each times its ``scale`` (nb,): entry
    k = (i, j) adds k e e^T to the block (i, i) and -k e e^T to (i, j). Triplets may repeat
    (several entries of one row add to its diagonal block); a sparse matrix sums them.
    The cost is that of the entries, not of the body: a low-rank correction's D
    (:meth:`perifrac.solvers.systems.FactoredSystem.correct_weights`)."""
    d = x.shape[1]
    i = owners[entries].astype(np.int64)
    j = bonds.indices[entries].astype(np.int64)
    length = bonds.length[entries]
    coef = bonds.cv[entries] * (bonds.vfac[entries] if current_rule else 1.0)
    e = (x[j] - x[i]) / length[:, None]
    block = (coef * scale[entries] / length)[:, None, None] * e[:, :, None] * e[:, None, :]
    shape = block.shape
    a = np.arange(d)
    r = np.broadcast_to((i * d)[:, None, None] + a[None, :, None], shape)
    ci = np.broadcast_to((i * d)[:, None, None] + a[None, None, :], shape)
    cj = np.broadcast_to((j * d)[:, None, None] + a[None, None, :], shape)
    rows = np.concatenate([r.ravel(), r.ravel()])
    cols = np.concatenate([ci.ravel(), cj.ravel()])
    vals = np.concatenate([block.ravel(), -block.ravel()])
    return rows, cols, vals


@dataclass(frozen=True)
class BondBased(MaterialDefaults):
    """The paper's bond-based material (:class:`~perifrac.material.interface.Material`).

    Parameters
    ----------
    kernel
        The micro-modulus shape g.
    dimension
        ``plane_stress``, ``plane_strain`` or ``3d``.
    youngs_modulus
        E, Pa.
    c0
        Micro-modulus constant per unit volume of the model (2D: divided by the thickness).
    damage
        The damage model (:mod:`perifrac.damage`): the paper's critical stretch
        (:class:`~perifrac.damage.critical_stretch.CriticalStretch`), one s0 per bond entry
        for material blocks, or LAMMPS's rule.
    horizon
        delta, m.
    dx
        Lattice spacing, m.
    volume
        Particle volume V, m^3.
    partial_volume
        The Eq. (21) rule: ``paper-current``, ``paper-reference`` or ``none``.
    """

    kernel: Kernel
    dimension: str
    youngs_modulus: float
    c0: float
    damage: DamageModel
    horizon: float
    dx: float
    volume: float
    partial_volume: str
    #: the bond constants as byte codes into tables (:meth:`on_bonds`, BondParams)
    code: np.ndarray | None = None
    length_table: np.ndarray | None = None
    cv_table: np.ndarray | None = None

    scratch_per_entry = TERMS_PER_ENTRY
    additive_stiffness = True  # each bond adds k e e^T to four blocks (stiffness_coo)
    #: the name of ``material.model``
    model = "bond"

    @property
    def current_rule(self) -> bool:
        return RULE_CODE[self.partial_volume] == RULE_CODE["paper-current"]

    @property
    def params(self) -> BondParams:
        return BondParams(
            self.horizon,
            0.5 * self.dx,
            self.current_rule,
            self.code,
            self.length_table,
            self.cv_table,
        )

    @property
    def poisson(self) -> float:
        return POISSON[self.dimension]

    @property
    def contact_modulus(self) -> float:
        """The micro-modulus c of Silling's short-range contact force (``contact.stiffness``
        times it, :mod:`perifrac.contact`): c0, per unit volume (2D: divided by the
        thickness)."""
        return self.c0

    def info_lines(self, factor: float | None) -> list[tuple[str, str]]:
        """``perifrac info``'s (label, text) lines: c0, then the damage model's (``factor``:
        the toughness factor of a calibrated s0, None elsewhere)."""
        return [("c0", f"{self.c0:.6g}"), *self.damage.info_lines(factor, "Eq. 13/14")]

    def summary(self) -> dict:
        """summary.json's entries of the material: its kernel, c0, the damage model's, the
        model and its Poisson's ratio (fixed per dimension)."""
        return {"kernel": self.kernel.name} | super().summary() | {"c0": self.c0}

    def bond_constants(
        self,
        lengths: np.ndarray,
        vectors: np.ndarray,
        volumes: np.ndarray | None = None,
        radii: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """(cv, vfac) of bonds of reference lengths ``lengths`` (shape (nb,), m): c(|xi|) V_j,
        times V_ij / V_j where the rule fixes it at set-up, and V_ij / V_j as float32. The bond
        law is central: ``vectors`` (xi, (nb, d)) is not used.

        ``volumes`` V_j (m^3) and ``radii`` r_j (m), shape (nb,), are the neighbours' off a
        lattice; None: the lattice's one volume and Eq. (21) with dx / 2.
        Elementwise in the bond, so a bond gets the same bits whichever rank builds it.
        """
        # every bond lies within delta up to round-off (HORIZON_TOLERANCE): clip, so |xi| = 3 dx
        # computed a hair above delta keeps its micro-modulus
        shape = self.kernel(np.minimum(lengths / self.horizon, 1.0))
        vfac = reference_factors(lengths, self.horizon, self.dx, self.partial_volume, radii)
        cv = self.c0 * shape * (self.volume if volumes is None else volumes)
        if self.partial_volume != "paper-current":
            cv *= vfac  # fixed at set-up; paper-current applies Eq. (21) every step
        return cv, vfac.astype(np.float32)

    def on_bonds(self, bonds: BondArrays, exchange=None) -> BondBased:
        """Itself with the byte codes of ``bonds``' constants (:mod:`perifrac.bonds.codes`),
        or without where they hold more pairs than a byte names. The codes are those of these
        bonds: a model whose bond constants change must call this again."""
        coded = bond_codes(bonds.length, bonds.cv)
        code, length_table, cv_table = (None, None, None) if coded is None else coded
        return dataclasses.replace(self, code=code, length_table=length_table, cv_table=cv_table)

    def check_bonds(self, bonds: BondArrays) -> None:
        """The byte codes (:meth:`on_bonds`) must be those of ``bonds``: as many entries."""
        if self.code is not None and self.code.size != bonds.indices.size:
            raise ValueError(
                f"the material's bond codes cover {self.code.size} entries, the bonds have "
                f"{bonds.indices.size}: give the model material.on_bonds(bonds.arrays)"
            )

    def bond_moduli(self, bonds: BondArrays) -> np.ndarray:
        """c V_ij per bond entry at the reference configuration (cv, times Eq. 21's factor
        where ``paper-current`` leaves it out of cv), shape (nb,): a bond of stretch s holds
        the energy (1/2) V_i c V_ij |xi| s^2 from its two entries."""
        cv = bonds.cv
        return cv * bonds.vfac if self.current_rule else cv

    def pair_forces(self, fam, y: np.ndarray, ell: np.ndarray, s: np.ndarray) -> np.ndarray:
        """The undamaged force magnitudes (N/m^3 on the particle) of an interior family's
        bonds (:class:`perifrac.material.softening.Family`) deformed to ``y`` (k, d), of
        lengths ``ell`` and stretches ``s`` (k,): cv s, times Eq. (21) on the current length
        under ``paper-current``, as the force loop has them."""
        f = fam.cv * s
        if self.current_rule:
            f = f * current_factors(ell, self.horizon, self.dx)
        return f

    #: under a homogeneous deformation the pairwise law is the same
    homogeneous_forces = pair_forces

    def stability_sum(self, bonds: BondArrays, out: np.ndarray) -> None:
        stiffness_sum(bonds.indptr, bonds.length, bonds.cv, bonds.vfac, self.current_rule, out)

    def gershgorin_density(self, x: np.ndarray, bonds: BondArrays, out: np.ndarray) -> None:
        gershgorin_density(x, bonds.indptr, bonds.indices, bonds.length, bonds.cv, out)

    def stiffness_coo(
        self, x: np.ndarray, bonds: BondArrays, state: np.ndarray, scale=None
    ) -> tuple:
        b = bonds
        return stiffness_coo(
            x, b.indptr, b.indices, b.length, b.cv, b.vfac, self.current_rule, state, scale
        )

    def entry_stiffness_coo(
        self,
        x: np.ndarray,
        owners: np.ndarray,
        bonds: BondArrays,
        entries: np.ndarray,
        scale: np.ndarray,
    ) -> tuple:
        return entry_stiffness_coo(x, owners, bonds, self.current_rule, entries, scale)

    def strain_energy_density(
        self,
        x: np.ndarray,
        u: np.ndarray,
        bonds: BondArrays,
        state: np.ndarray,
        out: np.ndarray,
        history=None,
    ) -> None:
        """W per particle; a softening law's bonds on their secants, 1 - D of ``history``
        (a solver state's damage history; None: undamaged)."""
        b = bonds
        secant = None
        per_bond = getattr(self.damage, "bond_damage", None)
        if history is not None and per_bond is not None:
            secant = 1.0 - per_bond(history, state)
        strain_energy_density(
            x,
            u,
            b.indptr,
            b.indices,
            b.length,
            b.cv,
            b.vfac,
            self.current_rule,
            state,
            out,
            secant,
        )
