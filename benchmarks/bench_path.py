"""The cost of a softening path against one elastic static solve of the same body (issue 30).

examples/petersson_beam.yaml: its path on the CMOD to 1 mm under each ``solver.path_iteration``
asked (the condensed steps, and the full iteration), and one static solve of the same beam
loaded 1 um down (every bond elastic: below s_y), all fresh processes with VTK and plots
off, in one run on one machine; the ratio of their ``wall_time_s`` (the solve, without
start-up and compilation), and the path's factorisations and corrections. The issue's bound
is 20 elastic solves at dx = 2.5 mm.

    python benchmarks/bench_path.py [--dx 0.01 0.005 ...] [--iteration condensed full]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
from pathlib import Path

from runs import summary_of

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "examples" / "petersson_beam.yaml"


def run(dx: float, extra: list[str]) -> dict:
    return summary_of(CASE, [f"discretization.dx={dx}", *extra], force=True)


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--dx", type=float, nargs="+", default=[0.01, 0.005])
    p.add_argument(
        "--iteration", nargs="+", default=["condensed"], choices=["condensed", "events", "full"]
    )
    args = p.parse_args()
    machine = f"{platform.machine()} {os.cpu_count()} cores"
    threads = os.environ.get("NUMBA_NUM_THREADS", str(os.cpu_count()))
    for dx in args.dx:
        # one elastic solve: the beam 1 um down at lambda = 1 (no bond reaches s_y)
        elastic = run(dx, ["solver={type: static}", "boundary_conditions.2.uy=-1.0e-6"])
        for iteration in args.iteration:
            path = run(dx, [f"solver.path_iteration={iteration}"])
            info = path["solver_info"]
            record = {
                "benchmark": "path_vs_elastic",
                "case": CASE.name,
                "dx": dx,
                "iteration": iteration,
                "particles": path["n_particles"],
                "elastic_s": elastic["wall_time_s"],
                "path_s": path["wall_time_s"],
                "ratio": path["wall_time_s"] / elastic["wall_time_s"],
                "path_status": path["status"],
                "peak_N": path["peak_force"]["value"],
                "factorisations": info["factorisations"],
                "corrections": path["steps"],
                "active_unknowns": info.get("condensed_unknowns"),
                "machine": machine,
                "threads": threads,
            }
            print(json.dumps(record), flush=True)


if __name__ == "__main__":
    main()
