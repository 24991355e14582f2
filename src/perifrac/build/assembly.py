"""The bonds, material and :class:`~perifrac.model.Model` of a case: :func:`build_model`,
and the assembly it shares with a rank's model (:func:`assemble`, :func:`model_keywords`)."""

from __future__ import annotations

import os

import numpy as np

from perifrac.bonds.arrays import INTACT, UNBREAKABLE
from perifrac.bonds.search import BondFamily, find_bonds
from perifrac.build.blocks import block_bonds
from perifrac.build.body import Body, build_body
from perifrac.build.growth import grow_tips
from perifrac.build.registry import material_factory
from perifrac.case import as_case
from perifrac.errors import CaseError
from perifrac.geometry.imported import equivalent_radius
from perifrac.geometry.lattice import Lattice
from perifrac.material.interface import Material
from perifrac.model import Bonds, Model, Settings
from perifrac.output.checkpoint import case_hash
from perifrac.schema import Case
from perifrac.serial import SERIAL


def build_model(case: Case | dict | str | os.PathLike, grow: bool = True) -> Model:
    """Discretise and validate a case; raises :class:`CaseError` on bad input. ``grow``: grow
    the grown pre-crack tips under the case's loads (False: a caller that puts loads of its
    own on the model grows them after, :func:`perifrac.build.growth.grow_tips`).

    ``case`` is a Case (checked again: a ``model_copy(update=...)`` skips pydantic's checks),
    a mapping of a case file's contents or a case file's path (:func:`perifrac.case.as_case`);
    anything else is a TypeError."""
    case = as_case(case)
    body = build_body(case)
    found = find_bonds(body.lattice.points, body.horizon, body.cracks)
    bonds, material = assemble(case, body, found, found.rows(), found.indices, body.lattice.points)
    model = Model(
        **model_keywords(case, body, bonds, material),
        lattice=body.lattice,
        conditions=body.conditions,
        sets=body.sets,
        probes=body.probes,
        blocks=None if body.blocks is None else body.blocks.map,
    )
    if grow:  # the grown tips' bonds broken in state0
        model.growth = grow_tips(model, body.tips)
    return model


def assemble(
    case: Case,
    body: Body,
    family: BondFamily,
    rows: np.ndarray,
    cols: np.ndarray,
    points: np.ndarray,
    exchange=None,
    comm=SERIAL,
) -> tuple[Bonds, Material]:
    """The :class:`~perifrac.model.Bonds` of ``family`` and the material on them, for the
    serial model and for a rank's (:func:`perifrac.parallel.partition.build_local_model`).

    Parameters
    ----------
    family
        The bonds in the model's own numbering (a rank's: its owned rows, then ghosts).
    rows, cols
        Global particle index of each entry's two ends, shape (nb,): the bonds' vectors xi,
        constants and initial states are computed from the body's global points and sets,
        so that an entry gets the same bits whichever rank holds it.
    points
        The model's particle positions, shape (n, d), m (the surface correction's).
    exchange
        A rank's halo exchange (None serially), which fills the ghosts' rows of what the
        material and the surface correction compute per particle.
    comm
        A rank's communicator (:data:`~perifrac.serial.SERIAL` serially): the blocks' s0 per
        entry is decided over the whole body's entries.
    """
    lattice = body.lattice
    xi = lattice.points[cols] - lattice.points[rows]
    off = neighbour_volumes(case, lattice, rows, cols)
    cv, vfac = body.material.bond_constants(family.lengths, xi, **off)
    state0 = initial_bond_states(case, body.sets, rows, cols)
    material = body.material
    if body.blocks is not None:
        cv, state0, material = block_bonds(
            body.blocks, rows, cols, family.lengths, state0, xi, off, comm
        )
    factors = material_factory(case.material).surface_factors(
        case, body.material, points, family, exchange
    )
    if factors is not None:
        cv *= factors
    bonds = Bonds(family.indptr, family.indices, family.lengths, cv, vfac, state0)
    return bonds, material.on_bonds(bonds.arrays, exchange)


def model_keywords(case: Case, body: Body, bonds: Bonds, material: Material) -> dict:
    """The keywords of :class:`~perifrac.model.Model` that the serial model and a rank's
    share: the particle volume, horizon and density, ``bonds`` and ``material`` (of
    :func:`assemble`) and the settings."""
    return {
        "volume": body.volume,
        "horizon": body.horizon,
        "density": case.material.density,
        "bonds": bonds,
        "material": material,
        "settings": settings(case),
    }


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
