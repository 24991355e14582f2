"""Crack-path measures on synthetic damage fields of known geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest

from perifrac.reference.closed_forms import mode2_kink_angle
from perifrac.verify.crack_paths import (
    DAMAGE_THRESHOLD,
    branch_count,
    branches_at_boundary,
    clusters,
    crack_angle,
    crack_front,
    cracked,
    first_branching,
    front_speeds,
    rayleigh_speed,
    symmetry_error,
)

DX = 0.002  # lattice spacing, m: the test cases' dx (tests/conftest.py)
SIDE = 0.2  # plate side, m: a 100 x 100 lattice at DX
HORIZON = 3 * DX  # horizon factor 3 (tests/conftest.py)
CENTRE = 0.1  # SIDE / 2, m: the notch line and mirror line of the plate
BOUNDS = (0.0, 0.0, SIDE, SIDE)
TIP = np.array([CENTRE, CENTRE])  # notch tip at the plate centre, a cell corner
ROUND_OFF = 1e-12  # damage from mirrored coordinates agrees to double round-off


@pytest.fixture(scope="module")
def points() -> np.ndarray:
    """Cell centres of the SIDE x SIDE plate at DX, shape (n, 2), m."""
    centres = (np.arange(round(SIDE / DX)) + 0.5) * DX
    x, y = np.meshgrid(centres, centres, indexing="ij")
    return np.column_stack([x.ravel(), y.ravel()])


def cut_damage(points: np.ndarray, segments: list[tuple[np.ndarray, np.ndarray]]) -> np.ndarray:
    """Damage (n,) of particles beside straight cuts, with a uniform bond weighting.

    A particle at distance d from a long straight cut loses the bonds in the circular segment
    of its horizon disc beyond the cut: (arccos h - h sqrt(1 - h^2)) / pi, h = d / HORIZON.
    """
    d = np.full(points.shape[0], np.inf)
    for a, b in segments:
        ab = b - a
        s = np.clip((points - a) @ ab / (ab @ ab), 0.0, 1.0)
        d = np.minimum(d, np.hypot(*(points - a - s[:, None] * ab).T))
    h = np.minimum(d / HORIZON, 1.0)
    return (np.arccos(h) - h * np.sqrt(1.0 - h**2)) / np.pi


def ray(origin: np.ndarray, angle_deg: float, length: float) -> tuple[np.ndarray, np.ndarray]:
    """A segment from ``origin`` (2,) at ``angle_deg`` from +x, ``length`` m long."""
    t = math.radians(angle_deg)
    return origin, origin + length * np.array([math.cos(t), math.sin(t)])


FORK = np.array([0.14, CENTRE])  # fork of the Y crack, m: 20 DX past the notch tip
BRANCH_ANGLE = 30.0  # deg, half the fork angle of the Y crack (the brief's test case)
REACH = 0.1  # m: long enough for a branch from FORK to leave the plate by the right edge


def y_damage(points: np.ndarray, upper: float = BRANCH_ANGLE, lower: float = -BRANCH_ANGLE):
    """A stem from the left edge to FORK, then two branches at ``upper`` and ``lower`` deg."""
    return cut_damage(
        points,
        [
            (np.array([0.0, CENTRE]), FORK),
            ray(FORK, upper, REACH),
            ray(FORK, lower, REACH),
        ],
    )


def test_threshold_separates_rows_beside_a_cut(points):
    # a cut between two rows (y = CENTRE): the rows at dx/2 are cracked, those at 1.5 dx not
    damage = cut_damage(points, [(np.array([0.0, CENTRE]), np.array([SIDE, CENTRE]))])
    rows = np.unique(points[cracked(damage), 1])
    np.testing.assert_allclose(rows, [CENTRE - DX / 2, CENTRE + DX / 2])
    assert cracked(np.array([DAMAGE_THRESHOLD]))[0]


def test_clusters_link_diagonals_not_second_neighbours():
    # a diagonal chain at sqrt(2) dx is one cluster; particles 2 dx apart are separate
    diagonal = np.column_stack([np.arange(4), np.arange(4)]) * DX
    spaced = np.column_stack([np.arange(4) * 2, np.full(4, 10)]) * DX
    pts = np.vstack([diagonal, spaced])
    mask = np.ones(len(pts), dtype=bool)
    mask[0] = False
    labels = clusters(pts, mask, DX)
    assert labels[0] == -1
    assert len(set(labels[1:4])) == 1
    assert len(set(labels[4:])) == 4
    assert labels.max() == 4  # labels 0 .. 4: the chain plus four singletons


def test_straight_crack(points):
    end = np.array([0.15, CENTRE])  # 25 DX from the tip
    damage = cut_damage(points, [(TIP, end)])
    assert crack_angle(points, damage, TIP, 3 * DX, 10 * DX) == pytest.approx(0.0, abs=1e-9)
    assert branch_count(points, damage, 0.121, DX) == 1  # a column centre in the band
    front, distance = crack_front(points, damage, TIP, DX)
    assert abs(front[0] - end[0]) <= DX
    assert abs(front[1] - CENTRE) <= DX
    assert distance == pytest.approx(np.hypot(*(front - TIP)))


def test_kinked_crack_angle(points):
    kink = mode2_kink_angle()  # -70.5 deg: paper Eq. (31), pure mode II
    damage = cut_damage(points, [ray(TIP, kink, 0.06)])
    angle = crack_angle(points, damage, TIP, 3 * DX, 10 * DX)
    assert angle == pytest.approx(kink, abs=2.0)  # 2 deg: the brief's tolerance


def test_angle_range_includes_plus_180():
    # straight back along -x, with a negative zero ordinate: +180, not -180
    pts = np.array([[-DX, -0.0]])
    assert crack_angle(pts, np.ones(1), np.zeros(2), 0.0, DX) == 180.0


def test_opposed_directions_have_no_angle():
    pts = np.array([[-DX, 0.0], [DX, 0.0]])
    assert crack_angle(pts, np.ones(2), np.zeros(2), 0.0, DX) is None


def test_y_branching(points):
    damage = y_damage(points)
    # the stem and the branches far apart
    assert branch_count(points, damage, 0.101, DX) == 1
    assert branch_count(points, damage, 0.181, DX) == 2
    found = first_branching(points, [(2e-5, np.zeros(len(points))), (5e-5, damage)], TIP, DX)
    assert found["time"] == 5e-5
    assert abs(found["x"] - FORK[0]) <= 3 * DX  # 3 DX: the brief's tolerance
    assert found["y"] == pytest.approx(CENTRE, abs=DX / 2)
    assert symmetry_error(points, damage, CENTRE, DX) < ROUND_OFF
    # both branches reach the right edge, none the top or bottom; the stem starts at the
    # notch tip, inside the left edge's inset line
    assert branches_at_boundary(points, damage, TIP, BOUNDS, DX) == 2
    assert branches_at_boundary(points, damage, TIP, BOUNDS, DX, sides=("top", "bottom")) == 0


def test_edge_tear_is_not_a_branch(points):
    damage = y_damage(points)
    # a loaded top layer torn along the edge, apart from the crack: not a branch
    top_row = points[:, 1] > SIDE - DX
    damage[top_row] = 0.5
    assert branches_at_boundary(points, damage, TIP, BOUNDS, DX) == 2


def test_ragged_edge_is_not_a_branching(points):
    damage = cut_damage(points, [(TIP, np.array([0.18, CENTRE]))])
    # one stray damaged particle 3 rows above the band at x = 0.131
    stray = np.flatnonzero(np.all(np.isclose(points, [0.131, CENTRE + 3.5 * DX]), axis=1))
    damage[stray] = 0.5  # damage on a cut, module docstring
    assert branch_count(points, damage, 0.131, DX) == 2
    assert first_branching(points, [(0.0, damage)], TIP, DX) is None


def test_asymmetric_field(points):
    damage = y_damage(points, lower=-20.0)  # lower branch 10 deg off the mirror image
    assert symmetry_error(points, damage, CENTRE, DX) > DAMAGE_THRESHOLD


def test_empty_damage(points):
    damage = np.zeros(len(points))
    assert not cracked(damage).any()
    assert (clusters(points, cracked(damage), DX) == -1).all()
    assert crack_angle(points, damage, TIP, 0.0, SIDE) is None
    assert crack_front(points, damage, TIP, DX) == (None, 0.0)
    assert branch_count(points, damage, 0.121, DX) == 0
    assert first_branching(points, [(0.0, damage)], TIP, DX) is None
    assert branches_at_boundary(points, damage, TIP, BOUNDS, DX) == 0
    assert symmetry_error(points, damage, CENTRE, DX) == 0.0


def test_growing_crack_front_speed(points):
    speed = 1000.0  # m/s, the imposed growth: 5 DX per 10 us frame
    start = np.array([CENTRE, CENTRE + DX / 2])  # on a particle row, so the band is one row
    times = np.array([1e-5, 2e-5, 3e-5, 4e-5])  # s, one frame per 10 us
    distances = []
    for t in times:
        damage = cut_damage(points, [(start, start + [speed * t, 0.0])])
        distances.append(crack_front(points, damage, start, DX)[1])
    # front: the particle half a dx past the tip, damage 0.39 (module docstring)
    np.testing.assert_allclose(distances, speed * times + DX / 2, rtol=1e-9)
    np.testing.assert_allclose(front_speeds(times, distances), speed, rtol=1e-9)


def viktorov(poisson: float) -> float:
    """c_R / c_s ~ (0.862 + 1.14 nu) / (1 + nu): Viktorov (1967), Freund (1990) Eq. 1.3.7."""
    return (0.862 + 1.14 * poisson) / (1.0 + poisson)


E, RHO = 22.0e9, 2400.0  # the paper's material, section 4 (tests/conftest.py)


def shear_speed(poisson: float) -> float:
    """sqrt(E / (2 (1 + nu) rho)), m/s."""
    return math.sqrt(E / (2.0 * (1.0 + poisson) * RHO))


# plane-strain solids where the approximation holds to 0.5 %; it drifts below nu = 0.15
# (1.4 % low at nu = 0), so nu = 0 is checked against its exact root below
@pytest.mark.parametrize("poisson", [0.2, 0.25, 0.3, 0.45])
def test_rayleigh_plane_strain_matches_viktorov(poisson):
    c_r = rayleigh_speed(E, poisson, RHO, plane_stress=False)
    assert c_r / shear_speed(poisson) == pytest.approx(viktorov(poisson), rel=5e-3)  # 0.5 %


def test_rayleigh_exact_at_zero_poisson():
    # nu = 0: c_s^2 / c_p^2 = 1/2, the rationalised Rayleigh equation is
    # (k^2 - 2) (k^4 - 6 k^2 + 4) = 0, and its root below 1 is k^2 = 3 - sqrt(5)
    k = rayleigh_speed(E, 0.0, RHO, plane_stress=False) / shear_speed(0.0)
    assert k == pytest.approx(math.sqrt(3.0 - math.sqrt(5.0)), rel=1e-10)


def test_rayleigh_plane_stress_is_plane_strain_at_effective_poisson():
    poisson = 1.0 / 3.0  # bond-based peridynamics in plane stress fixes nu = 1/3
    effective = poisson / (1.0 + poisson)  # 0.25: same c_s / c_p as in plane strain
    k = rayleigh_speed(E, poisson, RHO) / shear_speed(poisson)
    assert k == pytest.approx(viktorov(effective), rel=5e-3)  # 0.5 %
    k_strain = rayleigh_speed(E, effective, RHO, plane_stress=False) / shear_speed(effective)
    assert k == pytest.approx(k_strain, rel=1e-10)
    # a Poisson solid (nu = 1/4): k^2 = 2 - 2 / sqrt(3) exactly, Rayleigh (1885)
    assert k == pytest.approx(math.sqrt(2.0 - 2.0 / math.sqrt(3.0)), rel=1e-10)


def test_bad_arguments(points):
    with pytest.raises(ValueError, match="poisson"):
        rayleigh_speed(E, 0.5, RHO, plane_stress=False)  # nu = 1/2: c_p infinite
    with pytest.raises(ValueError, match="sides"):
        branches_at_boundary(points, np.zeros(len(points)), TIP, BOUNDS, DX, sides=("east",))
    with pytest.raises(ValueError, match="shapes"):
        front_speeds(np.zeros(3), np.zeros(2))
