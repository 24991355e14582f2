"""Time to equilibrium (beta = 5e-7) of the 1 kN cantilever for each quasi-static solver.

One JSON line per measurement, all in one run on one machine: damped, adr and static at
dx = 10, 5, 2 mm, and static at 1 mm. Each run is a fresh process (so peak RSS is its own),
with VTK and plots off. A run predicted to exceed ``--budget`` seconds is not run to the end:
its steps per second are measured on a short run and the steps it needs are extrapolated from
the next coarser dx (steps scale as 1/dx for both relaxation solvers: dt and the ADR step
both scale with dx against a fixed relaxation time); such records say ``"extrapolated": true``.
Ratios damped/static and adr/static close the run.

    python benchmarks/quasistatic.py [--quick] [--budget SECONDS]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
from pathlib import Path

from runs import summary_of

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "examples" / "cantilever_elastic.yaml"


def run(solver: str, dx: float, extra: list[str] = ()) -> dict:
    return summary_of(CASE, [f"discretization.dx={dx}", f"solver={{type: {solver}}}", *extra])


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--quick", action="store_true", help="dx = 10 and 5 mm only")
    p.add_argument("--budget", type=float, default=600.0, help="longest run, seconds")
    args = p.parse_args()
    grid = [0.01, 0.005] if args.quick else [0.01, 0.005, 0.002]
    machine = f"{platform.machine()} {os.cpu_count()} cores"
    threads = os.environ.get("NUMBA_NUM_THREADS", str(os.cpu_count()))
    results: dict[tuple[str, float], dict] = {}
    for solver in ("static", "adr", "damped"):
        prev = None
        for dx in grid:
            rec = {
                "benchmark": "quasistatic_cantilever",
                "solver": solver,
                "dx": dx,
                "machine": machine,
                "threads": threads,
            }
            predicted = None
            if prev is not None and solver != "static":
                # particles x4 and steps x(prev dx / dx) per halving of dx
                scale = (prev["dx"] / dx) ** 3
                predicted = prev["wall_s"] * scale
            if predicted is not None and predicted > args.budget:
                probe_steps = 2000
                s = run(
                    solver,
                    dx,
                    [
                        f"solver.max_steps_per_increment={probe_steps}",
                        f"solver.check_interval={probe_steps // 10}",
                    ],
                )
                rate = s["steps"] / s["wall_time_s"]
                steps = prev["steps"] * prev["dx"] / dx
                rec.update(
                    extrapolated=True,
                    steps=int(steps),
                    steps_per_s=rate,
                    wall_s=steps / rate,
                    n_particles=s["n_particles"],
                )
            else:
                s = run(solver, dx)
                rec.update(
                    extrapolated=False,
                    steps=s["steps"],
                    wall_s=s["wall_time_s"],
                    tip_uy=s["probes"]["tip"]["uy"],
                    residual=s["residual"],
                    peak_rss_mb=s["peak_rss_mb"],
                    n_particles=s["n_particles"],
                    status=s["status"],
                    solver_info=s.get("solver_info"),
                )
            results[solver, dx] = rec
            prev = rec
            print(json.dumps(rec), flush=True)
    if not args.quick:
        s = run("static", 0.001)
        rec = {
            "benchmark": "quasistatic_cantilever",
            "solver": "static",
            "dx": 0.001,
            "machine": machine,
            "threads": threads,
            "extrapolated": False,
            "steps": s["steps"],
            "wall_s": s["wall_time_s"],
            "tip_uy": s["probes"]["tip"]["uy"],
            "residual": s["residual"],
            "peak_rss_mb": s["peak_rss_mb"],
            "n_particles": s["n_particles"],
            "status": s["status"],
            "solver_info": s.get("solver_info"),
        }
        print(json.dumps(rec), flush=True)
    for dx in grid:
        st = results["static", dx]["wall_s"]
        print(
            json.dumps(
                {
                    "benchmark": "quasistatic_ratio",
                    "dx": dx,
                    "damped_over_static": results["damped", dx]["wall_s"] / st,
                    "adr_over_static": results["adr", dx]["wall_s"] / st,
                }
            ),
            flush=True,
        )


if __name__ == "__main__":
    main()
