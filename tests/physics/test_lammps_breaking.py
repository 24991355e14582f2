"""``material.breaking: lammps`` in explicit dynamics: a bond past its limit at step n still
acts in that step and stops from step n + 1 (LAMMPS peri/pmb), where perifrac's own rule
drops it at step n already; the option is refused where it cannot apply."""

import numpy as np
import pytest

from perifrac.build import build_model
from perifrac.case import from_mapping
from perifrac.errors import CaseError
from perifrac.solvers.explicit import ExplicitDynamics
from perifrac.solvers.stepping import advance
from tests.conftest import plate_case

S00 = 2.0e-4  # the critical stretch
# m/s, each end: a strain pulse of v / c = 3.3e-4 (c = sqrt(E / rho) = 3028 m/s, the
# paper's concrete), above S00; the end columns' bonds first break in the second step
PULL = 1.0
STEPS = 40


def _bar(breaking: str, s00: float = S00) -> dict:
    data = plate_case()
    data["material"]["kernel"] = "constant"
    data["material"]["critical_stretch"] = {"source": "value", "value": s00}
    data["material"]["breaking"] = breaking
    if breaking == "lammps":
        data["material"]["alpha"] = 0.0  # s0_i = s00 after the first pass: perifrac's limit
    data["sets"] = {"left": {"boundary": "left"}, "right": {"boundary": "right"}}
    data["initial_conditions"] = [
        {"set": "left", "velocity": [-PULL, 0.0]},
        {"set": "right", "velocity": [PULL, 0.0]},
    ]
    return data


def _steps(data: dict) -> tuple[list, list]:
    """u^1 ... u^STEPS of the bar, one step at a time, and the bond entries each broke."""
    model = build_model(from_mapping(data))
    solver = ExplicitDynamics(model)
    dt = 0.8 * model.stable_dt()
    state = ExplicitDynamics.init(model, dt)
    us, broke = [], []
    for _ in range(STEPS):
        broke.append(advance(model, state, 1, 0.0, path=solver.path, contact=solver.contact))
        us.append(state.u.copy())
    return us, broke


def test_a_bond_past_its_limit_acts_once_more_under_the_lammps_rule():
    intact, none = _steps(_bar("lammps", s00=1.0))  # a limit no bond reaches
    assert sum(none) == 0
    lammps, broke_l = _steps(_bar("lammps"))
    ours, broke_p = _steps(_bar("perifrac"))
    n = int(np.flatnonzero(broke_l)[0])  # the step from u^n to u^(n+1) broke the first bonds
    assert 0 < n < STEPS - 2
    # alpha = 0: both judge the same stretches against s00 and break first in the same step
    assert int(np.flatnonzero(broke_p)[0]) == n
    # us[k] is u^(k+1). LAMMPS's rule: the bonds broken at u^n pulled in that step, so u^(n+1)
    # is the intact body's, bit for bit, and u^(n+2) is not
    assert np.array_equal(lammps[n], intact[n])
    assert not np.array_equal(lammps[n + 1], intact[n + 1])
    # perifrac's rule: a bond that breaks at u^n adds no force in that step already
    assert np.array_equal(ours[n - 1], intact[n - 1])
    assert not np.array_equal(ours[n], intact[n])


@pytest.mark.parametrize(
    ("change", "key"),
    [
        ({"alpha": 0.25}, "material.alpha"),  # alpha without the lammps rule
        ({"breaking": "lammps", "critical_stretch": {"source": "none"}}, "material.breaking"),
        ({"breaking": "lammps", "model": "lps", "poissons_ratio": 0.25}, "material.breaking"),
        ({"breaking": "lammps", "blocks": True}, "material.breaking"),  # one s00, one alpha
    ],
)
def test_the_lammps_rule_is_refused_where_it_cannot_apply(change, key):
    data = plate_case()
    limit = {"critical_stretch": {"source": "value", "value": S00}}
    change = dict(change)
    if change.pop("blocks", False):
        data["sets"] = {"right": {"box": {"lower": [0.02, 0.0], "upper": [0.04, 0.02]}}}
        data["blocks"] = [{"name": "stiff", "set": "right", "material": {"youngs_modulus": 44e9}}]
    data["material"] = {**data["material"], **limit, **change}
    with pytest.raises(CaseError) as err:
        build_model(from_mapping(data))
    assert err.value.key == key
    assert "\n" not in str(err.value)


def test_a_quasi_static_solver_refuses_the_lammps_rule():
    from perifrac.run import run_case

    data = _bar("lammps")
    data["initial_conditions"] = []
    data["solver"] = {"type": "adr"}
    with pytest.raises(CaseError) as err:
        run_case(from_mapping(data), None)
    assert err.value.key == "material.breaking"


def test_the_summary_names_the_rule_and_its_constants():
    from perifrac.run import run_case

    data = _bar("lammps")
    data["material"]["alpha"] = 0.25
    summary = run_case(from_mapping(data), None).summary
    assert summary["breaking"] == "lammps" and summary["alpha"] == 0.25
    assert summary["critical_stretch"] == S00  # s00, not the stepping kernel's inf
    assert summary["broken_bonds"] > 0
