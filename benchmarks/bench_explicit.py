"""Explicit step throughput: bond entries per second, 2D and 3D, 1 and 2 threads.

Prints one JSON line per measurement. The 2D case is a 200k-particle plate (m = 3), the 3D
case the 100 x 100 x 10 block of the performance issue; damage and breaking are on (a
critical stretch that no bond reaches, so the work per step stays the same throughout).

    python benchmarks/bench_explicit.py [--quick]
"""

from __future__ import annotations

import argparse
import json
import platform
import time

import numba
import numpy as np

from perifrac.case import from_mapping
from perifrac.model import build_model
from perifrac.solvers.state import advance, initial_state

MATERIAL = {
    "youngs_modulus": 22e9,
    "density": 2400.0,  # paper section 4
    "critical_stretch": {"source": "value", "value": 1.0},
}


def case(dim: int, quick: bool) -> dict:
    if dim == 2:
        size = [0.2, 0.1] if quick else [0.5, 0.4]  # 20k or 200k particles at dx = 1 mm
    else:
        size = [0.05, 0.05, 0.01] if quick else [0.1, 0.1, 0.01]
    return {
        "dimension": "plane_stress" if dim == 2 else "3d",
        "geometry": {"size": size},
        "discretization": {"dx": 0.001, "horizon_factor": 3.015 if dim == 3 else 3},
        "material": MATERIAL,
        "solver": {"type": "explicit", "steps": 1},
    }


def measure(dim: int, threads: int, steps: int, quick: bool) -> dict:
    model = build_model(from_mapping(case(dim, quick)))
    state = initial_state(model, 1e-8)  # dt = 1e-8 s as in the paper
    rng = np.random.default_rng(0)
    state.u[:] = 1e-9 * rng.standard_normal(state.u.shape)
    state.u_prev[:] = state.u
    numba.set_num_threads(threads)
    advance(model, state, 2, 0.0, 1.0, 0.0, np.inf)  # compile and warm up
    t0 = time.perf_counter()
    advance(model, state, steps, 0.0, 1.0, 0.0, np.inf)
    wall = time.perf_counter() - t0
    entries = model.bonds.n_entries
    return {
        "benchmark": "explicit_step",
        "dimension": model.case.dimension,
        "threads": threads,
        "n_particles": model.n,
        "bond_entries": entries,
        "steps": steps,
        "wall_s": wall,
        "bond_entries_per_s": entries * steps / wall,
        "particle_steps_per_s": model.n * steps / wall,
        "machine": f"{platform.machine()} {numba.config.NUMBA_NUM_THREADS} cores",
    }


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--quick", action="store_true")
    args = p.parse_args()
    steps = 20 if args.quick else 100
    top = numba.config.NUMBA_NUM_THREADS
    for dim in (2, 3):
        for threads in sorted({1, min(2, top)}):
            print(json.dumps(measure(dim, threads, steps, args.quick)), flush=True)


if __name__ == "__main__":
    main()
