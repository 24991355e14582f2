"""A/B timing of two source trees in one run, alternated: the explicit step throughput of
``perifrac bench`` (2D and 3D, 1 and 2 threads) and the static solve of the 1 mm cantilever.

Each measurement is a fresh process with ``PYTHONPATH`` set to one tree's ``src``, so both
trees run on the same machine under the same load, in turns (A, B, A, B, ...). The medians
over the rounds and their ratio B / A close the run, as JSON lines.

    python benchmarks/ab_trees.py OLD_TREE NEW_TREE [--rounds 3] [--quick]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

#: one explicit measurement, the bench's own (``perifrac.bench.measure``) in that tree
EXPLICIT = """
import json, sys
from perifrac.bench import measure
dim, threads, steps = (int(a) for a in sys.argv[1:4])
print(json.dumps(measure(dim, threads, steps, sys.argv[4] == "1")))
"""

#: the static solve of the elastic cantilever (examples/cantilever_elastic.yaml, dx = 1 mm),
#: without outputs: the wall time of run_case after a warm-up at 10 mm
STATIC = """
import json, sys, time
from perifrac.case import load_case
from perifrac.run import run_case
path, dx = sys.argv[1], sys.argv[2]
quiet = ["output.vtk=false", "output.plots=false"]
run_case(load_case(path, ["discretization.dx=0.01", *quiet]), None)
t0 = time.perf_counter()
run_case(load_case(path, [f"discretization.dx={dx}", *quiet]), None)
print(json.dumps({"wall_s": time.perf_counter() - t0}))
"""


def _run(tree: Path, code: str, args: list[str]) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree / "src"))
    out = subprocess.run(
        [sys.executable, "-c", code, *args], env=env, capture_output=True, text=True, check=True
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("old", type=Path)
    p.add_argument("new", type=Path)
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--quick", action="store_true", help="small cases (a smoke test)")
    args = p.parse_args()
    steps = 20 if args.quick else 100
    dx = "0.005" if args.quick else "0.001"
    example = str(args.old / "examples" / "cantilever_elastic.yaml")
    keys = [("explicit", dim, threads) for dim in (2, 3) for threads in (1, 2)]
    keys.append(("static", 2, 0))
    samples: dict[tuple, dict[str, list[float]]] = {k: {"old": [], "new": []} for k in keys}
    for r in range(args.rounds):
        for key in keys:
            for label, tree in (("old", args.old), ("new", args.new)):
                kind, dim, threads = key
                if kind == "explicit":
                    rec = _run(
                        tree,
                        EXPLICIT,
                        [str(dim), str(threads), str(steps), "1" if args.quick else "0"],
                    )
                    value = rec["bond_entries_per_s"]
                else:
                    value = _run(tree, STATIC, [example, dx])["wall_s"]
                samples[key][label].append(value)
                print(json.dumps({"round": r, "tree": label, "kind": kind, "dimension": dim,
                                  "threads": threads, "value": value}), flush=True)  # fmt: skip
    for (kind, dim, threads), s in samples.items():
        old, new = statistics.median(s["old"]), statistics.median(s["new"])
        print(json.dumps({
            "benchmark": "ab_trees", "kind": kind, "dimension": dim, "threads": threads,
            "unit": "bond entries/s" if kind == "explicit" else "s",
            "old_median": old, "new_median": new, "new_over_old": new / old,
        }))  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
