"""The probes of a case (``probes``): the particles nearest each probe's point."""

from __future__ import annotations

import numpy as np

from perifrac.build.lattice import check_len, inside
from perifrac.errors import CaseError
from perifrac.geometry.lattice import Lattice
from perifrac.geometry.regions import nearest_particles
from perifrac.schema import Case


def case_probes(case: Case, lattice: Lattice) -> dict[str, np.ndarray]:
    out = {}
    for k, p in enumerate(case.probes):
        if p.name in out:
            raise CaseError(f"probes[{k}].name", p.name, "probe names must be unique")
        key = f"probes[{k}].point"
        check_len(p.point, lattice.dim, key)
        point = np.asarray(p.point, dtype=float)
        if not inside(point, lattice.lower, lattice.upper, 1e-9 * lattice.dx):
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
