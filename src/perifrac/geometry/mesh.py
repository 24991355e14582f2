"""Particles from a mesh: any file meshio reads (Gmsh .msh, Exodus, VTK / VTU, Abaqus .inp).

Each cell of the body's dimension (triangles and quadrilaterals in 2D; tetrahedra,
hexahedra, wedges and pyramids in 3D; higher-order cells by their corner nodes) becomes one
particle at its centroid, with its area times the thickness (2D) or its volume (3D). Lower-
dimensional cells (lines, boundary faces, vertices) make no particles; they only carry
physical groups.

Named sets:
- ``block_<k>``: the particles of the k-th cell block of the body's dimension (0-based);
- every physical group (Gmsh's ``$PhysicalNames``) and every named cell set (Abaqus
  ``*Elset``, meshio's ``cell_sets``): a group of body cells holds their particles; a group
  of lower-dimensional cells (a boundary line or face, a vertex) holds the particles of the
  body cells that contain all the nodes of one of its cells.
"""

from __future__ import annotations

import contextlib
import io
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from perifrac.errors import CaseError
from perifrac.geometry.imported import ImportedBody, check_particles

#: topological dimension of each corner-node cell type meshio names, and how many corner
#: nodes it has (a quadratic cell's first nodes are its corners in meshio's VTK ordering)
CELL_DIM = {
    "vertex": (0, 1),
    "line": (1, 2),
    "line3": (1, 2),
    "triangle": (2, 3),
    "triangle6": (2, 3),
    "triangle7": (2, 3),
    "quad": (2, 4),
    "quad8": (2, 4),
    "quad9": (2, 4),
    "tetra": (3, 4),
    "tetra10": (3, 4),
    "hexahedron": (3, 8),
    "hexahedron20": (3, 8),
    "hexahedron27": (3, 8),
    "wedge": (3, 6),
    "wedge15": (3, 6),
    "pyramid": (3, 5),
    "pyramid13": (3, 5),
}

#: the faces of each 3D corner cell, VTK node ordering (VTK file formats, cell types 10,
#: 12, 13, 14), each listed counter-clockwise seen from outside
FACES = {
    4: [(0, 2, 1), (0, 1, 3), (1, 2, 3), (0, 3, 2)],
    8: [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)],
    6: [(0, 1, 2), (3, 5, 4), (0, 3, 4, 1), (1, 4, 5, 2), (2, 5, 3, 0)],
    5: [(0, 3, 2, 1), (0, 1, 4), (1, 2, 4), (2, 3, 4), (3, 0, 4)],
}

#: a cell whose area or volume is below this fraction of the mean cell's is degenerate: the
#: shoelace and tetrahedron sums of a sound cell carry round-off of about 1e-16 relative to
#: the mesh's extent squared (cubed), far below this even for cells 1e-3 of the extent
DEGENERATE = 1e-9

#: a 2D body's nodes must lie in one plane z = const to within this fraction of the mesh's
#: in-plane extent: the reader drops z, so a tilted mesh would get its projected areas.
#: A plane z = const is exact in any float format (every node holds the same z); 1e-6 leaves
#: room for a plane written in single precision (float32 round-off 6e-8 of the extent)
PLANAR = 1e-6
#: body cells per block of the cell-overlap product (_check_overlap): 16384 cells of at
#: most about 100 node-sharing neighbours (a tetrahedral mesh's) keep the sparse product
#: below 2e6 entries (tens of MB)
OVERLAP_CHUNK = 16384


def _cell_measures(points: np.ndarray, cells: np.ndarray, dim: int):
    """Centroids (k, dim) m and signed areas (2D, m^2; positive counter-clockwise) or
    volumes (3D, m^3; positive for VTK's node order), shape (k,), of corner cells ``cells``
    (k, corners) over nodes ``points`` (N, dim).

    2D: the polygon's shoelace area and area centroid. 3D: the cell cut into tetrahedra
    from its node mean to every face's fan triangles; volume and centroid are their sums.
    """
    if dim == 2:
        x = points[cells, 0]
        y = points[cells, 1]
        x1 = np.roll(x, -1, axis=1)
        y1 = np.roll(y, -1, axis=1)
        cross = x * y1 - x1 * y
        signed = 0.5 * cross.sum(axis=1)
        safe = np.where(signed == 0.0, 1.0, signed)
        cx = ((x + x1) * cross).sum(axis=1) / (6.0 * safe)
        cy = ((y + y1) * cross).sum(axis=1) / (6.0 * safe)
        centroid = np.stack([cx, cy], axis=1)
        centroid[signed == 0.0] = points[cells[signed == 0.0]].mean(axis=1)
        return centroid, signed
    corners = cells.shape[1]
    nodes = points[cells]  # (k, corners, 3)
    apex = nodes.mean(axis=1)
    volume = np.zeros(cells.shape[0])
    moment = np.zeros((cells.shape[0], 3))
    for face in FACES[corners]:
        for t in range(1, len(face) - 1):
            a, b, c = nodes[:, face[0]], nodes[:, face[t]], nodes[:, face[t + 1]]
            v = np.einsum("ij,ij->i", a - apex, np.cross(b - apex, c - apex)) / 6.0
            volume += v
            moment += v[:, None] * (a + b + c + apex) / 4.0
    safe = np.where(volume == 0.0, 1.0, volume)
    centroid = np.where((volume == 0.0)[:, None], apex, moment / safe[:, None])
    return centroid, volume


#: the largest coordinate a mesh node may have, m: a cell's measure and centroid take
#: products of three coordinates, which stay below float64's 1.8e308 up to this (a specimen
#: is many orders of magnitude smaller; a larger value is a corrupt file)
MAX_COORDINATE = 1e100


def _check_coordinates(nodes: np.ndarray, path: str) -> None:
    """Refuse a cell node whose coordinates are not finite or beyond :data:`MAX_COORDINATE`."""
    bad = ~np.all(np.isfinite(nodes) & (np.abs(nodes) <= MAX_COORDINATE), axis=1)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise CaseError(
            "geometry.mesh",
            path,
            f"a node of its cells has coordinates {nodes[k].tolist()}; they must be finite "
            f"and within +-{MAX_COORDINATE:g} m",
        )


def read_mesh(path: str, dim: int, thickness: float) -> ImportedBody:
    """The particles of the mesh file ``path`` (module docstring).

    Parameters
    ----------
    path
        A file meshio reads; its format is taken from the extension.
    dim
        The case's spatial dimension, 2 or 3.
    thickness
        The 2D thickness t, m (1 in 3D).

    Raises
    ------
    CaseError
        Naming ``geometry.mesh`` where the file is missing or unreadable, a cell names a node
        the file does not have, it holds no cell of the body's dimension, a cell of zero area
        or volume, cells that overlap or whose centroids (nearly) coincide, or, in 2D, nodes
        off one plane z = const.
    """
    key = "geometry.mesh"
    if not Path(path).is_file():
        raise CaseError(key, path, "no such file (a relative path is read from the case file's "
                        "folder)")  # fmt: skip
    try:
        import meshio
    except ImportError:  # pragma: no cover - meshio is a core dependency (VTU frames)
        raise CaseError(key, path, "reading a mesh needs the meshio package") from None
    said = io.StringIO()
    try:
        with contextlib.redirect_stdout(said), contextlib.redirect_stderr(said):
            mesh = meshio.read(path)
    except (Exception, SystemExit) as exc:  # ReadError, KeyError ... by format; meshio exits
        # (SystemExit) when no reader of the extension's formats takes the file
        reason = str(exc).splitlines()[0] if str(exc) and not isinstance(exc, SystemExit) else ""
        reason = reason or " ".join(said.getvalue().split()) or type(exc).__name__
        raise CaseError(key, path, f"meshio cannot read it ({reason})") from None
    nodes = np.asarray(mesh.points, dtype=float)
    if nodes.ndim != 2 or nodes.shape[1] < dim:
        raise CaseError(key, path, f"its points need {dim} coordinates")
    _check_node_indices(mesh, nodes.shape[0], path)
    body_blocks = [k for k, b in enumerate(mesh.cells) if CELL_DIM.get(b.type, (-1,))[0] == dim]
    if not body_blocks:
        types = sorted({b.type for b in mesh.cells})
        raise CaseError(
            key, path, f"holds no {dim}D cells (found {types or 'none'}); a {dim}D body needs "
            + ("triangles or quads" if dim == 2 else "tetra, hexahedra, wedges or pyramids"),
        )  # fmt: skip
    used = np.unique(np.concatenate([np.asarray(mesh.cells[k].data).ravel() for k in body_blocks]))
    _check_coordinates(nodes[used], path)
    if dim == 2 and nodes.shape[1] > 2:
        _check_planar(nodes[used], path)
    nodes = nodes[:, :dim]
    centroids, measures, corner_rows, labels, first = [], [], [], [], {}
    start = 0
    for k in body_blocks:
        block = mesh.cells[k]
        corners = np.asarray(block.data)[:, : CELL_DIM[block.type][1]]
        c, m = _cell_measures(nodes, corners, dim)
        centroids.append(c)
        measures.append(m)
        corner_rows.append(corners)
        labels.append((k, block.type, start))
        first[k] = start
        start += m.size

    def label(i: int) -> str:
        """Body cell i as the file numbers it: its cell block and its index there."""
        k, kind, begin = next(entry for entry in reversed(labels) if entry[2] <= i)
        return f"cell {i - begin} of cell block {k} ({kind})"

    points = np.ascontiguousarray(np.concatenate(centroids))
    signed = np.concatenate(measures)
    measure = np.abs(signed)
    small = measure <= DEGENERATE * measure.mean()
    if small.any():
        i = int(np.flatnonzero(small)[0])
        raise CaseError(
            key,
            path,
            f"{int(small.sum())} cells have zero {'area' if dim == 2 else 'volume'} (the first "
            f"is body cell {i}, at {points[i].round(12).tolist()}); every cell needs a positive "
            "one",
        )
    _check_overlap(corner_rows, signed, nodes.shape[0], dim, path, label)
    volumes = measure * thickness if dim == 2 else measure
    check_particles(points, volumes, dim, thickness, key, path, label, volumes_given=False)
    sets = {f"block_{j}": _block_mask(first, k, mesh, start) for j, k in enumerate(body_blocks)}
    for name, per_block in _groups(mesh).items():
        mask = _group_mask(mesh, per_block, first, start, dim)
        if mask.any():
            sets[name] = mask
    extent = (nodes[used].min(axis=0), nodes[used].max(axis=0))
    return ImportedBody(points=points, volumes=volumes, sets=sets, extent=extent)


def _check_node_indices(mesh, n_nodes: int, path: str) -> None:
    """Every cell's node indices must lie in 0 .. n_nodes - 1: meshio reads a VTU's
    connectivity as it stands, so an index past the last node would fail deep inside the
    reader and a negative one would wrap to a node from the end."""
    for k, block in enumerate(mesh.cells):
        data = np.asarray(block.data)
        if block.type not in CELL_DIM or data.size == 0:  # a type the reader never reads
            continue
        bad = (data < 0) | (data >= n_nodes)
        if bad.any():
            c, j = (int(a) for a in np.argwhere(bad)[0])
            raise CaseError(
                "geometry.mesh", path, f"cell {c} of cell block {k} ({block.type}) names node "
                f"{int(data[c, j])}, but the file's {n_nodes} nodes are numbered 0 to "
                f"{n_nodes - 1} (0-based, as meshio reads them)",
            )  # fmt: skip


def _check_planar(nodes: np.ndarray, path: str) -> None:
    """A 2D body's nodes (k, 3) must lie in one plane z = const (:data:`PLANAR`)."""
    z = nodes[:, 2]
    out = float(z.max() - z.min())
    extent = float(np.max(nodes[:, :2].max(axis=0) - nodes[:, :2].min(axis=0)))
    if out > PLANAR * extent:
        raise CaseError(
            "geometry.mesh", path, f"its cells are not in a plane z = const: z spans {out:.3g} m "
            f"({float(z.min()):.6g} to {float(z.max()):.6g}) over an in-plane extent of "
            f"{extent:.3g} m; a 2D body's mesh must lie in the xy plane (its z would be "
            "dropped and its areas projected)",
        )  # fmt: skip


def _check_overlap(corner_rows, signed: np.ndarray, n_nodes: int, dim: int, path: str, label):
    """Refuse body cells that overlap: a cell whose nodes are all another's (a cell given
    twice, the triangles of a quad beside it, the tetrahedra of a hexahedron), or two cells
    on the same side of a shared edge (2D) or face (3D).

    With each cell's edges taken counter-clockwise (2D) or its faces outward (3D), a mesh
    whose cells do not overlap holds an edge or face at most once in each direction: one
    cell lies on its inner side (left of the edge, behind the face), at most one more on
    the other. The same oriented edge or face in two cells puts both on its inner side, so
    they overlap there, and their area or mass would be counted twice.

    Parameters
    ----------
    corner_rows
        Per body cell block, its cells' corner nodes, shape (k, corners).
    signed
        Signed area or volume of every body cell (:func:`_cell_measures`), shape (n,).
    label
        Body cell index -> how the message names it.
    """
    key = "geometry.mesh"
    rows = np.repeat(
        np.arange(signed.size),
        np.concatenate([np.full(c.shape[0], c.shape[1]) for c in corner_rows]),
    )
    cols = np.concatenate([c.ravel() for c in corner_rows])
    incidence = sp.csr_matrix((np.ones(rows.size), (rows, cols)), shape=(signed.size, n_nodes))
    incidence.sum_duplicates()
    incidence.data[:] = 1.0  # a node listed twice (a collapsed cell) counts once
    size = np.diff(incidence.indptr)
    for lo in range(0, signed.size, OVERLAP_CHUNK):
        shared = (incidence[lo : lo + OVERLAP_CHUNK] @ incidence.T).tocoo()
        i = shared.row + lo
        within = (i != shared.col) & (shared.data == size[i])
        if within.any():
            a, b = int(i[within][0]), int(shared.col[within][0])
            how = (
                "have the same nodes (a cell given twice)"
                if size[a] == size[b]
                else "overlap: every node of the first is one of the second's"
            )
            raise CaseError(
                key, path, f"{label(a)} and {label(b)} {how}; overlapping cells count their "
                f"{'area' if dim == 2 else 'volume'} and mass twice",
            )  # fmt: skip
    facets, owner = _oriented_facets(corner_rows, signed, dim)
    if not owner.size:
        return
    _, first, counts = np.unique(facets, axis=0, return_index=True, return_counts=True)
    if np.any(counts > 1):
        twice = facets[first[counts > 1][0]]
        hits = np.flatnonzero(np.all(facets == twice, axis=1))
        a, b = int(owner[hits[0]]), int(owner[hits[1]])
        what = "edge" if dim == 2 else "face"
        raise CaseError(
            key, path, f"{label(a)} and {label(b)} overlap: both lie on the same side of their "
            f"shared {what} (nodes {[int(v) for v in twice if v >= 0]}); overlapping cells "
            f"count their {'area' if dim == 2 else 'volume'} and mass twice",
        )  # fmt: skip


def _oriented_facets(corner_rows, signed: np.ndarray, dim: int):
    """Every body cell's edges (2D, counter-clockwise) or faces (3D, outward), shape (f, 2)
    or (f, 4), and the body cell of each, shape (f,). A face is rotated to start at its
    smallest node, a triangle padded with -1. Edges and faces that repeat a node (a
    collapsed cell's) are left out: they bound nothing."""
    out, owner = [], []
    start = 0
    for corners in corner_rows:
        k, c = corners.shape
        flip = signed[start : start + k] < 0.0
        cells = np.arange(start, start + k)
        start += k
        if dim == 2:
            ring = np.where(flip[:, None], corners[:, ::-1], corners)
            faces = [np.stack([ring, np.roll(ring, -1, axis=1)], axis=2).reshape(-1, 2)]
            owners = [np.repeat(cells, c)]
        else:
            faces, owners = [], []
            for face in FACES[c]:
                rows = corners[:, list(face)]
                rows = np.where(flip[:, None], rows[:, ::-1], rows)
                width = rows.shape[1]
                turn = (np.argmin(rows, axis=1)[:, None] + np.arange(width)) % width
                rows = np.take_along_axis(rows, turn, axis=1)
                faces.append(np.pad(rows, ((0, 0), (0, 4 - width)), constant_values=-1))
                owners.append(cells)
        for f, o in zip(faces, owners, strict=True):
            ordered = np.sort(f, axis=1)  # a triangle's one pad -1 differs from its nodes
            keep = np.all(ordered[:, 1:] != ordered[:, :-1], axis=1)
            out.append(f[keep])
            owner.append(o[keep])
    return np.concatenate(out).astype(np.int64), np.concatenate(owner)


def _block_mask(first: dict, k: int, mesh, n: int) -> np.ndarray:
    mask = np.zeros(n, dtype=bool)
    mask[first[k] : first[k] + len(mesh.cells[k].data)] = True
    return mask


def _groups(mesh) -> dict[str, dict[int, np.ndarray]]:
    """Per group name, its cells as {block index: cell indices in that block}: Gmsh's
    physical groups (``field_data`` names and the ``gmsh:physical`` cell tags), then the named
    cell sets (meshio's ``cell_sets``)."""
    out: dict[str, dict[int, np.ndarray]] = {}
    tags = mesh.cell_data.get("gmsh:physical")
    if tags is not None:
        for name, (tag, gdim) in ((n, v[:2]) for n, v in mesh.field_data.items()):
            found = {}
            for k, block in enumerate(mesh.cells):
                if CELL_DIM.get(block.type, (-1,))[0] != int(gdim):
                    continue
                hit = np.flatnonzero(np.asarray(tags[k]) == int(tag))
                if hit.size:
                    found[k] = hit
            out[name] = found
    for name, per_block in mesh.cell_sets.items():
        if name.startswith("gmsh:"):
            continue
        out.setdefault(name, {})
        for k, idx in enumerate(per_block):
            idx = np.asarray(idx, dtype=np.int64)
            if idx.size:
                out[name][k] = idx
    return out


def _group_mask(mesh, per_block: dict, first: dict, n: int, dim: int) -> np.ndarray:
    """The particles of one group (module docstring)."""
    mask = np.zeros(n, dtype=bool)
    facets = []
    for k, idx in per_block.items():
        block = mesh.cells[k]
        if k in first:  # cells of the body: their own particles
            mask[first[k] + idx] = True
        else:
            facets.append(np.asarray(block.data)[idx, : CELL_DIM[block.type][1]])
    if not facets:
        return mask
    n_nodes = len(mesh.points)

    def incidence(rows):
        k, c = rows.shape
        return sp.csr_matrix(
            (np.ones(k * c), (np.repeat(np.arange(k), c), rows.ravel())), shape=(k, n_nodes)
        )

    cells = sp.vstack(
        [
            incidence(np.asarray(mesh.cells[k].data)[:, : CELL_DIM[mesh.cells[k].type][1]])
            for k in first
        ]  # fmt: skip
    ).tocsr()
    cells.data[:] = 1.0  # a node listed twice (a collapsed cell) counts once
    for f in facets:
        shared = (incidence(f) @ cells.T).tocoo()  # nodes each facet shares with each cell
        need = np.array([np.unique(r).size for r in f])
        mask[shared.col[shared.data >= need[shared.row]]] = True
    return mask
