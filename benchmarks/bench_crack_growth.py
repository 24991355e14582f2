"""Crack growth with the static solver: the mode I plate's critical-load search, before and
after the solver's three rules for it (docs/solvers.md, "Factorisation reuse").

Both configurations run in one invocation, each in a fresh process, on the same machine:

- ``legacy``: PARDISO with its default 2 refinement steps, CG on a stale factor to 1e-12,
  refactoring only when one CG solve needs more than 40 iterations;
- ``current``: no refinement, inexact-Newton CG (a tenth of the Eq. 19 target), refactoring
  after a CG solve of more than 8 iterations.

One JSON line per configuration (wall time, loads found, broken bonds, factorisations, CG
iterations), then the ratio. The loads and broken bonds must agree.

    python benchmarks/bench_crack_growth.py [--dx 0.002]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "examples" / "mode1_plate.yaml"

CHILD = """
import json, sys, time
from perifrac.case import load_case
from perifrac.run import run_case
from perifrac.solvers import linear, static
if sys.argv[1] == "legacy":  # the rules before this benchmark's change
    linear.PARDISO_REFINEMENT = 2
    static.FORCING = linear.CG_RTOL  # CG always to CG_RTOL
    static.STALE_ITERATIONS = static.REFACTOR_AFTER
case = load_case(sys.argv[2], ["discretization.dx=" + sys.argv[3], "solver.post_failure=null",
                               "output={vtk: false, plots: false}"])
t0 = time.perf_counter()
res = run_case(case, None, quiet=True)
wall = time.perf_counter() - t0
s = res.summary
print(json.dumps({"wall_s": round(wall, 2), "critical_load": s["critical_load"]["value"],
                  "last_stable": s["critical_load"]["last_stable"],
                  "first_damage": s["critical_load"]["first_damage"],
                  "broken_bonds": s["broken_bonds"], "solves": s["steps"], **s["solver_info"]}))
"""


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--dx", type=float, default=0.002, help="grid spacing, m (default 2 mm)")
    args = p.parse_args()
    machine = f"{platform.machine()} {os.cpu_count()} cores"
    threads = os.environ.get("NUMBA_NUM_THREADS", str(os.cpu_count()))
    out = {}
    for config in ("current", "legacy"):
        proc = subprocess.run(
            [sys.executable, "-c", CHILD, config, str(CASE), str(args.dx)],
            check=True, capture_output=True, text=True, cwd=ROOT,
        )  # fmt: skip
        out[config] = json.loads(proc.stdout.strip().splitlines()[-1])
        rec = {"bench": "crack_growth_static", "config": config, "dx": args.dx,
               "machine": machine, "threads": threads, **out[config]}  # fmt: skip
        print(json.dumps(rec), flush=True)
    same = all(
        out["current"][k] == out["legacy"][k]
        for k in ("critical_load", "last_stable", "first_damage", "broken_bonds")
    )
    ratio = out["legacy"]["wall_s"] / out["current"]["wall_s"]
    print(json.dumps({"bench": "crack_growth_static", "speedup": round(ratio, 2),
                      "same_loads_and_bonds": same}))  # fmt: skip


if __name__ == "__main__":
    main()
