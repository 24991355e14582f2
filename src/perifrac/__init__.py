"""perifrac: extended bond-based peridynamics for deformation and fracture.

Typical use::

    import perifrac
    case = perifrac.load_case("examples/cantilever_elastic.yaml")
    result = perifrac.run_case(case, out_dir="runs/cantilever")
    print(result.summary["probes"]["tip"])

Importing perifrac leaves the environment as it is. The ``perifrac`` command sets
``OMP_WAIT_POLICY=PASSIVE`` for its own process (:mod:`perifrac.process`): set it yourself
before starting Python on a busy or shared machine, where spinning OpenMP threads slow small
models down many times over.
"""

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
