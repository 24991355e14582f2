"""A path's equilibrium on the process zone's unknowns: the static solver's gauge-controlled
steps with softening bonds, condensed by the factor of the elastic body (issue 30).

Softening and broken bonds lie in a narrow process zone; everywhere else the body is linear
to within its small rotations. With K0 the stiffness of the bonds' base weights ``w0`` (1
intact, 0 broken when the factor was made) and E the columns of the identity at the free
unknowns of every particle that has a bond off its base weight (the *active* unknowns, q of
them), Z = K0^{-1} E (n x q, solved once per unknown and kept over the path's steps), every
displacement of a step is

    u = u_b + Z delta + mu v,    lambda = lambda_b + mu,    v = K0^{-1} dR/dlambda(w0),

so the residual off the active unknowns does not change with (delta, mu) but by the
rotations' geometric terms: K0 Z is E there, and the stiffness change D of the active bonds
has its rows on the active unknowns (and the drive's). The Newton iteration of
:meth:`perifrac.solvers.static.StaticSolve._equilibrate_secant` (the consistent tangent,
its line search, the secant step as fallback, the gauge's bordered constraint) then runs on
the q + 1 unknowns (delta, mu): the residual on the active particles' rows alone (the force
kernel over those rows, :func:`perifrac.kernels.forces.rows_force`), the matrix
C = I + D_aa Z_aa (dense, q x q). A step's corrections cost no back-substitution and no
evaluation over the whole body. Once the active rows balance, the whole residual is taken:
where Eq. (19) holds the step is done (the bonds judged over the whole body, as the full
iteration's); else its rest (the rotations' terms, off the active unknowns) moves u_b by
one back-substitution, K0^{-1} r_rest, and where a bond off the active set left its base
weight its particles join the set (their columns of Z solved) and the iteration goes on.

The accepted states are those of the full iteration: Eq. (19) over every unknown and the
gauge on its target, the bonds judged over the whole body from the last converged load's
history. Only the path to them differs.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from perifrac.bonds.arrays import BROKEN, INTACT
from perifrac.damage.softening import MAX_STRETCH, sliced
from perifrac.solvers.forcing import Outcome
from perifrac.solvers.linear import SOLVE_BLOCK
from perifrac.solvers.state import State

#: a bond whose stretch passes this fraction of s_y makes its particles active at a step's
#: start: they are in the set before the bond softens, so that few steps grow it mid-way
ACTIVE_MARGIN = 0.8
#: the memory Z may take, bytes (its columns are n floats each)
CONDENSED_BYTES = 2 * 2**30
#: the inner iteration's tolerance on the active rows, a fraction of Eq. (19)'s beta: the
#: whole residual then meets beta with the rest's share
INNER_FRACTION = 0.25
#: rounds of the outer check (the whole residual) a step may take
OUTER_ROUNDS = 8


class Unfit(RuntimeError):
    """The condensed iteration cannot take this state (too many active unknowns, a loose
    particle): the full iteration takes the step."""


@dataclasses.dataclass
class _Space:
    """The active set of one stretch of iterations: particles, unknowns and Z's rows."""

    particles: np.ndarray  # the active particles, in the order they came
    act: np.ndarray  # their free unknowns, positions in solver.free, in the same order
    z: np.ndarray  # K0^-1 E_act, (n_free, q)
    zaa: np.ndarray  # z[act]
    near_dofs: np.ndarray  # the free dofs (global, flat) of the active particles, their
    #: neighbours and the gauge's
    near_particles: np.ndarray  # the particles of near
    zs: np.ndarray  # z[near]
    vs: np.ndarray  # v[near]
    entries: np.ndarray  # bond entries of the active particles' rows
    owners: np.ndarray  # their rows
    local: np.ndarray  # positions of the active unknowns in the rows' flat (n_p d) force
    apos: np.ndarray  # global flat dof -> position in act, -1 elsewhere
    vs_act: np.ndarray  # v[act]
    damage: object  # the softening law of ``entries`` alone


class CondensedPath:
    """The condensed equilibrium of a path's steps (module docstring) for a
    :class:`~perifrac.solvers.static.StaticSolve` with softening bonds: serial, a direct
    factor, a lattice body without contact, pins or loose particles. Holds the base factor's
    Z columns (kept over the steps) and v."""

    def __init__(self, solver, gauge_floor: float, line_search: tuple[float, ...]):
        self.solver = solver
        #: the full iteration's GAUGE_FLOOR and LINE_SEARCH (its Newton step's lengths)
        self.gauge_floor = gauge_floor
        self.line_search = line_search
        m = solver.model
        self.model = m
        self.n_free = solver.free.size
        self.limit = max(0, CONDENSED_BYTES // (8 * max(self.n_free, 1)))
        c = m.conditions
        self.fixed = c.fixed.astype(bool)
        self.drive = np.where(self.fixed, c.u_fix_load, 0.0)
        self.fixed_dofs = np.flatnonzero(self.fixed.ravel())
        ndof = m.n * m.dim
        self.free_pos = np.full(ndof, -1, dtype=np.int64)
        self.free_pos[solver.free] = np.arange(self.n_free)
        self.rows = solver._entry_rows
        self._reset()
        self.v: np.ndarray | None = None
        self.base: np.ndarray | None = None  # w0, the base factor's weights
        self.scale = np.zeros(m.bonds.n_entries)  # a scratch (nb,) of D's entry weights
        self.sy = np.broadcast_to(
            np.asarray(m.material.damage.elastic_limit, float), (m.bonds.n_entries,)
        )
        self.rebases = 0
        self.outer_solves = 0
        #: the event predictor whose tangent serves the next call's corrections
        self.chord = None
        #: the fraction of s_y past which a bond's particles join the active set
        self.margin = ACTIVE_MARGIN

    #: what solver_info reports of it: the active unknowns (Z's columns), the
    #: back-substitutions of the residual's rest, the factorisations of the base
    COUNTS = ("condensed_unknowns", "condensed_rest_solves", "condensed_rebases")

    def counts(self) -> dict[str, int]:
        """solver_info's counts (:data:`COUNTS`)."""
        values = (int(self.act.size), self.outer_solves, self.rebases)
        return dict(zip(self.COUNTS, values, strict=True))

    def order_ranks(self) -> np.ndarray:
        """Each particle's place in the active set's order, 1, 2, ... (0: not in it), as
        floats: a checkpoint's array, so that a resumed path solves the same columns in the
        same order (:meth:`resume`)."""
        ranks = np.zeros(self.model.n)
        ranks[self.order] = np.arange(1, self.order.size + 1)
        return ranks

    def resume(self, weights: np.ndarray, ranks: np.ndarray) -> None:
        """The base and the active set of a checkpoint (:meth:`order_ranks`), its factor just
        made again from ``weights`` (the same matrix, so the same factor)."""
        self._base_from(weights)
        self.rebases -= 1  # made again: the run's earlier part counted it
        held = np.flatnonzero(ranks > 0)
        self._extend(held[np.argsort(ranks[held], kind="stable")])

    def _reset(self) -> None:
        """Forget the active set and Z."""
        #: the active particles in the order they came, their free unknowns (positions in
        #: solver.free) in the same order, and Z's columns of those, in a pool (n_free, cap)
        self.order = np.zeros(0, dtype=np.int64)
        self.act = np.zeros(0, dtype=np.int64)
        self.pool: np.ndarray | None = None
        self.space: _Space | None = None  # the active set of the last step

    @staticmethod
    def eligible(solver) -> bool:
        """Whether the condensed iteration can take this solver's path steps."""
        m = solver.model
        return (
            solver.softening
            and solver.spec.path_iteration in ("condensed", "events")
            and solver.spec.control is not None
            and m.comm.size == 1
            and solver.method in ("pardiso", "cholmod", "splu")
            and solver.platens is None
            and solver.short_range is None
            and solver.rigid is None
            and solver.rhs_weights is None
            and not solver.krylov
            and solver.soft_pins.size == 0
            and getattr(m.material, "entry_stiffness_coo", None) is not None
            and bool(m.material.additive_stiffness)
        )

    # -- the base factor, Z and v ---------------------------------------------------------
    def _rebase(self, state: State) -> None:
        """Factor K0 of the state's bonds (1 intact, 0 broken) and make v; forget Z."""
        w0 = np.where(state.bond_state == BROKEN, 0.0, 1.0)
        self.solver.linear.refactor_weights(w0)
        self._base_from(w0)

    def _base_from(self, w0: np.ndarray) -> None:
        """v and an empty active set for the factor of the weights ``w0`` just made."""
        s = self.solver
        if s.loose.any():
            raise Unfit("a particle has come loose")
        self.base = w0
        self._reset()
        m = self.model
        k = s._change_matrix(w0).tocsr()  # K0 on every unknown
        q0 = m.conditions.b_load.reshape(-1)[s.free]
        q0 = q0 - k[s.free][:, self.fixed_dofs] @ self.drive.reshape(-1)[self.fixed_dofs]
        self.v = np.asarray(s.linear.factor.solve(q0)).reshape(-1)
        self.rebases += 1

    def _extend(self, particles: np.ndarray) -> None:
        """Add the ``particles`` not in the active set yet, in their order, and solve their
        columns of Z into the pool (in padded batches of :data:`SOLVE_BLOCK`, so that each
        column's bits are the same however it came). Raises :class:`Unfit` where Z would
        hold more than ``limit`` columns."""
        d = self.model.dim
        new = particles[~np.isin(particles, self.order)]
        if not new.size:
            return
        dofs = (new[:, None] * d + np.arange(d)).ravel()
        pos = self.free_pos[dofs]
        cols = pos[pos >= 0]
        q0 = self.act.size
        q1 = q0 + cols.size
        if q1 > self.limit:
            raise Unfit(f"{q1} active unknowns, more than Z may hold ({self.limit})")
        if self.pool is None or q1 > self.pool.shape[1]:
            have = 0 if self.pool is None else self.pool.shape[1]
            pool = np.empty((self.n_free, min(self.limit, max(q1, 2 * have, 256))), order="F")
            if self.pool is not None:
                pool[:, :q0] = self.pool[:, :q0]
            self.pool = pool
        factor = self.solver.linear.factor
        batch = SOLVE_BLOCK * 16
        for start in range(0, cols.size, batch):
            chunk = cols[start : start + batch]
            width = -(-chunk.size // SOLVE_BLOCK) * SOLVE_BLOCK
            e = np.zeros((self.n_free, width), order="F")
            e[chunk, np.arange(chunk.size)] = 1.0
            z = np.asarray(factor.solve(e)).reshape(self.n_free, width)
            self.pool[:, q0 + start : q0 + start + chunk.size] = z[:, : chunk.size]
        self.order = np.concatenate([self.order, new])
        self.act = np.concatenate([self.act, cols])

    def _space(self, gauge_particles: np.ndarray) -> _Space:
        """The active set's arrays: its particles in the order they came, Z's columns in
        the pool in the same order."""
        m = self.model
        d = m.dim
        b = m.bonds.arrays
        particles, act = self.order, self.act
        z = self.pool[:, : act.size] if act.size else np.zeros((self.n_free, 0))
        dofs = (particles[:, None] * d + np.arange(d)).ravel()
        if particles.size:
            spans = [np.arange(b.indptr[i], b.indptr[i + 1]) for i in particles]
            entries = np.concatenate(spans)
        else:
            entries = np.zeros(0, dtype=np.int64)
        owners = self.rows[entries]
        near_p = np.unique(np.concatenate([particles, b.indices[entries], gauge_particles]))
        near_dofs = (near_p[:, None] * d + np.arange(d)).ravel()
        npos = self.free_pos[near_dofs]
        keep = npos >= 0
        near, near_dofs = npos[keep], near_dofs[keep]
        local = np.flatnonzero(self.free_pos[dofs] >= 0)  # the rows' flat force, act's order
        apos = np.full(m.n * d, -1, dtype=np.int64)
        apos[self.solver.free[act]] = np.arange(act.size)
        sub = sliced(m.material.damage, entries)
        zs = np.ascontiguousarray(z[near])
        return _Space(particles, act, z, z[act], near_dofs, near_p, zs, self.v[near],
                      entries, owners, local, apos, self.v[act], sub)  # fmt: skip

    def _active_particles(self, state: State, stretch: np.ndarray) -> np.ndarray:
        """The particles of every bond entry off its base weight, softened (m past s_y), or
        stretched past :data:`ACTIVE_MARGIN` s_y at ``stretch``."""
        hot = state.history[MAX_STRETCH] > self.sy
        hot |= stretch > self.margin * self.sy
        hot &= state.bond_state == INTACT
        hot |= (state.bond_state == BROKEN) & (self.base != 0.0)
        k = np.flatnonzero(hot)
        return np.unique(np.concatenate([self.rows[k], self.model.bonds.indices[k]]))

    def _kept_space(self, state, particles, gauge_p, stretch_all) -> _Space:
        """The space of the last step where it holds ``particles`` and the gauge's, else
        one grown by them (the set only grows, until Z would hold too many columns: then the
        factor is made anew for the state's bonds, and the set starts again)."""
        kept = self.space
        if kept is not None and np.isin(particles, self.order).all():
            if np.isin(gauge_p, kept.near_particles).all():
                return kept
        try:
            self._extend(particles)
        except Unfit:
            self._rebase(state)
            self._extend(self._active_particles(state, stretch_all))
        self.space = self._space(gauge_p)
        return self.space

    # -- a step ---------------------------------------------------------------------------
    def equilibrate(self, state: State, gauge, target: float, recorder, limit: int,
                    tangent: bool) -> Outcome:  # fmt: skip
        """Equilibrium where ``gauge`` reads ``target``, lambda an unknown (module
        docstring), in at most ``limit`` corrections. Raises :class:`Unfit` where the state
        does not suit the condensed iteration.

        OpenBLAS runs on one thread meanwhile (:data:`_openblas`): its products here are
        small, and its threads, spinning after each, held the cores from the force kernel's
        (the Petersson beam at 5 mm to a CMOD of 0.2 mm: 131 s with them, 50 s without);
        and its numbers then do not depend on its thread count."""
        with _openblas().limit(limits=1):
            return self._equilibrate(state, gauge, target, recorder, limit, tangent)

    def _equilibrate(self, state, gauge, target, recorder, limit, tangent) -> Outcome:
        s = self.solver
        m = self.model
        c = m.conditions
        beta = s.spec.beta
        d = m.dim
        flat = state.u.reshape(-1)
        if self.base is None:
            self._rebase(state)
        stretch_all = s._stretches(state.u)
        particles = self._active_particles(state, stretch_all)
        grad0 = gauge.gradient(state.u)
        gauge_p = np.flatnonzero(np.any(grad0 != 0.0, axis=1))
        sp_ = self._kept_space(state, particles, gauge_p, stretch_all)
        scale = max(abs(target - gauge.value(state.u)), self.gauge_floor * abs(target))
        before = state.history[MAX_STRETCH]
        work_state = state.bond_state.copy()
        work_hist = {k: v.copy() for k, v in state.history.items()}
        law = m.material.law(work_hist)
        scratch = m.workspace()
        points = m.lattice.points

        def full_eval():
            judged = s._judged(state)
            r, psi, ref = s._residual(state, state.load_factor, judged)
            rel = psi / ref if ref > 0 else 0.0
            gap = target - gauge.value(state.u)
            return judged, r, max(rel, abs(gap) / scale), gap, ref

        judged, r, merit, gap, ref = full_eval()
        solves = 0
        base_u = flat.copy()
        base_lam = state.load_factor
        delta = np.zeros(sp_.act.size)
        mu = 0.0

        fixed_dofs = self.fixed_dofs
        fix_load = c.u_fix_load.reshape(-1)[fixed_dofs]
        fix_const = c.u_fix_const.reshape(-1)[fixed_dofs]

        def place(delta, mu):
            flat[sp_.near_dofs] = base_u[sp_.near_dofs] + sp_.zs @ delta + mu * sp_.vs
            state.load_factor = base_lam + mu
            flat[fixed_dofs] = state.load_factor * fix_load + fix_const

        def place_all(delta, mu):
            if mu == 0.0 and not delta.any():  # where it was put (a whole step's end)
                flat[s.free] = base_u[s.free]
            else:
                flat[s.free] = base_u[s.free] + sp_.z @ delta + mu * self.v
            state.load_factor = base_lam + mu
            flat[fixed_dofs] = state.load_factor * fix_load + fix_const

        def inner_eval():
            e = sp_.entries
            work_state[e] = state.bond_state[e]
            work_hist[MAX_STRETCH][e] = before[e]
            out = np.empty((sp_.particles.size, d))
            m.kernels.rows_force(points, state.u, m.bonds.arrays, work_state, law,
                                 sp_.particles, 1, out, scratch)  # fmt: skip
            b = state.load_factor * c.b_load[sp_.particles] + c.b_const[sp_.particles]
            ra = (out + b).reshape(-1)[sp_.local]
            g = target - gauge.value(state.u)
            rel = float(np.linalg.norm(ra)) / ref if ref > 0 else 0.0  # as _residual's
            return ra, max(rel, abs(g) / scale), g

        def entry_stretch():
            e, i = sp_.entries, sp_.owners
            j = m.bonds.arrays.indices[e]
            y = (points[j] + state.u[j]) - (points[i] + state.u[i])
            length = m.bonds.arrays.length[e]
            return np.linalg.norm(y, axis=1) / length - 1.0

        def weights(secant_only: bool):
            e = sp_.entries
            st = entry_stretch()
            ws = work_state[e]
            sub = sp_.damage
            g = 1.0 - sub.bond_damage({MAX_STRETCH: work_hist[MAX_STRETCH][e]}, ws)
            secant = np.where((st > 0.0) | (ws == BROKEN), g, 1.0)
            if secant_only:
                return secant
            return sub.tangent_weights(st, before[e], ws)

        def correction(w, ra, g):
            """(ddelta, dmu) of the bordered condensed system with entry weights w (on the
            event predictor's W, brought to w, where it serves this call)."""
            if chord is not None:
                a, bb = chord(ra, sp_.entries, w)
                return bordered(a, bb, g)
            e = sp_.entries
            change = w - self.base[e]
            nz = np.flatnonzero(change != 0.0)
            q = sp_.act.size
            dq = np.zeros(q)
            if nz.size:
                self.scale[e[nz]] = change[nz]
                rows_, cols_, vals = m.material.entry_stiffness_coo(
                    points, self.rows, m.bonds.arrays, e[nz], self.scale
                )
                self.scale[e[nz]] = 0.0
                ra_pos = sp_.apos[rows_]
                ca_pos = sp_.apos[cols_]
                on = ra_pos >= 0
                inner = on & (ca_pos >= 0)
                drive_part = on & (ca_pos < 0) & self.fixed.ravel()[cols_]
                stray = on & (ca_pos < 0) & ~self.fixed.ravel()[cols_]
                if np.any(stray & (vals != 0.0)):
                    raise _Grow(np.unique(cols_[stray] // d))
                drive = self.drive.reshape(-1)[cols_[drive_part]]
                np.add.at(dq, ra_pos[drive_part], -vals[drive_part] * drive)
                # D's rows and columns P (symmetric): (I + D Zaa) x = y has x = y off P and
                # (I + D_PP Zaa_PP) x_P = y_P - D_PP Zaa_PR y_R on P
                p_rows = np.unique(ra_pos[inner])
                where = np.full(q, -1, dtype=np.int64)
                where[p_rows] = np.arange(p_rows.size)
                dpp = sp.csr_matrix(
                    (vals[inner], (where[ra_pos[inner]], where[ca_pos[inner]])),
                    shape=(p_rows.size, p_rows.size),
                )
                zp = sp_.zaa[p_rows]
                cmu = dq.copy()
                cmu[p_rows] -= dpp @ sp_.vs_act[p_rows]
                y = np.stack([ra, cmu], axis=1)
                y0 = y.copy()
                y0[p_rows] = 0.0
                lu = sla.lu_factor(np.eye(p_rows.size) + dpp @ zp[:, p_rows], check_finite=False)
                xp = sla.lu_solve(lu, y[p_rows] - dpp @ (zp @ y0), check_finite=False)
                y0[p_rows] = xp
                a, bb = y0[:, 0], y0[:, 1]
            else:
                a, bb = ra.copy(), dq
            return bordered(a, bb, g)

        def bordered(a, bb, g):
            """(ddelta, dmu) of the parts a (of the residual) and bb (per unit mu): mu
            from the gauge's constraint."""
            grad = gauge.gradient(state.u)
            gflat = grad.reshape(-1)
            g_near = gflat[sp_.near_dofs]
            g_delta = g_near @ sp_.zs
            g_mu = float(g_near @ sp_.vs + np.sum(grad * self.drive))
            slope = float(g_delta @ bb) + g_mu
            if slope == 0.0:
                raise ArithmeticError("the gauge does not move with the load")
            dmu = (g - float(g_delta @ a)) / slope
            return a + dmu * bb, dmu

        def grow(extra: np.ndarray):
            nonlocal sp_, delta, mu, base_lam
            place_all(delta, mu)
            base_u[:] = flat
            base_lam = state.load_factor
            delta, mu = np.zeros(0), 0.0
            self._extend(np.unique(extra))
            sp_ = self._space(gauge_p)
            self.space = sp_
            delta = np.zeros(sp_.act.size)

        def fail(why: str) -> Outcome:
            broken = int(np.count_nonzero(judged[0] != state.bond_state)) // 2
            return Outcome(False, broken, solves, why)

        # the event predictor's tangent (perifrac.solvers.events), for this call alone
        events, self.chord = self.chord, None
        chord = None if events is None else events.chord

        for round_ in range(OUTER_ROUNDS):
            ra, inner, g = inner_eval()
            # a predicted step's residual is the rotations' terms over the whole body: the
            # whole Newton step first (below), then the active rows
            if events is not None and round_ == 0:
                inner = 0.0
            last_inner = math.inf
            while inner > INNER_FRACTION * beta:
                if solves >= limit:
                    place_all(delta, mu)
                    return fail("Eq. (19) not met by the condensed Newton iteration")
                if events is not None and inner <= beta and inner > 0.5 * last_inner:
                    break  # a bond at a kink: Eq. (19) over every unknown decides
                last_inner = inner
                d0, m0 = delta.copy(), mu
                accepted = False
                try:
                    if tangent:
                        try:
                            dd, dm = correction(weights(False), ra, g)
                        except (ArithmeticError, np.linalg.LinAlgError, ValueError):
                            dd = None
                        if dd is not None and np.all(np.isfinite(dd)) and math.isfinite(dm):
                            for alpha in self.line_search:
                                delta, mu = d0 + alpha * dd, m0 + alpha * dm
                                place(delta, mu)
                                trial = inner_eval()
                                if trial[1] < inner:
                                    ra, inner, g = trial
                                    accepted = True
                                    break
                    if not accepted and chord is not None:  # W's tangent did not serve
                        chord = None
                        delta, mu = d0, m0
                        place(delta, mu)
                        ra, inner, g = inner_eval()
                        continue
                    if not accepted:
                        delta, mu = d0, m0
                        place(delta, mu)
                        inner_eval()  # the judged states of (d0, m0) for the secant
                        dd, dm = correction(weights(True), ra, g)
                        if not (np.all(np.isfinite(dd)) and math.isfinite(dm)):
                            return fail("the condensed linear solve failed")
                        delta, mu = d0 + dd, m0 + dm
                        place(delta, mu)
                        ra, inner, g = inner_eval()
                        s.secant_iterations += 1
                except _Grow as more:
                    delta, mu = d0, m0
                    grow(more.particles)
                    place(delta, mu)
                    ra, inner, g = inner_eval()
                    continue
                except (ArithmeticError, np.linalg.LinAlgError, ValueError) as exc:
                    return fail(f"the condensed linear solve failed ({exc})")
                solves += 1
                state.step += 1  # a StaticState counts corrections
                recorder.status(state, 0, f"{state.step} solves")
            place_all(delta, mu)
            judged, r, merit, gap, ref = full_eval()
            state.extra["residual"] = merit
            if merit <= beta:  # paper Eq. (19) over every unknown, the gauge on its target
                broken = int(np.count_nonzero(judged[0] != state.bond_state)) // 2
                s.accept(state, judged, recorder)
                return Outcome(True, broken, solves)
            # bonds off the active set that left their base weights or near s_y: join it
            hot = self._active_particles(state, s._stretches(state.u))
            judged_off = judged[0] != state.bond_state
            hot = np.union1d(hot, self.rows[np.flatnonzero(judged_off)])
            extra = np.setdiff1d(hot, sp_.particles)
            if extra.size:
                grow(extra)
                continue
            # the rest (the rotations' terms off the active unknowns): one back-substitution
            rest = r[s.free].copy()
            if events is not None and events.q == sp_.act.size:
                # the whole residual on the tangent of the predictor's W, the gauge held
                du, dmu = events.whole_step(rest, gauge.gradient(state.u), gap)
                flat[s.free] += du
                state.load_factor += dmu
                flat[fixed_dofs] = state.load_factor * fix_load + fix_const
            else:
                rest[sp_.act] = 0.0
                y = np.asarray(s.linear.factor.solve(rest)).reshape(-1)
                flat[s.free] += y
            base_u[:] = flat
            base_lam = state.load_factor
            delta, mu = np.zeros(sp_.act.size), 0.0
            self.outer_solves += 1  # not a correction of the step's own (Outcome.iterations)
            state.step += 1
        return fail("Eq. (19) not met by the condensed iteration's outer rounds")


@functools.cache
def _openblas():
    """threadpoolctl's controller of the OpenBLAS libraries loaded (numpy's, scipy's)."""
    from threadpoolctl import ThreadpoolController

    return ThreadpoolController().select(internal_api="openblas")


class _Grow(Exception):
    """Particles that must join the active set (a bond off its base weight reaches them)."""

    def __init__(self, particles: np.ndarray):
        super().__init__(particles.size)
        self.particles = particles
