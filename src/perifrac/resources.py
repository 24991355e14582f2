"""Resource guards: memory, disk and work estimated from the case before anything is built.

The estimates use the lattice (particle count from the geometry, bond count from the interior
neighbour family) and per-item costs measured on this code (see the constants), so a case that
would not fit is refused in milliseconds instead of failing after minutes.

Work is counted in bond-entry updates for every solver and loading (:func:`work_parts`):
explicit steps, quasi-static increments (each at least one relaxation check of
``check_interval`` steps, or one static solve, and its bookkeeping,
:data:`perifrac.solvers.quasi_static.INCREMENT_OVERHEAD`), the most increments a critical-load
search can take, the gauge steps of a path, and post-failure dynamics. Whatever needs the
time step or the split increment count is checked again once the model is built
(:func:`perifrac.run.prepare`).
"""

from __future__ import annotations

import math
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

from perifrac.build.registry import material_factory
from perifrac.errors import CaseError
from perifrac.geometry.files import read_body
from perifrac.geometry.shapes import body_extent
from perifrac.material.calibration import lattice_offsets
from perifrac.process import available_memory
from perifrac.schema import Case
from perifrac.solvers.interface import Work
from perifrac.solvers.registry import solver_class

#: measured: the interpreter with numpy, scipy, numba and perifrac loaded, 155 MB peak RSS
BASE_BYTES = 160 * 2**20
#: bond arrays (indices 4, lengths 8, cv 8, vfac 4, state 1) plus set-up transients
#: (k-d tree pairs, CSR build): measured 631 MB peak for the explicit dx = 1 mm cantilever
#: (200600 particles, 5.57M entries): (631 - 155) MB / 5.57M = 90 B per entry, particles in
BYTES_PER_ENTRY = 90
#: displacement buffers, forces, loads, output fields, per particle and dimension (margin)
BYTES_PER_PARTICLE_DIM = 100
#: the largest explicit run accepted without --force: bond-entry updates (a day at 1e8/s)
MAX_WORK = 1e13
#: the largest model accepted at all (bond entries), whatever the memory
MAX_ENTRIES = 2e9
#: estimates are clamped here before becoming ints, so that no size overflows (1e300 m at
#: dx = 1e-300 m is refused by MAX_ENTRIES, not by an OverflowError)
CLAMP = 1e18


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
    holes, what a region leaves out of its bounding box and surface particles with short
    families are not subtracted)."""
    d = case.dim
    dx = case.discretization.dx
    cells = 1.0
    layers = math.ceil(case.discretization.horizon_factor - 1e-9)
    imported = read_body(case.geometry, d)
    extent = [] if imported is not None else body_extent(case.geometry, d)
    if imported is not None:  # a mesh's or point file's particles are known
        cells = float(imported.n)
    for a, size in enumerate(extent):
        n = size / dx
        for side in case.geometry.fictitious_layers:
            axis = {"left": 0, "right": 0, "bottom": 1, "top": 1, "back": 2, "front": 2}[side]
            if axis == a:
                n += layers
        # clamped as it grows: 1e300 cells of an axis times another's would be inf, and
        # inf times a solver's zero bytes per entry NaN (which int() refuses)
        cells = min(cells * max(n, 1.0), CLAMP)
    family = len(lattice_offsets(min(case.discretization.horizon_factor, 10.0), d))
    n = cells
    entries = n * family
    memory = BASE_BYTES + BYTES_PER_ENTRY * entries + BYTES_PER_PARTICLE_DIM * d * n
    memory += solver_class(case.solver).bytes_per_entry * _matrix_entries(case, n, entries)
    out = case.output
    frames = (out.vtk_frames + 2) if out.vtk else 0
    fields = 3 + 1 + 2 * (d * (d + 1) // 2) + 1  # displacement, damage, strain, stress, von Mises
    output = (frames * n * (3 * 4 + fields * 8) if frames else 0.0) + 10 * 2**20
    work = sum(p.updates for p in work_parts(case, entries))
    return Estimate(
        int(min(n, CLAMP)),
        int(min(entries, CLAMP)),
        int(min(memory, CLAMP)),
        int(min(output, CLAMP)),
        work,
    )


def _matrix_entries(case: Case, n: float, entries: float) -> float:
    """Entries of the solver's matrix pattern per unit of its ``bytes_per_entry``: the bonds'
    own, or those of a family reaching the solver's
    :meth:`~perifrac.solvers.interface.Solver.matrix_reach` horizons (the static solver's
    assembled LPS tangent: 2)."""
    tangent = material_factory(case.material).tangent_reach
    reach = solver_class(case.solver).matrix_reach(case.solver, tangent)
    if reach == 1.0:  # the bonds' own pattern (Solver.matrix_reach)
        return entries
    reach *= min(case.discretization.horizon_factor, 10.0)
    return n * len(lattice_offsets(reach, case.dim))


def work_parts(
    case: Case, entries: float, dt: float | None = None, increments: int | None = None
) -> list[Work]:
    """The bond-entry updates a run of ``case`` asks for, part by part.

    Parameters
    ----------
    entries
        Bond entries of the model (an estimate before it is built).
    dt
        The time step, s; the parts that need it (an explicit or post-failure duration) are
        left out while it is None.
    increments
        The step-loading increments once split as the solver needs (``damped``: Eq. 17);
        None: the requested ``solver.increments``.

    Each solver counts its own parts (:meth:`perifrac.solvers.interface.Solver.work`).
    """
    return solver_class(case.solver).work(case.solver, entries, dt, increments)


def max_work() -> float:
    """The work bound: ``PERIFRAC_MAX_WORK`` if set (a positive finite number), else
    :data:`MAX_WORK`."""
    raw = os.environ.get("PERIFRAC_MAX_WORK")
    if raw is None:
        return MAX_WORK
    try:
        value = float(raw)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0.0):
        raise CaseError(
            "PERIFRAC_MAX_WORK",
            raw,
            "must be a positive finite number of bond-entry updates, e.g. 1e13",
        )
    return value


def check_work(parts: list[Work], *, force: bool = False) -> float:
    """Refuse, naming the largest part's key, work beyond :func:`max_work` (unless
    ``force``); returns the total."""
    limit = max_work()
    total = sum(p.updates for p in parts)
    if total > limit and not force:
        big = max(parts, key=lambda p: p.updates)
        raise CaseError(
            big.key,
            big.value,
            f"{big.how}: about {total:.3g} bond-entry updates, over the bound {limit:.3g} "
            "(use --force to run it anyway)",
        )
    return total


def _gib(x: float) -> str:
    return f"{x / 2**30:.2f} GiB"


def check_size(case: Case) -> Estimate:
    """Refuse a case over the absolute size bound :data:`MAX_ENTRIES`, before building it."""
    est = estimate(case)
    if est.bond_entries > MAX_ENTRIES:
        raise CaseError(
            "discretization.dx",
            case.discretization.dx,
            f"gives {'over' if est.bond_entries >= CLAMP else 'about'} "
            f"{est.bond_entries:.3g} bond entries; at most {MAX_ENTRIES:.3g}",
        )
    return est


def check_resources(case: Case, out_dir: Path | None = None, *, force: bool = False) -> Estimate:
    """Refuse, with a CaseError, a case that will not fit in memory or on disk, or whose
    run exceeds the work bound (``--force`` lifts the memory and work checks)."""
    est = check_size(case)
    check_work(work_parts(case, est.bond_entries), force=force)
    if not force:
        avail = available_memory()
        if est.memory_bytes > avail:
            raise CaseError(
                "discretization.dx",
                case.discretization.dx,
                f"needs about {_gib(est.memory_bytes)} of memory, {_gib(avail)} "
                "available (use --force to try anyway)",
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
