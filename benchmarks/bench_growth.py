"""The cost of growing a pre-crack's tip (``geometry.cracks[].tip: grown``) against one
critical-load search of the same specimen (issue 31: "no more than one search").

Each specimen runs twice, each in a fresh process (benchmarks/runs.py) in one invocation: with
its cut tip, and with a grown tip. The calibrated s0 in both (the factor of each tip's kind).
One JSON line per run: the whole run's wall time (set-up included), the growth's own
seconds (``grown_tips[].wall_s``), the critical load; then a summary line per specimen with
``growth_over_search``: the growth's seconds over the cut run's whole wall time.

    python benchmarks/bench_growth.py [--dx 0.002]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
from pathlib import Path

from runs import summary_of

ROOT = Path(__file__).resolve().parents[1]
#: the specimens of the issue's validation: the mode I plate (its search only, no dynamics
#: after it) and the SENB
SPECIMENS = {
    "mode1_plate": (ROOT / "examples" / "mode1_plate.yaml", ["solver.post_failure=null"]),
    "senb": (ROOT / "examples" / "senb.yaml", []),
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dx", type=float, default=0.002, help="lattice spacing, m")
    args = parser.parse_args()
    machine = {
        "machine": platform.processor() or platform.machine(),
        "numba_threads": os.environ.get("NUMBA_NUM_THREADS", "all"),
    }
    for name, (case, extra) in SPECIMENS.items():
        walls = {}
        for tip in ("cut", "grown"):
            sets = [
                f"discretization.dx={args.dx}",
                "material.critical_stretch.source=calibrated",
                f"geometry.cracks[0].tip={tip}",
                *extra,
            ]
            s = summary_of(case, sets)
            growth = sum(g["wall_s"] for g in s.get("grown_tips", []))
            walls[tip] = (s["wall_time_s"], growth)
            row = {
                "specimen": name,
                "tip": tip,
                "dx": args.dx,
                "particles": s["n_particles"],
                "wall_s": round(s["wall_time_s"], 2),
                "growth_s": round(growth, 2),
                "critical_load": s["critical_load"]["value"],
                "unit": s["critical_load"]["unit"],
                **machine,
            }
            print(json.dumps(row), flush=True)
        search = walls["cut"][0]
        growth = walls["grown"][1]
        summary = {
            "specimen": name,
            "search_s": round(search, 2),
            "growth_s": round(growth, 2),
            "growth_over_search": round(growth / search, 3),
        }
        print(json.dumps(summary), flush=True)


if __name__ == "__main__":
    main()
