"""The case -> model layer: a case file's object, checked, made into a
:class:`~perifrac.model.Model` of parts.

:func:`build_model` is the flow geometry -> bonds -> material -> conditions. Every check that
can fail on user input happens here, before any solver runs or any file is written; the
model it returns holds no case, only the parts and the settings the solvers and outputs read.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from pydantic import ValidationError

from perifrac.bonds.arrays import INTACT, UNBREAKABLE
from perifrac.bonds.search import find_bonds
from perifrac.conditions import Conditions, build_conditions
from perifrac.contact import check_impactors
from perifrac.damage.critical_stretch import CriticalStretch
from perifrac.damage.lammps import ALPHA, LammpsRule
from perifrac.errors import MISSING, CaseError
from perifrac.gauges import check_gauges
from perifrac.geometry.cracks import Crack
from perifrac.geometry.files import read_body
from perifrac.geometry.imported import ImportedBody, equivalent_radius
from perifrac.geometry.lattice import (
    BOUNDARY_TOLERANCE,
    Hole,
    Lattice,
    build_lattice,
    build_region_lattice,
    perturb,
)
from perifrac.geometry.regions import (
    nearest_particles,
    select_boundary,
    select_box,
    select_segment,
    select_sphere,
)
from perifrac.geometry.shapes import body_shape, region_from_spec
from perifrac.material.blocks import BlockMap, Blocks
from perifrac.material.bond_based import BondBased
from perifrac.material.calibration import lattice_calibration
from perifrac.material.constants import critical_stretch, micromodulus_constant
from perifrac.material.kernels import get_kernel
from perifrac.material.lps import (
    DEFAULT_CORRECTION,
    DEFAULT_INFLUENCE,
    Lps,
    isotropy_coefficient,
    nu_allowed,
    nu_in_range,
)
from perifrac.material.lps import critical_stretch as lps_critical_stretch
from perifrac.material.surface import surface_factors
from perifrac.model import Bonds, Model, Settings
from perifrac.output.checkpoint import case_hash
from perifrac.resources import check_size
from perifrac.schema import Case, InterfaceSpec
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
    material: BondBased | Lps
    sets: dict[str, np.ndarray]
    conditions: Conditions
    probes: dict[str, np.ndarray]
    blocks: Blocks | None = None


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
    if case.material.surface_correction == "energy":
        m = case.discretization.horizon_factor
        cv *= surface_factors(body.material, m, body.lattice.points, found)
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


def build_body(case: Case) -> Body:
    """The per-particle part of :func:`build_model`; raises :class:`CaseError` on bad input."""
    check_size(case)  # before anything is allocated
    d = case.dim
    g = case.geometry
    dx = case.discretization.dx
    horizon = case.discretization.horizon_factor * dx
    imported = read_body(g, d)
    lattice = _lattice(case) if imported is None else imported_lattice(case, imported)
    cracks = _cracks(case, lattice)
    if case.compare and g.size is None:
        raise CaseError(
            "compare[0].closed_form",
            case.compare[0].closed_form,
            "the cantilever's closed form needs the geometry.size box",
        )

    m = case.material
    thickness = g.thickness if d == 2 else 1.0
    volume = dx**d * thickness
    if m.model == "lps":
        material = lps_material(case, horizon, volume)
    else:
        material = bond_material(case, horizon, volume)
    groups = {} if imported is None else {k: v.copy() for k, v in imported.sets.items()}
    sets = _sets(case, lattice, groups)
    weights = volume if lattice.volumes is None else lattice.volumes
    blocks = block_set(case, sets, material, horizon, volume)
    if m.breaking == "lammps":  # perifrac.damage.lammps: the rule's own pass breaks bonds
        if blocks is not None:
            raise CaseError(
                "material.breaking",
                m.breaking,
                "takes one material (one s00 and alpha), not blocks",
            )
        rule = LammpsRule(material.critical_stretch, ALPHA if m.alpha is None else m.alpha)
        material = dataclasses.replace(material, damage=rule)
    conditions = build_conditions(
        lattice, sets, case.boundary_conditions, case.initial_conditions, weights
    )
    period = solver_class(case.solver).pseudo_period
    if period is not None:  # a quasi-static loading: velocities are displacement rates
        conditions.fold_rates(period)
    probes = _probes(case, lattice)
    check_gauges(case.gauges, lattice, sets, probes)
    check_impactors(case.impactors, lattice, set(probes) | {g.name for g in case.gauges})
    if lattice.volumes is not None and (case.impactors or case.contact.short_range):
        key = "impactors" if case.impactors else "contact.short_range"
        value = [s.name for s in case.impactors] if case.impactors else True
        raise CaseError(key, value, "needs a lattice body (one particle volume), not a mesh's")
    return Body(lattice, cracks, horizon, volume, material, sets, conditions, probes, blocks)


def bond_material(case: Case, horizon: float, volume: float) -> BondBased:
    """The paper's :class:`~perifrac.material.bond_based.BondBased` of ``case``; raises
    :class:`CaseError` on keys it does not take."""
    m = case.material
    for key in ("poissons_ratio", "influence", "influence_correction"):
        if getattr(m, key) is not None:
            raise CaseError(
                f"material.{key}",
                getattr(m, key),
                "is for material.model: lps; bond-based fixes nu per dimension (1/3 plane "
                "stress, 1/4 plane strain and 3d)",
            )
    if m.alpha is not None and m.breaking != "lammps":
        raise CaseError("material.alpha", m.alpha, "is for material.breaking: lammps")
    if m.breaking == "lammps" and m.critical_stretch.source == "none":
        raise CaseError(
            "material.breaking", m.breaking, "needs a critical stretch (s00), not source none"
        )
    kernel = get_kernel(m.kernel)
    thickness = case.geometry.thickness if case.dim == 2 else 1.0
    # 2D constants are per unit thickness (docs/theory.md section 1)
    c0 = micromodulus_constant(kernel, case.dimension, m.youngs_modulus, horizon) / thickness
    s0 = _s0(case, kernel, horizon)
    if m.calibration == "lattice":
        factor = lattice_calibration(
            kernel, case.dimension, case.discretization.horizon_factor, m.partial_volume
        )
        c0 *= factor
        if m.critical_stretch.source in ("paper", "energy"):
            s0 /= math.sqrt(factor)  # G0 is proportional to c0 s0^2: keep the fracture energy
    return BondBased(
        kernel=kernel,
        dimension=case.dimension,
        youngs_modulus=m.youngs_modulus,
        c0=c0,
        damage=CriticalStretch(s0),
        horizon=horizon,
        dx=case.discretization.dx,
        volume=volume,
        partial_volume=m.partial_volume,
    )


def block_set(
    case: Case,
    sets: dict[str, np.ndarray],
    material: BondBased | Lps,
    horizon: float,
    volume: float,
) -> Blocks | None:
    """The :class:`~perifrac.material.blocks.Blocks` of ``case`` (None without ``blocks``),
    block 0 being ``material``; raises :class:`CaseError` on a block that names no set,
    blocks that overlap, and keys a block cannot take."""  # fmt: skip
    if not case.blocks:
        if case.interface != InterfaceSpec():  # the default, however written
            given = case.interface.model_dump(exclude_none=True)
            raise CaseError("interface", given, "is for blocks: none given")
        return None
    if case.material.model != "bond":
        raise CaseError(
            "blocks", case.blocks[0].name, "are for material.model: bond (one bond-based body)"
        )
    n = next(iter(sets.values())).size
    ids = np.zeros(n, dtype=np.int32)
    names, materials, breakable = ["(none)"], [material], [True]
    for k, b in enumerate(case.blocks):
        key = f"blocks[{k}]"
        if b.name in names:
            raise CaseError(f"{key}.name", b.name, f"must be unique and not one of {names}")
        if b.set not in sets:
            raise CaseError(f"{key}.set", b.set, f"must name a set: {sorted(sets)}")
        mask = sets[b.set]
        taken = mask & (ids != 0)
        if taken.any():
            other = int(ids[taken][0]) - 1
            raise CaseError(
                f"{key}.set",
                b.set,
                f"shares {int(taken.sum())} particles with blocks[{other}] "
                f"({case.blocks[other].name!r}): blocks must be disjoint (make the sets so with "
                "a difference)",
            )
        ids[mask] = k + 1
        names.append(b.name)
        materials.append(_block_material(case, k, horizon, volume))
        breakable.append(b.breakable)
    given = None
    if case.interface.rule == "given":
        given = _given_s0(case, materials, horizon, volume)
    modulus = np.array([mat.youngs_modulus for mat in materials])
    s0 = np.array([mat.critical_stretch for mat in materials])
    return Blocks(
        BlockMap(tuple(names), ids, modulus, s0),
        tuple(materials),
        np.array(breakable),
        case.interface.rule,
        given,
    )


def _with_material(
    case: Case, overrides: dict, key: str, horizon: float, volume: float
) -> BondBased:
    """The bond-based material of ``case`` with the material keys ``overrides`` (errors name
    ``key``) at the case's horizon and particle volume."""
    m = case.material
    if "kernel" in overrides and m.surface_correction != "none":
        raise CaseError(
            f"{key}.kernel",
            overrides["kernel"],
            "one kernel per body with material.surface_correction (its factors are the body "
            "kernel's)",
        )
    try:
        mat = type(m).model_validate(m.model_dump() | overrides)
    except ValidationError as exc:
        msg = exc.errors()[0]["msg"].removeprefix("Value error, ")
        raise CaseError(key, overrides, msg) from None
    sub = case.model_copy(update={"material": mat})
    try:
        return bond_material(sub, horizon, volume)
    except CaseError as exc:
        raise CaseError(f"{key}.{exc.key}", exc.value, exc.allowed) from None


def _block_material(case: Case, k: int, horizon: float, volume: float) -> BondBased:
    """The bond-based material of ``blocks[k]``."""
    over = case.blocks[k].material.overrides()
    return _with_material(case, over, f"blocks[{k}].material", horizon, volume)


def _given_s0(case: Case, materials: list[BondBased], horizon: float, volume: float) -> np.ndarray:
    """s0 of the ``given`` interface between each pair of blocks, shape (nk, nk): the body's
    material with the interface's keys and, as E, the harmonic mean of the two blocks' (the
    series stiffness of its bonds)."""
    own = case.interface.model_dump(exclude_none=True, exclude={"rule"})
    nk = len(materials)
    out = np.full((nk, nk), np.nan)
    for a in range(nk):
        for b in range(a + 1, nk):
            ea, eb = materials[a].youngs_modulus, materials[b].youngs_modulus
            keys = own | {"youngs_modulus": 2.0 * ea * eb / (ea + eb)}
            out[a, b] = out[b, a] = _with_material(
                case, keys, "interface", horizon, volume
            ).critical_stretch
    return out


def block_bonds(
    blocks: Blocks,
    rows: np.ndarray,
    cols: np.ndarray,
    lengths: np.ndarray,
    state0: np.ndarray,
    vectors: np.ndarray,
    off: dict[str, np.ndarray],
) -> tuple[np.ndarray, np.ndarray, BondBased]:
    """(cv, state0, material) of the bond entries rows[k] -> cols[k] (global particle
    indices, shape (nb,)) of vectors ``vectors`` (nb, d) of a body with blocks, ``off`` the
    neighbours' volumes and radii off a lattice (:func:`neighbour_volumes`): each entry's
    micro-modulus, the initial states ``state0`` with the entries that touch an unbreakable
    block made so, and the material (its s0 per entry where the entries' s0 differ)."""
    cv, s0 = blocks.bond_constants(rows, cols, lengths, vectors, **off)
    state0 = state0.copy()
    state0[blocks.unbreakable(rows, cols)] = UNBREAKABLE
    return cv, state0, blocks.material(s0, state0 == UNBREAKABLE)


def lps_material(case: Case, horizon: float, volume: float) -> Lps:
    """The :class:`~perifrac.material.lps.Lps` of ``case`` (no bonds yet); raises
    :class:`CaseError` on keys it does not take."""
    m = case.material
    nu = m.poissons_ratio
    if nu is None:
        raise CaseError("material.poissons_ratio", MISSING, "is required for material.model: lps")
    if not nu_in_range(case.dimension, nu):
        raise CaseError(
            "material.poissons_ratio",
            nu,
            f"lps in {case.dimension} needs {nu_allowed(case.dimension)}",
        )
    if m.calibration != "continuum":
        raise CaseError(
            "material.calibration",
            m.calibration,
            "lps takes continuum only: the lattice calibration scales the bond-based c0, and "
            "LPS normalises by each particle's discrete weighted volume",
        )
    if m.surface_correction != "none":
        raise CaseError(
            "material.surface_correction",
            m.surface_correction,
            "lps takes none only: its weighted volume and dilatation use each particle's "
            "actual neighbourhood",
        )
    src = m.critical_stretch.source
    if m.breaking != "perifrac":
        raise CaseError(
            "material.breaking", m.breaking, "lps takes perifrac only (LAMMPS's rule is PMB's)"
        )
    influence = m.influence or DEFAULT_INFLUENCE
    isotropy = _isotropy(case, influence)
    if src == "none":
        s0 = math.inf
    elif src == "value":
        s0 = m.critical_stretch.value
    elif src == "strength":
        s0 = m.tensile_strength / m.youngs_modulus
    else:  # paper, energy, calibrated: G0 by the energy integral of perifrac.material.lps
        s0 = lps_critical_stretch(
            influence, case.dimension, m.youngs_modulus, nu, horizon, m.fracture_energy
        )
        if src == "calibrated":  # over the LPS table's factor (perifrac.material.lps_toughness)
            from perifrac.material.toughness import calibrated_factor

            s0 /= calibrated_factor(case)
    return Lps(
        influence=influence,
        dimension=case.dimension,
        youngs_modulus=m.youngs_modulus,
        poissons_ratio=nu,
        damage=CriticalStretch(s0),
        horizon=horizon,
        dx=case.discretization.dx,
        volume=volume,
        partial_volume=m.partial_volume,
        isotropy=isotropy,
    )


def _isotropy(case: Case, influence: str) -> float:
    """c of LPS's direction factor on w (0 for ``influence_correction: none``); raises
    :class:`CaseError` where no positive factor makes the fourth moment isotropic."""
    correction = case.material.influence_correction or DEFAULT_CORRECTION
    if correction == "none":
        return 0.0
    m = case.discretization.horizon_factor
    c = isotropy_coefficient(influence, case.dim, m, case.material.partial_volume)
    if c is None:
        raise CaseError(
            "material.influence_correction",
            correction,
            f"needs a lattice whose bonds off the axes can balance the axial ones, which "
            f"horizon_factor {m} does not give (it takes at least sqrt(2) and a positive "
            f"factor on every bond): use none",
        )
    return c


def _lattice(case: Case) -> Lattice:
    """The case's particles: the ``size`` box or the region, with fictitious layers and
    holes, perturbed where ``geometry.perturbation`` asks."""
    d = case.dim
    g = case.geometry
    dx = case.discretization.dx
    for k, side in enumerate(g.fictitious_layers):
        if d == 2 and side in ("back", "front"):
            raise CaseError(
                f"geometry.fictitious_layers[{k}]", side, "back and front are 3D sides"
            )
    holes = []
    for k, h in enumerate(g.holes):
        _check_len(h.center, d, f"geometry.holes[{k}].center")
        if d == 2 and h.axis is not None:
            raise CaseError(f"geometry.holes[{k}].axis", h.axis, "axis is only for 3D cylinders")
        holes.append(Hole(tuple(h.center), h.radius, h.axis))
    extra = {
        "fictitious_sides": tuple(g.fictitious_layers),
        "fictitious_layers": math.ceil(case.discretization.horizon_factor - 1e-9),
        "holes": tuple(holes),
    }
    shape = body_shape(g, d)
    if shape is None:
        _check_len(g.size, d, "geometry.size")
        origin = np.zeros(d) if g.origin is None else np.asarray(g.origin, dtype=float)
        _check_len(origin, d, "geometry.origin")
        try:
            lattice = build_lattice(origin, np.asarray(g.size, dtype=float), dx, **extra)
        except ValueError as exc:
            raise CaseError(
                "discretization.dx",
                dx,
                f"every geometry.size must be a whole number of dx ({exc})",
            ) from None
    else:
        key, value = (
            ("geometry.polygon", g.polygon)
            if g.polygon is not None
            else ("geometry.region", g.region.model_dump(exclude_none=True))
        )
        try:
            lattice = build_region_lattice(shape, dx, **extra)
        except ValueError as exc:
            raise CaseError(key, value, f"the region is empty ({exc})") from None
        if not lattice.physical_mask().any():
            raise CaseError(
                key, value, f"the region, less its holes, holds no lattice site at dx = {dx:g} m"
            )
        for side, mask in lattice.fictitious.items():
            if not mask.any():
                raise CaseError(
                    "geometry.fictitious_layers",
                    side,
                    "the body has no particle in its outermost lattice layer on that side of "
                    "its bounding box, so the layer would be empty",
                )
    if lattice.n == 0 or not lattice.physical_mask().any():
        raise CaseError("geometry.holes", len(g.holes), "the holes remove every particle")
    return perturb(lattice, g.perturbation, g.seed)


def imported_lattice(case: Case, body: ImportedBody) -> Lattice:
    """The particles of a mesh or point file as a :class:`Lattice` with per-particle volumes
    (bounds: their bounding box); raises :class:`CaseError` on keys that need a lattice."""
    g = case.geometry
    m = case.material
    key = "geometry.mesh" if g.mesh is not None else "geometry.points"
    # (key, value, its default, what to do instead)
    needs_lattice = (
        ("geometry.fictitious_layers", g.fictitious_layers, [], "extend the mesh instead"),
        ("geometry.holes", g.holes, [], "cut the holes in the mesh or point file"),
        ("geometry.perturbation", g.perturbation, 0.0, "the file places the particles"),
        ("material.surface_correction", m.surface_correction, "none", "use none"),
    )
    for name, value, default, instead in needs_lattice:
        if value != default:
            raise CaseError(name, value, f"is for lattice bodies; with {key}: {instead}")
    if m.partial_volume == "paper-current":
        raise CaseError(
            "material.partial_volume",
            m.partial_volume,
            f"with {key} use paper-reference (Eq. 21 with each particle's equivalent radius, "
            "on the reference lengths) or none; paper-current is for lattices",
        )
    if m.calibration != "continuum":
        raise CaseError(
            "material.calibration",
            m.calibration,
            f"with {key} use continuum: the lattice calibration is a lattice's sum",
        )
    lower, upper = body.bounds()
    return Lattice(  # copies: the reader keeps its body (perifrac.geometry.files)
        points=body.points.copy(),
        dx=case.discretization.dx,
        lower=lower,
        upper=upper,
        volumes=body.volumes.copy(),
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


def _check_len(values, d: int, key: str) -> None:
    if len(values) != d:
        raise CaseError(
            key, list(values), f"needs {d} components for dimension {'3d' if d == 3 else '2D'}"
        )


def _s0(case: Case, kernel, horizon: float) -> float:
    m = case.material
    src = m.critical_stretch.source
    if src == "none":
        return math.inf
    if src == "calibrated":
        from perifrac.material.toughness import calibrated_factor

        factor = calibrated_factor(case)
        src = "paper"
    else:
        factor = 1.0
    if src == "paper" and case.dim == 3:
        raise CaseError(
            "material.critical_stretch.source",
            src,
            "'paper' (Eq. 13/14) is 2D only; use 'energy', 'strength' or 'value'",
        )
    return (
        critical_stretch(
            src,
            kernel=kernel,
            dimension=case.dimension,
            youngs_modulus=m.youngs_modulus,
            horizon=horizon,
            fracture_energy=m.fracture_energy,
            tensile_strength=m.tensile_strength,
            value=m.critical_stretch.value,
        )
        / factor
    )


def _inside(point: np.ndarray, lower: np.ndarray, upper: np.ndarray, tol: float) -> bool:
    return bool(np.all(point >= lower - tol) and np.all(point <= upper + tol))


def _cracks(case: Case, lattice: Lattice) -> tuple[Crack, ...]:
    d = case.dim
    origin, upper = lattice.lower, lattice.upper
    size = upper - origin
    tol = 1e-9 * float(size.max())  # round-off on points placed on the boundary
    shape = body_shape(case.geometry, d)
    out = []
    for k, c in enumerate(case.geometry.cracks):
        key = f"geometry.cracks[{k}].points"
        if len(c.points) != d:
            raise CaseError(
                key,
                c.points,
                f"needs {d} points ({'segment ends' if d == 2 else 'corners p0, p1, p2'})",
            )
        for p in c.points:
            _check_len(p, d, key)
            if not _inside(np.asarray(p), origin, upper, tol) or (
                shape is not None and not shape.contains(np.asarray([p], dtype=float), tol)[0]
            ):
                raise CaseError(key, c.points, "every point must lie in the body")
        pts = np.asarray(c.points)
        if d == 2 and np.allclose(pts[0], pts[1]):
            raise CaseError(key, c.points, "the segment has zero length")
        if d == 3 and np.linalg.norm(np.cross(pts[1] - pts[0], pts[2] - pts[0])) == 0.0:
            raise CaseError(key, c.points, "the corners must span a plane")
        out.append(Crack(tuple(tuple(p) for p in c.points)))
    return tuple(out)


def _sets(case: Case, lattice: Lattice, groups: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The named sets: ``all``, the ``groups`` a mesh or point file names, then the case's
    own ``sets``."""
    sets = {"all": np.ones(lattice.n, dtype=bool)}
    sets.update(groups)
    for name, spec in case.sets.items():
        key = f"sets.{name}"
        if name == "all":
            raise CaseError(key, name, "'all' is built in")
        if name in groups:
            source = "geometry.mesh" if case.geometry.mesh is not None else "geometry.points"
            raise CaseError(key, name, f"{source} names this set already; pick another name")
        mask = _select(spec, lattice, key, groups)
        if not mask.any():
            raise CaseError(
                key, spec.model_dump(exclude_defaults=True), "the set selects no particle"
            )
        sets[name] = mask
    return sets


def _select(spec, lattice: Lattice, key: str, groups: dict[str, np.ndarray]) -> np.ndarray:
    """The mask (n,) of one set spec (:class:`perifrac.schema.SetSpec`), members of its
    operations included; ``groups`` are the sets a mesh or point file names; errors name
    ``key`` and the path below it."""
    d = lattice.dim
    kind = spec.key()
    if kind in ("union", "intersection", "difference"):
        masks = [
            _select(s, lattice, f"{key}.{kind}[{k}]", groups)
            for k, s in enumerate(getattr(spec, kind))
        ]
        if kind == "union":
            return np.logical_or.reduce(masks)
        if kind == "intersection":
            return np.logical_and.reduce(masks)
        return masks[0] & ~np.logical_or.reduce(masks[1:])
    if kind == "box":
        _check_len(spec.box.lower, d, f"{key}.box.lower")
        _check_len(spec.box.upper, d, f"{key}.box.upper")
        return select_box(lattice, np.asarray(spec.box.lower), np.asarray(spec.box.upper))
    if kind == "boundary":
        if d == 2 and spec.boundary in ("back", "front"):
            raise CaseError(f"{key}.boundary", spec.boundary, "back and front are 3D sides")
        return select_boundary(lattice, spec.boundary, spec.layers)
    if kind == "near":
        _check_len(spec.near.point, d, f"{key}.near.point")
        return select_sphere(lattice, np.asarray(spec.near.point), spec.near.radius)
    if kind == "region":
        shape = region_from_spec(spec.region, d, f"{key}.region")
        return shape.contains(lattice.points, BOUNDARY_TOLERANCE * lattice.dx)
    if kind == "group":
        if spec.group not in groups:
            raise CaseError(
                f"{key}.group",
                spec.group,
                f"must name a set of geometry.mesh or geometry.points: {sorted(groups) or 'none'}",
            )
        return groups[spec.group]
    if kind == "segment":
        pts = spec.segment.points
        if len(pts) != 2:
            raise CaseError(f"{key}.segment.points", pts, "needs the 2 end points of a segment")
        for p in pts:
            _check_len(p, d, f"{key}.segment.points")
        return select_segment(lattice, np.asarray(pts, dtype=float), spec.segment.distance)
    if spec.fictitious not in lattice.fictitious:
        raise CaseError(
            f"{key}.fictitious",
            spec.fictitious,
            f"must be a side in geometry.fictitious_layers {sorted(lattice.fictitious)}",
        )
    return lattice.fictitious[spec.fictitious]


def _probes(case: Case, lattice: Lattice) -> dict[str, np.ndarray]:
    out = {}
    for k, p in enumerate(case.probes):
        if p.name in out:
            raise CaseError(f"probes[{k}].name", p.name, "probe names must be unique")
        key = f"probes[{k}].point"
        _check_len(p.point, lattice.dim, key)
        point = np.asarray(p.point, dtype=float)
        if not _inside(point, lattice.lower, lattice.upper, 1e-9 * lattice.dx):
            raise CaseError(
                key,
                p.point,
                f"must lie in the body {lattice.lower.tolist()} to {lattice.upper.tolist()}",
            )
        idx = nearest_particles(lattice, point)
        if np.linalg.norm(lattice.points[idx[0]] - point) > lattice.dx:
            raise CaseError(
                key, p.point, "must lie in the body, within dx of a particle (not in a hole)"
            )
        out[p.name] = idx
    return out
