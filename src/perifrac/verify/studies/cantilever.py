"""The cantilever of the paper's section 4.1: elastic deflection against FEM and Eq. (26)
(Fig. 8), the load-displacement curve (Fig. 9), the grid study (Fig. 10) and failure under
step loading against Eq. (27) (Fig. 11)."""

from __future__ import annotations

import numpy as np

from perifrac.output import overlay, style
from perifrac.reference import fem
from perifrac.reference.closed_forms import cantilever_failure_load, timoshenko_tip_deflection
from perifrac.verify.context import Context, read_frames, read_history
from perifrac.verify.figures import contour_pairs, curves, damage_maps
from perifrac.verify.records import Record
from perifrac.verify.studies import lattice

#: paper section 4.1: max uy and max ux of its PD at dx = 1 mm, F = 1 kN
PAPER_TIP_UY = -2.376e-5
PAPER_MAX_UX = 3.357e-6
#: paper section 4.1: max uy of its FEM (ANSYS) at F = 1 kN
PAPER_FEM_TIP_UY = -2.375e-5
#: paper section 4.1, Fig. 11: holds 10.8 kN, damage and failure at 10.9 kN
PAPER_LAST_STABLE = 10.8e3
PAPER_FAILURE = 10.9e3
#: paper section 4.1, Fig. 11, in words (no coordinates given)
PAPER_DAMAGE_START = "damage starts at the top of the clamped end"
#: paper section 4.1, Fig. 10, in words
PAPER_GRID = "the deflection does not change with dx"
#: FEM mesh cells across the 0.2 m height: -2.33408e-5 at 20, -2.33437e-5 m at 80 cells
#: (tests/unit/reference/test_fem.py), so 80 is converged to 1e-4
FEM_CELLS = {"fast": 20, "full": 80}
#: the cantilever's failure record says why it keeps s0 from the strength
STRENGTH_NOTE = (
    "strength-governed (no crack, Eq. 27): s0 from the strength ft / E; the toughness factor "
    "of critical_stretch.source: calibrated is for cracks and does not apply"
)
#: the issue's "larger m" beside the paper's plain model at m = 3: the quartic lattice at m = 5
#: has E_x = 1.010 E, G = 0.979 G and nu = 0.325 (m = 3: 1.037, 0.894, 0.295; calibration.py)
LARGER_M = 5


def larger_m(ctx: Context) -> tuple[int, ...]:
    """The horizon factors run beside m = 3: m = 5 in full mode only. On the fast grids
    delta = 5 dx is a quarter of the beam's or the slab's height (at 5 mm the slab's clamp
    bonds even break)."""
    return () if ctx.fast else (LARGER_M,)


def variant_label(calibration: str, surface: str, m: float) -> str:
    """The suffix a record's quantity gets for a variant beside the paper's plain model."""
    label = ", lattice-calibrated c0" if calibration == "lattice" else ""
    label += ", surface-corrected" if surface != "none" else ""
    return label + (f", m = {m}" if m != 3 else "")


def variant_tag(calibration: str, surface: str, m: float) -> str:
    """The run-directory suffix of the same variant, e.g. ``_lattice_surface``."""
    return (
        f"_{calibration}"
        + (f"_m{m}" if m != 3 else "")
        + ("_surface" if surface != "none" else "")
    )


#: the grid study's variant beside the paper's plain model: both corrections the issue offers
#: that leave m = 3, the lattice-calibrated c0 (bulk E_x = E) and the energy-method surface
#: correction (perifrac.material.surface)
CORRECTED = {"material.calibration": "lattice", "material.surface_correction": "energy"}

#: Fig. 9 samples F = 0, 2, ..., 10 kN: five load increments of 2 kN
CURVE_FORCE = 10.0e3
CURVE_INCREMENTS = 5
#: Fig. 10's grid spacings (paper section 4.1); fast mode drops the two finest
GRID = {"fast": (10.0e-3, 8.0e-3, 4.0e-3), "full": (10.0e-3, 8.0e-3, 4.0e-3, 2.0e-3, 1.0e-3)}


def _mode(ctx: Context) -> str:
    return "fast" if ctx.fast else "full"


def _dx(ctx: Context) -> float:
    return ctx.resolution(10.0e-3, 1.0e-3)  # fast: 100 x 20 particles; full: the paper's


def _fem(case, force: float, ctx: Context):
    length, height = case.geometry.size
    ref = fem.cantilever(
        length, height, force, case.material.youngs_modulus, cells_across=FEM_CELLS[_mode(ctx)]
    )
    return ref, f"FEM P2 plane stress, nu = 1/3, {ref.dofs} DOF"


def _tip_force(case) -> float:
    return next(bc.total[1] for bc in case.boundary_conditions if bc.type == "force")


def _timoshenko(case, force: float) -> float:
    m = case.material
    length, height = case.geometry.size
    return timoshenko_tip_deflection(force, length, height, m.youngs_modulus, 1.0 / 3.0)


def elastic(ctx: Context) -> list[Record]:
    """Tip uy and max |ux| at 1 kN, both kernels, the lattice-calibrated quartic, and the
    quartic at m = 5, the issue's "larger m" (Fig. 8)."""
    dx = _dx(ctx)
    records = []
    base = ctx.case("cantilever_elastic")
    force = _tip_force(base)
    ref, source = _fem(base, force, ctx)
    tip_fem = float(ref.at(np.array([[1.0, 0.1]]))[0, 1])  # the probe point of the case
    for kernel, calibration, surface, m in (
        ("quartic", "continuum", "none", 3),
        ("constant", "continuum", "none", 3),
        ("quartic", "lattice", "none", 3),
        ("quartic", "lattice", "energy", 3),
        *(("quartic", "continuum", "none", m) for m in larger_m(ctx)),
    ):
        case = ctx.case(
            "cantilever_elastic",
            {
                "discretization.dx": dx,
                "discretization.horizon_factor": m,
                "material.kernel": kernel,
                "material.calibration": calibration,
                "material.surface_correction": surface,
            },
        )
        res, wall = ctx.run(case, f"cantilever_{kernel}" + variant_tag(calibration, surface, m))
        keep = res.model.lattice.physical_mask()
        pts = res.model.lattice.points[keep]
        u = res.state.u[keep]
        u_fem = ref.at(pts)
        tip = res.summary["probes"]["tip"]["uy"]
        variant = kernel + variant_label(calibration, surface, m)
        common = dict(case="cantilever_elastic", dx=dx, solver=case.solver.type, wall_time_s=wall)
        records += [
            Record(
                quantity=f"tip uy ({variant})",
                ours=tip,
                paper=PAPER_TIP_UY if kernel == "quartic" else None,
                reference=tip_fem,
                reference_source=source,
                unit="m",
                **common,
            ),
            Record(
                quantity=f"tip uy vs Eq. 26 ({variant})",
                ours=tip,
                paper=PAPER_TIP_UY if kernel == "quartic" else None,
                reference=_timoshenko(case, force),
                reference_source="Eq. 26 (Timoshenko, kappa = 2/3)",
                unit="m",
                **common,
            ),
            Record(
                quantity=f"max |ux| ({variant})",
                ours=float(np.abs(u[:, 0]).max()),
                paper=PAPER_MAX_UX if kernel == "quartic" else None,
                reference=float(np.abs(u_fem[:, 0]).max()),
                reference_source=source + " (at the particles)",
                unit="m",
                **common,
            ),
        ]
        if (calibration, surface) == ("continuum", "none"):
            records += lattice.moduli("cantilever_elastic", case)
        if (kernel, calibration, surface, m) == ("quartic", "continuum", "none", 3):
            contour_pairs(
                ctx.figure("fig08_cantilever.png"),
                pts,
                {"ux (m)": (u[:, 0], u_fem[:, 0]), "uy (m)": (u[:, 1], u_fem[:, 1])},
                f"Cantilever, F = 1 kN, quartic kernel, {style.run_label(case.name, dx, m)}: "
                "PD above, FEM below (paper Fig. 8)",
                scene=overlay.scene(case),
                paper={
                    "ux (m)": f"max ux = {style.si(PAPER_MAX_UX, 'm')}",
                    "uy (m)": f"max |uy| = {style.si(-PAPER_TIP_UY, 'm')}",
                },
            )
    return records


def load_displacement(ctx: Context) -> list[Record]:
    """Tip uy for F = 0..10 kN, quartic and constant kernels, beside Eq. 26 and FEM (Fig. 9)."""
    dx = _dx(ctx)
    records = []
    pd = []
    base = ctx.case("cantilever_elastic")
    ref, source = _fem(base, -CURVE_FORCE, ctx)
    tip_fem = float(ref.at(np.array([[1.0, 0.1]]))[0, 1])
    for kernel, fmt in (("quartic", "o-"), ("constant", "s--")):
        case = ctx.case(
            "cantilever_elastic",
            {
                "discretization.dx": dx,
                "material.kernel": kernel,
                "boundary_conditions": [
                    {
                        "type": "displacement",
                        "set": "clamp",
                        "ux": 0.0,
                        "uy": 0.0,
                        "scale": "none",
                    },
                    {"type": "force", "set": "tip_layer", "total": [0.0, -CURVE_FORCE]},
                ],
                "solver.increments": CURVE_INCREMENTS,
                # Fig. 9 is elastic: the strength s0 of the case would crack the clamp near
                # 9 kN, so the fracture-energy s0 of Eq. (13) keeps the bonds intact
                "material.critical_stretch": {"source": "paper"},
                "compare": [],
            },
        )
        res, wall = ctx.run(case, f"load_displacement_{kernel}")
        hist = read_history(res.out_dir)
        pd.append((kernel, hist, fmt))
        records.append(
            Record(
                case="cantilever_elastic",
                quantity=f"tip uy at 10 kN ({kernel})",
                ours=float(hist["tip_uy"][-1]),
                paper=None,
                reference=tip_fem,
                reference_source=source,
                unit="m",
                dx=dx,
                solver=case.solver.type,
                wall_time_s=wall,
                note="Fig. 9 sampled at 0, 2, ..., 10 kN",
            )
        )
    curves(
        ctx.figure("fig09_load_displacement.png"),
        fig9_series(pd, base, tip_fem),
        "tip load F (kN)",
        "tip deflection -uy (um)",
        f"Cantilever load-displacement, {style.run_label(base.name, dx, 3)} (paper Fig. 9)",
        paper=[("paper's PD at F = 1 kN", 1.0, -PAPER_TIP_UY * 1e6)],
    )
    return records


def pd_curve(label: str, hist: dict[str, np.ndarray], fmt: str) -> tuple:
    """A PD series of Fig. 9 from a run's history: (label, F in kN, -tip uy in um, fmt).

    The tip force is the load factor times the case's |F| = :data:`CURVE_FORCE` (downward),
    so it is positive as on the references' axis, and so is the deflection -uy.
    """
    return (label, hist["load_factor"] * CURVE_FORCE / 1e3, -hist["tip_uy"] * 1e6, fmt)


def fig9_series(pd: list[tuple[str, dict, str]], base, tip_fem: float) -> list[tuple]:
    """Fig. 9's series: the PD runs ``pd`` as (kernel, history columns, format), then Eq. 26
    and FEM at F = 0, 2, ..., 10 kN; ``tip_fem`` is FEM's tip uy at the downward
    :data:`CURVE_FORCE`, m. Every series is (label, F in kN, -tip uy in um, format)."""
    series = [pd_curve(f"PD, {kernel} kernel", hist, fmt) for kernel, hist, fmt in pd]
    forces = np.linspace(0.0, CURVE_FORCE, CURVE_INCREMENTS + 1)
    timo = np.array([_timoshenko(base, -f) for f in forces])
    return series + [
        ("Eq. 26 (Timoshenko)", forces / 1e3, -timo * 1e6, "k-"),
        ("FEM P2", forces / 1e3, -tip_fem * forces / CURVE_FORCE * 1e6, "g:"),
    ]


def grid(ctx: Context) -> list[Record]:
    """Tip uy at each grid spacing and the deflection along the axis y = H/2 (Fig. 10)."""
    records = []
    base = ctx.case("cantilever_elastic")
    force = _tip_force(base)
    ref, source = _fem(base, force, ctx)
    tip_fem = float(ref.at(np.array([[1.0, 0.1]]))[0, 1])
    series = []
    for corrected, line in ((False, "-"), (True, "--")):
        for dx in GRID[_mode(ctx)]:
            overrides = {"discretization.dx": dx, **(CORRECTED if corrected else {})}
            case = ctx.case("cantilever_elastic", overrides)
            tag = f"grid_{dx * 1e3:g}mm" + ("_corrected" if corrected else "")
            res, wall = ctx.run(case, tag)
            pts = res.model.lattice.points
            keep = res.model.lattice.physical_mask() & (np.abs(pts[:, 1] - 0.1) < 0.5001 * dx)
            xs, inverse = np.unique(np.round(pts[keep, 0], 12), return_inverse=True)
            axis_uy = np.bincount(inverse, res.state.u[keep, 1]) / np.bincount(inverse)
            variant = variant_label("lattice", "energy", 3) if corrected else ""
            series.append((f"PD, dx = {dx * 1e3:g} mm{variant}", xs, -axis_uy * 1e6, line))
            records.append(
                Record(
                    case="cantilever_elastic",
                    quantity=f"grid study tip uy, dx = {dx * 1e3:g} mm{variant}",
                    ours=res.summary["probes"]["tip"]["uy"],
                    paper=PAPER_TIP_UY,
                    reference=tip_fem,
                    reference_source=source,
                    unit="m",
                    dx=dx,
                    solver=case.solver.type,
                    wall_time_s=wall,
                    paper_statement=PAPER_GRID,
                )
            )
    x = np.linspace(0.0, 1.0, 101)
    series.append(
        ("FEM P2", x, -ref.at(np.column_stack([x, np.full_like(x, 0.1)]))[:, 1] * 1e6, "k:")
    )
    curves(
        ctx.figure("fig10_grid_study.png"),
        series,
        "x (m)",
        "deflection -uy on the axis (um)",
        "Cantilever deflection along its axis, F = 1 kN, m = 3 (paper Fig. 10)",
        paper=[("paper's PD tip, dx = 1 mm", 1.0, -PAPER_TIP_UY * 1e6)],
    )
    # the tip's error against FEM by dx, both variants, with a 1 % band
    spacings = np.array(GRID[_mode(ctx)]) * 1e3
    errors = np.array([100.0 * r.rel_error for r in records]).reshape(2, -1)
    band = np.ones_like(spacings)
    curves(
        ctx.figure("fig10_grid_study_tip_error.png"),
        [
            ("PD, the paper's plain model", spacings, errors[0], "o-"),
            ("PD" + variant_label("lattice", "energy", 3), spacings, errors[1], "s--"),
            ("+-1 % band", spacings, band, "k:"),
            ("_lower band", spacings, -band, "k:"),
        ],
        "dx (mm)",
        "tip uy against FEM P2 (%)",
        "Cantilever tip deflection error by grid spacing, F = 1 kN, m = 3 (paper Fig. 10)",
        paper=[
            (
                "paper's PD against its FEM, dx = 1 mm",
                1.0,
                100.0 * (PAPER_TIP_UY / PAPER_FEM_TIP_UY - 1.0),
            ),
        ],  # fmt: skip
    )
    return records


def failure(ctx: Context) -> list[Record]:
    """Critical and first-damage loads and where damage starts (Fig. 11, Eq. 27)."""
    dx = _dx(ctx)
    case = ctx.case("cantilever_failure", {"discretization.dx": dx})
    res, wall = ctx.run(case, "cantilever_failure")
    cl = res.summary["critical_load"]
    length, height = case.geometry.size
    eq27 = cantilever_failure_load(case.material.tensile_strength, length, height)
    common = dict(case="cantilever_failure", dx=dx, solver=case.solver.type, wall_time_s=wall)
    region = cl["first_damage_region"] or {"centroid": [np.nan, np.nan]}
    records = [
        Record(
            quantity="critical load",
            ours=cl["value"],
            paper=PAPER_FAILURE,
            reference=eq27,
            reference_source="Eq. 27: ft H^2 / (6 L)",
            unit="N",
            note=STRENGTH_NOTE,
            **common,
        ),
        Record(
            quantity="first-damage load",
            ours=cl["first_damage"],
            paper=PAPER_FAILURE,
            reference=eq27,
            reference_source="Eq. 27: ft H^2 / (6 L)",
            unit="N",
            **common,
        ),
        Record(
            quantity="last stable load",
            ours=cl["last_stable"],
            paper=PAPER_LAST_STABLE,
            reference=None,
            reference_source=None,
            unit="N",
            **common,
        ),
        Record(
            quantity="first damage, x of its centroid",
            ours=region["centroid"][0],
            paper=None,
            reference=0.0,
            reference_source="beam theory: the clamp, x = 0 (largest moment)",
            unit="m",
            note=f"{region.get('particles', 0)} particles",
            paper_statement=PAPER_DAMAGE_START,
            **common,
        ),
        Record(
            quantity="first damage, y of its centroid",
            ours=region["centroid"][1],
            paper=None,
            reference=height,
            reference_source="beam theory: the top surface, y = H (most tension)",
            unit="m",
            paper_statement=PAPER_DAMAGE_START,
            **common,
        ),
    ]
    frames = read_frames(res.out_dir)
    pts = frames[0][1][:, :2]
    t_fail = frames[1][0] if len(frames) > 1 else frames[0][0]
    failed = style.si(cl["value"], "N")
    maps = [
        (f"{style.si(t - t_fail, 's')} after F = {failed}" if t > t_fail else f"F = {failed}",
         data["damage"])
        for t, _, data in frames[1:]
    ]  # fmt: skip
    damage_maps(
        ctx.figure("fig11_cantilever_failure.png"),
        pts,
        maps or [("final", frames[-1][2]["damage"])],
        f"Cantilever failure, {style.run_label(case.name, dx, case.discretization.horizon_factor)}"
        f": holds {style.si(cl['last_stable'], 'N')}, fails at {failed}\n(paper Fig. 11: holds "
        f"{style.si(PAPER_LAST_STABLE, 'N')}, fails at {style.si(PAPER_FAILURE, 'N')}, "
        f"damage at 1, 30, 50 us after; Eq. 27: {style.si(eq27, 'N')})",
        scene=overlay.scene(case),
    )
    return records


def failure_symmetric_root(ctx: Context) -> list[Record]:
    """The failure study with the root of beam theory instead of a fixed clamp.

    Eq. (27) is beam theory: plane sections, the root's face x = 0 held against axial motion
    but free of any corner. A fixed clamp (our case file) makes the top corner of the root a
    stress singularity. Here the beam is mirrored about its root: a 2L beam with F down at
    both ends and the reaction 2F up as a body force on the two columns of particles beside
    x = L, row by row in the parabolic shear of beam theory (Timoshenko's root shear
    tau(y) = 6 F y (H - y) / H^3, each row taking its integral, so nothing acts at the free
    surfaces; a uniform line load would end in a stress concentration there). By symmetry the
    section x = L stays plane and vertical, with no corner: Eq. (27)'s root. Loads are quoted
    as the tip force F (``load_control.reference`` = |F|).
    """
    dx = _dx(ctx)
    base = ctx.case("cantilever_failure", {"discretization.dx": dx})
    length, height = base.geometry.size
    force = _tip_force(base)
    half = 0.6 * dx  # the boxes take the two columns at L +- dx/2
    rows = round(height / dx)
    edges = np.linspace(0.0, height, rows + 1)
    # integral of 6 y (H - y) / H^3 from 0 to y: 3 (y/H)^2 - 2 (y/H)^3 (the share of F)
    share = np.diff(3.0 * (edges / height) ** 2 - 2.0 * (edges / height) ** 3)
    sets = {"left_tip": {"boundary": "left"}, "right_tip": {"boundary": "right"}}
    loads = [
        {"type": "force", "set": "left_tip", "total": [0.0, force]},
        {"type": "force", "set": "right_tip", "total": [0.0, force]},
    ]
    for k in range(rows):
        sets[f"root_{k}"] = {
            "box": {
                "lower": [length - half, edges[k] + 0.25 * dx],
                "upper": [length + half, edges[k + 1] - 0.25 * dx],
            }
        }
        loads.append(
            {"type": "force", "set": f"root_{k}", "total": [0.0, -2.0 * force * float(share[k])]}
        )
    case = ctx.case(
        "cantilever_failure",
        {
            "name": "cantilever_failure_symmetric_root",
            "discretization.dx": dx,
            "geometry.size": [2.0 * length, height],
            "geometry.fictitious_layers": [],
            "sets": sets,
            "boundary_conditions": loads,
            "probes": [{"name": "tip", "point": [2.0 * length, 0.5 * height]}],
            "solver.load_control.reference": abs(force),
            "solver.load_control.unit": "N",
            "solver.post_failure": None,
        },
    )  # fmt: skip
    res, wall = ctx.run(case, "cantilever_failure_symmetric_root")
    cl = res.summary["critical_load"]
    eq27 = cantilever_failure_load(case.material.tensile_strength, length, height)
    common = dict(
        case="cantilever_failure",
        dx=dx,
        solver=case.solver.type,
        wall_time_s=wall,
        note="symmetric root: the 2L beam mirrored about its root, no clamp corner",
    )
    region = cl["first_damage_region"] or {"centroid": [np.nan, np.nan]}
    return [
        Record(quantity="critical load, symmetric root", ours=cl["value"], paper=PAPER_FAILURE,
               reference=eq27, reference_source="Eq. 27: ft H^2 / (6 L)", unit="N", **common),
        Record(quantity="first-damage load, symmetric root", ours=cl["first_damage"],
               paper=PAPER_FAILURE, reference=eq27, reference_source="Eq. 27: ft H^2 / (6 L)",
               unit="N", **common),
        Record(quantity="first damage, |x - L| of its centroid, symmetric root",
               ours=abs(region["centroid"][0] - length), paper=None, reference=0.0,
               reference_source="beam theory: the root", unit="m", **common),
    ]  # fmt: skip
