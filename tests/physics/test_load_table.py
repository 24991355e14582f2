"""A load-factor table drives a load-unload cycle, and the body returns elastically (issue
18's must-show); a bad table is refused on one line."""

import math

import numpy as np
import pytest

from perifrac.case import from_mapping
from perifrac.errors import CaseError
from perifrac.run import run_case
from tests.conftest import PAPER_MATERIAL, plate_case

L = 0.04  # m: the plate's length (plate_case)
STRAIN = 2.0e-5  # below s0 = ft / E = 7.3e-5 (paper section 4's concrete): no bond breaks
# the fundamental period of a clamped-free bar, 4 L / c with c = sqrt(E / rho) (Graff, Wave
# Motion in Elastic Solids, section 2.3), taken 10 % long for the lattice's modulus (1.037 E
# at m = 3, material/calibration) and the clamp's compliance
PERIOD = 1.1 * 4.0 * L / math.sqrt(PAPER_MATERIAL["youngs_modulus"] / PAPER_MATERIAL["density"])
RISE = 20.0 * PERIOD  # s: each ramp of the cycle
HOLD = 2.0 * PERIOD


def _cycle_case():
    t1, t2, t3 = RISE, RISE + HOLD, 2 * RISE + HOLD
    force = PAPER_MATERIAL["youngs_modulus"] * STRAIN * 0.02  # sigma x H x t (t = 1 m)
    data = plate_case(solver={
        "type": "explicit",
        "duration": t3 + 3 * PERIOD,
        "load_factor": {"type": "table", "points": [[0.0, 0.0], [t1, 1.0], [t2, 1.0], [t3, 0.0]]},
    })  # fmt: skip
    data["material"]["critical_stretch"] = {"source": "strength"}
    data["sets"] = {"clamp": {"boundary": "left"}, "end": {"boundary": "right"}}
    data["boundary_conditions"] = [
        {"type": "displacement", "set": "clamp", "ux": 0.0, "uy": 0.0, "scale": "none"},
        {"type": "force", "set": "end", "total": [force, 0.0]},
    ]
    data["probes"] = [{"name": "tip", "point": [L, 0.01]}]
    data["output"] = {"vtk": False, "plots": False, "history_every": 10}
    return data, (t1, t2, t3)


def test_a_table_load_unload_cycle_returns_elastically():
    data, (t1, t2, t3) = _cycle_case()
    result = run_case(from_mapping(data), None)
    h = result.history
    t, lam, ux = h["time"], h["load_factor"], h["tip_ux"]
    assert result.summary["broken_bonds"] == 0
    held = (t > t1 + PERIOD) & (t < t2)
    peak = float(np.mean(ux[held]))
    assert peak > 0.5 * STRAIN * L  # loaded: of the order of eps L
    points = np.asarray(data["solver"]["load_factor"]["points"])
    assert np.allclose(lam, np.interp(t, points[:, 0], points[:, 1]), rtol=0.0, atol=1e-12)
    # two linear ramps of duration R leave a free vibration of the fundamental mode of at
    # most 2 x u_static T / (pi R) (single degree of freedom under a ramp: Chopra, Dynamics of
    # Structures, section 4.5), 1/(10 pi) of u_static at R = 20 T
    bound = 2.0 * PERIOD / (math.pi * RISE) * peak
    after = t > t3
    residual = float(np.max(np.abs(ux[after])))
    print(f"peak {peak:.4e} m, residual {residual:.3e} m, bound {bound:.3e} m")
    assert residual <= bound


@pytest.mark.parametrize(
    ("points", "says"),
    [
        ([], "needs points"),
        ([[0.0, 0.0], [0.0, 1.0]], "increase strictly"),
        ([[0.0, 0.0], [1.0]], "one pair"),
        ([[-1.0, 0.0]], "negative"),
    ],
)
def test_a_bad_table_is_refused_on_one_line(points, says):
    data = plate_case(solver={"type": "explicit", "steps": 2,
                              "load_factor": {"type": "table", "points": points}})  # fmt: skip
    with pytest.raises(CaseError, match=says) as err:
        from_mapping(data)
    assert "\n" not in str(err.value) and "solver.load_factor" in str(err.value)
