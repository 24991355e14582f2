"""Boundary and initial conditions as per-degree-of-freedom arrays (docs/theory.md section 3).

Every load is split into a part scaled by the load factor lambda that solvers drive and a
constant part: body force density b = lambda * b_load + b_const, and a fixed degree of
freedom takes u = lambda * u_fix_load + u_fix_const. A velocity condition adds
u_fix_rate * Lambda(t), Lambda the time integral of lambda (explicit dynamics,
:mod:`perifrac.solvers.load_path`); a quasi-static solver folds it into u_fix_load
(:meth:`Conditions.fold_rates`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from perifrac.errors import CaseError
from perifrac.geometry.lattice import Lattice, integrate
from perifrac.geometry.regions import select_boundary


class ConditionArrays(NamedTuple):
    """The arrays of :class:`Conditions` the stepping kernels take, shape (n, d) each."""

    b_load: np.ndarray
    b_const: np.ndarray
    fixed: np.ndarray
    u_fix_load: np.ndarray
    u_fix_const: np.ndarray
    u_fix_rate: np.ndarray


@dataclass
class Conditions:
    """Loads and constraints of a body with n particles in d dimensions.

    Attributes
    ----------
    fixed
        Constrained degrees of freedom, shape (n, d), uint8.
    u_fix_load, u_fix_const
        Prescribed displacement, scaled and unscaled parts, shape (n, d), m.
    b_load, b_const
        Body force density, scaled and unscaled parts, shape (n, d), N/m^3.
    velocity
        Initial velocity, shape (n, d), m/s.
    supports
        Per constrained set name, its mask of constrained degrees of freedom, shape (n, d).
    reference
        The load that lambda = 1 stands for, and its unit (:func:`load_reference`).
    u_fix_rate
        Prescribed velocity at lambda = 1 of the degrees of freedom a velocity condition
        drives, shape (n, d), m/s; None (the default) is zeros.
    period
        The pseudo-time of a quasi-static loading per unit of load factor, s, once
        :meth:`fold_rates` made its velocities displacement rates; None in physical time
        (explicit dynamics), where they stay velocities.
    """

    fixed: np.ndarray
    u_fix_load: np.ndarray
    u_fix_const: np.ndarray
    b_load: np.ndarray
    b_const: np.ndarray
    velocity: np.ndarray
    supports: dict[str, np.ndarray] = field(default_factory=dict)
    reference: tuple[float, str] = (1.0, "1")
    u_fix_rate: np.ndarray | None = None
    period: float | None = None

    def __post_init__(self):
        if self.u_fix_rate is None:
            self.u_fix_rate = np.zeros(self.u_fix_load.shape)

    def arrays(self) -> ConditionArrays:
        """The loads and constraints as the kernels' bundle (the same arrays, not copies)."""
        return ConditionArrays(
            self.b_load,
            self.b_const,
            self.fixed,
            self.u_fix_load,
            self.u_fix_const,
            self.u_fix_rate,
        )

    def fold_rates(self, period: float) -> None:
        """Turn the velocity conditions into displacement rates of a quasi-static loading
        whose pseudo-time runs ``period`` seconds per unit of load factor: u_fix_load gains
        u_fix_rate * period, and u_fix_rate becomes zero."""
        self.u_fix_load += self.u_fix_rate * period
        self.u_fix_rate[...] = 0.0
        self.period = period

    def total_load(self, volume) -> np.ndarray:
        """Sum of the scaled external forces at lambda = 1, shape (d,), N; ``volume`` as for
        :func:`~perifrac.geometry.lattice.integrate`."""
        return integrate(self.b_load, volume)

    def applied_force(self, load_factor: float, volume) -> np.ndarray:
        """Total external force at a load factor, scaled and constant parts, shape (d,), N."""
        return integrate(load_factor * self.b_load + self.b_const, volume)


def build_conditions(
    lattice: Lattice,
    sets: dict[str, np.ndarray],
    boundary_conditions: list,
    initial_conditions: list,
    volume: float,
) -> Conditions:
    """Turn the case's condition specs into arrays.

    Parameters
    ----------
    sets
        Named particle masks, each shape (n,).
    boundary_conditions, initial_conditions
        Specs from :mod:`perifrac.schema`.
    volume
        Particle volume V (dx^2 t in 2D, dx^3 in 3D), m^3, on a lattice; the per-particle
        volumes, shape (n,), m^3, of a body read from a mesh or a point file.
    """
    n, d = lattice.points.shape
    z = lambda: np.zeros((n, d))  # noqa: E731
    cond = Conditions(np.zeros((n, d), np.uint8), z(), z(), z(), z(), z())
    loaded = []  # (key, where, mask, vector) of each force and traction
    for k, bc in enumerate(boundary_conditions):
        key = f"boundary_conditions[{k}]"
        scaled = bc.type == "velocity" or bc.scale == "load_factor"  # a velocity is scaled
        if bc.type == "displacement":
            mask = _set(sets, bc.set, f"{key}.set")
            target = cond.u_fix_load if scaled else cond.u_fix_const
            comps = (bc.ux, bc.uy, bc.uz)
            if d == 2 and bc.uz is not None:
                raise CaseError(f"{key}.uz", bc.uz, "uz is only allowed in 3D")
            dof = np.zeros((n, d), dtype=bool)
            for a in range(d):
                if comps[a] is not None:
                    cond.fixed[mask, a] = 1
                    target[mask, a] = comps[a]
                    dof[mask, a] = True
            cond.supports[bc.set] = cond.supports.get(bc.set, np.zeros((n, d), bool)) | dof
        elif bc.type == "velocity":
            mask = _set(sets, bc.set, f"{key}.set")
            if d == 2 and bc.vz is not None:
                raise CaseError(f"{key}.vz", bc.vz, "vz is only allowed in 3D")
            dof = np.zeros((n, d), dtype=bool)
            for a, v in enumerate((bc.vx, bc.vy, bc.vz)[:d]):
                if v is not None:
                    cond.fixed[mask, a] = 1
                    cond.u_fix_rate[mask, a] = v
                    dof[mask, a] = True
            cond.supports[bc.set] = cond.supports.get(bc.set, np.zeros((n, d), bool)) | dof
        elif bc.type == "force":
            mask = _set(sets, bc.set, f"{key}.set")
            total = _vector(bc.total, d, f"{key}.total")
            # b V summed over the set is the total: V the lattice's one volume, or V_i
            held = mask.sum() * volume if np.ndim(volume) == 0 else volume[mask].sum()
            density = _density(total, held, f"{key}.total", bc.total)
            (cond.b_load if scaled else cond.b_const)[mask] += density
            loaded.append((f"{key}.set", bc.set, mask, total))
        else:
            mask = _traction_layer(lattice, sets, bc, key)
            traction = _vector(bc.traction, d, f"{key}.traction")
            density = _density(traction, lattice.dx, f"{key}.traction", bc.traction)
            (cond.b_load if scaled else cond.b_const)[mask] += density
            where = ("set", bc.set) if bc.set is not None else ("boundary", bc.boundary)
            loaded.append((f"{key}.{where[0]}", where[1], mask, traction))
    for key, where, mask, vector in loaded:
        _check_free(key, where, mask, vector, cond.fixed)
    for k, ic in enumerate(initial_conditions):
        mask = _set(sets, ic.set, f"initial_conditions[{k}].set")
        cond.velocity[mask] = _vector(ic.velocity, d, f"initial_conditions[{k}].velocity")
    cond.reference = load_reference(boundary_conditions)
    return cond


def load_reference(boundary_conditions: list) -> tuple[float, str]:
    """The load that lambda = 1 stands for in the specs ``boundary_conditions``, and its unit.

    Tractions: the largest traction magnitude (Pa); forces: the largest total force (N);
    prescribed displacements: the largest one (m); otherwise 1. Velocity conditions do not
    enter it.
    """
    scaled = [
        bc for bc in boundary_conditions if bc.type != "velocity" and bc.scale == "load_factor"
    ]
    tractions = [float(np.linalg.norm(bc.traction)) for bc in scaled if bc.type == "traction"]
    forces = [float(np.linalg.norm(bc.total)) for bc in scaled if bc.type == "force"]
    disps = [
        max(abs(v) for v in (bc.ux, bc.uy, bc.uz) if v is not None)
        for bc in scaled
        if bc.type == "displacement"
    ]
    if tractions:
        return max(tractions), "Pa"
    if forces:
        return max(forces), "N"
    if disps and max(disps) > 0:
        return max(disps), "m"
    return 1.0, "1"


def _traction_layer(lattice: Lattice, sets: dict[str, np.ndarray], bc, key: str) -> np.ndarray:
    """The particles a traction acts on, shape (n,): the outermost layer of ``bc.boundary``,
    its part in ``bc.set`` where both are given, or the set alone."""
    mask = np.ones(lattice.n, dtype=bool)
    if bc.boundary is not None:
        if lattice.dim == 2 and bc.boundary in ("back", "front"):
            raise CaseError(f"{key}.boundary", bc.boundary, "back and front are 3D sides")
        mask = select_boundary(lattice, bc.boundary, 1)
        if not mask.any():
            raise CaseError(f"{key}.boundary", bc.boundary, "the side has no particles")
    if bc.set is not None:
        mask = mask & _set(sets, bc.set, f"{key}.set")
        if not mask.any():
            raise CaseError(
                f"{key}.set",
                bc.set,
                f"shares no particle with the outermost layer of {bc.boundary}",
            )
    return mask


def _density(load: np.ndarray, per: float, key: str, value) -> np.ndarray:
    """A load's force density ``load / per`` (a total force over the set's volume, or a
    traction over dx), shape (d,), N/m^3; refused where a component overflows."""
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        density = load / per
    if not np.isfinite(density).all():
        raise CaseError(
            key, value, f"gives a force density of {density.tolist()} N/m^3; it must be finite"
        )
    return density


def _check_free(key: str, where: str, mask: np.ndarray, vector: np.ndarray, fixed) -> None:
    """Refuse a force or traction whose every nonzero component acts only on degrees of
    freedom that a displacement or velocity condition holds: the supports take all of it, and
    nothing moves under it (order-free: checked once every condition is in)."""
    comps = np.flatnonzero(vector)
    if comps.size and mask.any() and fixed[np.ix_(mask, comps)].all():
        axes = ", ".join("xyz"[a] for a in comps)
        raise CaseError(
            key,
            where,
            f"acts only on particles whose displacement in {axes} a displacement or velocity "
            "condition holds: the supports take it all and it moves nothing; load free "
            "particles",
        )


def _set(sets: dict[str, np.ndarray], name: str, key: str) -> np.ndarray:
    if name not in sets:
        raise CaseError(key, name, f"must name a set: {sorted(sets)}")
    return sets[name]


def _vector(values: list[float], d: int, key: str) -> np.ndarray:
    if len(values) != d:
        raise CaseError(key, values, f"needs {d} components")
    return np.asarray(values, dtype=float)
