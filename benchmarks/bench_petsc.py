"""The static solver on PETSc: strong scaling on 1 and 2 MPI ranks, and the weak-scaling model.

A 3D block with a through hole (tests/parallel/test_mpi_static.py's, scaled), clamped at one
end and loaded at the other, one elastic static solve; each run in a fresh process. One JSON
line per measurement:

- ``petsc_strong``: wall time of the run (``summary.json``'s ``wall_time_s``), KSP
  iterations, peak memory per rank, for PARDISO serially and for PETSc on 1 and 2 ranks,
  and the parallel efficiency T1 / (P T_P) of the PETSc runs;
- ``petsc_weak_model``: the projection to 64 ranks of benchmarks/README.md, from the
  measured cost per unknown and iteration and the CG's reductions and halo exchanges.

    python benchmarks/bench_petsc.py [--dx 0.001] [--length 0.08]

Needs petsc4py (``make petsc``) and mpi4py; prints one ``skipped`` line without them.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
MPIEXEC = str(Path(sys.executable).with_name("mpiexec"))
#: an InfiniBand-class network for the model beyond one node (bench_mpi.py's): latency, s,
#: and bandwidth, bytes/s
NET_LATENCY = 2e-6
NET_BANDWIDTH = 10e9
#: reductions per CG iteration: PETSc's CG takes two inner products (KSPSolve_CG)
CG_REDUCTIONS = 2
#: ranks of the weak-scaling model
MODEL_RANKS = (1, 2, 4, 8, 16, 32, 64)


def block(length: float, dx: float) -> dict:
    """The block of tests/parallel/test_mpi_static.py with its length ``length`` (m), its
    section 0.5 x 0.25 of it, the hole of a quarter of its section's height."""
    h, t = 0.5 * length, 0.25 * length
    return {
        "name": "petsc_block",
        "dimension": "3d",
        "geometry": {
            "size": [length, h, t],
            "holes": [
                {"center": [0.5 * length, 0.5 * h, 0.5 * t], "radius": 0.25 * h, "axis": "z"}
            ],  # fmt: skip
            "fictitious_layers": ["left"],
        },
        "discretization": {"dx": dx},
        "material": {"youngs_modulus": 22e9, "density": 2400.0, "fracture_energy": 110.0},
        "sets": {"clamp": {"fictitious": "left"}, "end": {"boundary": "right"}},
        "boundary_conditions": [
            {
                "type": "displacement",
                "set": "clamp",
                "ux": 0.0,
                "uy": 0.0,
                "uz": 0.0,
                "scale": "none",
            },  # fmt: skip
            {"type": "force", "set": "end", "total": [200.0, 0.0, -30.0]},
        ],
        "solver": {"type": "static", "increments": 1},
        "output": {"vtk": False, "plots": False},
    }


def run(case: Path, ranks: int, solver: str) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        args = [sys.executable, "-m", "perifrac.cli", "run", str(case), "--quiet", "--out", tmp]
        args += ["--force", "--set", f"solver.linear_solver={solver}"]
        if ranks > 1:
            args = [MPIEXEC, "-n", str(ranks), *args]
        env = dict(os.environ, NUMBA_NUM_THREADS="1" if ranks > 1 else "2")
        subprocess.run(args, check=True, cwd=ROOT, env=env)
        return json.loads((Path(tmp) / "summary.json").read_text())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dx", type=float, default=0.001)
    parser.add_argument("--length", type=float, default=0.08)
    args = parser.parse_args()
    try:
        import mpi4py  # noqa: F401
        import petsc4py  # noqa: F401
    except ImportError as exc:
        print(json.dumps({"bench": "petsc_strong", "skipped": f"{exc} (make petsc)"}))
        return
    with tempfile.TemporaryDirectory() as tmp:
        case = Path(tmp) / "block.yaml"
        case.write_text(yaml.safe_dump(block(args.length, args.dx)))
        results = {}
        for label, ranks, solver in (("pardiso", 1, "pardiso"), ("petsc-1", 1, "petsc"),
                                     ("petsc-2", 2, "petsc")):  # fmt: skip
            s = run(case, ranks, solver)
            info = s["solver_info"]
            results[label] = s
            rss = s.get("parallel", {}).get("peak_rss_mb", [s["peak_rss_mb"]])
            print(json.dumps({
                "bench": "petsc_strong", "run": label, "ranks": ranks,
                "particles": s["n_particles"], "unknowns": 3 * s["n_particles"],
                "wall_s": round(s["wall_time_s"], 2), "ksp_iterations": info.get("ksp_iterations"),
                "peak_rss_mb_per_rank": [round(v) for v in rss],
                "max_abs_displacement": s["max_abs_displacement"],
                "machine": platform.processor() or platform.machine(),
            }), flush=True)  # fmt: skip
    t1, t2 = results["petsc-1"]["wall_time_s"], results["petsc-2"]["wall_time_s"]
    print(
        json.dumps(
            {
                "bench": "petsc_strong",
                "efficiency_2": round(t1 / (2 * t2), 3),
                "petsc_over_pardiso": round(t1 / results["pardiso"]["wall_time_s"], 3),
            }
        )
    )
    weak_model(results["petsc-1"])


def weak_model(one: dict) -> None:
    """Per rank the 1-rank run's unknowns: its time scales with the unknowns per rank (the
    same on every rank count), plus per CG iteration the reductions (latency times log2 P)
    and the halo exchange of a cube's faces (six faces of three layers of ghosts, 24 bytes a
    particle); GAMG's iterations taken as constant in P (they grew from the 1-rank to the
    2-rank run by the ratio this prints)."""
    n = one["n_particles"]
    its = max(1, one["solver_info"]["ksp_iterations"])
    wall = one["wall_time_s"]
    side = n ** (1.0 / 3.0)
    halo = 6 * 3 * side * side * 24.0  # bytes per exchange, per rank
    for p in MODEL_RANKS:
        reduce = its * CG_REDUCTIONS * NET_LATENCY * math.log2(p) if p > 1 else 0.0
        exchange = its * (6 * NET_LATENCY + halo / NET_BANDWIDTH) if p > 1 else 0.0
        total = wall + reduce + exchange
        print(
            json.dumps(
                {
                    "bench": "petsc_weak_model",
                    "ranks": p,
                    "particles": n * p,
                    "wall_s": round(total, 3),
                    "efficiency": round(wall / total, 4),
                }
            )
        )


if __name__ == "__main__":
    main()
