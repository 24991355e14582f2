"""Explicit step throughput, perifrac against LAMMPS peri/pmb where `lmp` is installed.

One JSON line per measurement; see :mod:`perifrac.bench` for what is measured.

    python benchmarks/bench_explicit.py [--quick] [--json FILE]
"""

from __future__ import annotations

import argparse
import sys

from perifrac.bench import main

if __name__ == "__main__":
    p = argparse.ArgumentParser()
    p.add_argument("--quick", action="store_true")
    p.add_argument("--json", default=None)
    args = p.parse_args()
    sys.exit(main(args.quick, args.json))
