"""The step loop allocates nothing per step: Numba's runtime counts the same allocations for
a call of 1 step and of 300 steps (what a call does count is the wrapping of its array
arguments, once per call)."""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

SCRIPT = textwrap.dedent("""
    import numpy as np
    from numba.core.runtime import rtsys
    from perifrac.case import from_mapping
    from perifrac.build import build_model
    from perifrac.solvers.state import initial_state
    from perifrac.solvers.stepping import advance
    from tests.conftest import plate_case

    for dim in ("plane_stress", "3d"):
        model = build_model(from_mapping(plate_case(dim)))
        state = initial_state(model, 0.5 * model.stable_dt())
        advance(model, state, 4, 1e5, 1.0, 0.0, np.inf)  # compile
        counts = []
        for steps in (1, 300):
            before = rtsys.get_allocation_stats().alloc
            advance(model, state, steps, 1e5, 1.0, 0.0, np.inf)
            counts.append(rtsys.get_allocation_stats().alloc - before)
        print(dim, counts[1] - counts[0])
""")


def test_step_loop_allocates_nothing():
    # this tree's perifrac (src) and its tests, not an installed copy
    path = os.pathsep.join([str(ROOT / "src"), str(ROOT)])
    env = dict(os.environ, NUMBA_NRT_STATS="1", PYTHONPATH=path)
    out = subprocess.run(
        [sys.executable, "-c", SCRIPT],
        env=env,
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    counts = dict(line.split() for line in out.strip().splitlines())
    assert counts == {"plane_stress": "0", "3d": "0"}, out
