"""Predictive fracture: the calibrated critical stretch on specimens it was not calibrated on.

``critical_stretch.source: calibrated`` divides the paper's s0 by the toughness factor of the
K-field problem (:mod:`perifrac.material.toughness`). These studies run the paper's plain s0
and the calibrated one side by side on two specimens, each against its own LEFM reference:
the mode I plate (W of this plate by FEM) and a single-edge-notched beam in three-point
bending (ASTM E399's K formula). Fast mode: dx = 4 mm; full: 4 and 2 mm.
"""

from __future__ import annotations

from perifrac.reference.closed_forms import senb_critical_load
from perifrac.verify.context import Context
from perifrac.verify.records import Record
from perifrac.verify.studies import plates

SOURCES = ("paper", "calibrated")
#: the grid spacings of the validation (the fracture issue: 4 and 2 mm; fast: the coarsest)
SPACINGS = {"fast": (4.0e-3,), "full": (4.0e-3, 2.0e-3)}


def _spacings(ctx: Context) -> tuple[float, ...]:
    if ctx.dx is not None:
        return (ctx.dx,)
    return SPACINGS["fast" if ctx.fast else "full"]


def _note(res) -> str:
    factor = res.summary.get("toughness_factor")
    cl = res.summary["critical_load"]
    first = f"first damage at {cl['first_damage']:.6g} {cl['unit']}"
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
            sigma, w, cells = plates.plate_lefm(case, ctx.fast)
            records.append(
                Record(
                    case="mode1_plate",
                    quantity=f"critical stress, s0 {source}, this plate's W",
                    ours=res.summary["critical_load"]["value"],
                    paper=None,
                    reference=sigma,
                    reference_source=f"LEFM, W = {w:.3f} of this plate by FEM P2 ({cells} cells)",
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
