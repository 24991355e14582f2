"""A path's steps predicted bond event by bond event: the piecewise-linear path of the
linearised bonds through every change of a bond's branch, on the condensed path's unknowns
(issue 30).

With the bilinear law a bond's force over c is piecewise linear in its stretch s: elastic
(slope 1) up to s_y, then on its softening line (the negative slope -s_y / (s_c - s_y)) while
it loads past its largest stretch m, on its secant g(m) while it unloads or reloads below m,
the full slope in compression, 0 once broken. With the bonds' directions those of the
reference (the static solver's stiffness: its tangent leaves the rotations' geometric terms
to the residual), the equilibrium path between two *events* (a bond reaching s_y, s_c, m or
0) is a straight line in (u, lambda), and the next event along it is the smallest of the
bonds' distances to their thresholds over their stretch rates. So a step of the path need
not be found by Newton's method at all: it is followed exactly, event by event, each a
change of the tangent of a few bond entries.

The tangent is kept on the condensed path's active unknowns (:mod:`perifrac.solvers.condensed`):
with Z_aa the elastic base's flexibility there and D the stiffness change of the bonds off
their base weights, the condensed stiffness is S = Z_aa^-1 + D_aa, and its inverse

    W = S^-1 = Z_aa (I + D_aa Z_aa)^-1

is held (q x q). An event changes D in the blocks of a bond's two particles (E_P B E_Q^T),
and W by Woodbury's identity, W <- W - W_:P (I + B W_QP)^-1 B W_Q:, at O(|P| q^2); the rate
of the active unknowns per unit lambda, u' (S u' = the load's), follows at O(|P| q). New
active unknowns border W (their columns of Z, the new bonds still on their base). The
stretch rates of the active particles' bond entries are then gathers of u'.

The path's direction at each event: the sign of d lambda that makes the bonds on their
softening lines go on stretching (the energy they dissipate grows: past a limit point the
load falls, past a snap-back the gauge too), each softening bond that would then shorten
put on its secant, and one on its secant at m that would stretch put back on its line, until
the branches agree with the rates (a few rounds).

The predictor stops where the case's gauge reaches the step's target; the state it reaches
(u of the linearised increments, the bonds' largest stretches and breaks along the way)
is then equilibrated by the condensed Newton iteration at that gauge reading, with the
exact stretches: the accepted states are the full iteration's (Eq. 19 over every unknown).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from perifrac.bonds.arrays import BROKEN, INTACT
from perifrac.damage.softening import MAX_STRETCH, sliced
from perifrac.solvers.condensed import Unfit

#: the branches of a bond entry in the predictor: elastic (m <= s_y), loading on its
#: softening line (s = m > s_y), on its secant (0 < s < m), compressed after softening
#: (s <= 0 < s_y < m: the full force), broken (or broken at the base), never softening
ELASTIC, LOADING, SECANT, SHUT, GONE, HELD = range(6)
#: the events a predictor's step may take before it hands the state to the corrector
MAX_EVENTS = 50_000
#: events in a row that move the path by nothing, after which the step's predictor stops
STALLED = 1000
#: rounds of the branch choice at one event (a softening bond that would shorten goes on its
#: secant, one at m that would stretch back on its line)
BRANCH_ROUNDS = 12
#: the stretch rates of particles next to the active set (their Z rows times the forces) are
#: refreshed every this many events: they only tell when an elastic bond nears s_y there
NEIGHBOUR_REFRESH = 16
#: above this many changed unknowns an update of W is a new W (its O(q^3) beats Woodbury's
#: O(|P| q^2) there)
REBUILD_FRACTION = 0.25
#: the columns of pending Woodbury updates kept beside W (W0 - U V^T) before they are folded
#: into it by one matrix product: a rank-4 update of W itself streams all of W, twice
LAZY_RANK = 192
#: a bond's stretch rate below this fraction of the fastest softening bond's counts as none:
#: such a bond keeps its branch (a bond that hardly moves would otherwise flip between its
#: line and its secant at every event, each a change of W)
CHATTER = 1e-3
#: a bond within this fraction of its softening range below its largest stretch, at a step's
#: start, is on its line (the corrector's exact stretches leave the predictor's loading bonds
#: a hair below m; each would otherwise reload as the step's first events)
ON_LINE = 1e-4
#: a step's look-ahead: the bonds next to the active set whose stretch at the start's rates
#: would pass s_y within this many times the step join it before the step
LOOK_AHEAD = 1.0
#: the condensed path's active margin under the events (its own, 0.8 s_y, serves Newton's
#: steps, which must hold every bond that may soften within one): a bond's particles join
#: as it nears s_y, within a step's look-ahead, or as it reaches s_y on the set's boundary
EVENT_MARGIN = 0.95
#: the memory Z may take under the events, bytes: the process zone of a concrete beam at its
#: peak spans its ligament (l_ch = E G_F / f_t^2 = 0.34 m for the Petersson beam's 0.1 m):
#: 1000-2000 active particles at dx = 2.5 mm (measured), which a new base would hold again
EVENT_BYTES = 4 * 2**30
#: a growth of the set on the boundary takes with it the boundary's other particles whose
#: bonds are past this fraction of s_y (one batch of Z's columns, not one each)
GROW_MARGIN = 0.85


class EventPredictor:
    """The event-by-event predictor (module docstring) of a :class:`CondensedPath`, for the
    bilinear law. Holds W, u' and the entry weights W was made with, over the steps."""

    def __init__(self, path):
        self.path = path
        path.margin = EVENT_MARGIN
        path.limit = max(0, EVENT_BYTES // (8 * max(path.n_free, 1)))
        m = path.model
        self.model = m
        self.d = m.dim
        damage = m.material.damage
        nb = m.bonds.n_entries
        self.sy = np.broadcast_to(np.asarray(damage.elastic_limit, float), (nb,)).copy()
        self.sc = np.broadcast_to(np.asarray(damage.critical, float), (nb,)).copy()
        with np.errstate(divide="ignore", invalid="ignore"):
            self.slope = np.where(self.sc > self.sy, -self.sy / (self.sc - self.sy), 0.0)
        b = m.bonds.arrays
        self.coef = np.asarray(m.material.bond_moduli(b), float)
        x = m.lattice.points
        rows = path.rows
        self.e = (x[b.indices] - x[rows]) / b.length[:, None]
        self.length = b.length
        self.damage = damage
        self.drive_flat = path.drive.reshape(-1)
        self.fixed_flat = path.fixed.ravel()
        self.W: np.ndarray | None = None
        self.up: np.ndarray | None = None
        self.weights: np.ndarray | None = None  # per entry, what W holds (base elsewhere)
        self.q = 0
        self.base_count = -1
        self.updates = 0  # Woodbury updates of W
        self.failures = 0  # steps whose corrector failed: the condensed steps took them
        self.drift: np.ndarray | None = None
        self.drift_dg = 0.0
        self.predicted = None
        self.det_sign = 1.0  # the sign of det S
        self.orientation = 1.0  # sigma det S: constant along the path
        self.version = 0  # counts the changes of the weights (the chord's D is cached)
        self._chord_key = None
        self._chord_d = None

    @staticmethod
    def eligible(solver) -> bool:
        """The bilinear law, on a condensed path."""
        damage = solver.model.material.damage
        return getattr(damage, "law", None) == "bilinear"

    # -- W ---------------------------------------------------------------------------------
    def _z(self, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        p = self.path
        return p.pool[p.act[rows]][:, cols]

    def _coo(self, entries: np.ndarray, change: np.ndarray):
        """D's triplets (rows, columns: global dofs; values) of the bond ``entries``, each
        times its ``change`` of weight."""
        p = self.path
        m = self.model
        scale = p.scale
        scale[entries] = change
        rows, cols, vals = m.material.entry_stiffness_coo(
            m.lattice.points, p.rows, m.bonds.arrays, entries, scale
        )
        scale[entries] = 0.0
        return rows, cols, vals

    def _modified(self) -> np.ndarray:
        return np.flatnonzero(self.weights != self.path.base)

    def _active_coo(self, entries: np.ndarray, change: np.ndarray):
        """D's triplets of ``entries`` times ``change`` on the active unknowns: (rows and
        columns as active positions, values, the rows' drive part, the inner and the drive
        triplets). Raises :class:`Unfit` where a triplet reaches a free unknown off the set."""
        rows, cols, vals = self._coo(entries, change)
        ra, ca = self._apos[rows], self._apos[cols]
        on = ra >= 0
        off_set = on & (ca < 0)
        if np.any(off_set & ~self.fixed_flat[cols] & (vals != 0.0)):
            raise Unfit("a softening bond reaches past the active set")
        drive = off_set & self.fixed_flat[cols]
        drive_vals = vals[drive] * self.drive_flat[cols[drive]]
        return ra, ca, vals, on, on & (ca >= 0), drive, drive_vals

    def _d_matrix(self, entries: np.ndarray):
        """D of ``entries`` (their weights off the base) on the active unknowns (q x q,
        sparse) and its drive part D_ad drive (q,)."""
        q = self.q
        change = self.weights[entries] - self.path.base[entries]
        ra, ca, vals, _, inner, drive, drive_vals = self._active_coo(entries, change)
        dm = sp.csr_matrix((vals[inner], (ra[inner], ca[inner])), shape=(q, q))
        g = np.zeros(q)
        np.add.at(g, ra[drive], drive_vals)
        return dm, g

    def _tangent_d(self):
        """D and its drive part (:meth:`_d_matrix`) of W's weights, made once per change of
        them."""
        key = (self.q, self.version)
        if self._chord_key != key:
            self._chord_d = self._d_matrix(self._modified())
            self._chord_key = key
        return self._chord_d

    def _rebuild(self) -> None:
        """W and u' anew from the weights: W = Z (I + D Z)^-1, u' = (I - W D)(v - Z g)."""
        p = self.path
        q = self.q
        self._lazy(q)
        if not q:
            self.det_sign = 1.0
            self.W, self.up = np.zeros((0, 0)), np.zeros(0)
            return
        z = p.pool[p.act][:, :q]
        dm, g = self._d_matrix(self._modified())
        va = p.v[p.act]
        if dm.nnz == 0:
            self.det_sign = 1.0
            self.W = z.copy()
            self.up = va.copy()
        else:
            c = np.eye(q) + dm @ z
            lu = sla.lu_factor(c, check_finite=False)
            self.det_sign = _lu_sign(lu)  # sign det S = sign det C (det Z > 0)
            self.W = sla.lu_solve(lu, z.T, trans=1, check_finite=False).T.copy()
            rhs = va - z @ g
            self.up = rhs - self.W @ (dm @ rhs)

    def _lazy(self, q: int) -> None:
        """No pending updates: W = W0 (the pending ones are W0 - U V^T, U and V q x r)."""
        self.U = np.zeros((q, LAZY_RANK), order="F")
        self.V = np.zeros((q, LAZY_RANK), order="F")
        self.r = 0

    def _fold(self) -> None:
        """W0 <- W0 - U V^T: the pending updates into W (one matrix product)."""
        if self.r:
            self.W -= self.U[:, : self.r] @ self.V[:, : self.r].T
            self.r = 0

    def _w_cols(self, cols: np.ndarray) -> np.ndarray:
        r = self.r
        return self.W[:, cols] - self.U[:, :r] @ self.V[cols, :r].T

    def _w_rows(self, rows: np.ndarray) -> np.ndarray:
        r = self.r
        return self.W[rows] - self.U[rows, :r] @ self.V[:, :r].T

    def _w_times(self, x: np.ndarray) -> np.ndarray:
        r = self.r
        return self.W @ x - self.U[:, :r] @ (self.V[:, :r].T @ x)

    def _border(self) -> None:
        """New active unknowns (the condensed path's set grew): W and u' bordered with their
        columns of Z, their bonds on the base (the weights are then brought up to date)."""
        p = self.path
        q0, q1 = self.q, p.act.size
        old = np.arange(q0)
        new = np.arange(q0, q1)
        z_an = self._z(old, new)
        z_nn = self._z(new, new)
        self._fold()
        self.q = q1
        self._positions()
        # D on the old unknowns only (the new ones' entries are on the base)
        dm, g = self._d_matrix(self._modified())
        dm = dm[:q0][:, :q0]
        g = g[:q0]
        w = self.W
        dz = dm @ z_an  # D Z_aN, (q0, n)
        w_an = z_an - w @ dz  # (I - W D) Z_aN
        z_na = self._z(new, old)
        w_na = z_na - (dm.T @ z_na.T).T @ w  # Z_Na (I + D Z)^-1 = Z_Na - Z_Na D W
        out = np.empty((q1, q1))
        out[:q0, :q0] = w
        out[:q0, q0:] = w_an
        out[q0:, :q0] = w_na
        out[q0:, q0:] = z_nn - w_na @ dz
        self.W = out
        self._lazy(q1)
        force = -(dm @ self.up + g)  # the D forces per unit lambda at the old unknowns
        up_n = p.v[p.act[new]] + z_na @ force
        self.up = np.concatenate([self.up, up_n])

    def _positions(self) -> None:
        p = self.path
        m = self.model
        apos = np.full(m.n * self.d, -1, dtype=np.int64)
        apos[p.solver.free[p.act[: self.q]]] = np.arange(self.q)
        self._apos = apos

    def _update(self, entries: np.ndarray, new_weights: np.ndarray) -> None:
        """The ``entries`` take ``new_weights``: W and u' by Woodbury's identity (or anew
        where the change spans many unknowns)."""
        change = new_weights - self.weights[entries]
        keep = change != 0.0
        entries, change, new_weights = entries[keep], change[keep], new_weights[keep]
        if not entries.size:
            return
        ra, ca, vals, on, inner, drive, drive_vals = self._active_coo(entries, change)
        self.weights[entries] = new_weights
        self.version += 1
        prow = np.unique(ra[on])
        if prow.size > REBUILD_FRACTION * self.q:
            self._rebuild()
            return
        qcol = np.unique(ca[inner])
        wp = np.full(self.q, -1, dtype=np.int64)
        wp[prow] = np.arange(prow.size)
        wq = np.full(self.q, -1, dtype=np.int64)
        wq[qcol] = np.arange(qcol.size)
        b = np.zeros((prow.size, qcol.size))
        np.add.at(b, (wp[ra[inner]], wq[ca[inner]]), vals[inner])
        dg = np.zeros(prow.size)
        np.add.at(dg, wp[ra[drive]], drive_vals)
        w_p = self._w_cols(prow)
        w_q = self._w_rows(qcol)
        cap = np.eye(prow.size) + b @ w_q[:, prow]
        self.det_sign *= float(np.sign(np.linalg.det(cap)))  # det S' = det S det(cap)
        x = np.linalg.solve(cap, b @ w_q)  # W' = W - w_p x
        k = prow.size
        if self.r + k > LAZY_RANK:
            self._fold()
        if k > LAZY_RANK:
            self.W -= w_p @ x
        else:
            self.U[:, self.r : self.r + k] = w_p
            self.V[:, self.r : self.r + k] = x.T
            self.r += k
        rho = b @ self.up[qcol] + dg
        self.up -= (w_p - w_p @ x[:, prow]) @ rho
        self.updates += 1

    def sync(self) -> None:
        """W for the condensed path's base and active set: made anew on a new base, bordered
        where the set grew."""
        p = self.path
        if self.W is None or self.base_count != p.rebases:
            self.base_count = p.rebases
            self.weights = p.base.astype(float).copy()
            self.version += 1
            self.q = p.act.size
            self._positions()
            self._rebuild()
        elif p.act.size > self.q:
            self._border()

    # -- a step ----------------------------------------------------------------------------
    def predict(self, state, gauge, target: float, limit: float) -> float | None:
        """Move ``state`` along the linearised path from its equilibrium to where ``gauge``
        reads ``target``, event by event: its u, lambda, the bonds' largest stretches and
        breaks. Returns the gauge's linearised reading there (``target``, or where the
        events ran out), None where it cannot (the state as it was then is the caller's to
        restore). ``limit``: the gauge may go back (a snap-back) by at most this."""
        p = self.path
        s = p.solver
        if p.base is None:
            p._rebase(state)
        stretch_all = s._stretches(state.u)
        grad = gauge.gradient(state.u)
        gauge_p = np.flatnonzero(np.any(grad != 0.0, axis=1))
        value0 = gauge.value(state.u)
        try:
            p._kept_space(state, p._active_particles(state, stretch_all), gauge_p, stretch_all)
            self.sync()
            ahead = self._ahead(state, stretch_all, grad, target - value0)
            if ahead.size:
                p._kept_space(state, np.union1d(p.order, ahead), gauge_p, stretch_all)
                self.sync()
        except Unfit:
            return None
        walk = _Walk(self, state, stretch_all, grad, gauge_p, value0)
        while True:
            try:
                out = walk.run(target, limit)
            except Unfit:
                return None
            if out is None:
                return None
            walk.place(final=out != "grow")
            if out != "grow":
                break
            try:
                walk.regrow()
            except Unfit:
                return None
        reached = walk.g_now
        if out in ("stall", "back"):
            if walk.g_now <= value0:
                return None
            reached = gauge.value(state.u)
        # the last step's correction (the rotations' terms the linear bonds leave out),
        # scaled to this step's gauge increment
        self.predicted = (state.u.copy(), reached - value0)
        if self.drift is not None and self.drift_dg > 0.0:
            state.u += ((reached - value0) / self.drift_dg) * self.drift
        p.chord = self
        return reached

    def chord(self, ra: np.ndarray, entries=None, weights=None):
        """The condensed Newton iteration's parts on W's tangent, the ``entries`` at their
        tangent ``weights`` first (Woodbury's identity on W for those that changed): a =
        C^-1 ra = ra - D W ra and bb = -(D u' + D_ad drive), C = I + D Z."""
        if self.path.act.size != self.q:
            self.sync()  # the corrector's set grew: bordered
        if entries is not None:
            self._update(entries, weights)
        dm, g = self._tangent_d()
        a = ra - dm @ self._w_times(ra)
        bb = -(dm @ self.up + g)
        return a, bb

    def whole_step(self, r_free: np.ndarray, grad: np.ndarray, gap: float):
        """A Newton step on every unknown with the linearised tangent K0 + D (Woodbury's
        identity on the base factor: du = y + Z delta, y = K0^-1 r, delta = -C^-1 D y_a,
        C^-1 = I - D W) and the gauge's constraint (lambda moves by mu along u', the load's
        rate): (du on the free unknowns, mu). One back-substitution."""
        p = self.path
        s = p.solver
        if p.act.size != self.q:
            self.sync()
        dm, gd = self._tangent_d()
        bb = -(dm @ self.up + gd)  # the forces per unit lambda (chord's bb)
        y = np.asarray(s.linear.factor.solve(r_free)).reshape(-1)
        z = p.pool[:, : self.q] if self.q else np.zeros((p.n_free, 0))
        ya = y[p.act[: self.q]]
        dy = dm @ ya
        delta = -(dy - dm @ self._w_times(dy))
        # the gauge's reading of both parts, from its rows of Z alone
        g = grad.reshape(-1)
        gdofs = np.flatnonzero(g != 0.0)
        gpos = p.free_pos[gdofs]
        free_g = gpos >= 0
        rows = gpos[free_g]
        gf = g[gdofs][free_g]
        zg = z[rows]
        gr = float(gf @ (y[rows] + zg @ delta))
        gl = float(gf @ (p.v[rows] + zg @ bb))
        gl += float(g[gdofs][~free_g] @ self.drive_flat[gdofs[~free_g]])
        mu = (gap - gr) / gl if gl != 0.0 else 0.0
        return y + z @ (delta + mu * bb) + mu * p.v, mu

    def converged(self, state) -> None:
        """The corrector accepted the predicted step: its correction is the next step's
        drift."""
        if self.predicted is None:
            return
        u, dg = self.predicted
        self.drift = state.u - u
        self.drift_dg = dg
        self.predicted = None

    def _ahead(self, state, stretch, grad, dg: float) -> np.ndarray:
        """The particles of the elastic bonds that may pass s_y within the gauge's step
        ``dg`` (:data:`LOOK_AHEAD` times it at the rates of the step's start):
        they join the active set before the events start, so that no bond off it softens
        unseen."""
        p = self.path
        s = p.solver
        m = self.model
        d = self.d
        b = m.bonds.arrays
        upf = np.zeros(m.n * d)
        upf[self.fixed_flat] = self.drive_flat[self.fixed_flat]
        upf[s.free] = p.v
        known = np.ones(m.n, bool)  # the particles whose u' is known: all while D is empty
        if self.q:
            # u' = v + Z f' on the active set and its neighbours (their rows of Z); the
            # elastic v elsewhere is no rate of a softened body (past the peak its far field
            # unloads), so only the bonds within that ring are looked ahead
            sp_ = p.space
            known[:] = False
            known[sp_.near_particles] = True
            ent = sp_.entries
            upf[s.free[p.act[: self.q]]] = self.up
            force = self._forces(ent, p.rows[ent], self.weights[ent], upf, d)
            upf[sp_.near_dofs] = sp_.vs + sp_.zs[:, : self.q] @ force
        gate = float(np.sum(grad * upf.reshape(-1, d)))
        if gate == 0.0:
            return np.zeros(0, dtype=np.int64)
        u2 = upf.reshape(-1, d)
        look = (state.bond_state == INTACT) & known[p.rows] & known[b.indices]
        k = np.flatnonzero(look)
        r = np.einsum("kd,kd->k", self.e[k], u2[b.indices[k]] - u2[p.rows[k]]) / self.length[k]
        reach = stretch[k] + LOOK_AHEAD * np.maximum((dg / gate) * r, 0.0)  # the stretching
        k = k[reach > self.sy[k]]
        return np.unique(np.concatenate([p.rows[k], b.indices[k]]))

    def _secants(self, m_e: np.ndarray, ent: np.ndarray) -> np.ndarray:
        """g(m) of the bond entries ``ent``."""
        law = sliced(self.damage, ent)
        return 1.0 - law.bond_damage({MAX_STRETCH: m_e}, np.full(m_e.size, INTACT))

    def _weights(self, code, m_e, ent) -> np.ndarray:
        """The entries' tangent weights on their branches."""
        w = np.ones(ent.size)
        loading = code == LOADING
        w[loading] = self.slope[ent][loading]
        secant = code == SECANT
        w[secant] = self._secants(m_e[secant], ent[secant])
        w[code == GONE] = 0.0
        return w

    def _forces(self, ent, i, weights, upf, d) -> np.ndarray:
        """The D forces per unit lambda at the active unknowns: sum over the entries off
        their base of c (w - w0) s' e on their rows."""
        p = self.path
        change = weights - p.base[ent]
        on = change != 0.0
        if not on.any():
            return np.zeros(self.q)
        e = self.e[ent[on]]
        jj = self.model.bonds.arrays.indices[ent[on]]
        ii = i[on]
        rate = np.einsum("kd,kd->k", e, upf[jj[:, None] * d + np.arange(d)]
                         - upf[ii[:, None] * d + np.arange(d)]) / self.length[ent[on]]  # fmt: skip
        mag = self.coef[ent[on]] * change[on] * rate
        rows = (ii[:, None] * d + np.arange(d)).ravel()
        vals = (mag[:, None] * e).ravel()
        pos = self._apos[rows]
        keep = pos >= 0
        return np.bincount(pos[keep], vals[keep], minlength=self.q)

    def _h(self, s, mm, ent) -> np.ndarray:
        """The force over c of the entries at stretch s and largest stretch m (the secant
        law: g(max(m, s)) s in tension, s in compression)."""
        g = self._secants(np.maximum(mm, s), ent)
        return np.where(s > 0.0, g * s, s)


class _Walk:
    """One stretch of a step's events on one active set (a growth of the set starts the
    next): the tracked entries (the active particles' rows), their branches, stretches and
    largest stretches, and the rates u' of the dofs they read."""

    def __init__(self, pred: EventPredictor, state, stretch_all, grad, gauge_p, value0):
        self.pred = pred
        self.state = state
        self.grad = grad
        self.gauge_p = gauge_p
        self.value0 = value0
        self.g_now = value0
        self.lam = state.load_factor
        self._start(stretch_all)

    def _start(self, stretch_all) -> None:
        pred, state = self.pred, self.state
        p = pred.path
        m = pred.model
        d = pred.d
        sp_ = p.space
        ent = sp_.entries
        self.ent = ent
        self.i = p.rows[ent]
        self.j = m.bonds.arrays.indices[ent]
        self.start_u = state.u.copy()
        self.lam0 = self.lam
        self.s = stretch_all[ent].copy()
        self.m = state.history[MAX_STRETCH][ent].copy()
        self.before = (self.s.copy(), self.m.copy())
        self.sy, self.sc = pred.sy[ent], pred.sc[ent]
        self.code = self._classify(state.bond_state[ent], p.base[ent])
        self.dofs_i = self.i[:, None] * d + np.arange(d)
        self.dofs_j = self.j[:, None] * d + np.arange(d)
        apos = pred._apos
        # an end off the active set, on free unknowns: such an entry stays elastic, and its
        # reaching s_y grows the set
        self.boundary = ~np.all((apos[self.dofs_j] >= 0) | pred.fixed_flat[self.dofs_j], axis=1)
        self.weights = pred._weights(self.code, self.m, ent)
        pred._update(ent, self.weights)
        # u' on every dof the entries and the gauge read: the active ones from the
        # predictor, the fixed ones the drive's, their neighbours' by Z's rows
        self.upf = np.zeros(m.n * d)
        self.upf[pred.fixed_flat] = pred.drive_flat[pred.fixed_flat]
        nd = sp_.near_dofs
        off = apos[nd] < 0
        self.nn_dofs = nd[off]
        self.zs_n = sp_.zs[off][:, : pred.q]
        self.vs_n = sp_.vs[off]
        self.act_g = p.solver.free[p.act[: pred.q]]
        gdofs = (self.gauge_p[:, None] * d + np.arange(d)).ravel()
        g = np.flatnonzero(np.isin(self.nn_dofs, gdofs))  # the gauge's, fresh every event
        self.g_dofs, self.zs_g, self.vs_g = self.nn_dofs[g], self.zs_n[g], self.vs_n[g]

    def _classify(self, bond_state, base) -> np.ndarray:
        s, m, sy, sc = self.s, self.m, self.sy, self.sc
        code = np.full(s.size, ELASTIC)
        code[m > sy] = SECANT
        # on its line where the corrector left it a hair below m (the rotations' terms)
        code[(code == SECANT) & (s >= m - ON_LINE * (sc - sy))] = LOADING
        code[(code == SECANT) & (s <= 0.0)] = SHUT
        code[bond_state != INTACT] = HELD
        code[(bond_state == BROKEN) | (base == 0.0)] = GONE
        code[(code == LOADING) & (s >= sc)] = GONE
        return code

    def _rates(self, refresh: bool):
        """The tracked entries' stretch rates and the gauge's, per unit lambda."""
        pred, upf = self.pred, self.upf
        upf[self.act_g] = pred.up
        force = pred._forces(self.ent, self.i, self.weights, upf, pred.d)
        if refresh:
            upf[self.nn_dofs] = self.vs_n + self.zs_n @ force
        else:
            upf[self.g_dofs] = self.vs_g + self.zs_g @ force
        diff = upf[self.dofs_j] - upf[self.dofs_i]
        r = np.einsum("kd,kd->k", pred.e[self.ent], diff) / pred.length[self.ent]
        return r, float(np.sum(self.grad * upf.reshape(self.grad.shape)))

    def _branches(self, r, rg):
        """The branches made to agree with the rates (a few rounds) and the direction:
        (r, rg, sigma, tiny)."""
        pred, code = self.pred, self.code
        for _ in range(BRANCH_ROUNDS):
            loading = code == LOADING
            # the path's orientation: d lambda changes its sign where det S does
            sigma = pred.orientation * pred.det_sign
            fastest = np.abs(r[loading]) if loading.any() else np.abs(r)
            tiny = CHATTER * float(np.max(fastest, initial=0.0))
            off = loading & (sigma * r < -tiny)
            if 2 * np.count_nonzero(off) > np.count_nonzero(loading):
                # that way most softening bonds would unload at once (past a limit point the
                # determinant's sign flips back as they do): the path goes the other way
                pred.orientation = -pred.orientation
                sigma = -sigma
                off = loading & (sigma * r < -tiny)
            back = (code == SECANT) & (self.s >= self.m) & (sigma * r > tiny)
            if not (off.any() or back.any()):
                break
            code[off] = SECANT
            code[back] = LOADING
            self._change(off | back)
            r, rg = self._rates(False)
        return r, rg, sigma, tiny

    def _change(self, flip) -> None:
        """The ``flip`` entries take their branches' weights: W by Woodbury."""
        pred = self.pred
        k = np.flatnonzero(flip)
        new = pred._weights(self.code[k], self.m[k], self.ent[k])
        pred._update(self.ent[k], new)
        self.weights[k] = new

    def run(self, target: float, limit: float) -> str | None:
        """Events until the gauge reads ``target`` ("target"), the set must grow ("grow"),
        the gauge went back by more than ``limit`` ("back") or the events stall ("stall");
        None where the direction cannot be had."""
        code, s, m, sy, sc = self.code, self.s, self.m, self.sy, self.sc
        events = 0
        since = NEIGHBOUR_REFRESH
        stalled = 0
        while True:
            r, rg = self._rates(since >= NEIGHBOUR_REFRESH)
            since = 0 if since >= NEIGHBOUR_REFRESH else since + 1
            r, rg, sigma, tiny = self._branches(r, rg)
            rho = sigma * r
            up, down = rho > tiny, rho < -tiny
            dist = np.full(s.size, np.inf)
            to = (code == ELASTIC) & (rho > 0.0)  # to s_y
            dist[to] = (sy[to] - s[to]) / rho[to]
            to = (code == LOADING) & up  # to s_c
            dist[to] = (sc[to] - s[to]) / rho[to]
            to = (code == SECANT) & up  # back to m
            dist[to] = (m[to] - s[to]) / rho[to]
            to = ((code == SECANT) & down) | ((code == SHUT) & up)  # through 0
            dist[to] = -s[to] / rho[to]
            dist = np.maximum(dist, 0.0)
            grate = sigma * rg
            dg = (target - self.g_now) / grate if grate > 0.0 else np.inf
            step = float(dist.min(initial=np.inf))
            reached = dg <= step
            step = dg if reached else step
            if not np.isfinite(step):
                return None
            s += step * rho
            self.lam += sigma * step
            self.g_now += step * grate
            on = code == LOADING
            m[on] = np.maximum(m[on], s[on])
            if reached:
                self.g_now = target
                return "target"
            stalled = stalled + 1 if step == 0.0 else 0
            if stalled > STALLED or events > MAX_EVENTS:
                return "stall"
            if self.g_now < self.value0 - limit:
                return "back"
            hit = dist <= step * (1.0 + 1e-12) + 1e-300
            self.grow = hit & self.boundary & (code == ELASTIC)
            if self.grow.any():
                return "grow"
            loads = hit & (code == ELASTIC)
            s[loads] = np.maximum(s[loads], sy[loads])
            m[loads] = s[loads]
            breaks = hit & (code == LOADING)
            s[breaks] = sc[breaks]
            m[breaks] = sc[breaks]
            reloads = hit & (code == SECANT) & up
            s[reloads] = m[reloads]
            shuts = hit & (code == SECANT) & down
            opens = hit & (code == SHUT)
            s[shuts | opens] = 0.0
            code[loads | reloads] = LOADING
            code[breaks] = GONE
            code[shuts] = SHUT
            code[opens] = SECANT
            self._change(hit)
            events += 1

    def regrow(self) -> None:
        """The set grown by the boundary's particles that reached s_y or near it, and the
        walk started again from the state placed."""
        pred, state = self.pred, self.state
        p = pred.path
        stretch_all = p.solver._stretches(state.u)
        near = self.boundary & (self.s > GROW_MARGIN * self.sy)
        join = np.union1d(p._active_particles(state, stretch_all), self.j[near | self.grow])
        p._kept_space(state, join, self.gauge_p, stretch_all)
        pred.sync()
        self._start(stretch_all)

    def place(self, final: bool) -> None:
        """u = u0 + Z d_delta + d_lambda v, d_delta the tracked entries' forces off their
        base (the law's, from their stretches and largest stretches before and after), and
        the entries' largest stretches and breaks. At a step's ``final`` place the bonds
        still on their lines keep the m they had, and those that broke on the way stay
        whole: the corrector's exact stretches judge them (the linear ones are off by the
        rotations' terms, and damage would keep that error for good); those that went past
        a largest stretch and back keep it."""
        pred, state = self.pred, self.state
        p = pred.path
        ent, code = self.ent, self.code
        base = p.base[ent]
        s0, m0 = self.before
        h0 = np.where(base == 0.0, 0.0, pred._h(s0, m0, ent))
        h1 = np.where((base == 0.0) | (code == GONE), 0.0, pred._h(self.s, self.m, ent))
        extra = pred.coef[ent] * ((h1 - h0) - base * (self.s - s0))
        rows = self.dofs_i.ravel()
        vals = (extra[:, None] * pred.e[ent]).ravel()
        pos = pred._apos[rows]
        keep = pos >= 0
        delta = np.bincount(pos[keep], vals[keep], minlength=pred.q)
        flat = state.u.reshape(-1)
        flat[:] = self.start_u.reshape(-1)
        flat[p.solver.free] += (self.lam - self.lam0) * p.v
        if pred.q:
            flat[p.solver.free] += p.pool[:, : pred.q] @ delta
        c = pred.model.conditions
        fixed = p.fixed_dofs
        flat[fixed] = self.lam * c.u_fix_load.reshape(-1)[fixed] + c.u_fix_const.reshape(-1)[fixed]
        state.load_factor = self.lam
        hist = state.history[MAX_STRETCH]
        intact = state.bond_state[ent] == INTACT
        gone = (code == GONE) & intact
        if final:
            kept = intact & (code != LOADING) & ~gone
            hist[ent[kept]] = np.maximum(hist[ent[kept]], self.m[kept])
            return
        hist[ent[intact]] = np.maximum(hist[ent[intact]], self.m[intact])
        state.bond_state[ent[gone]] = BROKEN


def _lu_sign(lu) -> float:
    """The sign of the determinant of a matrix from its LU factor (scipy's lu_factor): the
    signs of U's diagonal and the parity of the row interchanges."""
    factor, pivots = lu
    flips = np.count_nonzero(pivots != np.arange(pivots.size))
    return float(np.prod(np.sign(np.diag(factor))) * (-1.0) ** flips)
