"""The dynamic branching case (paper section 4.3) to 1.4 ms at the stable dt: wall time.

Runs ``examples/dynamic_branching.yaml`` as it is (dx = 1 mm, 160k particles, 0.8 of the
Silling-Askari stable step) in a fresh process, with VTK frames and plots off so that the
number is the solver's, and prints one JSON line: wall time of the whole run and of the
solve, steps, bond entries per second, peak RSS.

    python benchmarks/bench_branching.py [--dx DX]   # --dx: a coarser grid for a quick look
"""

from __future__ import annotations

import argparse
import subprocess
import sys

CHILD = r"""
import json, resource, sys, time
import numba
from perifrac.case import load_case
from perifrac.run import run_case
t0 = time.perf_counter()
sets = ["output.vtk=false", "output.plots=false"] + sys.argv[1:]
result = run_case(load_case("examples/dynamic_branching.yaml", sets), None)
wall = time.perf_counter() - t0
s = result.summary
entries = result.model.bonds.n_entries
print(json.dumps({"benchmark": "dynamic_branching", "dx": s["dx"],
                  "n_particles": s["n_particles"], "bond_entries": entries,
                  "threads": numba.get_num_threads(), "steps": s["steps"], "dt": s["dt"],
                  "simulated_s": s["time"], "wall_s": wall, "solve_s": s["wall_time_s"],
                  "bond_entries_per_s": entries * s["steps"] / s["wall_time_s"],
                  "broken_bonds": s["broken_bonds"],
                  "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--dx", type=float, default=None, help="grid spacing, m (default: 1 mm)")
    args = p.parse_args()
    extra = [] if args.dx is None else [f"discretization.dx={args.dx}"]
    out = subprocess.run(
        [sys.executable, "-c", CHILD, *extra], check=True, capture_output=True, text=True
    )
    print(out.stdout.strip().splitlines()[-1], flush=True)


if __name__ == "__main__":
    main()
