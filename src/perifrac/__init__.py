"""perifrac: extended bond-based peridynamics for deformation and fracture.

Typical use::

    import perifrac
    case = perifrac.load_case("examples/cantilever_elastic.yaml")
    result = perifrac.run_case(case, out_dir="runs/cantilever")
    print(result.summary["probes"]["tip"])
"""

import os

# Numba's OpenMP layer spins idle threads by default; on a loaded or shared machine that
# costs 20x on small models (measured: 2.1 s against 0.12 s for 2000 steps of a 200-particle
# plate, 2 cores, one busy). Passive waiting keeps it robust; users may override it.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
# MKL's conditional numerical reproducibility, with PARDISO's fixed partitioning (see
# perifrac.solvers.linear): static solutions do not depend on the thread count (tested)
os.environ.setdefault("MKL_CBWR", "AUTO")

__version__ = "0.1.0"

from perifrac.case import load_case, override  # noqa: E402
from perifrac.errors import CaseError, DivergenceError  # noqa: E402
from perifrac.model import Model, build_model  # noqa: E402
from perifrac.run import RunResult, resume_run, run_case  # noqa: E402
from perifrac.schema import Case  # noqa: E402

__all__ = [
    "Case",
    "CaseError",
    "DivergenceError",
    "Model",
    "RunResult",
    "build_model",
    "load_case",
    "override",
    "resume_run",
    "run_case",
]
