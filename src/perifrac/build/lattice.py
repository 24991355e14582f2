"""The particles of a case: a lattice of its box or region (fictitious layers, holes, a
perturbation), or those of a mesh or point file, and the checks of their keys."""

from __future__ import annotations

import math

import numpy as np

from perifrac.bonds.search import isolated
from perifrac.build.registry import material_factory
from perifrac.errors import CaseError
from perifrac.geometry.imported import ImportedBody, spacing
from perifrac.geometry.lattice import (
    Hole,
    Lattice,
    build_lattice,
    build_region_lattice,
    perturb,
)
from perifrac.geometry.shapes import body_shape
from perifrac.schema import Case


def case_lattice(case: Case) -> Lattice:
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
        check_len(h.center, d, f"geometry.holes[{k}].center")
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
        check_len(g.size, d, "geometry.size")
        origin = np.zeros(d) if g.origin is None else np.asarray(g.origin, dtype=float)
        check_len(origin, d, "geometry.origin")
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
    if lattice.n == 1:  # no bond: Model.stable_dt would divide by zero
        key, value = ("geometry.size", g.size) if shape is None else (key, value)
        raise CaseError(key, value, f"holds one particle at dx = {dx:g} m; a body needs two "
                        "within the horizon to have a bond")  # fmt: skip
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
    material_factory(m).check_off_lattice(case, key)
    lower, upper = body.bounds()
    return Lattice(  # copies: the reader keeps its body (perifrac.geometry.files)
        points=body.points.copy(),
        dx=case.discretization.dx,
        lower=lower,
        upper=upper,
        volumes=body.volumes.copy(),
    )


def check_bonded(case: Case, body: ImportedBody) -> None:
    """Refuse a file's body in which no particle has a bond (particles farther apart than
    the horizon): it could carry nothing, and its stable time step would divide by zero."""
    alone = isolated(body.points, case.discretization.horizon_factor * case.discretization.dx)
    if alone.all():
        g = case.geometry
        key, value = (
            ("geometry.mesh", g.mesh) if g.mesh is not None else ("geometry.points", g.points)
        )
        raise CaseError(key, value, _bond_less(case, body, alone))


def _bond_less(case: Case, body: ImportedBody, alone: np.ndarray) -> str:
    """Why the particles ``alone`` (shape (n,), bool) of a file's body have no bond."""
    horizon = case.discretization.horizon_factor * case.discretization.dx
    if body.n == 1:
        return "the body has no bond: it holds one particle; a body needs two within the horizon"
    if alone.all():
        gap = f"{spacing(body.points)[0]:.3g} m"
        return (
            f"the body has no bond: no two of its {body.n} particles lie within the horizon "
            f"delta = {horizon:.3g} m (horizon_factor * dx; the closest pair's distance: {gap}); "
            "give discretization.dx the file's spacing"
        )
    first = int(np.flatnonzero(alone)[0])
    where = np.round(body.points[first], 12).tolist()
    return (
        f"{int(alone.sum())} of its {body.n} particles have no other within the horizon delta "
        f"= {horizon:.3g} m, so no bond holds them (the first: particle {first} at {where})"
    )


def imported_doubts(case: Case) -> list[str]:
    """The warning line for a file's body where some particles (not all: that is refused)
    have no bond; none for a lattice body or a file that cannot be read (the build names
    that)."""
    from perifrac.geometry.files import read_body, source

    found = source(case.geometry)
    if found is None:
        return []
    try:
        body = read_body(case.geometry, case.dim)
    except CaseError:
        return []
    alone = isolated(body.points, case.discretization.horizon_factor * case.discretization.dx)
    if not alone.any() or alone.all():
        return []
    key, path = found
    return [f"{key}: got {path!r}; {_bond_less(case, body, alone)}: they take no load"]


def check_len(values, d: int, key: str) -> None:
    if len(values) != d:
        raise CaseError(
            key, list(values), f"needs {d} components for dimension {'3d' if d == 3 else '2D'}"
        )


def inside(point: np.ndarray, lower: np.ndarray, upper: np.ndarray, tol: float) -> bool:
    return bool(np.all(point >= lower - tol) and np.all(point <= upper + tol))
