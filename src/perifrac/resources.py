"""Resource guards: memory, disk and work estimated from the case before anything is built.

The estimates use the lattice (particle count from the geometry, bond count from the interior
neighbour family) and per-item costs measured on this code (see the constants), so a case that
would not fit is refused in milliseconds instead of failing after minutes.
"""

from __future__ import annotations

import math
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

from perifrac.errors import CaseError
from perifrac.material.calibration import lattice_offsets
from perifrac.schema import Case

#: measured: the interpreter with numpy, scipy, numba and perifrac loaded, 155 MB peak RSS
BASE_BYTES = 160 * 2**20
#: bond arrays (indices 4, lengths 8, cv 8, vfac 4, state 1) plus set-up transients
#: (k-d tree pairs, CSR build): measured 631 MB peak for the explicit dx = 1 mm cantilever
#: (200600 particles, 5.57M entries): (631 - 155) MB / 5.57M = 90 B per entry, particles in
BYTES_PER_ENTRY = 90
#: displacement buffers, forces, loads, output fields, per particle and dimension (margin)
BYTES_PER_PARTICLE_DIM = 100
#: static solver: matrix, condensed copy and Cholesky factor: measured 2958 MB peak for the same
#: cantilever, (2958 - 631) MB / 5.57M = 418 B per entry beyond the explicit run; 450 with margin
STATIC_BYTES_PER_ENTRY = 450
#: the largest explicit run accepted without --force: bond-entry updates (a day at 1e8/s)
MAX_WORK = 1e13
#: the largest model accepted at all (bond entries), whatever the memory
MAX_ENTRIES = 2e9


@dataclass(frozen=True)
class Estimate:
    """What a case will need, estimated before building it."""

    n_particles: int
    bond_entries: int
    memory_bytes: int
    output_bytes: int
    work: float


def estimate(case: Case) -> Estimate:
    """Particles, bond entries, memory, output size and explicit work of a case (upper bounds:
    holes and surface particles with short families are not subtracted)."""
    d = case.dim
    dx = case.discretization.dx
    cells = 1.0
    layers = math.ceil(case.discretization.horizon_factor - 1e-9)
    for a, size in enumerate(case.geometry.size[:d]):
        n = size / dx
        for side in case.geometry.fictitious_layers:
            axis = {"left": 0, "right": 0, "bottom": 1, "top": 1, "back": 2, "front": 2}[side]
            if axis == a:
                n += layers
        cells *= max(n, 1.0)
    family = len(lattice_offsets(min(case.discretization.horizon_factor, 10.0), d))
    n = cells
    entries = n * family
    memory = BASE_BYTES + BYTES_PER_ENTRY * entries + BYTES_PER_PARTICLE_DIM * d * n
    if case.solver.type == "static":
        memory += STATIC_BYTES_PER_ENTRY * entries
    out = case.output
    frames = (out.vtk_frames + 2) if out.vtk else 0
    fields = 3 + 1 + 2 * (d * (d + 1) // 2) + 1  # displacement, damage, strain, stress, von Mises
    output = int(frames * n * (3 * 4 + fields * 8)) + 10 * 2**20
    work = 0.0
    if case.solver.type == "explicit" and case.solver.steps is not None:
        work = float(case.solver.steps) * entries
    return Estimate(
        int(min(n, 1e18)),
        int(min(entries, 1e18)),
        int(min(memory, 1e18)),
        int(min(output, 1e18)),
        work,
    )


def available_memory() -> int:
    """Memory available to a new allocation, bytes (MemAvailable, else physical memory)."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")


def _gib(x: float) -> str:
    return f"{x / 2**30:.2f} GiB"


def check_size(case: Case) -> Estimate:
    """Refuse a case over the absolute size bound :data:`MAX_ENTRIES`, before building it."""
    est = estimate(case)
    if est.bond_entries > MAX_ENTRIES:
        raise CaseError(
            "discretization.dx",
            case.discretization.dx,
            f"gives about {est.bond_entries:.3g} bond entries; at most {MAX_ENTRIES:.3g}",
        )
    return est


def check_resources(case: Case, out_dir: Path | None = None, *, force: bool = False) -> Estimate:
    """Refuse, with a CaseError, a case that will not fit in memory or on disk, or whose
    explicit run exceeds the work bound (``--force`` lifts the memory and work checks)."""
    est = check_size(case)
    if not force:
        avail = available_memory()
        if est.memory_bytes > avail:
            raise CaseError(
                "discretization.dx",
                case.discretization.dx,
                f"needs about {_gib(est.memory_bytes)} of memory, {_gib(avail)} "
                "available (use --force to try anyway)",
            )
        limit = float(os.environ.get("PERIFRAC_MAX_WORK", MAX_WORK))
        if est.work > limit:
            raise CaseError(
                "solver.steps",
                case.solver.steps,
                f"{est.work:.3g} bond-entry updates exceed the bound {limit:.3g} "
                "(use --force to run it anyway)",
            )
    if out_dir is not None:
        probe = Path(out_dir).resolve()
        while not probe.exists():
            probe = probe.parent
        free = shutil.disk_usage(probe).free
        if est.output_bytes > free:
            raise CaseError(
                "output.vtk_frames",
                case.output.vtk_frames,
                f"outputs need about {_gib(est.output_bytes)}, {_gib(free)} free on {probe}",
            )
    return est
