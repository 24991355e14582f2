"""The L-shaped bracket: the same body from a polygon, a union and a difference of boxes gives
the same particles and the same elastic tip deflection, and the polygon's deflection
converges to scikit-fem's (perifrac.reference.fem.l_bracket)."""

import numpy as np

from perifrac.case import from_mapping
from perifrac.reference import fem
from perifrac.run import run_case
from tests.conftest import PAPER_MATERIAL, plate_case

# the bracket: an arm [0, W] x [0, A] and a post [0, A] x [0, H], m; a tip force P, N
W, H, A, P = 0.2, 0.2, 0.05, 1000.0
POLYGON = [[0, 0], [W, 0], [W, A], [A, A], [A, H], [0, H]]
UNION = {"union": [{"box": {"lower": [0, 0], "upper": [W, A]}},
                   {"box": {"lower": [0, 0], "upper": [A, H]}}]}  # fmt: skip
DIFFERENCE = {"difference": [{"box": {"lower": [0, 0], "upper": [W, H]}},
                             {"box": {"lower": [A, A], "upper": [W, H]}}]}  # fmt: skip


def bracket_case(dx: float, body: dict) -> dict:
    """The bracket clamped by fictitious layers above the post's top (the FEM's clamped
    edge), loaded by P along -y on the arm's end layer, with a probe at the end's middle."""
    return plate_case(
        geometry=dict(body, fictitious_layers=["top"]),
        discretization={"dx": dx, "horizon_factor": 3},
        sets={"clamp": {"fictitious": "top"}, "tip": {"boundary": "right"}},
        boundary_conditions=[
            {"type": "displacement", "set": "clamp", "ux": 0.0, "uy": 0.0, "scale": "none"},
            {"type": "force", "set": "tip", "total": [0.0, -P]},
        ],
        probes=[{"name": "tip", "point": [W - 0.5 * dx, 0.5 * A]}],
        solver={"type": "static"},
    )


def _tip(dx: float, body: dict) -> tuple[float, int]:
    summary = run_case(from_mapping(bracket_case(dx, body))).summary
    return summary["probes"]["tip"]["uy"], summary["n_particles"]


def test_polygon_union_and_difference_give_the_same_tip_deflection():
    dx = 0.005  # 10 particles across an arm
    (poly, n), *others = [_tip(dx, {"polygon": POLYGON})] + [
        _tip(dx, {"region": r}) for r in (UNION, DIFFERENCE)
    ]
    assert n == 40 * 10 + 10 * 30 + 3 * 10  # arm, post above it, 3 fictitious layers
    for uy, m in others:
        assert m == n
        assert uy == poly  # the same particles and bonds: the same bits


def test_polygon_tip_deflection_converges_to_fem():
    # FEM: P2 triangles, 20 cells across an arm (measured 0.1 % below 40 cells: converged)
    ref = fem.l_bracket(W, H, A, -P, PAPER_MATERIAL["youngs_modulus"], 1.0 / 3.0, 1.0, 20)
    errors = []
    for dx in (0.005, 0.0025):
        uy, _ = _tip(dx, {"polygon": POLYGON})
        expected = ref.at(np.array([[W - 0.5 * dx, 0.5 * A]]))[0, 1]
        errors.append(uy / expected - 1.0)
    # measured against 40 cells: +8.5 % at dx = 5 mm, +3.0 % at 2.5 mm (and +0.44 % at
    # 1.25 mm): PD is softer at the free faces, less so as dx falls; bands of 1.5 points above
    # those, and the error must fall by more than half when dx halves
    assert 0.0 < errors[0] < 0.10
    assert 0.0 < errors[1] < 0.045
    assert errors[1] < 0.5 * errors[0]
