"""Contact force densities: rigid indenters (LAMMPS ``fix indent``) and Silling's short-range
force between particles without an intact bond (:mod:`perifrac.contact`).

Each kernel adds its force densities (N/m^3) to an array ``out`` of shape (n, d) and, for an
indenter, the sum of what it added to an exact accumulator (:mod:`perifrac.kernels.sums`),
one per component, so that the total over the particles, and over the ranks of a parallel
run, has the same bits in any order. Only the first ``n`` rows (a rank's owned ones) are
visited.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from perifrac.bonds.arrays import BROKEN
from perifrac.kernels.sums import acc_add


@nb.njit(cache=True)
def round_indenter(x, u, n, center, axis, radius, stiffness, out, acc):
    """A sphere (3D), circle (2D) or infinite cylinder (3D, along the unit ``axis``; a zero
    ``axis`` for the first two): force density K (R - r)^2 away from the centre (the axis)
    on every particle at a distance r < R from it.

    Parameters
    ----------
    x, u
        Reference positions and displacements, shape (n_rows, d), m.
    n
        Rows visited (a rank's owned ones).
    center, axis
        The centre, and the cylinder's unit axis or zeros, shape (d,), m and 1.
    radius, stiffness
        R (m) and K (N/m^5).
    out
        Force densities added, shape (n_rows, d), N/m^3.
    acc
        Exact accumulators of the added force densities per component, (d, ACC_LIMBS), int64.
    """
    d = x.shape[1]
    r2max = radius * radius
    for i in range(n):
        rel0 = x[i, 0] + u[i, 0] - center[0]
        rel1 = x[i, 1] + u[i, 1] - center[1]
        rel2 = x[i, 2] + u[i, 2] - center[2] if d == 3 else 0.0
        along = rel0 * axis[0] + rel1 * axis[1] + (rel2 * axis[2] if d == 3 else 0.0)
        rel0 -= along * axis[0]
        rel1 -= along * axis[1]
        if d == 3:
            rel2 -= along * axis[2]
        r2 = rel0 * rel0 + rel1 * rel1 + rel2 * rel2
        if r2 >= r2max or r2 == 0.0:  # outside, or at the centre where no direction is
            continue
        r = math.sqrt(r2)
        pen = radius - r
        scale = stiffness * pen * pen / r
        f0 = scale * rel0
        f1 = scale * rel1
        out[i, 0] += f0
        out[i, 1] += f1
        acc_add(acc[0], f0)
        acc_add(acc[1], f1)
        if d == 3:
            f2 = scale * rel2
            out[i, 2] += f2
            acc_add(acc[2], f2)


@nb.njit(cache=True)
def flat_punch(x, u, n, center, normal, radius, stiffness, out, acc):
    """A flat punch, the face through ``center`` with the unit outward ``normal`` and
    half-width R (a disc in 3D, a segment in 2D), solid behind it: force density K s^2 along
    the normal on every particle a depth s > 0 behind the face within R of its axis.

    Arguments as :func:`round_indenter`, with ``normal`` in place of ``axis``.
    """
    d = x.shape[1]
    r2max = radius * radius
    for i in range(n):
        rel0 = x[i, 0] + u[i, 0] - center[0]
        rel1 = x[i, 1] + u[i, 1] - center[1]
        rel2 = x[i, 2] + u[i, 2] - center[2] if d == 3 else 0.0
        s = rel0 * normal[0] + rel1 * normal[1] + (rel2 * normal[2] if d == 3 else 0.0)
        if s >= 0.0:
            continue
        l0 = rel0 - s * normal[0]
        l1 = rel1 - s * normal[1]
        l2 = rel2 - s * normal[2] if d == 3 else 0.0
        if l0 * l0 + l1 * l1 + l2 * l2 > r2max:
            continue
        fmag = stiffness * s * s
        for a in range(d):
            f = fmag * normal[a]
            out[i, a] += f
            acc_add(acc[a], f)


@nb.njit(cache=True)
def contact_power(force, u_a, u_b, n, acc):
    """Add sum_i force_i . (u_a - u_b)_i over the first ``n`` rows to the exact accumulator
    ``acc`` (ACC_LIMBS,): the work of the force densities ``force`` (n_rows, d) over a
    displacement increment, per unit volume (J/m^3 summed over particles)."""
    d = force.shape[1]
    for i in range(n):
        for a in range(d):
            f = force[i, a]
            if f != 0.0:
                acc_add(acc, f * (u_a[i, a] - u_b[i, a]))


@nb.njit(cache=True)
def short_range_force(x, u, pairs, bond_of, state, reach, c_over_delta, volume, out, bonded):
    """Silling's short-range force: particles i, j nearer than d_ij repel with the force
    density (c_S / delta) (d_ij - r) V along y_j - y_i, r = |y_j - y_i|, equal and opposite
    (Newton's third law exactly); a pair with an intact bond is skipped (its bond acts)
    unless ``bonded`` is 1.

    Parameters
    ----------
    x, u
        Reference positions and displacements, shape (n, d), m.
    pairs
        Candidate pairs (i, j), shape (np, 2), int64, from the current configuration.
    bond_of
        The bond entry of i -> j of each pair, or -1 where they have none, shape (np,).
    state
        Bond states, shape (nb,).
    reach
        d_ij of each pair, shape (np,), m.
    c_over_delta, volume
        c_S / delta (N/m^7) and the particle volume V (m^3).
    out
        Force densities added, shape (n, d), N/m^3.
    bonded
        1: pairs with an intact bond feel it too (LAMMPS ``peri/pmb``); 0: they do not.
    """
    d = x.shape[1]
    for p in range(pairs.shape[0]):
        k = bond_of[p]
        if bonded == 0 and k >= 0 and state[k] != BROKEN:
            continue
        i = pairs[p, 0]
        j = pairs[p, 1]
        r2 = 0.0
        for a in range(d):
            e = x[j, a] + u[j, a] - x[i, a] - u[i, a]
            r2 += e * e
        dist = reach[p]
        if r2 >= dist * dist or r2 == 0.0:
            continue
        r = math.sqrt(r2)
        scale = c_over_delta * (dist - r) * volume / r
        for a in range(d):
            f = scale * (x[j, a] + u[j, a] - x[i, a] - u[i, a])
            out[i, a] -= f
            out[j, a] += f


@nb.njit(cache=True)
def indenter_tangent(x, u, n, center, direction, radius, stiffness, punch, blocks, hit):
    """The stiffness of an indenter's force density, K_c = -df/du, a d x d block per particle
    in contact (:func:`round_indenter`, :func:`flat_punch`), for the static solver's Newton
    step.

    A punch's force density K s^2 n (s < 0 the signed depth) gives K_c = 2 K p n n^T, p = -s.
    A round indenter's K p^2 e (p = R - r, e the unit radial direction, r and e measured
    normal to ``direction``, the cylinder's axis or zeros) gives the radial part 2 K p e e^T
    less the geometric part K p^2 / r (P - e e^T), P = I - a a^T the projection normal to the
    axis (the direction turning with the particle).

    Parameters
    ----------
    x, u, n, center, direction, radius, stiffness
        As :func:`round_indenter` (``direction``: the punch's unit normal or the axis).
    punch
        1 for a flat punch, 0 for a round indenter.
    blocks
        K_c of each particle, shape (n_rows, d, d), N/m^4; written where ``hit``, else left.
    hit
        1 where the particle is in contact, else 0, shape (n_rows,), uint8; written.

    Returns
    -------
    int
        The particles in contact.
    """
    d = x.shape[1]
    r2max = radius * radius
    count = 0
    rel = np.zeros(3)
    for i in range(n):
        hit[i] = 0
        for a in range(d):
            rel[a] = x[i, a] + u[i, a] - center[a]
        along = 0.0
        for a in range(d):
            along += rel[a] * direction[a]
        if punch == 1:
            if along >= 0.0:
                continue
            lat2 = 0.0
            for a in range(d):
                lat = rel[a] - along * direction[a]
                lat2 += lat * lat
            if lat2 > r2max:
                continue
            k = 2.0 * stiffness * (-along)
            for a in range(d):
                for b in range(d):
                    blocks[i, a, b] = k * direction[a] * direction[b]
        else:
            for a in range(d):
                rel[a] -= along * direction[a]
            r2 = 0.0
            for a in range(d):
                r2 += rel[a] * rel[a]
            if r2 >= r2max or r2 == 0.0:
                continue
            r = math.sqrt(r2)
            pen = radius - r
            radial = 2.0 * stiffness * pen
            geometric = stiffness * pen * pen / r
            for a in range(d):
                for b in range(d):
                    e_ab = rel[a] * rel[b] / r2
                    p_ab = (1.0 if a == b else 0.0) - direction[a] * direction[b]
                    blocks[i, a, b] = radial * e_ab - geometric * (p_ab - e_ab)
        hit[i] = 1
        count += 1
    return count


@nb.njit(cache=True)
def short_range_tangent(
    x, u, pairs, bond_of, state, reach, c_over_delta, volume, bonded, blocks, active
):
    """The stiffness of :func:`short_range_force` per pair in contact, for the static
    solver's Newton step: the pair's force density on i, -c V (d - r) e (c = c_S / delta,
    e = (y_j - y_i) / r), gives K_c[i, i] = K_c[j, j] = G and K_c[i, j] = K_c[j, i] = -G,
    G = c V (e e^T - (d - r) / r (I - e e^T)) (the spring's part, then the turning of e).

    Arguments as :func:`short_range_force`, and

    Parameters
    ----------
    blocks
        G of each pair, shape (np, d, d), N/m^4; written where ``active``.
    active
        1 where the pair is in contact, else 0, shape (np,), uint8; written.

    Returns
    -------
    int
        The pairs in contact.
    """
    d = x.shape[1]
    count = 0
    e = np.zeros(3)
    for p in range(pairs.shape[0]):
        active[p] = 0
        k = bond_of[p]
        if bonded == 0 and k >= 0 and state[k] != BROKEN:
            continue
        i = pairs[p, 0]
        j = pairs[p, 1]
        r2 = 0.0
        for a in range(d):
            e[a] = x[j, a] + u[j, a] - x[i, a] - u[i, a]
            r2 += e[a] * e[a]
        dist = reach[p]
        if r2 >= dist * dist or r2 == 0.0:
            continue
        r = math.sqrt(r2)
        for a in range(d):
            e[a] /= r
        c = c_over_delta * volume
        turn = (dist - r) / r
        for a in range(d):
            for b in range(d):
                ee = e[a] * e[b]
                blocks[p, a, b] = c * (ee - turn * ((1.0 if a == b else 0.0) - ee))
        active[p] = 1
        count += 1
    return count
