"""Cantilever tip deflection against Timoshenko (paper Eq. 26) as dx shrinks. Slow: `make verify`.

Timoshenko's beam theory (kappa = 2/3) is itself an approximation of plane-stress elasticity:
the paper's FEM gives 2.375e-5 m beside its 2.364e-5 m. The FEM comparison at 1 % comes with
the verification issue; here the PD deflection must approach the beam value as dx shrinks.
"""

import pytest

from perifrac.case import load_case
from perifrac.reference.closed_forms import timoshenko_tip_deflection
from perifrac.run import run_case

REF = timoshenko_tip_deflection(-1000.0, 1.0, 0.2, 22e9, 1.0 / 3.0)  # Eq. (26): -2.364e-5 m


@pytest.mark.slow
@pytest.mark.parametrize("dx", [0.01, 0.004])
def test_tip_deflection_band(dx):
    case = load_case("examples/cantilever_elastic.yaml", [f"discretization.dx={dx}"])
    s = run_case(case).summary
    assert s["status"] == "completed"
    # measured: +2.1 % at dx = 10 mm, -1.75 % at dx = 4 mm (2 threads); a 3 % band
    assert s["probes"]["tip"]["uy"] / REF == pytest.approx(1.0, abs=0.03)
