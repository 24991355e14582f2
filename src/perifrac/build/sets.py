"""The named particle sets of a case (``sets``): selectors and their operations."""

from __future__ import annotations

import numpy as np

from perifrac.build.lattice import check_len
from perifrac.errors import CaseError
from perifrac.geometry.lattice import (
    BOUNDARY_TOLERANCE,
    Lattice,
)
from perifrac.geometry.regions import (
    select_boundary,
    select_box,
    select_segment,
    select_sphere,
)
from perifrac.geometry.shapes import region_from_spec
from perifrac.schema import Case


def named_sets(
    case: Case, lattice: Lattice, groups: dict[str, np.ndarray]
) -> dict[str, np.ndarray]:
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
        mask = select(spec, lattice, key, groups)
        if not mask.any():
            raise CaseError(
                key, spec.model_dump(exclude_defaults=True), "the set selects no particle"
            )
        sets[name] = mask
    return sets


def select(spec, lattice: Lattice, key: str, groups: dict[str, np.ndarray]) -> np.ndarray:
    """The mask (n,) of one set spec (:class:`perifrac.schema.SetSpec`), members of its
    operations included; ``groups`` are the sets a mesh or point file names; errors name
    ``key`` and the path below it."""
    d = lattice.dim
    kind = spec.key()
    if kind in ("union", "intersection", "difference"):
        masks = [
            select(s, lattice, f"{key}.{kind}[{k}]", groups)
            for k, s in enumerate(getattr(spec, kind))
        ]
        if kind == "union":
            return np.logical_or.reduce(masks)
        if kind == "intersection":
            return np.logical_and.reduce(masks)
        return masks[0] & ~np.logical_or.reduce(masks[1:])
    if kind == "box":
        check_len(spec.box.lower, d, f"{key}.box.lower")
        check_len(spec.box.upper, d, f"{key}.box.upper")
        return select_box(lattice, np.asarray(spec.box.lower), np.asarray(spec.box.upper))
    if kind == "boundary":
        if d == 2 and spec.boundary in ("back", "front"):
            raise CaseError(f"{key}.boundary", spec.boundary, "back and front are 3D sides")
        return select_boundary(lattice, spec.boundary, spec.layers)
    if kind == "near":
        check_len(spec.near.point, d, f"{key}.near.point")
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
            check_len(p, d, f"{key}.segment.points")
        return select_segment(lattice, np.asarray(pts, dtype=float), spec.segment.distance)
    if spec.fictitious not in lattice.fictitious:
        raise CaseError(
            f"{key}.fictitious",
            spec.fictitious,
            f"must be a side in geometry.fictitious_layers {sorted(lattice.fictitious)}",
        )
    return lattice.fictitious[spec.fictitious]
