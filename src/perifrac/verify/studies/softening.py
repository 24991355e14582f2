"""Softening bonds (issue 29, docs/theory.md section 7): the uniaxial bar against the law's two
inputs, and the L-shaped panel of Winkler et al. (2001) against its experiment, bond-based
and LPS at two spacings."""

from __future__ import annotations

import math

import numpy as np

from perifrac.bonds.arrays import BROKEN
from perifrac.solvers.forcing import bond_dissipation
from perifrac.verify.context import Context
from perifrac.verify.records import Record

BAR = "softening_bar"
L_PANEL = "l_panel"
#: the re-entrant corner of the L-shaped panel, m (examples/l_panel.yaml)
CORNER = (0.25, 0.25)
#: the peak load of test series A's mean curve, kN (Winkler's thesis, Abb. 7.12)
WINKLER_PEAK = 7.22
#: the benchmark's Poisson's ratio for LPS (the lShapedPanelBenchmark's material)
BENCHMARK_NU = 0.18
#: a particle counts as cracked above a third of its bonds lost (the damage maps' threshold,
#: perifrac.output.overlay.CRACK_DAMAGE)
CRACKED = 0.35


def bar(ctx: Context) -> list[Record]:
    """The bar's peak nominal stress against ft and its dissipated energy against G0 times the
    section, at m = 3 (fast) and m = 3 and 4 at two spacings (full)."""
    spacings = [ctx.resolution(2.5e-3, 2.5e-3)] + ([] if ctx.fast else [1.25e-3])
    records = []
    for dx in spacings:
        for m in (3.0,) if ctx.fast else (3.0, 4.0):
            tag = f"{BAR}_dx{dx * 1e3:g}mm_m{m:g}"
            # the finer bar takes twice as long to separate: s_c grows as the horizon shrinks
            duration = 0.006 * 2.5e-3 / dx
            case = ctx.case(BAR, {"discretization.dx": dx, "discretization.horizon_factor": m,
                                  "solver.duration": duration})  # fmt: skip
            res, wall = ctx.run(case, tag)
            records += _bar_records(case, res, dx, m, wall)
    return records


def _bar_records(case, res, dx: float, m: float, wall: float) -> list[Record]:
    g, mat = case.geometry, case.material
    area = g.size[1] * g.thickness
    peak = float(np.max(res.history["reaction_right_x"])) / area
    state, model = res.state, res.model
    broken = state.bond_state == BROKEN
    e = bond_dissipation(model, state)  # per entry, half a bond each: e.sum() is the total
    g0 = mat.fracture_energy * area
    common = dict(case=BAR, paper=None, dx=dx, solver=case.solver.type, wall_time_s=wall)
    return [
        Record(
            quantity=f"peak nominal stress, m = {m:g}",
            ours=peak / 1e6,
            reference=mat.tensile_strength / 1e6,
            reference_source="ft, the law's input (s_y calibrated on the lattice's uniaxial "
            "curve)",
            unit="MPa",
            note="the grip's largest reaction over the section",
            **common,
        ),
        Record(
            quantity=f"dissipated energy over G0 times the section, m = {m:g}",
            ours=float(e.sum()) / g0,
            reference=1.0,
            reference_source="G0, the law's input (s_c from the lattice plane's energy)",
            note=f"the broken bonds {float(e[broken].sum()) / g0:.3f}, the bonds softened and "
            f"not broken {float(e[~broken].sum()) / g0:.3f} (diffuse damage before the peak "
            "and a process zone wider than one plane)",
            **common,
        ),
    ]


def l_panel(ctx: Context) -> list[Record]:
    """The bond-based panel: :func:`_panel`."""
    return _panel(ctx, "bond")


def l_panel_lps(ctx: Context) -> list[Record]:
    """LPS at the benchmark's nu = 0.18: :func:`_panel`."""
    return _panel(ctx, "lps")


def _panel(ctx: Context, model: str) -> list[Record]:
    """The peak load against the experiment at 10 mm (fast) or 5 and 2.5 mm (full), and where
    the crack starts and runs."""
    spacings = [10.0e-3] if ctx.fast else [5.0e-3, 2.5e-3]
    records = []
    peaks: dict[str, list[float]] = {}
    for _ in (model,):
        for dx in spacings:
            changes = {"discretization.dx": dx}
            if model == "lps":
                changes |= {"material.model": "lps", "material.poissons_ratio": BENCHMARK_NU}
            tag = f"{L_PANEL}_{model}_dx{dx * 1e3:g}mm"
            case = ctx.case(L_PANEL, changes)
            res, wall = ctx.run(case, tag)
            peak = float(np.max(res.history["reaction_load_y"])) / 1e3
            peaks.setdefault(model, []).append(peak)
            common = dict(case=L_PANEL, paper=None, dx=dx, solver=case.solver.type,
                          wall_time_s=wall)  # fmt: skip
            x = res.model.lattice.points
            cracked = x[res.damage > CRACKED]
            band = cracked[(cracked[:, 1] > 0.24) & (cracked[:, 1] < 0.32)]
            nearest = float(np.min(np.linalg.norm(cracked - np.asarray(CORNER), axis=1)))
            records += [
                Record(
                    quantity=f"peak load ({model})",
                    ours=peak,
                    reference=WINKLER_PEAK,
                    reference_source="Winkler et al. (2001), test series A's mean curve; the "
                    "tests' peaks range over about 6.0 to 8.2 kN",
                    unit="kN",
                    note="bilinear softening, displacement control (explicit, 20 mm/s)",
                    **common,
                ),
                Record(
                    quantity=f"cracked particle nearest the re-entrant corner ({model})",
                    ours=nearest,
                    reference=0.0,
                    reference_source="the crack starts at the re-entrant corner (the experiment)",
                    unit="m",
                    **common,
                ),
                Record(
                    quantity=f"crack's reach to the left edge, x of its leftmost particle "
                    f"between y = 240 and 320 mm ({model})",
                    ours=float(band[:, 0].min()) if band.size else math.nan,
                    reference=0.0,
                    reference_source="the crack curves up from the corner into the arm and "
                    "runs to the left edge (the experiment's crack pattern)",
                    unit="m",
                    **common,
                ),
            ]
    for model, values in peaks.items():
        if len(values) == 2:
            records.append(
                Record(
                    case=L_PANEL,
                    quantity=f"peak load at 2.5 mm over the one at 5 mm ({model})",
                    ours=values[1] / values[0],
                    paper=None,
                    reference=1.0,
                    reference_source="convergence in dx (the issue asks within 5 %)",
                    dx=spacings[1],
                    solver="explicit",
                    wall_time_s=0.0,
                )
            )
    return records
