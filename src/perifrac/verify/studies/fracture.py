"""Predictive fracture: the calibrated critical stretch on specimens it was not calibrated on.

``critical_stretch.source: calibrated`` divides the paper's s0 by the toughness factor of the
K-field problem (:mod:`perifrac.calibration.kfield`). These studies run the paper's plain s0
and the calibrated one side by side on two specimens, each against its own LEFM reference:
the mode I plate (W of this plate by FEM) and a single-edge-notched beam in three-point
bending (ASTM E399's K formula). Fast mode: dx = 4 mm; full: 4 and 2 mm.
"""

from __future__ import annotations

import numpy as np

from perifrac.build.registry import calibrated_factor
from perifrac.errors import CaseError
from perifrac.output import style
from perifrac.reference.closed_forms import senb_critical_load
from perifrac.verify.context import Context
from perifrac.verify.figures import curves
from perifrac.verify.records import Record
from perifrac.verify.studies import plates

SOURCES = ("paper", "calibrated")
#: delta-m convergence of the mode I plate (Bobaru et al.: m grows at a fixed horizon). The
#: fracture issue's delta = 6 mm at m = 4 needs dx = 1.5 mm, which does not divide the 400 mm
#: plate; delta = 8 mm gives m = 3, 4, 5 at dx = 2.67, 2, 1.6 mm (150, 200, 250 cells).
#: Fast: delta = 40 mm at m = 3, 4 (dx = 13.3, 10 mm), to exercise it
FIXED_HORIZON = {"fast": (40.0e-3, (3, 4)), "full": (8.0e-3, (3, 4, 5))}
#: the grid spacings of the validation (the fracture issue: 4 and 2 mm; fast: the coarsest)
SPACINGS = {"fast": (4.0e-3,), "full": (4.0e-3, 2.0e-3)}


def _spacings(ctx: Context) -> tuple[float, ...]:
    if ctx.dx is not None:
        return (ctx.dx,)
    return SPACINGS["fast" if ctx.fast else "full"]


def _note(res) -> str:
    factor = res.summary.get("toughness_factor")
    cl = res.summary["critical_load"]
    fd = cl["first_damage"]
    first = "no damage" if fd is None else f"first damage at {fd:.6g} {cl['unit']}"
    return first if factor is None else f"s0 over the toughness factor {factor:.4g}; {first}"


def mode1_plate(ctx: Context) -> list[Record]:
    """The mode I plate, plain and calibrated s0, against its own LEFM (W by FEM)."""
    records = []
    for dx in _spacings(ctx):
        for source in SOURCES:
            changes = {
                "discretization.dx": dx,
                "material.critical_stretch.source": source,
                "solver.post_failure": None,  # the critical load only
            }
            case = ctx.case("mode1_plate", changes)
            res, wall = ctx.run(case, f"mode1_plate_s0_{source}_{dx * 1e3:g}mm")
            lefm = plates.plate_lefm(case, ctx.fast)
            records.append(
                Record(
                    case="mode1_plate",
                    quantity=f"critical stress, s0 {source}, this plate's W",
                    ours=res.summary["critical_load"]["value"],
                    paper=None,
                    reference=lefm.sigma,
                    reference_source=f"LEFM, W = {lefm.w:.3f} of this plate by FEM P2 "
                    f"({plates.fem_note(lefm)})",
                    dx=dx,
                    solver=case.solver.type,
                    wall_time_s=wall,
                    unit="Pa",
                    note=_note(res),
                )
            )
    return records


def senb(ctx: Context) -> list[Record]:
    """The SENB, plain and calibrated s0, against ASTM E399's critical load."""
    records = []
    for dx in _spacings(ctx):
        for source in SOURCES:
            changes = {"discretization.dx": dx, "material.critical_stretch.source": source}
            case = ctx.case("senb", changes)
            res, wall = ctx.run(case, f"senb_s0_{source}_{dx * 1e3:g}mm")
            mat, geo = case.material, case.geometry
            width = geo.size[1]
            reference = senb_critical_load(
                mat.youngs_modulus,
                mat.fracture_energy,
                width,
                4.0 * width,  # the example's span S = 4 W
                geo.cracks[0].points[1][1],  # the notch depth a
                geo.thickness,
            )
            value = res.summary["critical_load"]["value"]
            records.append(
                Record(
                    case="senb",
                    quantity=f"critical load, s0 {source}",
                    ours=None if value is None else value * 1.0e3,  # the case reads in kN
                    paper=None,
                    reference=reference,
                    reference_source="ASTM E399 Annex A3 (S = 4 W), K_Ic = sqrt(E G0)",
                    dx=dx,
                    solver=case.solver.type,
                    wall_time_s=wall,
                    unit="N",
                    note=_note(res),
                )
            )
    return records


def fixed_horizon(ctx: Context) -> list[Record]:
    """The mode I plate's critical stress against m at one horizon, plain and calibrated s0
    (a figure). The calibrated s0 needs a tabulated factor for each m; an m without one is
    recorded with no value and says so."""
    name = "mode1_plate"
    delta, factors = FIXED_HORIZON["fast" if ctx.fast else "full"]
    records = []
    series = {source: [] for source in SOURCES}
    for m in factors:
        dx = delta / m
        for source in SOURCES:
            changes = {
                "discretization.dx": dx,
                "discretization.horizon_factor": m,
                "material.critical_stretch.source": source,
                "solver.post_failure": None,
            }
            tag = f", delta = {delta * 1e3:g} mm, m = {m}, s0 {source}"
            case = ctx.case(name, changes)
            try:
                calibrated_factor(case)  # refuses an m the table lacks
            except CaseError as exc:  # no toughness factor for this m
                records.append(
                    Record(case=name, quantity="critical stress" + tag, ours=None, paper=None,
                           reference=None, reference_source=None, dx=dx, solver="static",
                           wall_time_s=0.0, unit="Pa", note=exc.allowed)
                )  # fmt: skip
                series[source].append(np.nan)
                continue
            res, wall = ctx.run(case, f"{name}_delta{delta * 1e3:g}mm_m{m}_s0_{source}")
            lefm = plates.plate_lefm(case, ctx.fast)
            value = res.summary["critical_load"]["value"]
            records.append(
                Record(case=name, quantity="critical stress" + tag, ours=value, paper=None,
                       reference=lefm.sigma,
                       reference_source=f"LEFM, W = {lefm.w:.3f} of this plate by FEM",
                       dx=dx, solver=case.solver.type, wall_time_s=wall, unit="Pa",
                       note=_note(res))
            )  # fmt: skip
            series[source].append(np.nan if value is None else value / 1e6)
    ms = np.array(factors, dtype=float)
    curves(
        ctx.figures / "fixed_horizon_mode1_plate.png",
        [
            ("PD, the paper's s0", ms, np.array(series["paper"]), "o-"),
            ("PD, calibrated s0", ms, np.array(series["calibrated"]), "s--"),
            (f"LEFM, this plate's W = {lefm.w:.3f}", ms, np.full_like(ms, lefm.sigma / 1e6), "k:"),
        ],
        "horizon factor m = delta / dx",
        "critical remote stress (MPa)",
        f"Mode I plate at a fixed horizon delta = {style.si(delta, 'm')}",
    )
    return records
