"""The bonds, material and :class:`~perifrac.model.Model` of a case: :func:`build_model`."""

from __future__ import annotations

import numpy as np

from perifrac.bonds.arrays import INTACT, UNBREAKABLE
from perifrac.bonds.search import find_bonds
from perifrac.build.blocks import block_bonds
from perifrac.build.body import build_body
from perifrac.build.registry import material_factory
from perifrac.errors import CaseError
from perifrac.geometry.imported import equivalent_radius
from perifrac.geometry.lattice import Lattice
from perifrac.model import Bonds, Model, Settings
from perifrac.output.checkpoint import case_hash
from perifrac.schema import Case


def build_model(case: Case) -> Model:
    """Discretise and validate a case; raises :class:`CaseError` on bad input."""
    body = build_body(case)
    found = find_bonds(body.lattice.points, body.horizon, body.cracks)
    xi = body.lattice.points[found.indices] - body.lattice.points[found.rows()]
    off = neighbour_volumes(case, body.lattice, found.rows(), found.indices)
    cv, vfac = body.material.bond_constants(found.lengths, xi, **off)
    state0 = initial_bond_states(case, body.sets, found.rows(), found.indices)
    material = body.material
    if body.blocks is not None:
        cv, state0, material = block_bonds(
            body.blocks, found.rows(), found.indices, found.lengths, state0, xi, off
        )
    factors = material_factory(case.material).surface_factors(
        case, body.material, body.lattice.points, found
    )
    if factors is not None:
        cv *= factors
    bonds = Bonds(found.indptr, found.indices, found.lengths, cv, vfac, state0)
    return Model(
        lattice=body.lattice,
        volume=body.volume,
        horizon=body.horizon,
        density=case.material.density,
        bonds=bonds,
        material=material.on_bonds(bonds.arrays),
        conditions=body.conditions,
        settings=settings(case),
        sets=body.sets,
        probes=body.probes,
        blocks=None if body.blocks is None else body.blocks.map,
    )


def settings(case: Case) -> Settings:
    """What the solvers and outputs read of ``case``, as plain data."""
    return Settings(
        solver=case.solver,
        output=case.output,
        checkpoints=case.run,
        name=case.name,
        case_hash=case_hash(case),
        geometry=case.geometry,
        gauges=list(case.gauges),
        impactors=list(case.impactors),
        contact=case.contact,
    )


def neighbour_volumes(
    case: Case, lattice: Lattice, rows: np.ndarray, cols: np.ndarray
) -> dict[str, np.ndarray]:
    """The keywords of :meth:`Material.bond_constants` for the bond entries rows[k] ->
    cols[k] (global indices, shape (nb,)): none on a lattice (one volume, Eq. 21 with dx / 2),
    else ``volumes`` V_j (m^3) and ``radii`` (m), shape (nb,): the mean of the two ends'
    equivalent radii (:func:`equivalent_radius`), so that V_i V_ij = V_j V_ji and the pair
    forces obey Newton's third law (docs/theory.md, "Particles off a lattice")."""
    if lattice.volumes is None:
        return {}
    thickness = case.geometry.thickness if case.dim == 2 else 1.0
    radius = equivalent_radius(lattice.volumes, case.dim, thickness)
    return {"volumes": lattice.volumes[cols], "radii": 0.5 * (radius[rows] + radius[cols])}


def initial_bond_states(
    case: Case, sets: dict[str, np.ndarray], rows: np.ndarray, cols: np.ndarray
) -> np.ndarray:
    """Initial state of the bond entries rows[k] -> cols[k] (global particle indices, shape
    (nb,)): unbreakable where either end is in a ``material.no_fail`` set, else intact."""
    state0 = np.full(rows.size, INTACT, dtype=np.uint8)
    no_fail = case.material.no_fail
    if no_fail:
        protect = np.zeros(next(iter(sets.values())).size, dtype=bool)
        for k, name in enumerate(no_fail):
            if name not in sets:
                raise CaseError(f"material.no_fail[{k}]", name, f"must name a set: {sorted(sets)}")
            protect |= sets[name]
        state0[protect[rows] | protect[cols]] = UNBREAKABLE
    return state0
