"""Rigid-body motions of a body: the modes, the ones its supports leave free, the static
solver's pins that hold those, and the free rigid motion left in a solution.

Where the displacement conditions leave a rigid motion free (a self-equilibrated plate, a
bar held along x only), the static solver's stiffness is singular along it, and it pins the
fewest degrees of freedom that remove it (:func:`rigid_pins`). Pins fix the datum, not the
physics: which particles they hold decides which rigid motion the solution carries (a pin
whose particle's deformation is not zero moves the whole body to meet it). So after each
load the solver measures the free rigid part of u (:class:`FreeMotion`) and, where it
exceeds :data:`RIGID_LEFTOVER` of the deformation, removes it: the reported displacement
then has zero least-squares mean along every rigid motion the supports leave free.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import null_space

#: a free rigid motion larger than this fraction of the deformation (the largest particle
#: displacement of each, :meth:`FreeMotion.measure`) is removed from a converged load's u
#: (issue 32: "a leftover rigid motion larger than 1e-3 of the deformation is removed").
#: Below it the motion changes no reading by more than 1e-3 of the deformation, and a case
#: whose pins leave so little is not touched (its numbers stay bit for bit)
RIGID_LEFTOVER = 1e-3
#: a candidate pin whose row of the free motions (scaled to the body, so 1 is a lever arm
#: of the body's size) is shorter than this, after the pins already chosen, would hold its
#: motion by a lever arm under 1e-3 of the body: :func:`spread_pins` then searches every
#: degree of freedom instead of the few far-apart particles
WEAK_LEVER = 1e-3
#: the shortest row a pin may have in that search, the rank tolerance the lattice's 3-2-1
#: pins are chosen with (:func:`rigid_pins`)
RANK_TOL = 1e-9


def rigid_modes(points: np.ndarray, centre: np.ndarray | None = None) -> np.ndarray:
    """Rigid-body modes of the particles, shape (n d, 3) in 2D or (n d, 6) in 3D: the
    translations along x, y (, z), then the rotations about ``centre`` (the particles' mean
    position where None), about z in 2D; about z, x and y in 3D (columns of unit angle,
    rad)."""
    n, d = points.shape
    c = points - (points.mean(axis=0) if centre is None else centre)
    modes = []
    for a in range(d):
        m = np.zeros((n, d))
        m[:, a] = 1.0
        modes.append(m)
    pairs = [(0, 1)] if d == 2 else [(0, 1), (1, 2), (2, 0)]
    for a, b in pairs:
        m = np.zeros((n, d))
        m[:, a] = -c[:, b]
        m[:, b] = c[:, a]
        modes.append(m)
    return np.stack([m.ravel() for m in modes], axis=1)


def scaled_modes(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`rigid_modes` with each column divided by its largest entry (a rotation's by the
    body's largest distance from its mean position, m), so that translations and rotations
    compare; and those divisors, shape (3,) or (6,)."""
    modes = rigid_modes(points)
    scale = np.abs(modes).max(axis=0)
    scale = np.where(scale > 0, scale, 1.0)
    return modes / scale, scale


#: the eigenvalue of the held rows' Gram matrix, relative to its largest, below which a
#: combination of modes moves no held degree of freedom (:class:`DistributedFreeMotion`):
#: the Gram matrix squares the singular values, and its eigenvalues' round-off is the machine
#: epsilon times the largest (2e-16), so 1e-12 (a singular value 1e-6 of the largest) keeps
#: 4 digits above it
FREE_RANK_TOL = 1e-12


def whole_mean(points: np.ndarray, comm) -> np.ndarray:
    """The mean position of the whole body from a rank's owned ``points`` (n, d), by sums
    over ``comm`` (the same on every rank; a serial run's own mean)."""
    return np.asarray(comm.sum(points.sum(axis=0))) / comm.sum(float(points.shape[0]))


def free_basis(modes: np.ndarray, fixed: np.ndarray) -> np.ndarray:
    """The combinations of ``modes`` (n d, m) that move no degree of freedom in ``fixed``
    (n d,) bool: an orthonormal basis, shape (m, k), k = 0 where the supports hold every
    rigid motion."""
    return null_space(modes[fixed]) if fixed.any() else np.eye(modes.shape[1])


def rigid_pins(points: np.ndarray, fixed: np.ndarray) -> np.ndarray:
    """Degrees of freedom (flat indices) to pin so that no rigid motion is left free.

    On a lattice: 3-2-1 supports, all components at the particle nearest the centroid, then
    for each axis the components normal to it at the farthest particle on the lattice line
    through it (so that a symmetric deformation needs no rigid rotation to meet the pins).
    Elsewhere (a body read from a mesh or a point file, whose particles lie on no such line):
    :func:`spread_pins`.
    """
    n, d = points.shape
    modes, _ = scaled_modes(points)
    constrained = list(np.flatnonzero(fixed.ravel()))
    full = modes.shape[1]

    def rank(rows):
        if not rows:
            return 0
        return np.linalg.matrix_rank(modes[rows], tol=RANK_TOL)

    have = rank(constrained)
    if have == full:
        return np.zeros(0, dtype=np.int64)
    centre = points.mean(axis=0)
    first = int(np.argmin(np.linalg.norm(points - centre, axis=1)))
    candidates = [(first, list(range(d)))]
    for a in range(d):
        others = [b for b in range(d) if b != a]
        tol = 1e-9 * (1.0 + float(np.abs(points).max()))
        line = np.all(np.abs(points[:, others] - points[first, others]) < tol, axis=1)
        line[first] = False
        if not line.any():  # not a lattice
            return spread_pins(points, fixed)
        far = int(np.flatnonzero(line)[np.argmax(np.abs(points[line, a] - points[first, a]))])
        candidates.append((far, others + [a]))
    pins: list[int] = []
    for p, comps in candidates:
        for a in comps:
            dof = p * d + a
            if dof in constrained or dof in pins:
                continue
            r = rank(constrained + pins + [dof])
            if r > have:
                pins.append(dof)
                have = r
            if have == full:
                return np.asarray(pins, dtype=np.int64)
    return np.asarray(pins, dtype=np.int64)


def spread_pins(points: np.ndarray, fixed: np.ndarray) -> np.ndarray:
    """Pins for a body on no lattice: as many degrees of freedom as the supports leave rigid
    motions free, chosen to hold them well: among the components of the particle nearest the
    centroid and of the extreme particles along each axis, greedily the one whose row of the
    free motions is longest after the pins already chosen (Gram-Schmidt with pivoting: the
    pinned rows span the largest volume, so a rotation is held by a lever arm of the body's
    size). Where those particles cannot hold every free motion by :data:`WEAK_LEVER`, every
    unsupported degree of freedom is a candidate."""
    n, d = points.shape
    modes, _ = scaled_modes(points)
    held = fixed.ravel().astype(bool)
    motions = modes @ free_basis(modes, held)  # (n d, k)
    k = motions.shape[1]
    if k == 0:
        return np.zeros(0, dtype=np.int64)
    centre = points.mean(axis=0)
    particles = [int(np.argmin(np.linalg.norm(points - centre, axis=1)))]
    for a in range(d):
        particles += [int(np.argmin(points[:, a])), int(np.argmax(points[:, a]))]
    dofs = np.asarray([p * d + a for p in particles for a in range(d)], dtype=np.int64)
    dofs = dofs[np.sort(np.unique(dofs, return_index=True)[1])]  # in that order, once each
    dofs = dofs[~held[dofs]]
    pins = _pivoted_rows(motions[dofs], k, WEAK_LEVER)
    if len(pins) == k:
        return dofs[pins]
    dofs = np.flatnonzero(~held)
    return dofs[_pivoted_rows(motions[dofs], k, RANK_TOL)]


def _pivoted_rows(rows: np.ndarray, k: int, shortest: float) -> list[int]:
    """Up to ``k`` of ``rows`` (c, k), each the longest after projecting out the ones taken
    before (the first of equal ones), while that length is at least ``shortest``."""
    rest = rows.copy()
    chosen: list[int] = []
    for _ in range(k):
        length = np.linalg.norm(rest, axis=1)
        i = int(np.argmax(length))
        if length[i] < shortest:
            break
        chosen.append(i)
        q = rest[i] / length[i]
        rest -= np.outer(rest @ q, q)
    return chosen


class FreeMotion:
    """The rigid motions a body's supports leave free, and how much of them a displacement
    holds.

    Parameters
    ----------
    points
        Reference positions, shape (n, d), m.
    fixed
        The supported degrees of freedom, shape (n, d), bool.
    weights
        Particle volumes, shape (n,), m^3, that weigh the least-squares fits (a body read
        from a file); None for equal ones (a lattice).
    """

    def __init__(self, points: np.ndarray, fixed: np.ndarray, weights: np.ndarray | None):
        n, d = points.shape
        self.dim = d
        self.modes, self.scale = scaled_modes(points)
        self.held = fixed.reshape(-1).astype(bool)
        self.basis = free_basis(self.modes, self.held)  # (m, k)
        self.motions = self.modes @ self.basis  # (n d, k)
        self.weights = None if weights is None else np.repeat(weights, d)

    def within(self, combos: np.ndarray) -> FreeMotion:
        """The same body with only the free motions ``combos`` (k, j) of this one's free
        basis left free (orthonormal columns): those of a body held by platens that the
        contact does not hold (:func:`unheld_combos`)."""
        out = object.__new__(type(self))
        out.__dict__.update(self.__dict__)
        out.basis = self.basis @ combos
        out.motions = self.modes @ out.basis
        return out

    @property
    def free(self) -> int:
        """How many independent rigid motions are free."""
        return self.basis.shape[1]

    # the particles' sums and maxima, and the rows of u this object holds: the whole body's
    # here; a rank's owned rows, reduced over the ranks, in DistributedFreeMotion
    def _sum(self, x: np.ndarray) -> np.ndarray:
        return x

    def _largest(self, v: np.ndarray) -> float:
        """The largest particle's length of ``v`` (n d,)."""
        return float(np.linalg.norm(v.reshape(-1, self.dim), axis=1).max(initial=0.0))

    def _flat(self, u: np.ndarray) -> np.ndarray:
        return u.reshape(-1)

    def _fit(self, columns: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The least-squares coefficients of ``columns`` (n d, k) for ``u`` (n d,)."""
        wc = columns if self.weights is None else columns * self.weights[:, None]
        return np.linalg.solve(self._sum(wc.T @ columns), self._sum(wc.T @ u))

    def measure(self, u: np.ndarray) -> tuple[np.ndarray, float]:
        """The free rigid part of ``u`` (n, d), m: its coefficients on :func:`rigid_modes`
        (translation of the mean position, m, then rotations, rad), shape (3,) or (6,); and
        its size against the deformation: the largest particle displacement of the free
        rigid part over that of u less its whole rigid fit (inf where u is rigid and moves
        along a free motion, 0 where it does not)."""
        flat = self._flat(u)
        if self.free == 0:
            return np.zeros(self.modes.shape[1]), 0.0
        own = self.basis @ self._fit(self.motions, flat)  # on the scaled modes
        rigid = self._largest(self.modes @ own)
        whole = self.modes @ self._fit(self.modes, flat)
        deformation = self._largest(flat - whole)
        if deformation > 0.0:
            fraction = float(rigid / deformation)
        else:
            fraction = np.inf if rigid > 0.0 else 0.0
        return own / self.scale, fraction

    def remove(self, u: np.ndarray, coefficients: np.ndarray) -> None:
        """Subtract the rigid motion of ``coefficients`` (:meth:`measure`'s) from ``u``
        (n, d), in place; the supported degrees of freedom keep their values exactly (the
        free motions do not move them, to round-off)."""
        part = self.modes @ (coefficients * self.scale)
        part[self.held] = 0.0
        self._flat(u)[:] -= part  # a rank's ghosts follow at the next exchange


class DistributedFreeMotion(FreeMotion):
    """:class:`FreeMotion` of the whole body on a rank of a parallel run: ``points``,
    ``fixed`` and ``weights`` are the rank's owned rows (its ghosts left out), and every sum
    and maximum over the particles goes through ``comm`` (the same numbers on every rank).
    The modes turn about the whole body's mean position and are scaled by the whole body's
    largest entries, the free basis is the null space of the held rows' Gram matrix summed
    over the ranks: the serial class's motions, to round-off."""

    def __init__(self, points, fixed, weights, comm):
        n, d = points.shape
        self.dim, self.comm, self.owned = d, comm, n
        modes = rigid_modes(points, whole_mean(points, comm))
        scale = np.asarray(comm.max(np.abs(modes).max(axis=0, initial=0.0)))
        scale = np.where(scale > 0, scale, 1.0)
        self.modes, self.scale = modes / scale, scale
        self.held = fixed.reshape(-1).astype(bool)
        held = self.modes[self.held]
        gram = np.asarray(comm.sum(held.T @ held))
        values, vectors = np.linalg.eigh(gram)
        top = max(float(values.max()), 0.0)
        small = values <= FREE_RANK_TOL * top
        self.basis = vectors[:, small] if top > 0.0 else np.eye(modes.shape[1])
        self.motions = self.modes @ self.basis
        self.weights = None if weights is None else np.repeat(weights, d)

    def _sum(self, x: np.ndarray) -> np.ndarray:
        return np.asarray(self.comm.sum(x))

    def _largest(self, v: np.ndarray) -> float:
        return float(self.comm.max(super()._largest(v)))

    def _flat(self, u: np.ndarray) -> np.ndarray:
        return u[: self.owned].reshape(-1)


def as_report(coefficients: np.ndarray, dim: int) -> dict[str, list[float]]:
    """:meth:`FreeMotion.measure`'s coefficients as ``translation`` (d,), m, and ``rotation``
    about z in 2D (1,), about x, y and z in 3D (3,), rad."""
    c = [float(v) for v in coefficients]
    rotation = [c[2]] if dim == 2 else [c[4], c[5], c[3]]
    return {"translation": c[:dim], "rotation": rotation}


#: a free motion whose contact stiffness is below this fraction of the best-held one's is
#: not held by the contact (:func:`unheld_combos`): a flat platen's stiffness along its face
#: is zero, a round one's tangential (geometric) stiffness is its force over its radius, of
#: the order of p / R against its normal stiffness, 1e-4 and less at penetrations p of
#: micrometres under radii of millimetres
CONTACT_HOLDS = 1e-3


def unheld_combos(motions: np.ndarray, stiffness) -> np.ndarray:
    """The combinations (orthonormal columns, shape (k, j)) of the free ``motions`` (n d, k)
    that a contact of ``stiffness`` (n d, n d; sparse or None) does not hold: the
    eigenvectors of motions^T K_c motions whose eigenvalue is below :data:`CONTACT_HOLDS`
    of the largest (all of them where nothing is in contact)."""
    k = motions.shape[1]
    if stiffness is None or k == 0:
        return np.eye(k)
    c = motions.T @ (stiffness @ motions)
    values, vectors = np.linalg.eigh(0.5 * (c + c.T))
    top = float(values.max())
    if top <= 0.0:
        return np.eye(k)
    return vectors[:, values < CONTACT_HOLDS * top]
