"""The per-particle part of a case's model, before any bond exists: :class:`Body`."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from perifrac.build.blocks import check_no_interface
from perifrac.build.cracks import GrownTip, case_cracks, warn_tips_on_particle_lines
from perifrac.build.inputs import finite_positive, refuse_derived
from perifrac.build.lattice import case_lattice, check_bonded, imported_lattice
from perifrac.build.probes import case_probes
from perifrac.build.registry import material_factory
from perifrac.build.sets import named_sets
from perifrac.conditions import Conditions, build_conditions
from perifrac.contact import check_impactors
from perifrac.errors import CaseError
from perifrac.gauges import check_gauges
from perifrac.geometry.cracks import Crack
from perifrac.geometry.files import read_body
from perifrac.geometry.lattice import Lattice
from perifrac.material.blocks import Blocks
from perifrac.material.interface import Material
from perifrac.resources import check_size
from perifrac.schema import Case
from perifrac.solvers.registry import solver_class


@dataclass
class Body:
    """Everything of a case that lives per particle, before any bond exists: the lattice,
    the pre-cracks, the material scalars, the named sets, the conditions and the probes.

    :func:`build_model` adds the bonds of every particle; a rank of a parallel run
    (:mod:`perifrac.parallel.partition`) adds those of its own particles only.
    """

    lattice: Lattice
    cracks: tuple[Crack, ...]
    horizon: float
    volume: float
    material: Material
    sets: dict[str, np.ndarray]
    conditions: Conditions
    probes: dict[str, np.ndarray]
    blocks: Blocks | None = None
    #: the pre-cracks whose tips :func:`perifrac.build.growth.grow_tips` grows
    tips: tuple[GrownTip, ...] = ()


def build_body(case: Case) -> Body:
    """The per-particle part of :func:`build_model`; raises :class:`CaseError` on bad input."""
    check_size(case)  # before anything is allocated
    d = case.dim
    g = case.geometry
    dx = case.discretization.dx
    horizon = case.discretization.horizon_factor * dx
    imported = read_body(g, d)
    lattice = case_lattice(case) if imported is None else imported_lattice(case, imported)
    cracks, tips = case_cracks(case, lattice)
    warn_tips_on_particle_lines(case, lattice)
    if case.compare and g.size is None:
        raise CaseError(
            "compare[0].closed_form",
            case.compare[0].closed_form,
            "the cantilever's closed form needs the geometry.size box",
        )

    thickness = g.thickness if d == 2 else 1.0
    try:
        volume = dx**d * thickness
    except OverflowError:  # Python's float power raises where numpy's gives inf
        volume = math.inf
    if not finite_positive(volume):
        raise refuse_derived(case, f"a particle volume of {volume:g} m^3")
    factory = material_factory(case.material)
    material = factory.build(case, horizon, volume)
    groups = {} if imported is None else {k: v.copy() for k, v in imported.sets.items()}
    sets = named_sets(case, lattice, groups)
    weights = volume if lattice.volumes is None else lattice.volumes
    blocks = None
    if case.blocks:
        blocks = factory.blocks(case, sets, material, horizon, volume)
    else:
        check_no_interface(case)
    conditions = build_conditions(
        lattice, sets, case.boundary_conditions, case.initial_conditions, weights
    )
    period = solver_class(case.solver).pseudo_period
    if period is not None:  # a quasi-static loading: velocities are displacement rates
        conditions.fold_rates(period)
    probes = case_probes(case, lattice)
    check_gauges(case.gauges, lattice, sets, probes)
    check_impactors(case.impactors, lattice, set(probes) | {g.name for g in case.gauges})
    if lattice.volumes is not None and (case.impactors or case.contact.short_range):
        key = "impactors" if case.impactors else "contact.short_range"
        value = [s.name for s in case.impactors] if case.impactors else True
        raise CaseError(key, value, "needs a lattice body (one particle volume), not a mesh's")
    if imported is not None:
        check_bonded(case, imported)  # before any bond search: Model.stable_dt needs a bond
    return Body(lattice, cracks, horizon, volume, material, sets, conditions, probes, blocks, tips)
