"""Writers for a run directory: ``summary.json``, ``history.csv``, ``vtk/*.vtu`` + ``.pvd``
(and, in a parallel run, a ``.pvtu`` per frame that ties each rank's ``.vtu`` piece together).

VTK files go through meshio as unstructured grids of vertex cells; the ``.pvd`` collection
that ties them into a time series is a few lines of XML that ParaView reads.

Every file is written atomically and never through a symlink (:mod:`perifrac.output.rundir`):
a failed write raises :class:`perifrac.errors.OutputError` and leaves the old file as it was.
"""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

import numpy as np

from perifrac.output.rundir import write_file, write_text, write_via_path


def jsonable(value, finite_only: bool = True):
    """Plain Python types for JSON; non-finite floats become None when ``finite_only``
    (``summary.json``), and stay as they are otherwise (Python's JSON writes NaN, Infinity)."""
    if isinstance(value, dict):
        return {k: jsonable(v, finite_only) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v, finite_only) for v in value]
    if isinstance(value, (np.floating, float)):
        v = float(value)
        return v if math.isfinite(v) or not finite_only else None
    if isinstance(value, (np.integer, np.bool_)):
        return value.item()
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist(), finite_only)
    return value


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to a temporary file created exclusively beside ``path``, then rename it
    into place (a symlink at ``path`` is refused)."""
    write_text(path, text)


def write_summary(path: Path, summary: dict) -> None:
    """``summary.json``; non-finite numbers become null."""
    write_atomic(path, json.dumps(jsonable(summary), indent=2) + "\n")


def write_history(path: Path, rows: list[dict]) -> None:
    """``history.csv``: one row per sample, columns from the first row."""
    if not rows:
        return
    data = history_bytes(rows, list(rows[0]))
    write_file(path, lambda f: f.write(data))


def history_bytes(rows: list[dict], fields: list[str], header: bool = True) -> bytes:
    """``rows`` as lines of ``history.csv`` (UTF-8), with its header line of ``fields`` first
    where ``header``: the bytes :func:`write_history` writes, so that appending the lines of
    later rows gives the file of all of them. A float is written as its ``repr`` (read back
    to the same bits), an int as digits, None as an empty field."""
    f = io.StringIO(newline="")
    w = csv.DictWriter(f, fieldnames=fields)
    if header:
        w.writeheader()
    for row in rows:
        w.writerow({k: _fmt(row.get(k)) for k in fields})
    return f.getvalue().encode()


def _fmt(v):
    if isinstance(v, (float, np.floating)):
        return repr(float(v))
    return v


def write_vtu(path: Path, points: np.ndarray, point_data: dict[str, np.ndarray]) -> None:
    """One frame as a ``.vtu`` of vertex cells; 2D points are padded with z = 0.

    Parameters
    ----------
    points
        Positions, shape (n, d), m.
    point_data
        Fields, each shape (n,) or (n, k).
    """
    import meshio

    n, d = points.shape
    pts = np.zeros((n, 3))
    pts[:, :d] = points
    data = {}
    for name, arr in point_data.items():
        arr = np.asarray(arr, dtype=float)
        if arr.ndim == 2 and arr.shape[1] == 2:  # vectors get z = 0 for ParaView's glyphs
            arr = np.column_stack([arr, np.zeros(n)])
        data[name] = arr
    cells = [("vertex", np.arange(n, dtype=np.int64).reshape(-1, 1))]
    mesh = meshio.Mesh(pts, cells, point_data=data)
    write_via_path(path, lambda tmp: meshio.write(tmp, mesh, file_format="vtu", binary=True))


def write_pvtu(path: Path, pieces: list[str], point_data: dict[str, np.ndarray]) -> None:
    """A ParaView parallel unstructured grid: the ``.vtu`` pieces (paths relative to
    ``path``'s folder) and the point arrays they hold, as :func:`write_vtu` writes them.

    Parameters
    ----------
    point_data
        One piece's fields (only their names and component counts are used).
    """
    lines = [
        '<?xml version="1.0"?>',
        '<VTKFile type="PUnstructuredGrid" version="0.1" byte_order="LittleEndian">',
        '  <PUnstructuredGrid GhostLevel="0">',
        "    <PPointData>",
    ]
    for name, arr in point_data.items():
        arr = np.asarray(arr)
        comps = 1 if arr.ndim == 1 else (3 if arr.shape[1] == 2 else arr.shape[1])
        lines.append(
            f'      <PDataArray type="Float64" Name="{name}" NumberOfComponents="{comps}"/>'
        )
    lines += [
        "    </PPointData>",
        "    <PPoints>",
        '      <PDataArray type="Float64" NumberOfComponents="3"/>',
        "    </PPoints>",
    ]
    lines += [f'    <Piece Source="{p}"/>' for p in pieces]
    lines += ["  </PUnstructuredGrid>", "</VTKFile>", ""]
    write_atomic(path, "\n".join(lines))


def write_pvd(path: Path, frames: list[tuple[float, str]]) -> None:
    """A ParaView collection of (time, relative .vtu path)."""
    lines = [
        '<?xml version="1.0"?>',
        '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
        "  <Collection>",
    ]
    for t, name in frames:
        lines.append(f'    <DataSet timestep="{t:.9g}" group="" part="0" file="{name}"/>')
    lines += ["  </Collection>", "</VTKFile>", ""]
    write_atomic(path, "\n".join(lines))
