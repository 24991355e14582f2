"""Crack paths as data: the cracks of a damage field as polylines, their lengths, tips and
directions, written as ``crack_path.csv`` and ``crack_path.vtu``.

A particle is cracked when its damage (the fraction of its bonds broken, paper Eq. 5) reaches
a threshold, :data:`CRACK_DAMAGE` = 0.35 by default. Why 0.35: with a uniform bond weighting,
a particle at distance d from a long straight cut loses the bonds whose far end lies beyond
the cut, a circular segment of its horizon disc, so its damage is
(arccos h - h sqrt(1 - h^2)) / pi with h = d / horizon. A particle on the cut (d = 0) loses
half its bonds (damage 0.5). For the horizon of 3 dx, the particles either side of a cut that
runs between two rows (d = dx / 2) have damage 0.39, and the next rows out (d = 1.5 dx) 0.19.
A threshold of 0.35 (reached at d = 0.7 dx) keeps the one or two rows that the cut passes
between and drops the partly damaged rows beside them, so a crack is a band one or two
particles thick. Bonds cut by a pre-crack are never made (bond search), so a notch carries no
damage and is not part of a measured crack. The same threshold draws the crack line of
``damage.png``. A threshold of 0.5 keeps only particles on a crack's line or where cracks
cross (a clean straight cut between two rows has none); 0.25 (d = 1.2 dx) widens the band.

How a path is read (:func:`extract`):

1. The cracked particles are clustered: two are linked when closer than ``LINK_FACTOR``
   spacings (diagonal neighbours at sqrt(2) dx are, particles two spacings apart are not).
   Each cluster is one crack.
2. A cluster's links make a graph (edge lengths the particles' distances); distances along
   it are geodesic, the shortest way through the band of cracked particles. The crack's main
   path is the shortest path from its root to the particle geodesically farthest from it.
   The root is the particle nearest the crack's start point where one lies within a horizon
   of it (a notch tip, or ``--from``), else the end of the cluster's longest geodesic nearer
   the start; with no start, the end of the longest geodesic with the smaller x (then y).
3. Branches: the particle geodesically farthest from the paths found so far starts a new
   path back to them (the shortest one), while that is more than ``BRANCH_MIN`` horizons: a
   branched crack gives several polylines, and the band's width (a few dx, under a horizon)
   gives none.
4. Each cracked particle of the cluster belongs to the path whose particle is nearest;
   each path is smoothed into the centre line of its band: at stations one spacing apart
   along it, the mean of its particles within half a horizon of the station along the path
   (the window shrinks at the ends, so that the end points stay the band's ends).
5. Distances run along the smoothed polyline from the crack's start; a branch's start from
   where it leaves its parent. Cracks whose main path is shorter than a horizon are left
   out (specks), and the cracks are ordered by length, longest first.

In 3D the paths are those of the crack's trace on the body's mid-plane normal to z (the layer
of particles nearest it: the slice ``damage.png`` shows first), the polylines' z that plane's;
the centre line of a crack surface that is not a through crack in a plate is not sought.

Directions (:func:`direction`) are angles in degrees from +x, counter-clockwise positive, in
(-180, 180], in the xy plane. The local direction at a distance s along a path is the
principal axis of the path's cracked particles within a fitting radius of its point at s,
oriented along the path; the secant direction is that of the chord from the path's start to
its point at s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from scipy.spatial import cKDTree

from perifrac.geometry.crack_trace import CRACK_DAMAGE, LINK_FACTOR, clusters, cracked

#: a branch is a path at least this many horizons long from the paths found before it: the
#: band of a crack is one to three spacings wide at the thresholds used (0.25 to 0.5, module
#: docstring), under one horizon (3 dx), so its width makes no branch
BRANCH_MIN = 2.0
#: at most this many polylines per crack (a ragged damage zone is not a tree of cracks)
MAX_BRANCHES = 16
#: the smoothing window along a path, in horizons (its full width)
WINDOW = 1.0
#: the thresholds and the fitting radii (in horizons) of the sensitivity table
#: (``perifrac crack``): the threshold's band 0.25 to 0.5 (module docstring) and radii of one
#: to three horizons
THRESHOLDS = (0.25, 0.35, 0.5)
RADII = (1.0, 2.0, 3.0)
#: points of a smoothed polyline closer than this many spacings are merged (round-off of
#: equal means)
MERGE = 1e-9
#: the file names of a run's crack paths
CSV_NAME = "crack_path.csv"
VTK_NAME = "crack_path.vtu"


#: a damage-weighted resultant shorter than this fraction of the total weight has no direction
#: (the unit vectors cancel); far above double round-off (1e-16), far below any real crack
RESULTANT_TOLERANCE = 1e-9


def crack_angle(
    points: np.ndarray,
    damage: np.ndarray,
    tip: np.ndarray,
    r_min: float,
    r_max: float,
    threshold: float = CRACK_DAMAGE,
) -> float | None:
    """Direction of the crack seen from a tip, in degrees.

    The cracked particles p in the annulus r_min <= |p - tip| <= r_max each contribute the unit
    vector (p - tip) / |p - tip|, weighted by their damage; the angle is that of the mean
    vector, from +x, counter-clockwise positive, in (-180, 180]. A particle exactly at the tip
    has no direction and is left out. Used for the mode I crack angle (0 deg) and the mode II
    kink angle (-70.5 deg, paper Eq. 31).

    Parameters
    ----------
    points
        Particle positions, shape (n, 2), m.
    damage
        Damage, shape (n,).
    tip
        Crack or notch tip, shape (2,), m.
    r_min, r_max
        Inner and outer radius of the annulus, m.
    threshold
        Damage at which a particle counts as cracked.

    Returns
    -------
    float or None
        The angle, deg; None when no cracked particle lies in the annulus or their unit
        vectors cancel.
    """
    rel = np.asarray(points, dtype=float) - np.asarray(tip, dtype=float)
    r = np.hypot(rel[:, 0], rel[:, 1])
    keep = cracked(damage, threshold) & (r >= r_min) & (r <= r_max) & (r > 0.0)
    if not keep.any():
        return None
    w = np.asarray(damage, dtype=float)[keep]
    resultant = (w[:, None] * rel[keep] / r[keep, None]).sum(axis=0)
    if np.hypot(*resultant) <= RESULTANT_TOLERANCE * w.sum():
        return None
    return _degrees(resultant)


def _degrees(v: np.ndarray) -> float:
    """Angle of the 2D vector ``v`` from +x, deg, in (-180, 180]."""
    angle = math.degrees(math.atan2(v[1], v[0]))
    return 180.0 if angle == -180.0 else angle


# -- paths ------------------------------------------------------------------------------------
@dataclass
class Polyline:
    """One polyline of a crack.

    Attributes
    ----------
    branch
        0 for the crack's main path, 1, 2, ... for its branches in the order found.
    parent
        The branch it leaves (None for the main path).
    points
        The smoothed polyline, shape (k, d), m, from its start to its tip.
    distance
        Distance along the crack from the crack's start at each point, shape (k,), m.
    members
        Indices (into the points given to :func:`extract`) of the cracked particles this
        path stands for, shape (p,).
    """

    branch: int
    parent: int | None
    points: np.ndarray
    distance: np.ndarray
    members: np.ndarray

    @property
    def length(self) -> float:
        """Length of the polyline, m."""
        return float(self.distance[-1] - self.distance[0])

    @property
    def start(self) -> np.ndarray:
        return self.points[0]

    @property
    def tip(self) -> np.ndarray:
        return self.points[-1]

    def at(self, s: float) -> np.ndarray | None:
        """The point at distance ``s`` (m, along the crack from its start) on this path,
        shape (d,), linearly between its points; None outside its range."""
        dist = self.distance
        if s < dist[0] - MERGE * max(dist[-1], 1.0) or s > dist[-1] + MERGE * max(dist[-1], 1.0):
            return None
        return np.array(
            [np.interp(s, dist, self.points[:, a]) for a in range(self.points.shape[1])]
        )


@dataclass
class Crack:
    """One crack: a cluster of cracked particles and its polylines.

    Attributes
    ----------
    id
        0, 1, ... in order of length, longest first.
    paths
        Its polylines, the main path first (:class:`Polyline`).
    particles
        Indices of its cracked particles, shape (p,).
    """

    id: int
    paths: list[Polyline] = field(default_factory=list)
    particles: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))

    @property
    def main(self) -> Polyline:
        return self.paths[0]

    @property
    def start(self) -> np.ndarray:
        return self.main.start

    @property
    def length(self) -> float:
        """Length of all its polylines together, m."""
        return float(sum(p.length for p in self.paths))

    @property
    def tips(self) -> list[np.ndarray]:
        """The end of each polyline, shape (d,) each, the main path's first."""
        return [p.tip for p in self.paths]


def extract(
    points: np.ndarray,
    damage: np.ndarray,
    spacing: float,
    horizon: float,
    threshold: float = CRACK_DAMAGE,
    starts: np.ndarray | None = None,
    min_length: float | None = None,
) -> list[Crack]:
    """The cracks of a damage field as polylines (the module docstring's method).

    Parameters
    ----------
    points
        Particle positions, shape (n, d), m (d = 2, or 3: the mid-plane normal to z).
    damage
        Damage, shape (n,), in [0, 1].
    spacing
        Particle spacing (the lattice's dx, or a mesh's median neighbour distance), m.
    horizon
        The horizon, m: the smoothing window and the branch and speck lengths scale with it.
    threshold
        Damage at which a particle counts as cracked.
    starts
        Candidate start points, shape (k, d) m (the pre-cracks' end points, ``--from``):
        each crack starts from the one nearest it. None: the rule of the module docstring.
    min_length
        Cracks whose main path is shorter are left out, m; None: one horizon.

    Returns
    -------
    list of Crack
        Longest first.
    """
    points = np.asarray(points, dtype=float)
    damage = np.asarray(damage, dtype=float)
    dim = points.shape[1]
    rows = np.arange(points.shape[0])
    if dim == 3:
        rows = _mid_layer(points, spacing)
    xy = points[rows, :2]
    mask = cracked(damage[rows], threshold)
    labels = clusters(xy, mask, spacing)
    min_length = horizon if min_length is None else min_length
    starts2 = None if starts is None else np.asarray(starts, dtype=float).reshape(-1, dim)[:, :2]
    cracks = []
    for label in range(labels.max() + 1):
        local = np.flatnonzero(labels == label)
        paths = _paths(xy[local], spacing, horizon, starts2)
        if not paths or paths[0].length < min_length:
            continue
        for p in paths:
            p.members = rows[local[p.members]]
            if dim == 3:  # the polylines lie in the layer's plane
                z = np.full((p.points.shape[0], 1), points[rows[local[0]], 2])
                p.points = np.hstack([p.points, z])
        cracks.append(Crack(id=-1, paths=paths, particles=rows[local]))
    cracks.sort(key=lambda c: (-c.length, tuple(c.start)))
    for k, c in enumerate(cracks):
        c.id = k
    return cracks


def _mid_layer(points: np.ndarray, spacing: float) -> np.ndarray:
    """Rows of the particles in the layer nearest the mid-plane normal to z, shape (p,)."""
    z = points[:, 2]
    mid = 0.5 * (z.min() + z.max())
    nearest = z[np.argmin(np.abs(z - mid))]
    return np.flatnonzero(np.abs(z - nearest) < 0.5 * spacing)


def _graph(xy: np.ndarray, spacing: float):
    """The cluster's links as a symmetric CSR graph (k, k), weights the distances, m."""
    k = xy.shape[0]
    pairs = cKDTree(xy).query_pairs(LINK_FACTOR * spacing, output_type="ndarray")
    if pairs.size == 0:
        return coo_matrix((k, k)).tocsr()
    w = np.linalg.norm(xy[pairs[:, 0]] - xy[pairs[:, 1]], axis=1)
    graph = coo_matrix((w, (pairs[:, 0], pairs[:, 1])), shape=(k, k)).tocsr()
    return (graph + graph.T).tocsr()


def _walk(pred: np.ndarray, node: int) -> list[int]:
    """The nodes from ``node`` back along the predecessors to the source, source first."""
    out = [node]
    while pred[out[-1]] >= 0:
        out.append(int(pred[out[-1]]))
    return out[::-1]


def _root(graph, xy: np.ndarray, horizon: float, starts: np.ndarray | None) -> int:
    """The node a crack's main path starts from (module docstring, step 2)."""
    far_a = int(np.argmax(dijkstra(graph, indices=0)))
    dist_a = dijkstra(graph, indices=far_a)
    far_b = int(np.argmax(dist_a))
    ends = [far_a, far_b]
    if starts is None or starts.size == 0:
        return min(ends, key=lambda i: (xy[i, 0], xy[i, 1]))
    gap, nearest = cKDTree(xy).query(starts)
    start = starts[int(np.argmin(gap))]
    if gap.min() <= horizon:
        return int(nearest[int(np.argmin(gap))])
    return min(ends, key=lambda i: float(np.linalg.norm(xy[i] - start)))


def _paths(xy: np.ndarray, spacing: float, horizon: float, starts) -> list[Polyline]:
    """The polylines of one cluster of positions ``xy`` (k, 2)."""
    k = xy.shape[0]
    if k < 2:
        return []
    graph = _graph(xy, spacing)
    root = _root(graph, xy, horizon, starts)
    dist, pred = dijkstra(graph, indices=root, return_predecessors=True)
    raw = [(_walk(pred, int(np.argmax(dist))), None)]
    chosen = list(raw[0][0])
    owner = dict.fromkeys(chosen, 0)
    while len(raw) < MAX_BRANCHES:
        gap, pred, source = dijkstra(
            graph, indices=chosen, min_only=True, return_predecessors=True
        )
        far = int(np.argmax(gap))
        if gap[far] < BRANCH_MIN * horizon:
            break
        nodes = _walk(pred, far)
        raw.append((nodes, owner[int(source[far])]))
        for n in nodes[1:]:
            owner[n] = len(raw) - 1
        chosen += nodes[1:]
    # every particle to the path whose node is nearest (the main path first on ties)
    node_path = np.array([p for p, (nodes, _) in enumerate(raw) for _ in nodes])
    node_rows = np.array([n for nodes, _ in raw for n in nodes])
    _, near = cKDTree(xy[node_rows]).query(xy)
    paths: list[Polyline] = []
    for b, (nodes, parent) in enumerate(raw):
        members = np.flatnonzero(node_path[near] == b)
        line = _smooth(xy, nodes, members, node_rows[near[members]], spacing, horizon)
        offset = 0.0
        if parent is not None:
            up = paths[parent]
            offset = float(up.distance[np.argmin(np.linalg.norm(up.points - line[0], axis=1))])
        seg = np.linalg.norm(np.diff(line, axis=0), axis=1)
        distance = offset + np.concatenate([[0.0], np.cumsum(seg)])
        paths.append(Polyline(b, parent, line, distance, members))
    return paths


def _smooth(xy, nodes, members, member_nodes, spacing: float, horizon: float) -> np.ndarray:
    """The centre line of one path's band (module docstring, step 4), shape (k, 2)."""
    path = xy[nodes]
    s_nodes = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    s_of = dict(zip(nodes, s_nodes, strict=True))
    s_members = np.array([s_of[n] for n in member_nodes])
    total = float(s_nodes[-1])
    count = max(2, int(math.ceil(total / spacing)) + 1)
    stations = np.linspace(0.0, total, count)
    half = 0.5 * WINDOW * horizon
    line = []
    for t in stations:
        h = min(half, t, total - t)
        near = np.abs(s_members - t) <= h + MERGE * spacing
        if near.any():
            line.append(xy[members[near]].mean(axis=0))
        else:  # no particle of its own there (a branch's first station, at its parent)
            line.append([np.interp(t, s_nodes, path[:, a]) for a in range(2)])
    line = np.array(line)
    keep = np.concatenate(
        [[True], np.linalg.norm(np.diff(line, axis=0), axis=1) > MERGE * spacing]
    )
    line = line[keep]
    if line.shape[0] == 1:  # every station at one point: a path of one particle's width
        line = np.vstack([line, line])
    return line


# -- directions --------------------------------------------------------------------------------
def direction(path: Polyline, points: np.ndarray, s: float, radius: float) -> float | None:
    """The local direction of ``path`` at distance ``s`` along the crack, deg (module
    docstring): the principal axis of its particles (rows of ``points`` (n, d), m) within
    ``radius`` (m) of its point at ``s``, oriented along the path; None where ``s`` lies
    outside the path or fewer than two particles are that near."""
    centre = path.at(s)
    if centre is None:
        return None
    xy = np.asarray(points, dtype=float)[path.members, :2]
    near = xy[np.linalg.norm(xy - centre[:2], axis=1) <= radius]
    if near.shape[0] < 2:
        return None
    _, sing, vt = np.linalg.svd(near - near.mean(axis=0), full_matrices=False)
    if sing[0] == 0.0:
        return None
    axis = vt[0]
    ahead = path.at(min(s + radius, path.distance[-1]))
    behind = path.at(max(s - radius, path.distance[0]))
    along = (ahead - behind)[:2]
    if axis @ along < 0.0:
        axis = -axis
    return _degrees(axis)


def secant(path: Polyline, s: float) -> float | None:
    """The direction of the chord from the path's start to its point at ``s``, deg; None
    outside the path or at its start."""
    end = path.at(s)
    if end is None:
        return None
    chord = (end - path.start)[:2]
    if not np.any(chord):
        return None
    return _degrees(chord)


# -- files ------------------------------------------------------------------------------------
def csv_text(cracks: list[Crack], dim: int) -> str:
    """``crack_path.csv``: a header line, then one line per polyline point: crack id, branch,
    point index, x, y (, z) m, distance along the crack from its start m."""
    names = ["crack", "branch", "point", *("xyz"[:dim]), "distance"]
    lines = [",".join(names)]
    for c in cracks:
        for p in c.paths:
            for k, (pt, s) in enumerate(zip(p.points, p.distance, strict=True)):
                coords = ",".join(repr(float(v)) for v in pt[:dim])
                lines.append(f"{c.id},{p.branch},{k},{coords},{float(s)!r}")
    return "\n".join(lines) + "\n"


def read_csv(path: Path) -> list[Crack]:
    """The cracks of a ``crack_path.csv`` (their polylines; no particles)."""
    import csv

    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    coords = [a for a in "xyz" if rows and a in rows[0]]
    by: dict[int, dict[int, list]] = {}
    for r in rows:
        by.setdefault(int(r["crack"]), {}).setdefault(int(r["branch"]), []).append(r)
    cracks = []
    for cid in sorted(by):
        paths = []
        for b in sorted(by[cid]):
            pts = sorted(by[cid][b], key=lambda r: int(r["point"]))
            xyz = np.array([[float(r[a]) for a in coords] for r in pts])
            dist = np.array([float(r["distance"]) for r in pts])
            paths.append(Polyline(b, None if b == 0 else 0, xyz, dist, np.zeros(0, dtype=int)))
        cracks.append(Crack(id=cid, paths=paths))
    return cracks


def write_files(run, cracks: list[Crack], dim: int) -> list[str]:
    """``crack_path.csv`` and, where there is a crack, ``crack_path.vtu`` in the run
    directory ``run`` (:class:`perifrac.output.rundir.RunDir`: each named in its manifest
    before it is written); the VTK file holds the polylines as line cells, with the point
    data ``distance`` (m) and the cell data ``crack`` and ``branch``. Returns the names
    written."""
    import meshio

    from perifrac.output.rundir import write_text, write_via_path

    write_text(run.path(CSV_NAME), csv_text(cracks, dim))
    pts, lines, crack_id, branch, dist = [], [], [], [], []
    start = 0
    for c in cracks:
        for p in c.paths:
            k = p.points.shape[0]
            padded = np.zeros((k, 3))
            padded[:, :dim] = p.points[:, :dim]
            pts.append(padded)
            dist.append(p.distance)
            lines.append(np.column_stack([np.arange(k - 1), np.arange(1, k)]) + start)
            crack_id.append(np.full(k - 1, c.id))
            branch.append(np.full(k - 1, p.branch))
            start += k
    if not pts:  # no crack: no polyline file (a VTU of no cells is one meshio cannot read)
        return [CSV_NAME]
    mesh = meshio.Mesh(
        np.vstack(pts),
        [("line", np.vstack(lines).astype(np.int64))],
        point_data={"distance": np.concatenate(dist)},
        cell_data={
            "crack": [np.concatenate(crack_id).astype(float)],
            "branch": [np.concatenate(branch).astype(float)],
        },
    )
    path = run.path(VTK_NAME)
    write_via_path(path, lambda tmp: meshio.write(tmp, mesh, file_format="vtu", binary=True))
    return [CSV_NAME, VTK_NAME]


def summary(cracks: list[Crack], threshold: float, files: list[str]) -> dict:
    """What ``summary.json`` says of the cracks: the threshold, the ``files`` written, and
    per crack its length, start and tips, m."""
    return {
        "threshold": threshold,
        "files": files,
        "cracks": [
            {
                "id": c.id,
                "length": c.length,
                "start": c.start.tolist(),
                "tips": [t.tolist() for t in c.tips],
            }
            for c in cracks
        ],
    }
