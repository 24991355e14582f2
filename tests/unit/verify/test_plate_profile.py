"""The mode II plate's crack-direction profile (perifrac.verify.studies.plates)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from perifrac.verify.studies import plates
from tests.unit.verify.test_crack_paths import DX, cut_damage, ray

TIP = np.array(plates.TIP)  # the plates' notch tip, m
COMMON = dict(case="mode2_plate", dx=DX, solver="static", wall_time_s=0.0)
REF = {"reference": -70.5, "reference_source": "Eq. 31, K_I = 0"}


@pytest.fixture(scope="module")
def points():
    """Cell centres of a 400 x 400 mm plate at DX, like the paper's, shape (n, 2), m."""
    centres = (np.arange(round(0.4 / DX)) + 0.5) * DX
    x, y = np.meshgrid(centres, centres, indexing="ij")
    return np.column_stack([x.ravel(), y.ravel()])


def test_a_straight_crack_has_one_direction_on_every_ring(points):
    damage = cut_damage(points, [ray(TIP, -60.0, 0.1)])  # 100 mm long, past the last ring
    records = plates.direction_profile(points, damage, 3 * DX, REF, COMMON)
    assert len(records) == len(plates.PROFILE_RINGS)
    for r in records:
        assert r.ours == pytest.approx(-60.0, abs=1.0)  # 1 deg: the lattice's steps
        assert r.abs_error == pytest.approx(r.ours + 70.5)


def test_a_turning_crack_shows_its_turn_and_rings_inside_the_horizon_are_left_out(points):
    bend = TIP + 0.025 * np.array([math.cos(-0.87), math.sin(-0.87)])
    # -50 deg (0.87 rad) for 25 mm, then -70 deg
    damage = cut_damage(points, [(TIP, bend), ray(bend, -70.0, 0.08)])
    records = plates.direction_profile(points, damage, 10.0e-3, REF, COMMON)
    # the 6-12 mm ring lies inside a 10 mm horizon: no record
    assert [r.quantity for r in records] == [
        "crack direction, ring 20-30 mm",
        "crack direction, ring 30-50 mm",
        "crack direction, ring 50-80 mm",
    ]
    angles = [r.ours for r in records]
    assert angles[0] > angles[1] > angles[2]  # steepening with distance
    # each is the mean direction, seen from the tip, of the path's points in its ring (closed
    # form of the polyline, sampled every 0.1 mm): a chord's direction, not the tangent's
    path = np.vstack(
        [
            TIP + np.outer(np.linspace(0.0, 1.0, 251), bend - TIP),
            bend + np.outer(np.linspace(0.0, 0.08, 801), ray(TIP, -70.0, 1.0)[1] - TIP),
        ]
    )
    rel = path - TIP
    r = np.hypot(*rel.T)
    for (r_min, r_max), ours in zip(plates.PROFILE_RINGS[1:], angles, strict=True):
        ring = (r >= r_min) & (r <= r_max)
        mean = (rel[ring] / r[ring, None]).sum(axis=0)
        expected = math.degrees(math.atan2(mean[1], mean[0]))
        assert ours == pytest.approx(expected, abs=1.0)  # 1 deg: the lattice's steps
