"""Grown pre-crack tips (``geometry.cracks[k].tip: grown``): the last part of a pre-crack
broken bond by bond in the specimen itself, as a crack that has propagated there.

Why: a cut pre-crack (every bond across it left out) is sharper than a crack the model grows.
On the K-field problem a cut tip starts to break at 1.142 K_ref, and a running crack needs
1.312 (quartic kernel, m = 3; docs/verification.md, "The R-curve"). A specimen's pre-crack
stands for a real, grown crack (ASTM E399 fatigue pre-cracks its specimens for this reason),
so a grown tip gives it the bond states of one: it starts to grow at the load it needs to run,
and one toughness factor calibrates every specimen.

How: a sequentially linear stage (event by event, as Rots et al., Eng. Fract. Mech. 75, 2008)
under the specimen's own loads. The body, cut up to where the growth starts, is linear in its
small strains: at load factor lambda a bond's stretch is s = s_c + lambda s_1 (paper Eq. 4 to
first order, s_c of the constant loads). Each event scales the load so that the most critical
bond across the grown part just reaches its s0, and breaks that one bond (a tie goes to the
first in entry order). Mirror images in a symmetric specimen are not broken together: that
grows a crack mirror-symmetric bond by bond, which the lattice alone allows along its axes.
Broken one by one, the crack needs the same K along the lattice's axes and across them (the
K-field problem, quartic kernel, m = 3: 1.365, 1.405 and 1.395 K_ref at 0, 30 and 45 degrees;
in pairs at 0 degrees it needed 1.23), and a nearly symmetric specimen (the SENB's pin and
roller) grows as a symmetric one.

Growth runs in saw teeth, about one per lattice period: an event of high load breaks the bond
that holds the tip, the events after it need less load (they would run at the same load), up
to the next tooth. The state before a tooth is where a running crack arrests, so a tip grown
to there starts to break at the load it needs to run. Events go on until the body's compliance
under the load reaches that of the body cut over the whole crack (the crack's LEFM length),
and on for one dx of growth; the grown state is the one before the tooth nearest that length
(lengths measured by the fracture energy of the broken bonds). Brittle bonds keep no other
state, so the load is then taken off.

Only the bonds across the grown part of the crack, and across its extension one horizon and
one dx past the tip, may break: the crack grows where the pre-crack says it is, whatever the
mode of the load.

Cost: one factorisation of the cut body's stiffness, one back-substitution per unknown at the
ends of those bonds (A^{-1} restricted to them, G = A^{-1}[P, P]), and per event a
Sherman-Morrison-Woodbury update of (I - G D)^{-1} on those unknowns, D the stiffness of the
bonds broken so far. Nothing else of the body is solved again. A material whose stiffness is
not a sum over bonds (LPS) is solved whole at each event instead (:class:`WholeStage`).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from perifrac.bonds.arrays import BROKEN, INTACT
from perifrac.build.cracks import GrownTip
from perifrac.errors import CaseError

#: the most unknowns at the bonds' ends that a growth holds, dense: G and (I - G D)^{-1} take
#: 8 p^2 bytes each, 1 GiB at this p
MAX_UNKNOWNS = 8000
#: columns of A^{-1} solved at once for G
COLUMNS = 64


@dataclass(frozen=True)
class Growth:
    """What growing one tip did, for the run's summary.

    Attributes
    ----------
    crack
        The index of the pre-crack in ``geometry.cracks``.
    length
        The growth asked for, m.
    grown
        The length the broken bonds' fracture energy stands for, m.
    matched
        The length grown (as ``grown``) when the body's compliance under the load reached that
        of the body cut over the whole crack; the grown state is the tooth nearest it (None:
        never reached, then the length asked for).
    bonds
        Bonds broken (each of two entries).
    events
        Events run (past the grown state too, by one dx of growth).
    arrest_load
        The least load factor at which a bond near the crack breaks in the grown state: the
        load at which the grown tip starts to break, as the linear stage sees it.
    loads
        Per event: its load factor, the length grown before it (m), and the least load
        factor at which any bond between the ends of those that may break would break
        (shape (events, 3)).
    unknowns
        The unknowns at the ends of the bonds that may break (the size of G).
    wall_s
        Seconds, the factorisation included.
    """

    crack: int
    length: float
    grown: float
    matched: float | None
    bonds: int
    events: int
    arrest_load: float
    loads: np.ndarray
    unknowns: int
    wall_s: float

    def summary(self) -> dict:
        """The summary.json entry (the event series stays out)."""
        out = dataclasses.asdict(self)
        del out["loads"]
        out["wall_s"] = round(self.wall_s, 3)
        return out


def stage_for(model, tips: tuple[GrownTip, ...]) -> LinearStage:
    """The linear stage of ``tips`` on ``model``: restricted to the bonds' ends where the
    stiffness is a sum over bonds (:class:`LinearStage`), else on the whole body
    (:class:`WholeStage`); refuses a sum over bonds without each bond's own stiffness
    (``entry_stiffness_coo``)."""
    if not getattr(model.material, "additive_stiffness", False):
        return WholeStage(model, tips)
    if not hasattr(model.material, "entry_stiffness_coo"):
        raise CaseError(
            f"geometry.cracks[{tips[0].index}].tip",
            "grown",
            f"needs a material that assembles its bonds' stiffness ({type(model.material)})",
        )
    return LinearStage(model, tips)


def grow_tips(model, tips: tuple[GrownTip, ...]) -> tuple[Growth, ...]:
    """Grow every tip in turn, each on the body the ones before left; mark the broken bond
    entries in ``model.bonds.state0`` and return what each growth did."""
    if not tips:
        return ()
    t0 = time.perf_counter()
    stage = stage_for(model, tips)
    out = []
    for tip in tips:
        out.append(stage.grow(tip, t0))
        t0 = time.perf_counter()
    model.bonds.state0[stage.broken_entries()] = BROKEN
    return tuple(out)


def teeth(series: np.ndarray, dx: float) -> np.ndarray:
    """The events that start a saw tooth: the highest load of any event within dx / 2 of
    growth on either side (a lattice period is about dx; the events between teeth need less).
    ``series`` is :attr:`Growth.loads`; the events at the ends are not counted."""
    load, length = series[:, 2], series[:, 1]
    out = []
    for k in range(1, load.size - 1):
        close = np.abs(length - length[k]) <= 0.5 * dx
        if load[k] >= load[close].max() and length[k] + 0.5 * dx <= length[-1]:
            out.append(k)
    return np.array(out, dtype=np.int64)


def _fracture_energies(model, s0: np.ndarray) -> np.ndarray:
    """The energy that breaking each bond entry dissipates, up to a common factor: bond-based
    1/2 c s0^2 |xi| V_j V_ij (cv holds c V_j, times V_ij / V_j where the rule fixes it); LPS
    (its deviatoric part) w s0^2 |xi|^2 V_j V_ij (cv holds w V_ij)."""
    bonds, material = model.bonds, model.material
    if getattr(material, "model", "bond") == "lps":
        return bonds.cv * bonds.lengths**2 * s0**2
    vfac = bonds.vfac if getattr(material, "current_rule", False) else 1.0
    return bonds.cv * vfac * bonds.lengths * s0**2


class LinearStage:
    """The linear stage shared by the tips: the cut body's factor, the restricted Green's
    function G on the unknowns at the ends of every breakable bond, and (I - G D)^{-1}."""

    def __init__(self, model, tips: tuple[GrownTip, ...]):
        from perifrac.schema import StaticSolver
        from perifrac.solvers.static import StaticSolve, row_volumes

        spec = StaticSolver(type="static")
        self.model = view = dataclasses.replace(
            model, settings=dataclasses.replace(model.settings, solver=spec)
        )
        solver = StaticSolve(view)
        self.solver = solver
        n, d = model.n, model.dim
        x = model.lattice.points
        bonds = model.bonds
        self.rows, self.cols = bonds.rows(), bonds.arrays.indices
        state0 = bonds.state0
        c = model.conditions
        fixed = c.fixed.astype(bool)
        on_support = fixed.any(axis=1)
        # each bond's two entries tested alike: from its lower-numbered end (a bond that
        # touches the crack's end would otherwise cross it one way and not the other)
        a, b = x[np.minimum(self.rows, self.cols)], x[np.maximum(self.rows, self.cols)]
        self.bond_ends = (a, b)
        self.candidates = {}
        for tip in tips:
            allowed = tip.region.cuts(a, b) & (state0 == INTACT)
            allowed &= ~(on_support[self.rows] | on_support[self.cols])
            self.candidates[tip.index] = np.flatnonzero(allowed)
        every = np.unique(np.concatenate(list(self.candidates.values())))
        for tip in tips:
            if self.candidates[tip.index].size == 0:
                raise CaseError(
                    f"geometry.cracks[{tip.index}].tip",
                    "grown",
                    "no breakable bond crosses the crack's grown part away from the supports",
                )
        # the unknowns at the ends of the breakable bonds, by position among the free ones
        ends = np.unique(np.concatenate([self.rows[every], self.cols[every]]))
        # the other bonds between those particles: watched, not broken (see grow)
        among = np.zeros(n, dtype=bool)
        among[ends] = True
        watched = among[self.rows] & among[self.cols] & (state0 == INTACT)
        watched &= ~(on_support[self.rows] | on_support[self.cols])
        watched[every] = False
        self.watched = np.flatnonzero(watched)
        self.broken = np.zeros(bonds.n_entries, dtype=bool)
        s0 = np.broadcast_to(np.asarray(model.material.damage.s0, dtype=float), self.rows.shape)
        self.s0 = s0
        self.energy = _fracture_energies(model, s0)
        self.x, self.d, self.state0 = x, d, state0
        weights = row_volumes(model)
        self.weights = np.ones(n * d) if weights is None else weights
        self._setup_solve(ends, tips)

    def _setup_solve(self, ends: np.ndarray, tips: tuple[GrownTip, ...]) -> None:
        """G on the unknowns at ``ends`` (the ends of the bonds that may break), and the
        load's solution there."""
        from perifrac.solvers.static import stiffness_matrix

        solver, model = self.solver, self.model
        n, d = model.n, model.dim
        c = model.conditions
        fixed = c.fixed.astype(bool)
        state0 = self.state0
        dofs = (ends[:, None] * d + np.arange(d)).ravel()
        position = np.full(n * d, -1, dtype=np.int64)
        position[solver.free] = np.arange(solver.free.size)
        free_at = position[dofs]
        dofs, free_at = dofs[free_at >= 0], free_at[free_at >= 0]
        p = dofs.size
        if p > MAX_UNKNOWNS:
            tip = tips[0]
            raise CaseError(
                f"geometry.cracks[{tip.index}].growth",
                tip.length,
                f"grows across {p} unknowns, at most {MAX_UNKNOWNS}: a shorter growth or a "
                "narrower crack front",
            )
        self.p = p
        self.local = np.full(n * d, p, dtype=np.int64)  # unknowns outside P: slot p, zero
        self.local[dofs] = np.arange(p)
        # the right-hand sides of the load and of the constant loads, as the static solve's
        w = self.weights
        solver.linear.refactor(state0)
        self.factorisations = 1

        def rhs(body_force, prescribed):
            u = np.where(fixed, prescribed, 0.0).ravel()
            out = w * body_force.ravel()
            if np.any(u):  # the whole body's matrix, for the prescribed unknowns' columns
                out -= stiffness_matrix(model, state0) @ u
            return out[solver.free]

        load = rhs(c.b_load, c.u_fix_load)
        const = rhs(c.b_const, c.u_fix_const)
        self.free_at = free_at
        self.y = np.column_stack(
            [solver.linear.factor.solve(load), solver.linear.factor.solve(const)]
        )[free_at]
        self.has_const = bool(np.any(const))
        g = np.empty((p, p))
        for k in range(0, p, COLUMNS):
            cols = free_at[k : k + COLUMNS]
            e = np.zeros((solver.free.size, cols.size), order="F")
            e[cols, np.arange(cols.size)] = 1.0
            g[:, k : k + cols.size] = solver.linear.factor.solve(e)[free_at]
        self.g = g
        self.m = np.eye(p)  # (I - G D)^{-1}
        self.dmat = np.zeros((p, p))  # D, the stiffness of the broken bonds on P

    def _bond_of(self, entries: np.ndarray, lam: np.ndarray) -> np.ndarray:
        """The two entries of the bond of least load (the first in entry order of a tie)."""
        k = int(np.argmin(lam))
        i, j = self.rows[entries[k]], self.cols[entries[k]]
        return entries[
            (self.rows[entries] == j) & (self.cols[entries] == i) | (entries == entries[k])
        ]

    def snapshot(self):
        """What :meth:`restore` takes back to: the broken bonds and what holds them."""
        return self.m.copy(), self.dmat.copy(), self.broken.copy()

    def restore(self, snap) -> None:
        m, dmat, broken = snap
        self.m, self.dmat, self.broken = m.copy(), dmat.copy(), broken.copy()

    def broken_entries(self) -> np.ndarray:
        return np.flatnonzero(self.broken)

    def _break(self, entries: np.ndarray) -> None:
        """Take the stiffness of ``entries`` off: M <- (I - G (D + dD))^{-1} by Woodbury on
        dD's support S."""
        m = self.model
        scale = np.zeros(m.bonds.n_entries)
        scale[entries] = 1.0
        rows, cols, vals = m.material.entry_stiffness_coo(
            m.lattice.points, self.rows, m.bonds.arrays, entries, scale
        )
        vals = vals * self.weights[rows]
        i, j = self.local[rows], self.local[cols]
        inside = (i < self.p) & (j < self.p)
        i, j, vals = i[inside], j[inside], vals[inside]
        support, inverse = np.unique(np.concatenate([i, j]), return_inverse=True)
        s = support.size
        delta = np.zeros((s, s))
        np.add.at(delta, (inverse[: i.size], inverse[i.size :]), vals)
        mu = self.m @ (self.g[:, support] @ delta)
        cap = np.eye(s) - mu[support]
        self.m += mu @ np.linalg.solve(cap, self.m[support])
        self.dmat[np.ix_(support, support)] += delta
        self.broken[entries] = True

    def compliance(self) -> float:
        """y^T A_B^{-1} y less that of the cut body, of the load's right-hand side y: by
        Woodbury, y_P^T D (I - G D)^{-1} y_P (the load's work at unit load factor, up to the
        particle volume)."""
        y = self.y[:, 0]
        return float(y @ (self.dmat @ (self.m @ y)))

    def _loads(self, entries: np.ndarray) -> np.ndarray:
        """The load factor at which each of ``entries`` reaches s0 (inf where the load does
        not stretch it)."""
        u = self.m @ self.y  # (p, 2): the load's, the constant loads'
        u = np.vstack([u, np.zeros((1, 2))])  # slot p: an unknown outside P (a pin)
        d = self.d
        ia = self.local[self.rows[entries][:, None] * d + np.arange(d)]
        ja = self.local[self.cols[entries][:, None] * d + np.arange(d)]
        xi = self.x[self.cols[entries]] - self.x[self.rows[entries]]
        l2 = np.sum(xi * xi, axis=1)
        du = u[ja] - u[ia]  # (ne, d, 2)
        return self._to_loads(entries, np.einsum("kd,kdc->kc", xi, du) / l2[:, None])

    def _to_loads(self, entries: np.ndarray, s: np.ndarray) -> np.ndarray:
        """The load factor at which each of ``entries`` reaches s0, from its stretch under
        the load and under the constant loads (``s``, shape (ne, 2)); inf where the load
        does not stretch it."""
        s1 = s[:, 0]
        margin = self.s0[entries] - (s[:, 1] if self.has_const else 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where((s1 > 0.0) & (margin > 0.0), margin / s1, np.inf)

    def reload(self, rhs: np.ndarray) -> None:
        """A new load: ``rhs`` on the free unknowns of the cut body (the constant loads'
        column kept)."""
        self.y[:, 0] = self.solver.linear.factor.solve(rhs)[self.free_at]

    def advance(self, tip: GrownTip, stop, load_at=None) -> tuple[np.ndarray, list]:
        """Break the bonds across ``tip``'s region one event at a time until ``stop(grown,
        compliance)`` says so, ``load_at(grown)`` (optional) giving the load's right-hand side
        before each event; returns :attr:`Growth.loads` and each event's bond entries."""
        entries = self.candidates[tip.index]
        entries = entries[~self.broken[entries]]
        a, b = self.bond_ends
        across = tip.segment.cuts(a, b) & (self.state0 == INTACT)
        target = float(self.energy[across].sum())
        loads, picks = [], []
        taken = 0.0
        while True:
            grown = tip.length * taken / target
            if load_at is not None:
                self.reload(load_at(grown))
            lam = np.where(self.broken[entries], np.inf, self._loads(entries))
            least = float(lam.min())
            if not np.isfinite(least) or stop(grown, self.compliance()):
                break
            # the load at which anything near the crack breaks next: a watched bond off the
            # crack's line may need less than the next one across it
            first = min(least, float(self._loads(self.watched).min(initial=np.inf)))
            loads.append((least, grown, first))
            pick = self._bond_of(entries, lam)
            picks.append(pick)
            self._break(pick)
            taken += float(self.energy[pick].sum())
        return np.array(loads, dtype=float).reshape(-1, 3), picks

    def grow(self, tip: GrownTip, t0: float) -> Growth:
        a, b = self.bond_ends
        across = tip.segment.cuts(a, b) & (self.state0 == INTACT)
        dx = self.model.lattice.dx
        start = self.snapshot()
        # the compliance of the body cut to the tip, which the grown one is to match
        self._break(np.flatnonzero(across))
        cut = self.compliance()
        self.restore(start)
        reached = []  # the length grown when the compliance reached the cut's

        def stop(grown: float, compliance: float) -> bool:
            if not reached and compliance >= cut:
                reached.append(grown)
            return bool(reached) and grown > reached[0] + dx

        series, picks = self.advance(tip, stop)
        matched = reached[0] if reached else None
        aim = tip.length if matched is None else matched
        if series.shape[0] == 0:
            raise CaseError(
                f"geometry.cracks[{tip.index}].tip",
                "grown",
                "is grown under the case's force, traction and displacement conditions, and "
                "they do not open this crack (impactors and velocities take no part in it)",
            )
        near = teeth(series, dx)
        if near.size == 0:
            raise CaseError(
                f"geometry.cracks[{tip.index}].growth",
                tip.length,
                f"could not be grown: the load breaks the bonds across the grown part only to "
                f"{series[-1, 1] if series.size else 0.0:.4g} m",
            )
        stop_at = int(near[np.argmin(np.abs(series[near, 1] - aim))])
        # back to the grown state: the events before ``stop_at``
        kept = np.concatenate(picks[:stop_at]) if stop_at else np.zeros(0, dtype=np.int64)
        self.restore(start)
        if kept.size:
            self._break(kept)
        return Growth(
            crack=tip.index,
            length=tip.length,
            grown=float(series[stop_at, 1]),
            matched=matched,
            bonds=int(kept.size // 2),
            events=len(series),
            arrest_load=float(series[stop_at, 2]),
            loads=series,
            unknowns=self.p,
            wall_s=time.perf_counter() - t0,
        )


class WholeStage(LinearStage):
    """The linear stage on the whole body, for a material whose stiffness is not a sum over
    bonds (LPS: a broken bond changes the dilatation of both its particles, so the stiffness
    changes over their families, beyond the bond's ends). Each new set of broken bonds is
    solved anew by the static solver's own linear solve (for LPS: CG on its tangent,
    preconditioned by its bond-based majorant, whose factor the broken bonds correct by
    Woodbury): the events cost a solve each, not a dense update."""

    def _setup_solve(self, ends: np.ndarray, tips: tuple[GrownTip, ...]) -> None:
        """The load's and the constant loads' right-hand sides: the residual at the
        prescribed displacements, the free unknowns at 0."""
        from perifrac.solvers.static import StaticSolve

        view = self.model
        self.state = StaticSolve.init(view, 1.0)  # its bond states: the stage's
        fixed = view.conditions.fixed.astype(bool)
        c = view.conditions
        rhs = []
        for lam in (1.0, 0.0):
            self.state.u[:] = np.where(fixed, lam * c.u_fix_load + c.u_fix_const, 0.0)
            r, _, _ = self.solver._residual(self.state, lam)
            rhs.append(r[self.solver.free])
        self.rhs = np.column_stack([rhs[0] - rhs[1], rhs[1]])
        self.has_const = bool(np.any(self.rhs[:, 1]))
        self.state.u[:] = 0.0
        self.p = self.solver.free.size
        self._solution = None
        self._start = float(self.rhs[:, 0] @ self._solve()[:, 0])

    def _solve(self) -> np.ndarray:
        """The load's and the constant loads' solutions on the free unknowns, for the bonds
        broken now (kept until they change)."""
        if self._solution is None:
            state, solver = self.state, self.solver
            load = solver._solve(state, self.rhs[:, 0].copy(), 1e-12)
            const = (
                solver._solve(state, self.rhs[:, 1].copy(), 1e-12)
                if self.has_const
                else np.zeros_like(load)
            )
            self._solution = np.column_stack([load, const])
        return self._solution

    def reload(self, rhs: np.ndarray) -> None:
        self.rhs[:, 0] = rhs
        self._solution = None

    def _loads(self, entries: np.ndarray) -> np.ndarray:
        n, d = self.model.n, self.d
        full = np.zeros((n * d, 2))
        full[self.solver.free] = self._solve()
        full = full.reshape(n, d, 2)
        rows, cols = self.rows[entries], self.cols[entries]
        xi = self.x[cols] - self.x[rows]
        du = full[cols] - full[rows]  # (ne, d, 2)
        return self._to_loads(
            entries, np.einsum("kd,kdc->kc", xi, du) / np.sum(xi * xi, 1)[:, None]
        )

    def _break(self, entries: np.ndarray) -> None:
        self.broken[entries] = True
        self.state.bond_state[entries] = BROKEN
        self._solution = None

    def compliance(self) -> float:
        return float(self.rhs[:, 0] @ self._solve()[:, 0]) - self._start

    def snapshot(self):
        return self.broken.copy()

    def restore(self, snap) -> None:
        self.broken = snap.copy()
        self.state.bond_state[:] = np.where(snap, BROKEN, self.state0)
        self._solution = None
