"""Strong scaling of explicit steps on 1 and 2 MPI ranks, and the weak-scaling model.

The 3D 100 x 100 x 10 block of ``benchmarks/bench_explicit.py`` (:func:`perifrac.bench._case`),
one Numba thread per rank. One JSON line per measurement:

- ``mpi_strong``: wall time per step on P ranks, bond entries per second, parallel
  efficiency T1 / (P T_P) against the 1-rank run of the same launch series;
- ``mpi_halo``: per rank, owned and ghost particles, messages and bytes per exchange, and the
  time of one exchange alone (the step's communication);
- ``mpi_weak_model``: the model of docs/scaling.md for 1 .. 1024 ranks, from the measured
  compute per particle-step and exchange cost.

    python benchmarks/bench_mpi.py [--quick] [--steps N]

A worker mode (``--worker``) is what ``mpiexec -n P`` runs.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
#: exchanges timed alone to measure the communication of one step
EXCHANGE_REPEATS = 50
#: horizon in cells of the block (bench_explicit's HORIZON_3D = 3.015): 3 layers of ghosts
GHOST_LAYERS = 3
#: an InfiniBand-class network for the model beyond one node: latency (s) and bandwidth
#: (bytes/s), conservative against HDR InfiniBand's ~1 us and 25 GB/s (NVIDIA datasheet)
NET_LATENCY = 2e-6
NET_BANDWIDTH = 10e9


def worker(steps: int, quick: bool) -> None:
    from perifrac.bench import DT, _case
    from perifrac.build import build_model
    from perifrac.case import from_mapping
    from perifrac.parallel.comm import world
    from perifrac.solvers.state import initial_state
    from perifrac.solvers.stepping import advance

    comm = world()
    case = from_mapping(_case(3, quick))
    if comm.size > 1:
        from perifrac.parallel.partition import build_local_model

        model = build_local_model(case, comm)
    else:
        model = build_model(case)
    state = initial_state(model, DT)
    rng = np.random.default_rng(0)
    u0 = 1e-9 * rng.standard_normal((model.n_global, 3))
    state.u[:] = u0[model.global_ids]
    state.u_prev[:] = state.u
    advance(model, state, 2, 0.0, 1.0, 0.0, math.inf)  # compile and warm up
    comm.barrier()
    t0 = time.perf_counter()
    advance(model, state, steps, 0.0, 1.0, 0.0, math.inf)
    comm.barrier()
    wall = time.perf_counter() - t0
    halo = {"ghosts": 0, "messages": 0, "bytes": 0, "exchange_s": 0.0}
    if model.distributed:
        h = model.partition.halo
        comm.barrier()
        t1 = time.perf_counter()
        for _ in range(EXCHANGE_REPEATS):
            h.exchange(state.u)
        comm.barrier()
        halo = {
            "ghosts": h.ghost_rows,
            "messages": h.messages,
            "bytes": h.sent_rows * 3 * 8,
            "exchange_s": (time.perf_counter() - t1) / EXCHANGE_REPEATS,
        }
    rows = comm.gather({"owned": model.n_owned, "entries": model.bonds.n_entries, **halo})
    if comm.rank == 0:
        import numba

        print(
            json.dumps(
                {
                    "ranks": comm.size,
                    "threads": numba.get_num_threads(),
                    "n_particles": model.n_global,
                    "bond_entries": model.entries_global,
                    "steps": steps,
                    "wall_s": wall,
                    "per_rank": rows,
                }
            )
        )


def launch(ranks: int, steps: int, quick: bool) -> dict:
    mpiexec = Path(sys.executable).with_name("mpiexec")
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT / "src"), env.get("PYTHONPATH")]))
    cmd = [sys.executable, __file__, "--worker", "--steps", str(steps)] + (
        ["--quick"] if quick else []
    )
    if ranks > 1:
        cmd = [str(mpiexec), "-n", str(ranks), *cmd]
    out = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=3600)
    if out.returncode != 0:
        raise RuntimeError(out.stdout + out.stderr)
    return json.loads(out.stdout.strip().splitlines()[-1])


def weak_model(t_particle: float, owned: int, latency: float, bandwidth: float) -> list[dict]:
    """Time per step on P = 1 .. 1024 ranks of ``owned`` particles each (docs/scaling.md).

    The block is 10 cells thick, so RCB cuts it into columns: a rank of s x s x 10 cells,
    s = sqrt(owned / 10), has up to 4 face and 4 corner neighbours; each face sends
    s x 10 x GHOST_LAYERS particles, each corner about GHOST_LAYERS^2 x 10 x pi / 4.
    """
    s = math.sqrt(owned / 10)
    out = []
    for p in [2**k for k in range(11)]:
        px = 2 ** math.ceil(math.log2(p) / 2)  # RCB's grid of columns, px x py
        py = p // px
        faces = (2 if px > 2 else px - 1) + (2 if py > 2 else py - 1)  # of the busiest rank
        corners = faces * (faces - 1) // 2 if px > 1 and py > 1 else 0
        corners = min(corners, 4)
        ghosts = faces * s * 10 * GHOST_LAYERS + corners * 10 * math.pi / 4 * GHOST_LAYERS**2
        messages = faces + corners
        comm = messages * latency + ghosts * 3 * 8 / bandwidth
        compute = t_particle * owned
        out.append(
            {
                "ranks": p,
                "particles_per_rank": owned,
                "ghosts_per_rank": round(ghosts),
                "messages_per_rank": messages,
                "compute_s": compute,
                "halo_s": comm,
                "step_s": compute + comm,
                "efficiency": compute / (compute + comm),
            }
        )
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="the 50 x 50 x 10 block")
    ap.add_argument("--steps", type=int, default=None)
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    steps = args.steps or (20 if args.quick else 50)
    if args.worker:
        worker(steps, args.quick)
        return 0
    machine = f"{platform.machine()}, {os.cpu_count()} cores"
    runs = {p: launch(p, steps, args.quick) for p in (1, 2)}
    t1 = runs[1]["wall_s"]
    for p, r in runs.items():
        rec = {
            "benchmark": "mpi_strong",
            "machine": machine,
            "ranks": p,
            "threads_per_rank": r["threads"],
            "n_particles": r["n_particles"],
            "bond_entries": r["bond_entries"],
            "steps": r["steps"],
            "wall_s": r["wall_s"],
            "step_s": r["wall_s"] / r["steps"],
            "bond_entries_per_s": r["bond_entries"] * r["steps"] / r["wall_s"],
            "speedup": t1 / r["wall_s"],
            "parallel_efficiency": t1 / (p * r["wall_s"]),
        }
        print(json.dumps(rec), flush=True)
    cells = (50, 50, 10) if args.quick else (100, 100, 10)
    for rank, row in enumerate(runs[2]["per_rank"]):
        # the model's face term for this split: one face of cells[1] x cells[2] cells
        face = cells[1] * cells[2] * GHOST_LAYERS
        print(
            json.dumps(
                {
                    "benchmark": "mpi_halo",
                    "machine": machine,
                    "rank": rank,
                    "ghosts_face_model": face,
                    **row,
                }
            )
        )
    # the model's inputs: compute per particle-step (1 rank), exchange cost (2 ranks)
    r1 = runs[1]
    t_particle = r1["wall_s"] / r1["steps"] / r1["n_particles"]
    row = runs[2]["per_rank"][0]
    beta_here = row["bytes"] / max(row["exchange_s"], 1e-12)  # bytes/s incl. latency
    owned = row["owned"]
    for name, lat, bw in (
        ("measured shared memory", 0.0, beta_here),
        ("network (assumed)", NET_LATENCY, NET_BANDWIDTH),
    ):
        for m in weak_model(t_particle, owned, lat, bw):
            print(
                json.dumps(
                    {
                        "benchmark": "mpi_weak_model",
                        "interconnect": name,
                        "t_particle_s": t_particle,
                        **m,
                    }
                )
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
