"""The contact kernels against their closed forms (perifrac.kernels.contact), and the
impactors' history columns."""

import numpy as np
import pytest

from perifrac.bonds.arrays import BROKEN, INTACT
from perifrac.contact import columns
from perifrac.kernels.contact import flat_punch, round_indenter, short_range_force
from perifrac.kernels.sums import ACC_LIMBS, acc_normalise, acc_value
from perifrac.schema import Impactor

K = 1.0e17  # N/m^5: the LAMMPS PERI example's indenter (examples/peri/in.peri.pmb)
R = 1.5e-3  # m: its radius


def _total(acc: np.ndarray) -> np.ndarray:
    out = []
    for a in range(acc.shape[0]):
        acc_normalise(acc[a])
        out.append(acc_value(acc[a], np.empty(ACC_LIMBS, dtype=np.int64)))
    return np.array(out)


def _push(kernel, x, u, center, direction):
    out = np.zeros_like(x)
    acc = np.zeros((x.shape[1], ACC_LIMBS), dtype=np.int64)
    kernel(x, u, x.shape[0], center, direction, R, K, out, acc)
    return out, _total(acc)


def test_a_sphere_pushes_by_k_times_the_squared_penetration_along_the_radius():
    x = np.array([[0.0, 1.0e-3, 0.0], [0.0, 0.0, 2.0e-3], [3.0e-4, -4.0e-4, 0.0]])
    u = np.zeros_like(x)
    u[0, 1] = -2.0e-4  # at r = 0.8 mm
    out, total = _push(round_indenter, x, u, np.zeros(3), np.zeros(3))
    assert out[0] == pytest.approx([0.0, K * (R - 8.0e-4) ** 2, 0.0], rel=1e-15)  # outwards
    assert np.all(out[1] == 0.0)  # outside: r = 2 mm > R
    r = 5.0e-4
    assert out[2] == pytest.approx(K * (R - r) ** 2 * x[2] / r, rel=1e-14)
    assert np.allclose(total, out.sum(axis=0), rtol=1e-15, atol=0.0)


def test_a_cylinder_ignores_the_distance_along_its_axis():
    x = np.array([[5.0e-4, 0.0, 0.0], [5.0e-4, 7.0e-3, 0.0]])
    out, _ = _push(round_indenter, x, np.zeros_like(x), np.zeros(3), np.array([0.0, 1.0, 0.0]))
    assert np.array_equal(out[0], out[1])
    assert out[0, 0] == pytest.approx(K * (R - 5.0e-4) ** 2, rel=1e-15)


def test_a_punch_pushes_along_its_normal_what_lies_behind_its_face():
    normal = np.array([0.0, -1.0])  # the face at y = 0, pushing down
    x = np.array([[0.0, 2.0e-4], [1.0e-3, 3.0e-4], [2.0e-3, 1.0e-4], [0.0, -1.0e-4]])
    out, total = _push(flat_punch, x, np.zeros_like(x), np.zeros(2), normal)
    assert out[0] == pytest.approx([0.0, -K * 2.0e-4**2], rel=1e-15)
    assert out[1] == pytest.approx([0.0, -K * 3.0e-4**2], rel=1e-15)
    assert np.all(out[2] == 0.0)  # beyond the half-width R
    assert np.all(out[3] == 0.0)  # in front of the face
    assert np.allclose(total, out.sum(axis=0), rtol=1e-15, atol=0.0)


@pytest.mark.parametrize(("state", "bonded", "acts"), [
    (INTACT, 0, False), (BROKEN, 0, True), (INTACT, 1, True),
])  # fmt: skip
def test_the_short_range_force_is_equal_and_opposite(state, bonded, acts):
    dx = 1.0e-3
    x = np.array([[0.0, 0.0], [dx, 0.0]])
    u = np.array([[0.0, 0.0], [-0.2 * dx, 0.0]])  # 0.8 dx apart, inside 0.9 dx
    out = np.zeros_like(x)
    pairs = np.array([[0, 1]], dtype=np.int64)
    c_over_delta, volume = 2.0e19, dx**2  # N/m^7, m^3: any values
    reach = np.array([0.9 * dx])
    states = np.array([state], dtype=np.uint8)
    args = (pairs, np.array([0]), states, reach, c_over_delta, volume)
    short_range_force(x, u, *args, out, bonded)
    if not acts:
        assert np.all(out == 0.0)
        return
    push = c_over_delta * 0.1 * dx * volume  # (c_S / delta) (d - r) V
    assert out[0] == pytest.approx([-push, 0.0], rel=1e-12)
    assert np.array_equal(out[0], -out[1])


def test_an_impactors_columns():
    spec = Impactor(name="b", shape="circle", center=[0, 0], radius=1.0, velocity=[0, -1])
    assert columns(spec, 2) == [
        "impactor:b:x", "impactor:b:y", "impactor:b:vx", "impactor:b:vy",
        "impactor:b:fx", "impactor:b:fy", "impactor:b:work",
    ]  # fmt: skip


@pytest.mark.parametrize(
    ("kernel", "direction"),
    [
        (flat_punch, [0.0, -1.0]),  # a punch pressing down
        (round_indenter, [0.0, 0.0]),  # a circle
        (flat_punch, [0.6, 0.0, -0.8]),  # a tilted 3D punch
        (round_indenter, [0.0, 0.0, 0.0]),  # a sphere
        (round_indenter, [0.0, 0.0, 1.0]),  # a cylinder along z
    ],
)
def test_the_indenter_tangent_is_the_derivative_of_its_force(kernel, direction):
    # K_c = -df/du (the static solver's Newton step, perifrac.contact.Platens) against
    # central differences of the force kernel, particle by particle
    from perifrac.kernels.contact import indenter_tangent

    d = len(direction)
    rng = np.random.default_rng(7)
    centre = np.zeros(d)
    # particles 0.2 R to 0.9 R from the centre (inside a round one; behind a punch's face
    # within its half-width where s < 0), plus one outside each
    x = rng.uniform(-0.6 * R, 0.6 * R, size=(12, d))
    x[-1] = 3.0 * R  # outside both shapes
    normal = np.asarray(direction) / (np.linalg.norm(direction) or 1.0)
    u = np.zeros_like(x)
    blocks = np.zeros((x.shape[0], d, d))
    hit = np.zeros(x.shape[0], dtype=np.uint8)
    punch = int(kernel is flat_punch)
    count = indenter_tangent(x, u, x.shape[0], centre, normal, R, K, punch, blocks, hit)
    forces, _ = _push(kernel, x, u, centre, normal)
    touching = np.any(forces != 0.0, axis=1)
    assert count == touching.sum() and np.array_equal(hit.astype(bool), touching)
    assert 0 < count < x.shape[0]
    h = 1e-9 * R  # the penetrations are 0.1-1 R: the difference's error is O(h^2 / R^2)
    for i in np.flatnonzero(touching):
        fd = np.zeros((d, d))
        for b in range(d):
            up, down = u.copy(), u.copy()
            up[i, b] += h
            down[i, b] -= h
            fd[:, b] = -(
                _push(kernel, x, up, centre, normal)[0][i]
                - _push(kernel, x, down, centre, normal)[0][i]
            ) / (2.0 * h)
        scale = np.abs(fd).max()
        # measured: at most 1.2e-7 of the block's largest entry (the difference's rounding,
        # eps K R^2 / h); 1e-5 leaves room for other rounding, far below a wrong term (O(1))
        assert np.allclose(blocks[i], fd, rtol=0.0, atol=1e-5 * scale)


@pytest.mark.parametrize("d", [2, 3])
def test_the_short_range_tangent_is_the_derivative_of_its_force(d):
    # K_c = -df/du of a pair in contact (the static solver's crack faces) against central
    # differences of short_range_force, all four d x d blocks
    from perifrac.kernels.contact import short_range_tangent

    dx = 1.0e-3
    x = np.zeros((2, d))
    x[1, 0] = dx
    u = np.zeros((2, d))
    u[1, :2] = [-0.15 * dx, 0.1 * dx]  # 0.86 dx apart, tilted: the turning term acts
    pairs = np.array([[0, 1]], dtype=np.int64)
    c_over_delta, volume = 2.0e19, dx**d  # N/m^(d+4), m^d: any values
    args = (pairs, np.array([-1]), np.zeros(0, dtype=np.uint8), np.array([0.9 * dx]))
    blocks = np.zeros((1, d, d))
    active = np.zeros(1, dtype=np.uint8)
    count = short_range_tangent(x, u, *args, c_over_delta, volume, 0, blocks, active)
    assert count == 1 and active[0] == 1

    def force(v):
        out = np.zeros_like(x)
        short_range_force(x, v, *args, c_over_delta, volume, out, 0)
        return out.reshape(-1)

    h = 1e-9 * dx
    fd = np.zeros((2 * d, 2 * d))
    for col in range(2 * d):
        up, down = u.copy().reshape(-1), u.copy().reshape(-1)
        up[col] += h
        down[col] -= h
        fd[:, col] = -(force(up.reshape(2, d)) - force(down.reshape(2, d))) / (2.0 * h)
    g = blocks[0]
    exact = np.block([[g, -g], [-g, g]])
    # the difference's rounding, as the indenters' (measured below 1e-6 of the largest entry)
    assert np.allclose(exact, fd, rtol=0.0, atol=1e-5 * np.abs(fd).max())
