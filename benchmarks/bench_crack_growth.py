"""Crack growth with the static solver: the mode I plate's critical-load search against one
elastic static run of the same plate, and the search under earlier rules for it
(docs/solvers.md, "Factorisation reuse").

Each run is a fresh process on the same machine, in one invocation:

- ``elastic``: the same plate (set-up included) at its 1 MPa reference load, one increment,
  bonds that never break: the cost of one elastic static run;
- ``current``: the search with the solver's rules: no PARDISO refinement, inexact Newton,
  broken bonds corrected on the factor by a low-rank (Woodbury) update;
- ``cg``: the rules before the low-rank update: CG on the stale factor, refactoring after a
  CG solve of more than 8 iterations;
- ``legacy``: the rules before those: PARDISO's 2 refinement steps, CG to 1e-12,
  refactoring only when one CG solve needs more than 40 iterations.

One JSON line per run (wall time, loads found, broken bonds, factorisations, CG iterations,
low-rank solves), then a summary line with ``search_s``, ``solve_s``, ``search_over_solve``
and whether every search run found the same loads and broke the same bonds (a sha256 of the
final bond states). At ``--dx 0.001`` only ``elastic`` and ``current`` run unless
``--configs`` names others (``legacy`` takes more than 15 minutes there).

    python benchmarks/bench_crack_growth.py [--dx 0.002] [--configs elastic,current,cg,legacy]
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
import hashlib, json, sys, time
from perifrac.case import load_case
from perifrac.run import run_case
from perifrac.solvers import linear, static, systems
config = sys.argv[1]
sets = ["discretization.dx=" + sys.argv[3], "solver.post_failure=null",
        "output={vtk: false, plots: false}"]
if config == "elastic":  # one increment at the reference load, no bond breaks
    sets += ["solver.load_control=null", "solver.increments=1",
             "material.critical_stretch={source: none}"]
if config in ("cg", "legacy"):  # no low-rank correction: CG on the stale factor
    systems.LOW_RANK_MAX = 0
if config == "legacy":  # the rules before the inexact-Newton CG
    linear.PARDISO_REFINEMENT = 2
    static.FORCING = linear.CG_RTOL  # CG always to CG_RTOL
    systems.STALE_ITERATIONS = systems.REFACTOR_AFTER
case = load_case(sys.argv[2], sets)
t0 = time.perf_counter()
res = run_case(case, None, quiet=True)
wall = time.perf_counter() - t0
s = res.summary
cl = s.get("critical_load") or {}
print(json.dumps({"wall_s": round(wall, 2), "critical_load": cl.get("value"),
                  "last_stable": cl.get("last_stable"), "first_damage": cl.get("first_damage"),
                  "broken_bonds": s["broken_bonds"],
                  "bonds_sha256": hashlib.sha256(res.state.bond_state.tobytes()).hexdigest(),
                  "solves": s["steps"], **s["solver_info"]}))
"""

#: the runs at each dx unless --configs names them: legacy takes > 15 min at 1 mm
DEFAULT_CONFIGS = {0.001: "elastic,current"}
ALL_CONFIGS = "elastic,current,cg,legacy"


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--dx", type=float, default=0.002, help="grid spacing, m (default 2 mm)")
    p.add_argument("--configs", default=None, help=f"comma-separated subset of {ALL_CONFIGS}")
    args = p.parse_args()
    configs = (args.configs or DEFAULT_CONFIGS.get(args.dx, ALL_CONFIGS)).split(",")
    machine = f"{platform.machine()} {os.cpu_count()} cores"
    threads = os.environ.get("NUMBA_NUM_THREADS", str(os.cpu_count()))
    out = {}
    for config in configs:
        proc = subprocess.run(
            [sys.executable, "-c", CHILD, config, str(CASE), str(args.dx)],
            check=True, capture_output=True, text=True, cwd=ROOT,
        )  # fmt: skip
        out[config] = json.loads(proc.stdout.strip().splitlines()[-1])
        rec = {"bench": "crack_growth_static", "config": config, "dx": args.dx,
               "machine": machine, "threads": threads, **out[config]}  # fmt: skip
        print(json.dumps(rec), flush=True)
    searches = [c for c in configs if c != "elastic"]
    keys = ("critical_load", "last_stable", "first_damage", "broken_bonds", "bonds_sha256")
    summary = {"bench": "crack_growth_static", "dx": args.dx,
               "same_loads_and_bonds": all(out[c][k] == out[searches[0]][k]
                                           for c in searches for k in keys)}  # fmt: skip
    if "current" in out and "elastic" in out:
        search, solve = out["current"]["wall_s"], out["elastic"]["wall_s"]
        summary.update(search_s=search, solve_s=solve, search_over_solve=round(search / solve, 2))
    for other in ("cg", "legacy"):
        if other in out and "current" in out:
            summary[f"speedup_over_{other}"] = round(
                out[other]["wall_s"] / out["current"]["wall_s"], 2
            )
    print(json.dumps(summary))


if __name__ == "__main__":
    main()
