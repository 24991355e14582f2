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

# first, before any module with a jitted function: Numba's cache keyed on the kernels' sources
from perifrac import numba_cache  # noqa: F401  # isort: skip
from perifrac.build import build_model
from perifrac.case import load_case, override
from perifrac.errors import CaseError, DivergenceError
from perifrac.model import Model
from perifrac.run import RunResult, resume_run, run_case
from perifrac.schema import Case
from perifrac.version import __version__

__all__ = [
    "__version__",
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
