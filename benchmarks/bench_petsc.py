"""The static solver on PETSc: strong and weak scaling on 1 and 2 MPI ranks, the weak-scaling
model to 64 ranks, and a 3D case that PARDISO cannot factor in this machine's memory.

A 3D block with a through hole (tests/parallel/test_mpi_static.py's, scaled: length L,
section L/2 x L/4), clamped at one end and loaded at the other, one elastic static solve;
each run in a fresh process, with PETSc's own profile (``-log_view``) for the time in KSP's
solve, the preconditioner's setup and the products. One JSON line per measurement:

- ``petsc_strong``: the block at L on PARDISO serially and on PETSc on 1 and 2 ranks: wall
  time (``summary.json``'s ``wall_time_s``: build, assembly, solve), KSP iterations, the
  profile's seconds, peak memory per rank; then the speed-up T1 / T2 and PETSc over PARDISO;
- ``petsc_mumps`` (where PETSc has MUMPS, ``make petsc-mumps``): the same block on
  ``petsc-mumps`` on 1 and 2 ranks, records as ``petsc_strong``'s, then its speed-up and its
  time over PARDISO's;
- ``petsc_weak``: the block at L on 1 rank against the block of twice its thickness (twice
  the unknowns) on 2 ranks: the measured weak-scaling efficiency at 2 ranks;
- ``petsc_weak_model``: the projection to 64 ranks of benchmarks/README.md from the 1-rank
  run's measured costs (below);
- ``petsc_large`` (``--large``): the block at L = 0.224 m, dx = 2 mm (163k particles, 475k
  unknowns): the serial run refused before it starts by PARDISO's own memory estimate
  (``check_direct_memory``), then solved on 2 ranks with PETSc: wall, peak memory per rank,
  KSP iterations per solve. It needs about 20 GB; about 10 minutes.

    python benchmarks/bench_petsc.py [--dx 0.002] [--length 0.128] [--large]

Needs petsc4py (``make petsc``) and mpi4py; prints one ``skipped`` line without them.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import re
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
#: the events of PETSc's profile that the records give (seconds, the slowest rank's)
EVENTS = ("KSPSolve", "PCSetUp", "MatMult", "PCApply")
#: the --large block: length, m, and dx, m (PARDISO's analysis: 28.5 GB for its factor)
LARGE = (0.224, 0.002)


def block(length: float, dx: float, thickness: float = 1.0) -> dict:
    """The block of tests/parallel/test_mpi_static.py with its length ``length`` (m), its
    section 0.5 x 0.25 of it (the thickness times ``thickness``), the hole of a quarter of its
    section's height."""
    h, t = 0.5 * length, 0.25 * length * thickness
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


def profile(text: str) -> dict:
    """{event: (count, seconds)} of PETSc's ``-log_view`` for :data:`EVENTS` (the slowest
    rank's time, the count's maximum)."""
    out = {}
    for line in text.splitlines():
        parts = line.split()
        if len(parts) > 4 and parts[0] in EVENTS and re.fullmatch(r"\d+", parts[1]):
            out[parts[0]] = (int(parts[1]), float(parts[3]))
    return out


def run(data: dict, ranks: int, solver: str, check: bool = True) -> dict:
    """One run in a fresh process; its summary with ``profile`` (PETSc's events) added, or,
    where it fails and ``check`` is False, ``{"returncode", "stderr"}``."""
    with tempfile.TemporaryDirectory() as tmp:
        case = Path(tmp) / "block.yaml"
        case.write_text(yaml.safe_dump(data))
        out, log = Path(tmp) / "run", Path(tmp) / "petsc.log"
        args = [sys.executable, "-m", "perifrac.cli", "run", str(case), "--quiet", "--out"]
        args += [str(out), "--force", "--set", f"solver.linear_solver={solver}"]
        if ranks > 1:
            args = [MPIEXEC, "-n", str(ranks), *args]
        env = dict(os.environ, NUMBA_NUM_THREADS="1" if ranks > 1 else "2")
        if solver.startswith("petsc"):
            env["PETSC_OPTIONS"] = f"{env.get('PETSC_OPTIONS', '')} -log_view :{log}".strip()
        done = subprocess.run(args, cwd=ROOT, env=env, capture_output=True, text=True)
        if done.returncode != 0:
            if check:
                sys.stderr.write(done.stderr)
                raise SystemExit(f"bench_petsc: {solver} on {ranks} ranks failed")
            return {"returncode": done.returncode, "stderr": done.stderr.strip()}
        summary = json.loads((out / "summary.json").read_text())
        summary["profile"] = profile(log.read_text()) if log.exists() else {}
        return summary


def record(bench: str, label: str, ranks: int, s: dict) -> dict:
    info = s["solver_info"]
    rss = s.get("parallel", {}).get("peak_rss_mb", [s["peak_rss_mb"]])
    line = {
        "bench": bench, "run": label, "ranks": ranks, "particles": s["n_particles"],
        "wall_s": round(s["wall_time_s"], 2), "solves": s["steps"],
        "ksp_iterations": info.get("ksp_iterations"), "pc_setups": info.get("pc_setups"),
        "peak_rss_mb_per_rank": [round(v) for v in rss],
        "max_abs_displacement": s["max_abs_displacement"],
        "machine": platform.processor() or platform.machine(), "cores": os.cpu_count(),
    }  # fmt: skip
    for event, (count, seconds) in s["profile"].items():
        line[f"{event}_s"] = round(seconds, 3)
        line[f"{event}_count"] = count
    print(json.dumps(line), flush=True)
    return line


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dx", type=float, default=0.002)
    parser.add_argument("--length", type=float, default=0.128)
    parser.add_argument("--large", action="store_true", help="the 28 GB case (about 20 GB)")
    args = parser.parse_args()
    try:
        import mpi4py  # noqa: F401
        import petsc4py  # noqa: F401
    except ImportError as exc:
        print(json.dumps({"bench": "petsc_strong", "skipped": f"{exc} (make petsc)"}))
        return
    if args.large:
        large()
        return
    data = block(args.length, args.dx)
    runs = {}
    for label, ranks, solver in (("pardiso", 1, "pardiso"), ("petsc-1", 1, "petsc"),
                                 ("petsc-2", 2, "petsc")):  # fmt: skip
        runs[label] = record("petsc_strong", label, ranks, run(data, ranks, solver))
    t1, t2 = runs["petsc-1"]["wall_s"], runs["petsc-2"]["wall_s"]
    direct = runs["pardiso"]["wall_s"]
    print(json.dumps({"bench": "petsc_strong", "speedup_2": round(t1 / t2, 3),
                      "efficiency_2": round(t1 / (2 * t2), 3),
                      "petsc_over_pardiso": round(t1 / direct, 3)}))  # fmt: skip
    if has_mumps():
        for label, ranks in (("mumps-1", 1), ("mumps-2", 2)):
            runs[label] = record("petsc_mumps", label, ranks, run(data, ranks, "petsc-mumps"))
        m1, m2 = runs["mumps-1"]["wall_s"], runs["mumps-2"]["wall_s"]
        print(json.dumps({"bench": "petsc_mumps", "speedup_2": round(m1 / m2, 3),
                          "mumps_over_pardiso": round(m1 / direct, 3)}))  # fmt: skip
    weak = record(
        "petsc_weak", "petsc-2-double", 2, run(block(args.length, args.dx, 2.0), 2, "petsc")
    )
    print(json.dumps({"bench": "petsc_weak", "efficiency_2": round(t1 / weak["wall_s"], 3),
                      "iterations_1": runs["petsc-1"]["ksp_iterations"],
                      "iterations_2": weak["ksp_iterations"]}))  # fmt: skip
    weak_model(runs["petsc-1"], weak)


def has_mumps() -> bool:
    """Whether petsc4py's PETSc was built with MUMPS (asked in a fresh process, so that this
    one never starts PETSc)."""
    code = "from perifrac.solvers.distributed import has_mumps; print(has_mumps())"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    return done.stdout.strip() == "True"


def weak_model(one: dict, two: dict) -> None:
    """The wall time at P ranks, each with the 1-rank run's unknowns, from the two measured
    runs: T(P) = T1 + delta log2 P + network(P).

    - T1: the 1-rank run (build, assembly, GAMG setup, solve), the rank's own work;
    - delta = T2 - T1, the 2-rank weak run's extra time on this machine (two ranks on two
      cores: the halo and the reductions in shared memory, GAMG's parallel setup and coarse
      levels, the ranks' imbalance and their shared memory bandwidth), taken again at every
      doubling of P (the depth of the reductions' tree and of GAMG's coarse-level exchanges
      grows as log2 P);
    - network(P) for P > 1, per CG iteration: the reductions (:data:`CG_REDUCTIONS`, latency
      times log2 P) and the halo exchanges (the profile's products per iteration over all
      levels, each to up to six neighbours, a cube's faces of ghosts: six faces of three
      layers, 24 bytes a particle, the fine level's, so an upper bound), over
      :data:`NET_LATENCY` and :data:`NET_BANDWIDTH`;
    - the iterations growing per doubling of P as they did from the 1-rank to the 2-rank weak
      run (not below constant)."""
    n = one["particles"]
    t1, t2 = one["wall_s"], two["wall_s"]
    delta = t2 - t1
    its1 = max(1, one["ksp_iterations"])
    growth = max(1.0, two["ksp_iterations"] / its1)  # per doubling of the ranks
    products = one.get("MatMult_count", its1) / its1  # per CG iteration, every level
    side = n ** (1.0 / 3.0)
    halo = 6 * 3 * side * side * 24.0  # bytes per exchange, per rank
    for p in MODEL_RANKS:
        levels = math.log2(p)
        its = its1 * growth**levels
        reduce = CG_REDUCTIONS * NET_LATENCY * levels
        exchange = products * (6 * NET_LATENCY + halo / NET_BANDWIDTH) if p > 1 else 0.0
        total = t1 + delta * levels + its * (reduce + exchange)
        print(json.dumps({"bench": "petsc_weak_model", "ranks": p, "particles": n * p,
                          "ksp_iterations": round(its), "wall_s": round(total, 2),
                          "efficiency": round(t1 / total, 3)}))  # fmt: skip


def large() -> None:
    """The --large block: PARDISO's refusal in one process, then PETSc on 2 ranks."""
    length, dx = LARGE
    data = block(length, dx)
    refused = run(data, 1, "pardiso", check=False)
    print(json.dumps({"bench": "petsc_large", "run": "pardiso", "ranks": 1,
                      "returncode": refused.get("returncode", 0),
                      "message": refused.get("stderr", "")[-400:]}), flush=True)  # fmt: skip
    s = run(data, 2, "petsc")
    line = record("petsc_large", "petsc-2", 2, s)
    its = line["ksp_iterations"] or 0
    print(
        json.dumps(
            {
                "bench": "petsc_large",
                "iterations_per_solve": round(its / max(1, line["solves"]), 1),
            }
        )
    )


if __name__ == "__main__":
    main()
