"""Which file a case's body is read from, and the reading, kept per file.

:func:`read_body` picks the reader (:mod:`perifrac.geometry.mesh`,
:mod:`perifrac.geometry.points`) for a case's ``geometry`` and keeps the last bodies it read,
so that the size estimate, the build and the figures read a file once.
"""

from __future__ import annotations

import os
from functools import lru_cache

from perifrac.geometry.imported import ImportedBody
from perifrac.geometry.mesh import read_mesh
from perifrac.geometry.points import read_points


def source(geometry) -> tuple[str, str] | None:
    """(key, path) of the file a case's geometry names, or None for a lattice body."""
    if getattr(geometry, "mesh", None) is not None:
        return "geometry.mesh", geometry.mesh
    if getattr(geometry, "points", None) is not None:
        return "geometry.points", geometry.points
    return None


def read_body(geometry, dim: int) -> ImportedBody | None:
    """The body a case's geometry (:class:`perifrac.schema.Geometry`) reads from a file, or
    None for a lattice body. Raises :class:`~perifrac.errors.CaseError` naming the key."""
    found = source(geometry)
    if found is None:
        return None
    key, path = found
    try:
        stamp = os.stat(path).st_mtime_ns
    except OSError:
        stamp = None  # the reader names the problem
    return _read(key, path, dim, geometry.thickness if dim == 2 else 1.0, stamp)


@lru_cache(maxsize=4)
def _read(key: str, path: str, dim: int, thickness: float, stamp) -> ImportedBody:
    """:func:`read_body`'s reading, kept per (file, modification time)."""
    if key == "geometry.mesh":
        return read_mesh(path, dim, thickness)
    return read_points(path, dim, thickness)
