"""Memory per bond entry and peak RSS of explicit runs, and the set-up cost of 1M particles.

One JSON line per measurement. Each memory case runs in a fresh process (its own peak RSS):
the model is built and 10 explicit steps are taken. The set-up case times the whole model
build of a 1000 x 1000 plate (1M particles, m = 3), and its lattice and neighbour search alone.

    python benchmarks/bench_memory_setup.py
"""

from __future__ import annotations

import json
import subprocess
import sys

CHILD = r"""
import json, resource, sys, math
import numpy as np
from perifrac.bench import _case
from perifrac.case import from_mapping
from perifrac.build import build_model
from perifrac.solvers.state import initial_state
from perifrac.solvers.stepping import advance
dim = int(sys.argv[1])
model = build_model(from_mapping(_case(dim, False)))
state = initial_state(model, 1e-8)
advance(model, state, 10, 0.0, 1.0, 0.0, math.inf)
b = model.bonds
arrays = {"indices": b.indices, "lengths": b.lengths, "cv": b.cv, "vfac": b.vfac,
          "state": state.bond_state}
coded = model.material.code is not None  # |xi| and c V as byte codes (perifrac.bonds.codes)
if coded:
    arrays["code"] = model.material.code
per_entry = {k: v.nbytes / b.n_entries for k, v in arrays.items()}
# read every step: the indices, the states and the constants (their codes where the model
# has them); the states are written back too (the force loop stores each entry's state,
# broken or not: a byte store instead of a branch)
constants = ("code",) if coded else ("lengths", "cv")
streamed = sum(per_entry[k] for k in ("indices", "state", *constants)) + per_entry["state"]
print(json.dumps({"benchmark": "memory", "dimension": model.material.dimension,
                  "n_particles": model.n, "bond_entries": b.n_entries,
                  "bytes_per_entry_stored": sum(per_entry.values()),
                  "bytes_per_entry_streamed_per_step": streamed,
                  "per_entry": per_entry,
                  "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""


SETUP_PARTS = r"""
import json, time
import numpy as np
from perifrac.bonds.search import find_bonds
from perifrac.geometry.lattice import build_lattice
t0 = time.perf_counter()
lattice = build_lattice(np.zeros(2), np.array([1.0, 1.0]), 1e-3)
t1 = time.perf_counter()
bonds = find_bonds(lattice.points, 3e-3)
t2 = time.perf_counter()
print(json.dumps({"lattice_s": t1 - t0, "neighbour_search_s": t2 - t1,
                  "n_particles": lattice.n, "bond_entries": bonds.n_entries}))
"""

SETUP_WHOLE = r"""
import json, time
from perifrac.case import from_mapping
from perifrac.build import build_model
data = {"geometry": {"size": [1.0, 1.0]}, "discretization": {"dx": 1e-3},
        "material": {"youngs_modulus": 22e9, "density": 2400.0,
                     "critical_stretch": {"source": "none"}},
        "solver": {"type": "explicit", "steps": 1}}
t0 = time.perf_counter()
model = build_model(from_mapping(data))
print(json.dumps({"build_model_s": time.perf_counter() - t0}))
"""


def _child(code: str, *args: str) -> dict:
    out = subprocess.run(
        [sys.executable, "-c", code, *args], capture_output=True, text=True, check=True
    ).stdout
    return json.loads(out.strip().splitlines()[-1])


def setup_cost() -> dict:
    """The 1M-particle 2D set-up: the whole model build, and the lattice and neighbour search
    alone, each in a fresh process. On this noisy 2-core machine repeats vary by +-30 %, so
    the parts do not subtract from the whole reliably; both are reported as measured."""
    parts = _child(SETUP_PARTS)
    whole = _child(SETUP_WHOLE)
    return {"benchmark": "setup_1M_2d", **parts, **whole}


def main() -> None:
    for dim in (2, 3):
        out = subprocess.run(
            [sys.executable, "-c", CHILD, str(dim)], capture_output=True, text=True, check=True
        ).stdout
        print(out.strip(), flush=True)
    print(json.dumps(setup_cost()), flush=True)


if __name__ == "__main__":
    main()
