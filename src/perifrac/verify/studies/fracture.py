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
#: (s0, pre-crack tip) of the runs: the paper's and the calibrated s0 on the cut pre-crack,
#: and the calibrated s0 on a grown tip (perifrac.build.growth, its own toughness factor)
VARIANTS = (("paper", "cut"), ("calibrated", "cut"), ("calibrated", "grown"))
#: the SENB's runs: VARIANTS with the plain model, and the grown tip with the surface
#: correction (material.surface_correction: energy; the table's rows measured with it): a beam
#: 8 horizons deep at 4 mm is softer within a horizon of its faces than the FEM's continuum
SENB_VARIANTS = (*((s, t, "none") for s, t in VARIANTS), ("calibrated", "grown", "energy"))
#: the edge-cracked plate of another notch length: the mode I plate with a = 120 mm (a whole
#: number of the FEM's cells, 4 mm at 50 cells per half height)
OTHER_NOTCH = 0.12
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


def _variant(source: str, tip: str) -> tuple[str, str]:
    """(the quantity's words, the run's tag) of a variant: the cut tip's as before."""
    if tip == "cut":
        return f"s0 {source}", f"s0_{source}"
    return f"s0 {source}, {tip} tip", f"s0_{source}_{tip}"


def _tipped(crack: list, tip: str) -> list[dict]:
    """The case's ``geometry.cracks`` with the first crack's ``tip`` set."""
    return [{"points": crack, "tip": tip}]


def mode1_plate(ctx: Context) -> list[Record]:
    """The mode I plate, plain and calibrated s0, cut and grown tips, against its own LEFM
    (W by FEM)."""
    return _plate_records(ctx, "mode1_plate", None)


def other_notch(ctx: Context) -> list[Record]:
    """The mode I plate with a notch of OTHER_NOTCH instead of 200 mm, calibrated s0 on a
    grown tip, against its own LEFM (W by FEM): the same factor on another specimen. At 2 mm
    (fast: 4 mm)."""
    dx = ctx.dx if ctx.dx is not None else (4.0e-3 if ctx.fast else 2.0e-3)
    return _plate_records(ctx, "mode1_plate", OTHER_NOTCH, (dx,), VARIANTS[1:])


def _plate_records(ctx, name, notch, spacings=None, variants=VARIANTS) -> list[Record]:
    records = []
    for dx in spacings or _spacings(ctx):
        for source, tip in variants:
            words, tag = _variant(source, tip)
            changes = {
                "discretization.dx": dx,
                "material.critical_stretch.source": source,
                "solver.post_failure": None,  # the critical load only
            }
            crack = [[0.0, 0.2], [0.2 if notch is None else notch, 0.2]]
            changes["geometry.cracks"] = _tipped(crack, tip)
            if notch is not None:
                words, tag = f"{words}, a = {notch * 1e3:g} mm", f"{tag}_a{notch * 1e3:g}mm"
            case = ctx.case(name, changes)
            res, wall = ctx.run(case, f"{name}_{tag}_{dx * 1e3:g}mm")
            lefm = plates.plate_lefm(case, ctx.fast)
            records.append(
                Record(
                    case=name,
                    quantity=f"critical stress, {words}, this plate's W",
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
    """The SENB, plain and calibrated s0, cut and grown tips, against ASTM E399's critical
    load (point supports and load) and against the FEM of the example's own supports and load
    (strips 8 mm wide, which hold the beam's ends against rotation: 5.3 % above ASTM)."""
    records = []
    notch = ctx.case("senb", {}).geometry.cracks[0].points  # the example's, a / W = 0.48
    for dx in _spacings(ctx):
        for source, tip, surface in SENB_VARIANTS:
            words, tag = _variant(source, tip)
            if surface != "none":
                words, tag = f"{words}, surface correction {surface}", f"{tag}_{surface}"
            crack = [list(p) for p in notch]
            changes = {
                "discretization.dx": dx,
                "material.critical_stretch.source": source,
                "material.surface_correction": surface,
                "geometry.cracks": _tipped(crack, tip),
            }
            case = ctx.case("senb", changes)
            res, wall = ctx.run(case, f"senb_{tag}_{dx * 1e3:g}mm")
            value = res.summary["critical_load"]["value"]
            ours = None if value is None else value * 1.0e3  # the case reads in kN
            for reference, source_words, suffix in _senb_references(case, ctx.fast):
                records.append(
                    Record(
                        case="senb",
                        quantity=f"critical load, {words}{suffix}",
                        ours=ours,
                        paper=None,
                        reference=reference,
                        reference_source=source_words,
                        dx=dx,
                        solver=case.solver.type,
                        wall_time_s=wall,
                        unit="N",
                        note=_note(res),
                    )
                )
    return records


#: FEM cells across the SENB's depth (1 mm; measured P_c 51.77 / 51.64 kN at 100 / 200 cells,
#: 0.25 %), fast mode half as many
SENB_CELLS = {"fast": 50, "full": 100}


def _senb_references(case, fast: bool) -> list[tuple[float, str, str]]:
    """(P_c in N, its source, the quantity's suffix): ASTM E399, and the FEM of the beam with
    the example's support and load boxes (perifrac.reference.fem.senb_energy_release)."""
    import math

    from perifrac.reference.fem import senb_energy_release

    mat, geo = case.material, case.geometry
    width = geo.size[1]
    notch = geo.cracks[0].points[1][1]
    astm = senb_critical_load(
        mat.youngs_modulus, mat.fracture_energy, width, 4.0 * width, notch, geo.thickness
    )
    g = senb_energy_release(
        0.5 * geo.size[0],
        width,
        notch,
        SENB_SUPPORT,
        SENB_LOAD_HALF_WIDTH,
        mat.youngs_modulus,
        1.0 / 3.0,  # plane stress, bond-based nu
        geo.thickness,
        SENB_CELLS["fast" if fast else "full"],
    )
    fem_words = (
        "FEM P2 of the example's supports and load (8 mm strips), K_Ic = sqrt(E G0), "
        "G by compliance"
    )
    return [
        (astm, "ASTM E399 Annex A3 (S = 4 W), K_Ic = sqrt(E G0)", ""),
        (math.sqrt(mat.fracture_energy / g), fem_words, ", the example's supports (FEM)"),
    ]


#: the example's support strip along x (m, examples/senb.yaml: the cells of its support
#: particles, 196 to 204 mm) and the half width of its load strip (4 mm)
SENB_SUPPORT = (0.196, 0.204)
SENB_LOAD_HALF_WIDTH = 0.004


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
        ctx.figure("fixed_horizon_mode1_plate.png"),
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
