"""The explicit throughput benchmark behind ``perifrac bench`` and ``benchmarks/``.

Measures full explicit steps (forces, breaking, update and Eq. 19 sums; a critical stretch
no bond reaches, so the work stays constant) in bond entries per second, for a 2D plate and
the 3D 100 x 100 x 10 block (horizon 3.015 dx) of the performance issue, on 1 and 2 threads.
Where LAMMPS (``lmp``) is on the PATH, the same block runs with ``pair_style peri/pmb``
(same particles, horizon, dt; its input is written here) on 1 and 2 MPI ranks, and each
perifrac record carries ``peer`` and ``ratio_vs_peer`` for the same worker count.
"""

from __future__ import annotations

import json
import math
import platform
import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

#: the paper's material (section 4); a critical stretch that no bond reaches in 100 steps
MATERIAL = {
    "youngs_modulus": 22e9,
    "density": 2400.0,
    "critical_stretch": {"source": "value", "value": 1.0},
}
#: the state-based material measured beside the bond-based one: LPS (Silling et al. 2007) at
#: nu = 0.25, the bond-based model's own nu in plane strain and 3D, so the two describe the
#: same solid in 3D
LPS = {"model": "lps", "poissons_ratio": 0.25}
#: the bond-based model with a softening law (issue 29) measured beside the brittle one: the
#: bilinear law with stretches no bond reaches (its loop is branch-free, so the work is that of
#: a softening bond whatever the stretch)
SOFTENING = {
    "youngs_modulus": 22e9,
    "density": 2400.0,
    "damage": {"law": "bilinear", "elastic_limit": 0.5, "critical_stretch": 1.0},
}
DT = 1e-8  # s, the paper's time step at dx = 1 mm
HORIZON_3D = 3.015  # in dx: LAMMPS's usual m for the simple-cubic PMB examples


def _case(dim: int, quick: bool, material: str = "bond") -> dict:
    if dim == 2:
        size = [0.2, 0.1] if quick else [0.5, 0.4]  # 20k or 200k particles at dx = 1 mm
    else:
        size = [0.05, 0.05, 0.01] if quick else [0.1, 0.1, 0.01]  # 25k or 100k particles
    return {
        "dimension": "plane_stress" if dim == 2 else "3d",
        "geometry": {"size": size},
        "discretization": {"dx": 0.001, "horizon_factor": 3 if dim == 2 else HORIZON_3D},
        "material": {"bond": MATERIAL, "lps": {**MATERIAL, **LPS}, "softening": SOFTENING}[
            material
        ],
        "solver": {"type": "explicit", "steps": 1},
        "output": {"vtk": False, "plots": False},
    }


def measure(dim: int, threads: int, steps: int, quick: bool, material: str = "bond") -> dict:
    """One perifrac measurement, of the bond-based model, of LPS (``material="lps"``) or of
    the bond-based model with softening bonds (``"softening"``)."""
    import numba

    from perifrac.build import build_model
    from perifrac.case import from_mapping
    from perifrac.solvers.state import initial_state
    from perifrac.solvers.stepping import advance

    model = build_model(from_mapping(_case(dim, quick, material)))
    state = initial_state(model, DT)
    rng = np.random.default_rng(0)
    state.u[:] = 1e-9 * rng.standard_normal(state.u.shape)
    state.u_prev[:] = state.u
    top = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        advance(model, state, 2, 0.0, 1.0, 0.0, math.inf)  # compile and warm up
        t0 = time.perf_counter()
        advance(model, state, steps, 0.0, 1.0, 0.0, math.inf)
        wall = time.perf_counter() - t0
    finally:
        numba.set_num_threads(top)
    entries = model.bonds.n_entries
    return {
        "benchmark": "explicit_step",
        "code": "perifrac",
        "model": model.material.model,
        "damage": model.material.damage.name,
        "dimension": model.material.dimension,
        "threads": threads,
        "n_particles": model.n,
        "bond_entries": entries,
        "steps": steps,
        "wall_s": wall,
        "bond_entries_per_s": entries * steps / wall,
        "particle_steps_per_s": model.n * steps / wall,
    }


def lammps_input(cells: tuple[int, int, int], steps: int, horizon_factor: float) -> str:
    """A LAMMPS peri/pmb input for a simple-cubic block of 1 mm cells (SI units)."""
    from perifrac.material.constants import micromodulus_constant
    from perifrac.material.kernels import KERNELS

    dx = 1e-3
    horizon = horizon_factor * dx
    # PMB micro-modulus, the constant kernel in 3D: c = 12 E / (pi delta^4)
    # (docs/theory.md section 1)
    c = micromodulus_constant(KERNELS["constant"], "3d", MATERIAL["youngs_modulus"], horizon)
    nx, ny, nz = cells
    return "\n".join(
        [
            "units si",
            "atom_style peri",
            "atom_modify map array",
            "boundary s s s",
            # lattice points 0 .. n-1 along each axis: n x n x n particles, as perifrac places them
            f"lattice sc {dx}",
            f"region box block -0.5 {nx - 0.5} -0.5 {ny - 0.5} -0.5 {nz - 0.5}",
            "create_box 1 box",
            "create_atoms 1 box",
            "pair_style peri/pmb",
            f"pair_coeff * * {c:.10g} {horizon:.10g} 1.0 0.25",
            f"set group all density {MATERIAL['density']}",
            f"set group all volume {dx**3:.10g}",
            "velocity all create 1e-3 4928459 dist gaussian",
            "neighbor 0.0001 bin",
            "neigh_modify delay 1000000 every 1000000 check no",
            "fix 1 all nve",
            f"timestep {DT}",
            "thermo 1000000",
            f"run {steps}",
            "",
        ]
    )


def run_lammps(ranks: int, steps: int, quick: bool) -> dict | None:
    """Time the 3D block in LAMMPS on ``ranks`` MPI ranks; None without ``lmp``."""
    lmp = shutil.which("lmp")
    if lmp is None:
        return None
    cells = (50, 50, 10) if quick else (100, 100, 10)
    with tempfile.TemporaryDirectory() as tmp:
        inp = Path(tmp) / "in.peri"
        inp.write_text(lammps_input(cells, steps, HORIZON_3D))
        cmd = [lmp, "-in", str(inp), "-log", str(Path(tmp) / "log.lammps")]
        if ranks > 1:
            mpirun = shutil.which("mpirun")
            if mpirun is None:
                return None
            cmd = [mpirun, "--allow-run-as-root", "--oversubscribe", "-np", str(ranks), *cmd]
        out = subprocess.run(cmd, cwd=tmp, capture_output=True, text=True, timeout=1800)
        text = out.stdout + (Path(tmp) / "log.lammps").read_text(errors="replace")
    loop = re.search(
        r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", text
    )
    neigh = re.search(r"Total # of neighbors = (\d+)", text)
    if loop is None or neigh is None:
        raise RuntimeError(f"LAMMPS did not report its timing:\n{text[-2000:]}")
    wall = float(loop.group(1))
    entries = int(neigh.group(1))
    return {
        "benchmark": "explicit_step",
        "code": "lammps peri/pmb",
        "dimension": "3d",
        "threads": ranks,
        "n_particles": int(loop.group(4)),
        "bond_entries": entries,
        "steps": int(loop.group(3)),
        "wall_s": wall,
        "bond_entries_per_s": entries * int(loop.group(3)) / wall,
    }


def run_all(quick: bool = False) -> list[dict]:
    """Every measurement of one benchmark run, peers included."""
    import numba

    steps = 20 if quick else 100
    counts = sorted({1, min(2, numba.config.NUMBA_NUM_THREADS)})
    machine = f"{platform.machine()}, {numba.config.NUMBA_NUM_THREADS} cores"
    records = []
    peers = {w: run_lammps(w, steps, quick) for w in counts}
    for dim in (2, 3):
        for threads in counts:
            rec = measure(dim, threads, steps, quick)
            rec["machine"] = machine
            peer = peers.get(threads) if dim == 3 else None
            if peer is not None:
                rec["peer"] = peer["code"]
                rec["ratio_vs_peer"] = rec["bond_entries_per_s"] / peer["bond_entries_per_s"]
            records.append(rec)
            # LPS on the same particles, beside the bond-based model of the same run
            lps = measure(dim, threads, steps, quick, "lps")
            lps["machine"] = machine
            lps["ratio_vs_bond"] = lps["bond_entries_per_s"] / rec["bond_entries_per_s"]
            records.append(lps)
            # softening bonds on the same particles: the cost of the history per entry
            soft = measure(dim, threads, steps, quick, "softening")
            soft["machine"] = machine
            soft["ratio_vs_bond"] = soft["bond_entries_per_s"] / rec["bond_entries_per_s"]
            records.append(soft)
    for peer in peers.values():
        if peer is not None:
            peer["machine"] = machine
            records.append(peer)
    return records


def check_json(path: Path) -> None:
    """Refuse a ``--json`` path that cannot take the records, before the benchmark runs: a
    symlink (never written through), a directory or another non-file, a missing or
    unwritable folder. An existing regular file is replaced (its name was given).

    Raises
    ------
    CaseError
        With key ``--json``.
    """
    import os
    import stat

    from perifrac.errors import CaseError

    try:
        if path.is_symlink():
            raise CaseError("--json", str(path), "is a symlink; perifrac never writes through one")
        if path.exists() and not stat.S_ISREG(path.stat().st_mode):
            raise CaseError("--json", str(path), "must be a file, not a directory or a device")
        folder = path.parent
        if not folder.is_dir():
            raise CaseError("--json", str(path), f"must be in an existing folder; {folder} is not")
        if not os.access(folder, os.W_OK | os.X_OK):
            raise CaseError(
                "--json", str(path), f"must be in a folder one can write; {folder} is not"
            )
    except OSError as exc:  # a name too long, a loop of links ...
        raise CaseError("--json", str(path), f"cannot be written: {exc.strerror}") from None


def main(quick: bool, json_path: str | None) -> int:
    """Run the benchmark, print each record as a JSON line and write them all to ``json_path``
    (checked first, :func:`check_json`; written atomically, never through a symlink)."""
    from perifrac.output.writers import write_atomic

    if json_path:
        check_json(Path(json_path))
    if shutil.which("lmp") is None:
        print("LAMMPS (lmp) not on the PATH: peer comparison skipped (`make bench-peers`)")
    records = run_all(quick)
    for rec in records:
        print(json.dumps(rec), flush=True)
    if json_path:
        write_atomic(Path(json_path), json.dumps(records, indent=2) + "\n")
    return 0
