"""Particles from a text point file, Peridigm's text discretisation.

One particle a line, its columns separated by commas or white space: x, y[, z] (m), volume
(m^3; in 2D the area times the thickness) and an optional integer block id. Lines starting
with ``#`` are comments. A first line of column names (``x y z volume block``, in any order;
``block_id`` for ``block``, as Peridigm's files write it) sets the columns' order; without one
they are in the order above. Each block id ``b`` becomes the set ``block_<b>``.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from perifrac.errors import CaseError
from perifrac.geometry.imported import ImportedBody, check_particles

KEY = "geometry.points"
#: the column names a header line may hold
NAMES = ("x", "y", "z", "volume", "block", "block_id")
_SPLIT = re.compile(r"[,\s]+")
#: a comma with the white space around it: a CSV row's field separator
_COMMA = re.compile(r"\s*,\s*")


def _columns(header: list[str] | None, width: int, dim: int, path: str) -> dict[str, int]:
    """Column index of each of x, y[, z], volume[, block]."""
    coords = ["x", "y", "z"][:dim]
    if header is not None:
        names = ["block" if h == "block_id" else h for h in header]
        twice = sorted({h for h in names if h in NAMES and names.count(h) > 1})
        if twice:
            raise CaseError(
                KEY, path, f"its header {header} names {twice} more than once (block_id is "
                "block); each column may be named once",
            )  # fmt: skip
        missing = [c for c in [*coords, "volume"] if c not in names]
        if missing:
            raise CaseError(
                KEY, path, f"its header {header} lacks {missing}: it needs {coords + ['volume']}"
                " and may name block",
            )  # fmt: skip
        return {c: names.index(c) for c in [*coords, "volume", "block"] if c in names}
    if width not in (dim + 1, dim + 2):
        raise CaseError(
            KEY,
            path,
            f"has {width} columns; a {dim}D file needs {dim + 1} ({', '.join(coords)}, volume) "
            f"or {dim + 2} (and block)",
        )
    out = {c: a for a, c in enumerate(coords)}
    out["volume"] = dim
    if width == dim + 2:
        out["block"] = dim + 1
    return out


def read_points(path: str, dim: int, thickness: float = 1.0) -> ImportedBody:
    """The particles of the point file ``path`` (module docstring); ``thickness``: the 2D
    thickness t, m (1 in 3D), which the volumes hold.

    Raises
    ------
    CaseError
        Naming ``geometry.points`` where the file is missing or unreadable, its header names
        a column twice, a row has the wrong number of columns, an empty field (two commas)
        or a value that is not a number, a value is NaN or infinite, a volume is not positive
        or out of proportion to the spacing, two particles (nearly) coincide, a block id is
        not an integer, or a 2D file's z column is not constant
        (:func:`perifrac.geometry.imported.check_particles`).
    """
    if not Path(path).is_file():
        raise CaseError(KEY, path, "no such file (a relative path is read from the case file's "
                        "folder)")  # fmt: skip
    try:
        lines = Path(path).read_text().splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise CaseError(KEY, path, f"cannot be read as text ({exc})") from None
    rows = [(k + 1, ln.strip()) for k, ln in enumerate(lines)]
    rows = [(k, ln) for k, ln in rows if ln and not ln.startswith("#")]
    for line, text in rows:
        if "," in text and "" in _COMMA.split(text):  # a field left out would shift the rest
            raise CaseError(
                KEY, path, f"line {line} has an empty field ({text[:60]!r}); every column needs "
                "a value",
            )  # fmt: skip
    header = None
    if lines and lines[0].lstrip().startswith("#"):  # Peridigm: "# x y z block_id volume"
        words = _SPLIT.split(lines[0].lstrip("# \t").strip().lower())
        if "volume" in words:
            header = words
    if rows and header is None and set(_SPLIT.split(rows[0][1].lower())) & set(NAMES):
        header = _SPLIT.split(rows[0][1].lower())
        rows = rows[1:]
    if not rows:
        raise CaseError(KEY, path, "holds no particle rows")
    table = [_SPLIT.split(ln) for _, ln in rows]
    width = len(table[0])
    cols = _columns(header, width, dim, path)
    need = len(header) if header is not None else width
    try:
        values = np.empty((len(table), need))
        for r, (row, (line, _)) in enumerate(zip(table, rows, strict=True)):
            if len(row) != need:
                raise CaseError(
                    KEY, path, f"line {line} has {len(row)} columns, the file's rows {need}"
                )
            values[r] = [float(v) for v in row]
    except ValueError as exc:
        if isinstance(exc, CaseError):
            raise
        raise CaseError(KEY, path, f"line {line} holds a value that is not a number "
                        f"({exc})") from None  # fmt: skip
    bad = ~np.isfinite(values).all(axis=1)
    if bad.any():
        line = rows[int(np.flatnonzero(bad)[0])][0]
        raise CaseError(KEY, path, f"line {line} holds NaN or an infinite value; every value "
                        "must be finite")  # fmt: skip
    volumes = values[:, cols["volume"]]
    if np.any(volumes <= 0.0):
        r = int(np.flatnonzero(volumes <= 0.0)[0])
        raise CaseError(
            KEY, path, f"line {rows[r][0]} has volume {volumes[r]:g}; every volume must be "
            "positive (m^3)",
        )  # fmt: skip
    points = np.ascontiguousarray(values[:, [cols[c] for c in "xyz"[:dim]]])
    if dim == 2 and header is not None and "z" in header:
        z = values[:, header.index("z")]
        if np.any(z != z[0]):
            r = int(np.flatnonzero(z != z[0])[0])
            raise CaseError(
                KEY, path, f"line {rows[r][0]} has z = {z[r]:g}, line {rows[0][0]} z = {z[0]:g}; "
                "a 2D body's points must lie in one plane z = const (z is dropped)",
            )  # fmt: skip
    volumes = np.ascontiguousarray(volumes)
    check_particles(
        points, volumes, dim, thickness, KEY, path, lambda i: f"line {rows[i][0]}",
        volumes_given=True,
    )  # fmt: skip
    sets = {}
    if "block" in cols:
        block = values[:, cols["block"]]
        if np.any(block != np.round(block)):
            r = int(np.flatnonzero(block != np.round(block))[0])
            raise CaseError(KEY, path, f"line {rows[r][0]} has block id {block[r]:g}; block "
                            "ids are integers")  # fmt: skip
        for b in np.unique(block).astype(np.int64):
            sets[f"block_{b}"] = block == b
    return ImportedBody(points=points, volumes=volumes, sets=sets)
