"""Contact in explicit dynamics: rigid indenters (``impactors``) and Silling's short-range
force between particles without an intact bond (``contact.short_range``); docs/theory.md
section 5.

Both are force densities on the particles, evaluated at u^n before each central-difference
step and added to its external force density (:func:`perifrac.solvers.stepping.advance`); the
stepping kernel itself is unchanged.

**Indenters.** A particle that penetrates an indenter by p = R - r > 0 feels the force density
K p^2 pushing it out, the law of LAMMPS ``fix indent`` (F(r) = -K (r - R)^2 for r < R) read
as a force density, as LAMMPS's ``peri`` styles read every force: K is in N/m^5. The force on
the indenter is minus the sum of V K p^2 n over the particles, an exact sum
(:mod:`perifrac.kernels.sums`), so a parallel run has the serial bits. An indenter moves at
its prescribed velocity times the load factor, X^n = X^0 + v Lambda(t_n), or freely with its
mass M by the leapfrog form of the central difference the particles follow:
V^{n+1/2} = V^{n-1/2} + dt F^n / M, X^{n+1} = X^n + dt V^{n+1/2}. The target's momentum then
gains exactly the dt V sum f_c that the indenter loses, up to the rounding of the sums.

Under the static solver (:class:`Platens`) a prescribed indenter is a platen at
X = X^0 + v lambda T, T the solver's ``pseudo_period`` (the choice a velocity condition
makes: u = v lambda T), and the solver adds the stiffness of its force density
(:func:`perifrac.kernels.contact.indenter_tangent`), and of the short-range force
(:meth:`ShortRange.tangent`), to its Newton step; a free indenter is refused there.

The default K is :func:`default_stiffness`. Each indenter writes the columns of
:func:`columns` to ``history.csv``: position, velocity (V^{n-1/2}, the backward difference, as
the particles' kinetic energy takes it), the force on it at the row's state, and the work its
force has done on the target, sum over steps of V f_c^n . (u^{n+1} - u^{n-1}) / 2.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp

from perifrac.errors import CaseError
from perifrac.geometry.lattice import Lattice
from perifrac.kernels.contact import (
    contact_power,
    flat_punch,
    indenter_tangent,
    round_indenter,
    short_range_force,
    short_range_tangent,
)
from perifrac.kernels.sums import ACC_LIMBS, acc_normalise, acc_value

if TYPE_CHECKING:
    from perifrac.model import Model

COMPONENTS = "xyz"
AXES = {"x": 0, "y": 1, "z": 2}
#: the shapes each dimension takes
SHAPES = {2: ("circle", "punch"), 3: ("sphere", "cylinder", "punch")}


def columns(spec, dim: int) -> list[str]:
    """The ``history.csv`` columns of one impactor: ``impactor:<name>:x`` ... (m), ``:vx`` ...
    (m/s), ``:fx`` ... (N, the force on the indenter) and ``:work`` (J, done on the target)."""
    comps = COMPONENTS[:dim]
    head = f"impactor:{spec.name}:"
    return (
        [head + c for c in comps]
        + [head + "v" + c for c in comps]
        + [head + "f" + c for c in comps]
        + [head + "work"]
    )


def impactor_units(specs: list, dim: int) -> dict[str, str]:
    """The unit of each impactor column."""
    units = {}
    for s in specs:
        for col in columns(s, dim):
            tail = col.rsplit(":", 1)[1]
            units[col] = {"v": "m/s", "f": "N", "w": "J"}.get(tail[0], "m")
    return units


def check_impactors(specs: list, lattice: Lattice, taken: set[str]) -> None:
    """Raise a one-line :class:`CaseError` on an impactor the body cannot take: a name used
    twice or by a probe or gauge, a shape of the other dimension, a vector without d
    components, a zero punch normal."""
    d = lattice.dim
    seen = set(taken)
    for k, s in enumerate(specs):
        key = f"impactors[{k}]"
        if s.name in seen:
            raise CaseError(
                f"{key}.name", s.name, "impactor names must be unique, not a probe's or gauge's"
            )
        seen.add(s.name)
        if s.shape not in SHAPES[d]:
            raise CaseError(
                f"{key}.shape", s.shape, f"in {d}D takes one of {', '.join(SHAPES[d])}"
            )
        for name in ("center", "velocity", "normal"):
            v = getattr(s, name)
            if v is not None and len(v) != d:
                raise CaseError(f"{key}.{name}", v, f"needs {d} components")
        if s.normal is not None and not np.any(np.asarray(s.normal, float)):
            raise CaseError(f"{key}.normal", s.normal, "must not be zero")


#: the most an indenter may move in one time step, in dx: at the default stiffness the
#: penalty contact is stable for penetrations below 0.56 dx (:func:`default_stiffness`), so
#: one step must not carry it deeper than half a spacing into the particles (at 1e9 m/s it
#: would pass through a plate between two steps)
MAX_STEP_TRAVEL = 0.5
#: a particle inside an indenter at the start by at most this many dx touches it: the
#: round-off of a centre placed at R from a surface particle (the 3-point bend's roller)
START_TOLERANCE = 1e-6
#: a free impactor farther from its start than this many times (|v0| t + the body's
#: diagonal) has been flung by its contact, not moved by it: bouncing elastically off a body
#: at rest it moves at most |v0| t, and ten times that leaves room for a moving body's push
RUNAWAY_FACTOR = 10.0


def check_motion(model: Model, dt: float, largest_factor: float) -> None:
    """Refuse, before the run, an impactor that one time step ``dt`` (s) moves more than
    :data:`MAX_STEP_TRAVEL` dx (a prescribed one at its velocity times ``largest_factor``,
    the load factor's largest magnitude over the run; a free one at its initial velocity),
    a free one lighter than one particle of the body (rho V: a rigid indenter lighter than
    the particles it pushes is flung by their contact force, its own step unstable at the
    particles' dt), and one that starts inside the body (:func:`check_start`)."""
    dx = model.lattice.dx
    particle = model.density * float(np.max(model.volume))
    for k, s in enumerate(model.settings.impactors):
        key = f"impactors[{k}]"
        speed = float(np.linalg.norm(s.velocity)) * (1.0 if s.mass is not None else largest_factor)
        if speed * dt > MAX_STEP_TRAVEL * dx:
            scaled = (
                "" if s.mass is not None else f" times the largest load factor {largest_factor:g}"
            )
            raise CaseError(
                f"{key}.velocity",
                s.velocity,
                f"moves {s.name!r} {speed * dt / dx:.3g} dx per time step (|v|{scaled}, at dt "
                f"= {dt:.3g} s); at most {MAX_STEP_TRAVEL:g} dx, or it passes particles between "
                f"two steps: give solver.dt at most {MAX_STEP_TRAVEL * dx / speed:.3g} s, or a "
                "lower speed",
            )
        if s.mass is not None and s.mass < particle:
            raise CaseError(
                f"{key}.mass",
                s.mass,
                f"makes {s.name!r} lighter than one particle of the body (rho V = "
                f"{particle:.3g} kg): a rigid indenter lighter than the particles it pushes is "
                "flung by their contact force; give at least that",
            )
    check_start(model)


def check_start(model: Model) -> None:
    """Refuse an impactor (or a platen of the static solver) that starts inside the body,
    deeper than :data:`START_TOLERANCE` dx: its first step would push the particles inside
    it out at once (2214 of 2278 bonds broke in the first step of one such case)."""
    dx = model.lattice.dx
    u = np.zeros((model.n, model.dim))
    for k, s in enumerate(model.settings.impactors):
        probe = Indenter(s, model, 1.0)  # K = 1: the force density is p^2
        probe.push(model.lattice.points, u, model.n_owned, probe.center0)
        pen = np.sqrt(np.linalg.norm(probe.force_density[: model.n_owned], axis=1))
        depth = model.comm.max(float(pen.max()) if pen.size else 0.0)
        inside = model.comm.sum(np.array([np.count_nonzero(pen > START_TOLERANCE * dx)]))[0]
        if depth > START_TOLERANCE * dx:
            raise CaseError(
                f"impactors[{k}].center",
                s.center,
                f"starts {s.name!r} {depth / dx:.3g} dx deep in the body ({int(inside)} "
                "particles inside it): start it outside the body, touching it at most",
            )


def runaway(model: Model, state) -> str | None:
    """Why the free impactors of ``state`` (a :class:`~perifrac.solvers.state.ContactState`)
    cannot be right: a position or velocity that is not finite, or one farther from its start
    than :data:`RUNAWAY_FACTOR` (|v0| t + the body's diagonal); None where they can."""
    d = model.dim
    rows = state.impactors
    span = float(np.linalg.norm(model.lattice.upper - model.lattice.lower))
    t = state.step * state.dt
    for k, s in enumerate(model.settings.impactors):
        if not np.isfinite(rows[k, : 2 * d]).all():
            return f"impactor {s.name!r} has a position or velocity that is NaN or inf"
        if s.mass is None:
            continue  # prescribed: X^0 + v Lambda(t), exact
        reach = RUNAWAY_FACTOR * (float(np.linalg.norm(s.velocity)) * t + span)
        gone = float(np.linalg.norm(rows[k, :d] - np.asarray(s.center, float)))
        if gone > reach:
            return (
                f"free impactor {s.name!r} is {gone:.3g} m from its start, beyond "
                f"{RUNAWAY_FACTOR:g} (|v0| t + the body's diagonal) = {reach:.3g} m: its contact "
                "flung it (is impactors[].mass too small, or stiffness too large?)"
            )
    return None


def check_contact(
    model: Model, takes_contact: bool, solver: str, takes_platens: bool = False
) -> None:
    """Refuse impactors and short-range contact for a solver that does not move them in time
    (``takes_contact`` False: the quasi-static ones, whose pseudo-time gives an indenter no
    speed and its contact no inertia). A solver that ``takes_platens`` (static, damped, adr:
    :class:`Platens`) takes impactors of prescribed velocity, and refuses free ones and, with
    any contact, the post-failure dynamics (which would run without the contact forces)."""
    if takes_contact:
        return
    if takes_platens:  # and the short-range force (StaticSolve._residual)
        spec = model.settings.solver
        contact = model.settings.impactors or model.settings.contact.short_range
        if contact and getattr(spec, "post_failure", None) is not None:
            raise CaseError(
                "solver.post_failure",
                spec.post_failure.model_dump(exclude_defaults=True),
                "the post-failure dynamics would run without the contact forces (impactors, "
                "contact.short_range): leave post_failure out, or use explicit",
            )
        for k, s in enumerate(model.settings.impactors):
            if s.mass is not None:
                raise CaseError(
                    f"impactors[{k}].mass",
                    s.mass,
                    f"makes {s.name!r} a free impactor, which needs solver.type explicit; "
                    f"under {solver} an impactor is a platen moved as prescribed: leave mass out",
                )
    elif model.settings.impactors:
        raise CaseError(
            "impactors",
            [s.name for s in model.settings.impactors],
            f"need solver.type explicit (solver.type {solver} has no time to move them in)",
        )
    if model.settings.contact.short_range and not takes_platens:
        raise CaseError("contact.short_range", True, f"needs solver.type explicit, not {solver}")
    damage = model.material.damage
    if damage.after_step is not None:  # a pass after each central-difference step
        raise CaseError(
            "material.breaking", damage.name, f"needs solver.type explicit, not {solver}"
        )


def initial_rows(specs: list, dim: int, load_factor: float) -> np.ndarray:
    """The indenters' state at t = 0, shape (m, 2 d + 1), rows [X (d), V^{n-1/2} (d), work]:
    each at its centre, moving at its velocity (a prescribed one times the initial load
    factor), no work done."""
    out = np.zeros((len(specs), 2 * dim + 1))
    for k, s in enumerate(specs):
        out[k, :dim] = s.center
        out[k, dim : 2 * dim] = np.asarray(s.velocity, float) * (
            1.0 if s.mass is not None else load_factor
        )
    return out


def default_stiffness(model: Model) -> float:
    """K = k / (2 dx), N/m^5, k = max_i sum_j V_ij c_j / |xi_j| (N/m^4) the stiffest
    particle's bond stiffness, the sum behind the stable time step (docs/theory.md section 2).

    The contact stiffness of a penetration p is dF/dp = 2 K p; this K makes it equal the bond
    stiffness k at p = dx. At the default time step (0.8 of the stable one) a particle stays
    stable while k + 2 K p <= k / 0.8^2, i.e. for penetrations below 0.56 dx; a contact deeper
    than that is too soft to mean anything.
    """
    acc = np.empty(model.n)
    model.material.stability_sum(model.bonds.arrays, acc)
    k = model.comm.max(float(acc.max()) if acc.size else 0.0)
    return k / (2.0 * model.lattice.dx)


class Indenter:
    """One impactor over a model: its shape's kernel and constants, and its force density
    buffer, shape (n, d)."""

    def __init__(self, spec, model: Model, stiffness: float):
        d = model.dim
        self.spec = spec
        self.name = spec.name
        self.radius = spec.radius
        self.stiffness = stiffness
        self.mass = spec.mass
        self.center0 = np.asarray(spec.center, dtype=float)
        self.velocity = np.asarray(spec.velocity, dtype=float)
        self.direction = np.zeros(d)  # a sphere's or circle's: no axis
        self.kernel = round_indenter
        if spec.shape == "cylinder":
            self.direction[AXES[spec.axis]] = 1.0
        elif spec.shape == "punch":
            normal = np.asarray(spec.normal, dtype=float)
            self.direction = normal / np.linalg.norm(normal)
            self.kernel = flat_punch
        self.force_density = np.zeros((model.n, d))

    def push(self, x: np.ndarray, u: np.ndarray, n: int, center: np.ndarray) -> np.ndarray:
        """Fill the buffer with this indenter's force densities at u and its centre; returns
        the exact accumulators of their sum, (d, ACC_LIMBS), this rank's part."""
        acc = np.zeros((x.shape[1], ACC_LIMBS), dtype=np.int64)
        self.force_density[...] = 0.0
        self.kernel(
            x, u, n, center, self.direction, self.radius, self.stiffness, self.force_density, acc
        )
        return acc


class Contact:
    """The case's contact forces over a model: its indenters and, where on, the short-range
    force. ``b`` holds the external force density of the next step, b_const plus the contact
    force densities, shape (n, d), N/m^3. ``short_range=False`` leaves the short-range
    force out (for readings of the indenters alone)."""

    def __init__(self, model: Model, short_range: bool = True):
        self.model = model
        specs = model.settings.impactors
        default = default_stiffness(model) if any(s.stiffness is None for s in specs) else 0.0
        self.indenters = [
            Indenter(s, model, default if s.stiffness is None else s.stiffness) for s in specs
        ]
        on = short_range and model.settings.contact.short_range
        self.short_range = ShortRange(model) if on else None
        self.b = np.zeros((model.n, model.dim))
        self.u_old = np.zeros((model.n, model.dim))  # u^{n-1} of the step under way
        #: the indenters' rows while a relaxation solver relaxes one load (platens held at
        #: :func:`platen_rows` of its load factor, moved by no step); None: they move in time
        self.held_rows: np.ndarray | None = None

    @staticmethod
    def of(model: Model) -> Contact | None:
        """The model's contact, or None where it has neither impactors nor short-range
        contact (the stepping then runs as without this module)."""
        s = model.settings
        if s.impactors or s.contact.short_range:
            return Contact(model)
        return None

    def forces(self, u: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """The force on each indenter at displacement ``u`` and the centres of ``rows`` (the
        indenters' state), shape (m, d), N (collective: exact sums over the ranks); each
        indenter's buffer is left holding its force densities on the particles."""
        m = self.model
        d = m.dim
        out = np.zeros((len(self.indenters), d))
        work = np.empty(ACC_LIMBS, dtype=np.int64)
        for k, ind in enumerate(self.indenters):
            acc = ind.push(m.lattice.points, u, m.n_owned, rows[k, :d])
            m.comm.sum_limbs(acc)
            for a in range(d):
                acc_normalise(acc[a])
                out[k, a] = -acc_value(acc[a], work) * m.volume
        return out

    def load(self, u: np.ndarray, bond_state: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """Set ``b`` to b_const plus every contact force density at u^n (and ``rows``, the
        indenters at step n); returns the forces on the indenters, (m, d), N (collective)."""
        f = self.forces(u, rows)
        self.b[...] = self.model.conditions.b_const
        for ind in self.indenters:
            self.b += ind.force_density
        if self.short_range is not None:
            self.short_range.add(u, bond_state, self.b)
        return f

    def move(self, rows: np.ndarray, f: np.ndarray, us: tuple, step: int, path, dt) -> None:
        """After the step from n = ``step`` to n + 1: add each indenter's work over it,
        V f_c^n . (u^{n+1} - u^{n-1}) / 2, and move the indenters to n + 1 (``rows`` in
        place); ``f`` the forces on them at n, ``us`` (u^{n+1}, u^n, u^{n-1}), ``path`` the
        load factor's path, ``dt`` the time step (s)."""
        m = self.model
        d = m.dim
        u_new, u, u_old = us
        work = np.empty(ACC_LIMBS, dtype=np.int64)
        for k, ind in enumerate(self.indenters):
            acc = np.zeros(ACC_LIMBS, dtype=np.int64)
            contact_power(ind.force_density, u_new, u, m.n_owned, acc)
            contact_power(ind.force_density, u, u_old, m.n_owned, acc)
            m.comm.sum_limbs(acc)
            acc_normalise(acc)
            rows[k, 2 * d] += 0.5 * m.volume * acc_value(acc, work)
            if ind.mass is None:  # X^{n+1} = X^0 + v Lambda(t_{n+1}), exact in closed form
                lam_int = float(path.integrals(np.array([step + 1]), dt)[0])
                new = ind.center0 + ind.velocity * lam_int
                rows[k, d : 2 * d] = (new - rows[k, :d]) / dt
                rows[k, :d] = new
            else:
                rows[k, d : 2 * d] += dt * f[k] / ind.mass
                rows[k, :d] += dt * rows[k, d : 2 * d]


class ShortRange:
    """Silling's short-range force over a serial model: the candidate pairs of the current
    configuration, from a k-d tree searched to d_max + skin, searched again once a particle
    has moved half the skin since the last search."""

    def __init__(self, model: Model):
        spec = model.settings.contact
        dx = model.lattice.dx
        self.model = model
        self.spec = spec
        self.d_max = spec.radius_factor * dx
        self.skin = spec.skin * dx
        # c_S / delta, N/m^7
        self.c_over_delta = spec.stiffness * model.material.contact_modulus / model.horizon
        n = model.n
        b = model.bonds
        rows = np.repeat(np.arange(n), np.diff(b.indptr))
        from scipy.sparse import csr_matrix

        # entry index + 1 of each bond i -> j (0: no bond)
        self.entry = csr_matrix(
            (np.arange(1, b.indices.size + 1), (rows, b.indices)), shape=(n, n)
        )
        self.u_built = None
        self.pairs = np.zeros((0, 2), dtype=np.int64)
        self.bond_of = np.zeros(0, dtype=np.int64)
        self.reach = np.zeros(0)
        self.searches = 0

    def _search(self, u: np.ndarray) -> None:
        from scipy.spatial import cKDTree

        x = self.model.lattice.points
        y = x + u
        pairs = cKDTree(y).query_pairs(self.d_max + self.skin, output_type="ndarray")
        self.pairs = np.ascontiguousarray(pairs, dtype=np.int64)
        i, j = self.pairs[:, 0], self.pairs[:, 1]
        self.bond_of = np.asarray(self.entry[i, j]).ravel().astype(np.int64) - 1
        spacing = np.linalg.norm(x[j] - x[i], axis=1)
        self.reach = np.minimum(self.spec.spacing_factor * spacing, self.d_max)
        self.u_built = u.copy()
        self.searches += 1

    def add(self, u: np.ndarray, bond_state: np.ndarray, out: np.ndarray) -> None:
        """Add the short-range force densities at ``u`` to ``out``, shape (n, d)."""
        moved2 = np.sum((u - self.u_built) ** 2, axis=1) if self.u_built is not None else None
        # two particles that each moved under half the skin came no nearer than by the skin
        if moved2 is None or float(moved2.max()) > (0.5 * self.skin) ** 2:
            self._search(u)
        m = self.model
        short_range_force(
            m.lattice.points,
            u,
            self.pairs,
            self.bond_of,
            bond_state,
            self.reach,
            self.c_over_delta,
            m.volume,
            out,
            int(self.spec.bonded),
        )

    def tangent(self, u: np.ndarray, bond_state: np.ndarray) -> sp.csr_matrix:
        """K_c = -d(short-range force density)/du at ``u`` over the candidate pairs of the
        last :meth:`add` (call it first), all n d degrees of freedom, CSR, N/m^4: per pair in
        contact G on its two diagonal blocks and -G on the two off them
        (:func:`perifrac.kernels.contact.short_range_tangent`)."""
        m = self.model
        n, d = m.n, m.dim
        npairs = self.pairs.shape[0]
        blocks = np.zeros((npairs, d, d))
        active = np.zeros(npairs, dtype=np.uint8)
        count = short_range_tangent(
            m.lattice.points, u, self.pairs, self.bond_of, bond_state, self.reach,
            self.c_over_delta, m.volume, int(self.spec.bonded), blocks, active,
        )  # fmt: skip
        if count == 0:
            return sp.csr_matrix((n * d, n * d))
        on = np.flatnonzero(active)
        g = blocks[on]
        comp = np.arange(d)
        rows, cols, vals = [], [], []
        for a, b, sign in ((0, 0, 1.0), (1, 1, 1.0), (0, 1, -1.0), (1, 0, -1.0)):
            ra = (self.pairs[on, a] * d)[:, None, None] + comp[None, :, None]
            cb = (self.pairs[on, b] * d)[:, None, None] + comp[None, None, :]
            rows.append(np.broadcast_to(ra, g.shape).ravel())
            cols.append(np.broadcast_to(cb, g.shape).ravel())
            vals.append((sign * g).ravel())
        coo = (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols)))
        return sp.csr_matrix(coo, shape=(n * d, n * d))


def platen_rows(specs: list, dim: int, load_factor: float, period: float) -> np.ndarray:
    """The indenters of a quasi-static solver at ``load_factor``, rows as
    :func:`initial_rows`: each at X^0 + v lambda T, T = ``period`` (the solver's
    ``pseudo_period``, s per unit load factor, as a velocity condition's u = v lambda T:
    :meth:`perifrac.conditions.Conditions.fold_rates`), its velocity v (m per unit of
    pseudo-time), and its work NaN (not summed: a quasi-static run has no time steps)."""
    out = np.zeros((len(specs), 2 * dim + 1))
    for k, s in enumerate(specs):
        v = np.asarray(s.velocity, float)
        out[k, :dim] = np.asarray(s.center, float) + v * (load_factor * period)
        out[k, dim : 2 * dim] = v
        out[k, 2 * dim] = np.nan
    return out


class Platens:
    """The impactors of the static solver (platens, rigid indenters moved as prescribed:
    :func:`platen_rows`): their force densities on the particles at (u, lambda), the forces
    on them, and the stiffness of the former for Newton's step (:meth:`tangent`)."""

    def __init__(self, model: Model, period: float):
        self.model = model
        self.period = period
        self.contact = Contact(model, short_range=False)
        n, d = model.n, model.dim
        self.blocks = np.zeros((n, d, d))
        self.hit = np.zeros(n, dtype=np.uint8)

    def rows(self, load_factor: float) -> np.ndarray:
        """The indenters' rows at ``load_factor`` (:func:`platen_rows`)."""
        return platen_rows(self.model.settings.impactors, self.model.dim, load_factor, self.period)

    def force_density(self, u: np.ndarray, load_factor: float) -> np.ndarray:
        """The sum of the indenters' force densities on the particles, shape (n, d), N/m^3."""
        self.contact.forces(u, self.rows(load_factor))
        out = np.zeros_like(u)
        for ind in self.contact.indenters:
            out += ind.force_density
        return out

    def tangent(self, u: np.ndarray, load_factor: float) -> sp.csr_matrix:
        """K_c = -d(force density)/du over all n d degrees of freedom, CSR, N/m^4: a d x d
        block per particle in contact with an indenter
        (:func:`perifrac.kernels.contact.indenter_tangent`), summed over the indenters."""
        m = self.model
        n, d = m.n, m.dim
        rows, cols, vals = [], [], []
        block = np.arange(d)
        for ind, centre in zip(self.contact.indenters, self.rows(load_factor), strict=True):
            punch = int(ind.kernel is flat_punch)
            count = indenter_tangent(
                m.lattice.points, u, n, centre[:d], ind.direction, ind.radius,
                ind.stiffness, punch, self.blocks, self.hit,
            )  # fmt: skip
            if count == 0:
                continue
            idx = np.flatnonzero(self.hit)
            base = (idx * d)[:, None, None]
            rows.append(np.broadcast_to(base + block[None, :, None], (idx.size, d, d)).ravel())
            cols.append(np.broadcast_to(base + block[None, None, :], (idx.size, d, d)).ravel())
            vals.append(self.blocks[idx].ravel())
        if not rows:
            return sp.csr_matrix((n * d, n * d))
        coo = (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols)))
        return sp.csr_matrix(coo, shape=(n * d, n * d))
