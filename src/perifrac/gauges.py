"""Gauges: what a laboratory reads off a specimen, one ``history.csv`` column each.

- ``distance`` (CMOD, an extensometer): the change in distance between the two particles
  nearest the points P and Q, |y_Q - y_P| - |x_Q - x_P| with y = x + u, m; column
  ``gauge:<name>``;
- ``force``: the force the rest of the body exerts through its bonds on a set, sum over the
  set of V (L u)_i, or across a plane the force that the side the normal points to exerts on
  the other side (sum of V (L u)_i over the particles with (x - p).n <= 0: tension positive
  along n), N; columns ``gauge:<name>_x``, ``_y`` (, ``_z``). External loads on the set are not
  part of it;
- ``crack_tip``: how far the damage reaches from a point P along a direction, the largest
  (x - P).n over the particles with damage >= the gauge's ``damage``, 0 where none does, m;
  column ``gauge:<name>``. A direction along which no cracked particle lies (none of those
  beyond a horizon of P within 45 deg of it) while some lie elsewhere is warned about, once.
  Without a direction the gauge follows the crack: the cracked particles are clustered as the
  crack paths are (:func:`perifrac.output.crack_path.clusters`), the crack is the clusters
  with a particle within a horizon of P (P where the crack starts: a notch tip; the notch
  itself carries no damage), and the reading is the largest |x - P| over it, 0 where no
  cluster reaches P.

A gauge reads the whole body on every rank of a parallel run (``model.comm`` reductions): the
nearest particle of a distance gauge is found over all particles (the smallest global index
among equally near ones), its owner contributes its position, the others zeros, so the value
has the serial bits; so has the crack tip's maximum, and a followed crack tip clusters the
cracked particles of every rank, gathered in rank order on each (the same clusters on every
rank). A force gauge adds per-rank partial sums, as the reactions do, and may differ from
serial in the last bits.
"""

from __future__ import annotations

import warnings
from typing import TYPE_CHECKING

import numpy as np

from perifrac.errors import CaseError, CaseWarning
from perifrac.geometry.lattice import Lattice, integrate
from perifrac.geometry.regions import nearest_particles

if TYPE_CHECKING:
    from perifrac.model import Model

COMPONENTS = "xyz"
#: points nearer than this many dx to the nearest distance count as tied (as probes do)
TIE = 1e-9
#: a cracked particle lies along a crack tip gauge's direction within 45 deg of it (cos 45):
#: a crack further off reads under 0.71 of its length, a guess worth a warning
ALONG_COSINE = 0.5 * 2.0**0.5


def columns(spec, dim: int) -> list[str]:
    """The ``history.csv`` columns of one gauge spec."""
    if spec.type == "force":
        return [f"gauge:{spec.name}_{COMPONENTS[a]}" for a in range(dim)]
    return [f"gauge:{spec.name}"]


def gauge_units(specs: list, dim: int) -> dict[str, str]:
    """The unit of each gauge column: m for distances and crack tips, N for forces."""
    return {col: "N" if g.type == "force" else "m" for g in specs for col in columns(g, dim)}


def gauge_column(name: str, specs: list) -> str:
    """The history column a name stands for in ``output.load_curve``: a scalar gauge's name
    is its column ``gauge:<name>``; any other name is a column as it is."""
    for g in specs:
        if g.name == name and g.type != "force":
            return f"gauge:{name}"
    return name


def check_gauges(specs: list, lattice: Lattice, sets: dict[str, np.ndarray], probes) -> None:
    """Raise a one-line :class:`CaseError` on a gauge the body cannot read: a name used
    twice or by a probe, a history column another gauge writes too, a point outside the
    body or a vector without d components, an unknown set, a zero normal or direction."""
    d = lattice.dim
    seen = set(probes)
    written: dict[str, int] = {}  # history column -> the gauge writing it
    for k, g in enumerate(specs):
        key = f"gauges[{k}]"
        if g.name in seen:
            raise CaseError(f"{key}.name", g.name, "gauge names must be unique and not a probe's")
        seen.add(g.name)
        for col in columns(g, d):  # a force gauge f writes gauge:f_x, as a gauge named f_x
            if col in written:
                j = written[col]
                raise CaseError(
                    f"{key}.name",
                    g.name,
                    f"writes the history column {col!r}, as gauges[{j}] ({specs[j].name!r}, "
                    f"{specs[j].type}) does; rename one so that their columns differ",
                )
            written[col] = k
        if g.type == "distance":
            if len(g.points) != 2:
                raise CaseError(f"{key}.points", g.points, "needs two points [P, Q]")
            ends = []
            for p in g.points:
                _point(p, lattice, f"{key}.points")
                idx = nearest_particles(lattice, np.asarray(p, dtype=float))[0]
                if np.linalg.norm(lattice.points[idx] - p) > lattice.dx:
                    raise CaseError(f"{key}.points", p, "must lie within dx of a particle")
                ends.append(idx)
            if ends[0] == ends[1]:
                raise CaseError(
                    f"{key}.points", g.points, "P and Q have the same nearest particle"
                )
        elif g.type == "force" and g.set is not None:
            if g.set not in sets:
                raise CaseError(f"{key}.set", g.set, f"must name a set: {sorted(sets)}")
        elif g.type == "force":
            _point(g.plane.point, lattice, f"{key}.plane.point")
            _direction(g.plane.normal, d, f"{key}.plane.normal")
        else:
            _point(g.start, lattice, f"{key}.from")
            if g.direction is not None:
                _direction(g.direction, d, f"{key}.direction")


def _point(p: list[float], lattice: Lattice, key: str) -> None:
    if len(p) != lattice.dim:
        raise CaseError(key, p, f"needs {lattice.dim} components")
    tol = 1e-9 * lattice.dx  # round-off of a point placed on the boundary
    point = np.asarray(p, dtype=float)
    if np.any(point < lattice.lower - tol) or np.any(point > lattice.upper + tol):
        raise CaseError(
            key, p, f"must lie in the body {lattice.lower.tolist()} to {lattice.upper.tolist()}"
        )


def _direction(v: list[float], d: int, key: str) -> None:
    if len(v) != d:
        raise CaseError(key, v, f"needs {d} components")
    if not np.any(np.asarray(v, dtype=float)):
        raise CaseError(key, v, "must not be zero")


def growth(ref: np.ndarray, du: np.ndarray) -> float:
    """|ref + du| - |ref|, m, without the cancellation of two near lengths: a distance
    gauge's reading from its reference vector and the change of it."""
    return float(du @ (2.0 * ref + du)) / (np.linalg.norm(ref + du) + np.linalg.norm(ref))


def _warn(text: str) -> None:
    warnings.warn(text, CaseWarning, stacklevel=3)


class Gauges:
    """The case's gauges over a model (built collectively on every rank).

    Attributes
    ----------
    warn
        Called with the line of a warning (once per gauge, on rank 0): a crack tip's
        direction along which no cracked particle lies. Default: a
        :class:`~perifrac.errors.CaseWarning`; a run's recorder prints it.
    """

    def __init__(self, model: Model):
        self.model = model
        self.warn = _warn
        self.warned: set[str] = set()
        self.specs = list(model.settings.gauges)
        n = model.n_owned
        self.points = model.lattice.points[:n]
        self.nearest = {}
        self.halves = {}
        for g in self.specs:
            if g.type == "distance":
                self.nearest[g.name] = [self._nearest(np.asarray(p, float)) for p in g.points]
            elif g.type == "force" and g.plane is not None:
                normal = np.asarray(g.plane.normal, float)
                side = (self.points - np.asarray(g.plane.point, float)) @ normal
                self.halves[g.name] = side <= 0.0

    def _nearest(self, point: np.ndarray) -> np.ndarray:
        """The owned index of the particle of the whole body nearest ``point`` (shape (1,)
        on its owner, (0,) elsewhere): the smallest global index among the tied nearest."""
        comm = self.model.comm
        gids = self.model.global_ids[: self.model.n_owned]
        dist = np.linalg.norm(self.points - point, axis=1)
        best = comm.min(float(dist.min()) if dist.size else np.inf)
        tied = gids[dist <= best + TIE * self.model.lattice.dx]
        gid = comm.min(int(tied.min()) if tied.size else np.iinfo(np.int64).max)
        return np.flatnonzero(gids == gid)

    def _position(self, idx: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(x, u) of one particle of the whole body, shape (d,) each, on every rank."""
        d = self.model.dim
        mine = np.zeros(2 * d)
        if idx.size:
            mine[:d] = self.points[idx[0]]
            mine[d:] = u[idx[0]]
        both = self.model.comm.sum(mine)
        return both[:d], both[d:]

    def read(self, u: np.ndarray, force: np.ndarray, dmg: np.ndarray) -> dict[str, float]:
        """The gauges' columns at displacement ``u`` and internal force density ``force``
        (L u), shapes (n, d), and damage ``dmg`` (n,) (collective)."""
        m = self.model
        n = m.n_owned
        out = {}
        for g in self.specs:
            if g.type == "distance":
                (xp, up), (xq, uq) = (self._position(i, u) for i in self.nearest[g.name])
                out[f"gauge:{g.name}"] = growth(xq - xp, uq - up)
            elif g.type == "force":
                inside = m.sets[g.set][:n] if g.set is not None else self.halves[g.name]
                total = m.comm.sum(integrate(force[:n], m.weights, inside))
                for a, col in enumerate(columns(g, m.dim)):
                    out[col] = float(total[a])
            elif g.direction is None:
                out[f"gauge:{g.name}"] = self._followed(g, dmg[:n])
            else:
                out[f"gauge:{g.name}"] = self._directed(g, dmg[:n])
        return out

    def _directed(self, g, dmg: np.ndarray) -> float:
        """The largest reach along the gauge's direction of the owned cracked particles, over
        every rank, m; warns (once) where none lies within a horizon of the ray."""
        m = self.model
        direction = np.asarray(g.direction, float)
        direction = direction / np.linalg.norm(direction)
        rel = self.points - np.asarray(g.start, float)
        reach = rel @ direction
        hit = dmg >= g.damage
        dist = np.linalg.norm(rel, axis=1)
        away = hit & (dist > m.horizon)  # nearer, a particle tells no direction
        along = away & (reach >= ALONG_COSINE * dist)
        counts = m.comm.sum(np.array([away.sum(), along.sum()], dtype=float))
        if counts[0] > 0 and counts[1] == 0 and g.name not in self.warned:
            self.warned.add(g.name)
            if m.comm.rank == 0:
                self.warn(
                    f"gauge {g.name!r} (crack_tip): none of the {int(counts[0])} cracked "
                    f"particles beyond a horizon of {list(g.start)} lies within 45 deg of "
                    f"the direction {list(g.direction)}; the crack runs elsewhere, and the "
                    "gauge reads its projection on that direction: leave out direction to "
                    "follow the crack"
                )
        cracked = reach[hit]
        return m.comm.max(max(0.0, float(cracked.max())) if cracked.size else 0.0)

    def _followed(self, g, dmg: np.ndarray) -> float:
        """The largest distance from ``from`` over the crack that starts there (module
        docstring), m; the same on every rank (collective)."""
        from perifrac.geometry.crack_trace import clusters

        m = self.model
        mine = self.points[dmg >= g.damage]
        parts = m.comm.concat([mine])  # every rank's, in rank order
        pts = np.vstack([np.asarray(p, dtype=float).reshape(-1, m.dim) for p in parts])
        if pts.shape[0] == 0:
            return 0.0
        start = np.asarray(g.start, float)
        labels = clusters(pts, np.ones(pts.shape[0], dtype=bool), m.lattice.dx)
        r = np.linalg.norm(pts - start, axis=1)
        crack = np.isin(labels, np.unique(labels[r <= m.horizon]))
        return float(r[crack].max()) if crack.any() else 0.0


class ControlGauge:
    """A ``distance`` gauge as the constraint of path following (one process): its value
    and its gradient in u."""

    def __init__(self, model: Model, name: str):
        gauges = Gauges(model)
        if name not in gauges.nearest:
            names = [g.name for g in gauges.specs if g.type == "distance"]
            raise CaseError("solver.control.gauge", name, f"must name a distance gauge: {names}")
        self.p, self.q = (int(i[0]) for i in gauges.nearest[name])
        self.ref = model.lattice.points[self.q] - model.lattice.points[self.p]

    def value(self, u: np.ndarray) -> float:
        """The gauge's reading at u, m (:func:`growth`, as :meth:`Gauges.read`)."""
        return growth(self.ref, u[self.q] - u[self.p])

    def gradient(self, u: np.ndarray) -> np.ndarray:
        """dg/du, shape (n, d): the unit vector from P to Q at u, +e at Q and -e at P."""
        y = self.ref + u[self.q] - u[self.p]
        e = y / np.linalg.norm(y)
        out = np.zeros_like(u)
        out[self.q] += e
        out[self.p] -= e
        return out


class BondStretchGauge:
    """The stretch of one bond, particles ``i`` to ``j``, as the constraint of a path's step
    (:func:`perifrac.loading.gauge_following`'s local steps): its value and its gradient in
    u. Dimensionless."""

    def __init__(self, points: np.ndarray, i: int, j: int):
        self.i, self.j = int(i), int(j)
        self.ref = points[self.j] - points[self.i]
        self.length = float(np.linalg.norm(self.ref))

    def value(self, u: np.ndarray) -> float:
        """(|y| - |xi|) / |xi| at u."""
        return float(np.linalg.norm(self.ref + u[self.j] - u[self.i])) / self.length - 1.0

    def gradient(self, u: np.ndarray) -> np.ndarray:
        """ds/du, shape (n, d): e / |xi| at j and -e / |xi| at i, e the bond's direction at u."""
        y = self.ref + u[self.j] - u[self.i]
        e = y / (np.linalg.norm(y) * self.length)
        out = np.zeros_like(u)
        out[self.j] += e
        out[self.i] -= e
        return out


class DissipationGauge:
    """The energy the bonds dissipate from a state on, J (2D: through the thickness), as the
    constraint of a path's step (:func:`perifrac.loading.gauge_following`'s dissipation
    steps): sum over bond entries of (1/2) V_i cv |xi| (d(max(m, s)) - d(m)), d the damage
    model's dissipated energy per c |xi|
    (:meth:`~perifrac.damage.softening.Softening.dissipated_stretch_energy`), m each entry's
    largest stretch in the state and s its stretch at u: the bonds judged from the state, as
    the static solver judges them, so a converged step's reading is the energy its damage
    dissipated (:func:`perifrac.solvers.forcing.bond_dissipation`'s, summed).

    It is taken over the intact ``entries`` given (those that can soften within the step);
    the others count as dissipating nothing. The energy grows while any bond softens,
    wherever it is, and never falls, so it orders the states of a local snap-back that a
    displacement gauge does not (Gutierrez 2004, "Energy release control for numerical
    simulations of failure in quasi-brittle solids"; Verhoosel, Remmers and Gutierrez 2009).
    """

    def __init__(self, model: Model, history: dict, bond_state: np.ndarray, entries):
        from perifrac.bonds.arrays import INTACT
        from perifrac.damage.softening import MAX_STRETCH, sliced

        b = model.bonds.arrays
        entries = np.asarray(entries, dtype=np.int64)
        entries = entries[bond_state[entries] == INTACT]
        self.entries = entries
        self.points = model.lattice.points
        self.i = model.bonds.rows()[entries]
        self.j = b.indices[entries]
        self.length = b.length[entries]
        self.law = sliced(model.material.damage, entries)
        self.key = MAX_STRETCH
        self.before = history[MAX_STRETCH][entries].copy()
        self.intact = np.full(entries.size, INTACT, dtype=bond_state.dtype)
        volumes = model.particle_volumes()[self.i]
        self.weight = 0.5 * volumes * model.material.bond_moduli(b)[entries] * self.length
        self.start = self._energy(self.before)

    def _stretch(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        y = (self.points[self.j] + u[self.j]) - (self.points[self.i] + u[self.i])
        norm = np.linalg.norm(y, axis=1)
        return norm / self.length - 1.0, y / norm[:, None]

    def _energy(self, m: np.ndarray) -> np.ndarray:
        return self.weight * self.law.dissipated_stretch_energy({self.key: m}, self.intact)

    def value(self, u: np.ndarray) -> float:
        """The energy dissipated from the state to u, J."""
        s, _ = self._stretch(u)
        return float(np.sum(self._energy(np.maximum(self.before, s)) - self.start))

    def gradient(self, u: np.ndarray) -> np.ndarray:
        """dD/du, shape (n, d): on each entry loading along its softening branch,
        (1/2) V_i cv |xi| (1/2) (phi(s) - phi'(s) s) ds/du, phi the envelope (dd/dm of
        d = work - (1/2) phi(m) m); nothing elsewhere."""
        s, e = self._stretch(u)
        law = self.law
        sy = np.broadcast_to(np.asarray(law.elastic_limit, dtype=float), s.shape)
        sc = np.broadcast_to(np.asarray(law.critical, dtype=float), s.shape)
        loading = (s >= self.before) & (s > sy) & (s < sc)
        slope = law.tangent_weights(s, self.before, self.intact)
        envelope = (1.0 - law.bond_damage({self.key: s}, self.intact)) * s
        rate = np.where(loading, 0.5 * self.weight * (envelope - slope * s), 0.0)
        push = (rate / self.length)[:, None] * e
        out = np.zeros_like(u)
        np.add.at(out, self.j, push)
        np.add.at(out, self.i, -push)
        return out

    @classmethod
    def near_softening(cls, model: Model, state, margin: float) -> DissipationGauge:
        """The gauge over the intact entries of ``state`` stretched past ``margin`` s_y."""
        from perifrac.kernels.forces import entry_stretches

        b = model.bonds.arrays
        stretch = np.empty(b.indices.size)
        entry_stretches(model.lattice.points, state.u, b.indptr, b.indices, b.length, stretch)
        sy = np.asarray(model.material.damage.elastic_limit, dtype=float)
        entries = np.flatnonzero(stretch > margin * sy)
        return cls(model, state.history, state.bond_state, entries)
