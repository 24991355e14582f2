"""The notched plates of the paper's section 4.2: mode I (Fig. 13, Eq. 30) and mode II
(Fig. 14, Eq. 31) crack growth under step loading."""

from __future__ import annotations

import functools
import math
from typing import NamedTuple

import numpy as np

from perifrac.output import overlay, style
from perifrac.reference import fem
from perifrac.reference.closed_forms import (
    edge_crack_factor,
    mode1_critical_stress,
    mode2_kink_angle,
)
from perifrac.verify import crack_paths
from perifrac.verify.context import Context, read_frames
from perifrac.verify.figures import curves, damage_maps
from perifrac.verify.records import Record
from perifrac.verify.studies import lattice
from perifrac.verify.studies.cantilever import larger_m

#: paper section 4.2: first damage and the load at which the crack runs, Pa
#: and the crack's direction, deg, where the paper gives one ("angle"), or in words ("path")
PAPER = {
    "mode1_plate": {"first": 0.6e6, "critical": 0.7e6, "angle": None,
                    "path": "the crack runs horizontally", "figure": 13},
    "mode2_plate": {"first": 1.8e6, "critical": 1.88e6, "angle": -70.2, "path": "",
                    "figure": 14},
}  # fmt: skip
#: the notch tip of both plates: a = 200 mm from the middle of the left edge (Fig. 12)
TIP = (0.2, 0.2)
#: the crack direction is read on the ring delta <= r <= delta + max(10 dx, 20 mm) around the
#: notch tip: outside the tip's own horizon, and near enough to give the initial direction
RING_DX = 10
RING_MIN = 20.0e-3
#: the mode II crack's direction farther out, on rings of fixed radii (m): the path leaves the
#: tip shallower than Eq. 31 and steepens (REPORT.md); a ring inside the tip's horizon, or one
#: the crack has not reached, gives no direction
PROFILE_RINGS = ((6.0e-3, 12.0e-3), (20.0e-3, 30.0e-3), (30.0e-3, 50.0e-3), (50.0e-3, 80.0e-3))
#: FEM cells across the half height for the plate's own LEFM factor. Fast: 25 cells. Full: from
#: 50, doubled until W moves by less than FEM_W_TOL (measured, P2 elements: W = 2.9974 /
#: 3.0026 / 3.0056 / 3.0071 at 50 / 100 / 200 / 400 cells, moves of 0.175 / 0.098 / 0.052 %,
#: so 200 cells)
FEM_CELLS = {"fast": 25, "full": 50}
#: the issue's convergence rule for W: refine until it moves by less than 0.1 %
FEM_W_TOL = 1.0e-3
#: the finest mesh the refinement may reach (400 cells: 1.3 M unknowns)
FEM_MAX_CELLS = 400


#: the mode I plate's horizon-factor study: m at one dx, so that the m = 3 excess over Eq. 30
#: is seen beside the trend in m (fast: two points on the coarse grid, to exercise it)
HORIZON_STUDY = {"fast": (10.0e-3, (3, 4)), "full": (4.0e-3, (3, 4, 5, 6, 8))}


#: one FEM solve per plate and mesh within a verify: the main study (at each m) and the horizon
#: study ask for the same geometry factor
_energy_release = functools.lru_cache(maxsize=None)(fem.edge_crack_energy_release)


class PlateLefm(NamedTuple):
    """The plate's own LEFM critical stress, with its FEM geometry factor."""

    sigma: float  # Pa
    w: float
    cells: int  # FEM cells across the half height
    change: float | None  # relative move of W from half as many cells (full mode)


def fem_note(lefm: PlateLefm) -> str:
    """The mesh behind a PlateLefm, for a record's note."""
    moved = "" if lefm.change is None else f" (W moved {100 * lefm.change:.2f} % from half)"
    return f"{lefm.cells} cells per half height{moved}"


def plate_lefm(case, fast: bool) -> PlateLefm:
    """Eq. (30)'s critical stress with the geometry factor W of this plate from FEM instead of
    the long-strip 2.84.

    G = g sigma^2 from :func:`perifrac.reference.fem.edge_crack_energy_release`, so
    sigma_cr = sqrt(G0 / g) and W = sqrt(E g / (pi a)) (plane stress, K = sqrt(E G)). In full
    mode the mesh is doubled from ``FEM_CELLS["full"]`` until W moves by less than
    ``FEM_W_TOL``.
    """
    mat = case.material
    width, height = case.geometry.size
    notch = case.geometry.cracks[0].points[1][0]  # from the left edge: a

    def factor(cells: int) -> tuple[float, float]:
        g = _energy_release(
            width, height, notch, mat.youngs_modulus, thickness=case.geometry.thickness,
            cells_across=cells,
        )  # fmt: skip
        return g, math.sqrt(mat.youngs_modulus * g / (math.pi * notch))

    cells = FEM_CELLS["fast" if fast else "full"]
    g, w = factor(cells)
    change = None
    while not fast and cells < FEM_MAX_CELLS:
        g, w_fine = factor(2 * cells)
        cells, change, w = 2 * cells, abs(w_fine / w - 1.0), w_fine
        if change < FEM_W_TOL:
            break
    return PlateLefm(math.sqrt(mat.fracture_energy / g), w, cells, change)


def run(ctx: Context, name: str) -> list[Record]:
    """The plate at m = 3 (the paper's plain model, with the figure), and in full mode at the
    issue's larger m = 5 too."""
    records = []
    for m in (3, *larger_m(ctx)):
        records += _run_one(ctx, name, m)
    return records


def _run_one(ctx: Context, name: str, m: int) -> list[Record]:
    dx = ctx.resolution(10.0e-3, 1.0e-3)  # fast: 40 x 40 particles; full: the paper's 1 mm
    case = ctx.case(name, {"discretization.dx": dx, "discretization.horizon_factor": m})
    res, wall = ctx.run(case, name + (f"_m{m}" if m != 3 else ""))
    cl = res.summary["critical_load"]
    mat = case.material
    paper = PAPER[name]
    common = dict(case=name, dx=dx, solver=case.solver.type, wall_time_s=wall)
    if name == "mode1_plate":
        sigma = mode1_critical_stress(mat.youngs_modulus, mat.fracture_energy, TIP[0])
        ref = {"reference": sigma, "reference_source": "Eq. 30: LEFM, W = 2.84"}
        angle_ref = {"reference": 0.0, "reference_source": "Eq. 31 with K_II = 0"}
        lefm = plate_lefm(case, ctx.fast)
        plate_ref = {
            "reference": lefm.sigma,
            "reference_source": f"LEFM, W = {lefm.w:.3f} of this plate by FEM P2",
            "note": f"energy release rate of the square plate, {fem_note(lefm)}",
        }
    else:
        ref = {"reference": None, "reference_source": None}
        angle_ref = {"reference": mode2_kink_angle(), "reference_source": "Eq. 31, K_I = 0"}
    frames = read_frames(res.out_dir)
    pts = frames[0][1][:, :2]
    damage = frames[-1][2]["damage"]
    horizon = res.model.horizon
    angle = crack_paths.crack_angle(
        pts, damage, np.array(TIP), horizon, horizon + max(RING_DX * dx, RING_MIN)
    )
    records = [
        Record(quantity="critical stress", ours=cl["value"], paper=paper["critical"], unit="Pa",
               **ref, **common),
        Record(quantity="first-damage stress", ours=cl["first_damage"], paper=paper["first"],
               unit="Pa", **ref, **common),
        Record(quantity="last stable stress", ours=cl["last_stable"], paper=None, unit="Pa",
               reference=None, reference_source=None, **common),
        Record(quantity="crack angle" if name == "mode1_plate" else "kink angle", ours=angle,
               paper=paper["angle"], paper_statement=paper["path"], unit="deg",
               note="damage-weighted direction from the notch tip, ring "
               f"{horizon * 1e3:g}-{(horizon + max(RING_DX * dx, RING_MIN)) * 1e3:g} mm",
               **angle_ref, **common),
    ]  # fmt: skip
    if name == "mode2_plate":
        records += direction_profile(pts, damage, horizon, angle_ref, common)
    if name == "mode1_plate":
        records += [
            Record(quantity="critical stress, this plate's W", ours=cl["value"],
                   paper=paper["critical"], unit="Pa", **plate_ref, **common),
            Record(quantity="first-damage stress, this plate's W", ours=cl["first_damage"],
                   paper=paper["first"], unit="Pa", **plate_ref, **common),
        ]  # fmt: skip
    if m != 3:
        for r in records:
            r.quantity += f", m = {m}"
    if name == "mode1_plate":
        records += lattice.moduli(name, case) + lattice.fracture_energy(name, case)
        if m == 3:
            records.append(geometry_factor(lefm, case.geometry.size[0], common))
    if m != 3:
        return records  # the figure shows the paper's plain model
    t_fail = frames[1][0] if len(frames) > 1 else frames[0][0]
    failed = mpa(cl["value"])
    symbol = "sigma" if name == "mode1_plate" else "tau"
    maps = [
        (f"{style.si(t - t_fail, 's')} after {symbol} = {failed}" if t > t_fail
         else f"{symbol} = {failed}", data["damage"])
        for t, _, data in frames[1:]
    ]  # fmt: skip
    damage_maps(
        ctx.figure(f"fig{paper['figure']}_{name}.png"),
        pts,
        maps or [("final", damage)],
        f"{style.run_label(name, dx, m)}: first damage {mpa(cl['first_damage'])}, runs at "
        f"{failed}\n(paper Fig. {paper['figure']}: first damage {mpa(paper['first'])}, runs at "
        f"{mpa(paper['critical'])})",
        scene=overlay.scene(case),
    )
    return records


def mpa(stress: float | None) -> str:
    """A stress in MPa, the paper's unit for the plates (section 4.2)."""
    return style.si(stress, "Pa", fixed="M")


def geometry_factor(lefm: PlateLefm, width: float, common: dict) -> Record:
    """The plate's W by FEM (``lefm``, :func:`plate_lefm`) beside the paper's 2.84 and
    Tada's long strip of the same a / b (``width`` b, m); ``common`` holds the other fields of
    the Record."""
    relative_depth = TIP[0] / width
    return Record(
        quantity="geometry factor W of this plate",
        ours=lefm.w,
        paper=2.84,  # paper Eq. (29)-(30)
        reference=edge_crack_factor(relative_depth),
        reference_source=f"Tada, Paris and Irwin: a long strip, a / b = {relative_depth:g}",
        unit="1",
        note=f"FEM P2 energy release rate of the square plate, {fem_note(lefm)}",
        **common,
    )


def direction_profile(
    pts: np.ndarray, damage: np.ndarray, horizon: float, angle_ref: dict, common: dict
) -> list[Record]:
    """The crack's direction from the notch tip, deg, on each of :data:`PROFILE_RINGS` that lies
    outside the tip's horizon: the kink angle's damage-weighted measure
    (:func:`perifrac.verify.crack_paths.crack_angle`). ``pts`` (n, 2) m, ``damage`` (n,);
    ``angle_ref`` and ``common`` are the other fields of each Record."""
    records = []
    for r_min, r_max in PROFILE_RINGS:
        if r_min < horizon:
            continue
        angle = crack_paths.crack_angle(pts, damage, np.array(TIP), r_min, r_max)
        quantity = f"crack direction, ring {r_min * 1e3:g}-{r_max * 1e3:g} mm"
        note = "damage-weighted direction from the notch tip, last frame"
        records.append(
            Record(
                quantity=quantity,
                ours=angle,
                paper=None,
                unit="deg",
                note=note,
                **angle_ref,
                **common,
            )
        )
    return records


def horizon_study(ctx: Context) -> list[Record]:
    """Critical and first-damage stress of the mode I plate against m at one dx (a figure)."""
    name = "mode1_plate"
    dx, factors = HORIZON_STUDY["fast" if ctx.fast else "full"]
    records, first, critical = [], [], []
    for m in factors:
        case = ctx.case(
            name,
            {
                "discretization.dx": dx,
                "discretization.horizon_factor": m,
                "solver.post_failure": None,  # the loads only
            },
        )
        res, wall = ctx.run(case, f"{name}_horizon_{dx * 1e3:g}mm_m{m}")
        cl = res.summary["critical_load"]
        mat = case.material
        sigma = mode1_critical_stress(mat.youngs_modulus, mat.fracture_energy, TIP[0])
        common = dict(case=name, dx=dx, solver=case.solver.type, wall_time_s=wall, unit="Pa",
                      reference=sigma, reference_source="Eq. 30: LEFM, W = 2.84")  # fmt: skip
        tag = f", dx = {dx * 1e3:g} mm, m = {m}"
        records += [
            Record(quantity="critical stress" + tag, ours=cl["value"],
                   paper=PAPER[name]["critical"], **common),
            Record(quantity="first-damage stress" + tag, ours=cl["first_damage"],
                   paper=PAPER[name]["first"], **common),
        ]  # fmt: skip
        first.append(np.nan if cl["first_damage"] is None else cl["first_damage"] / 1e6)
        critical.append(np.nan if cl["value"] is None else cl["value"] / 1e6)
    ms = np.array(factors, dtype=float)
    lefm = plate_lefm(case, ctx.fast)
    curves(
        ctx.figure("horizon_study_mode1_plate.png"),
        [
            ("PD critical stress", ms, np.array(critical), "o-"),
            ("PD first-damage stress", ms, np.array(first), "s--"),
            ("Eq. 30 (W = 2.84)", ms, np.full_like(ms, sigma / 1e6), "k-"),
            (
                f"LEFM, this plate's W = {lefm.w:.3f}",
                ms,
                np.full_like(ms, lefm.sigma / 1e6),
                "k:",
            ),  # fmt: skip
        ],
        "horizon factor m = delta / dx",
        "remote stress (MPa)",
        f"Mode I plate against m at dx = {style.si(dx, 'm')}",
        paper=[
            (
                f"paper: runs at {mpa(PAPER[name]['critical'])}",
                None,
                PAPER[name]["critical"] / 1e6,
            ),
            (
                f"paper: first damage {mpa(PAPER[name]['first'])}",
                None,
                PAPER[name]["first"] / 1e6,
            ),
        ],
    )
    return records


#: the mode II plate on perturbed lattices (issue 17): offsets up to PERTURBATION dx per axis
#: (geometry.perturbation), one run per seed of PERTURBED_SEEDS and one on the lattice itself,
#: at dx = 2 mm (fast: 10 mm). A choice: a quarter of dx keeps each particle within a quarter
#: cell of its site and turns a nearest bond by up to 45 deg (0.5 dx across over 0.5 dx along,
#: at worst), enough to break the lattice's preferred directions
PERTURBATION = 0.25
PERTURBED_SEEDS = (1, 2, 3)


def perturbed(ctx: Context) -> list[Record]:
    """The mode II plate's kink angle and critical stress on the lattice and on perturbed
    lattices of three seeds: each run, and the seeds' mean and spread (a figure of the four
    damage maps)."""
    name = "mode2_plate"
    dx = ctx.resolution(10.0e-3, 2.0e-3)
    angle_ref = {"reference": mode2_kink_angle(), "reference_source": "Eq. 31, K_I = 0"}
    paper = PAPER[name]
    records, maps, sites = [], [], None
    angles, loads, walls = [], [], []
    for seed in (None, *PERTURBED_SEEDS):
        changes = {"discretization.dx": dx}
        label = "lattice"
        if seed is not None:
            changes.update({"geometry.perturbation": PERTURBATION, "geometry.seed": seed})
            label = f"perturbed {PERTURBATION:g} dx, seed {seed}"
        case = ctx.case(name, changes)
        tag = f"{name}_perturbed_{dx * 1e3:g}mm_" + ("lattice" if seed is None else f"seed{seed}")
        res, wall = ctx.run(case, tag)
        frames = read_frames(res.out_dir)
        pts = frames[0][1][:, :2]
        sites = pts if seed is None else sites  # the particles' order is the seed's too
        damage = frames[-1][2]["damage"]
        horizon = res.model.horizon
        ring = horizon + max(RING_DX * dx, RING_MIN)
        angle = crack_paths.crack_angle(pts, damage, np.array(TIP), horizon, ring)
        critical = res.summary["critical_load"]["value"]
        common = dict(case=name, dx=dx, solver=case.solver.type, wall_time_s=wall)
        note = f"damage-weighted direction from the notch tip, ring {horizon * 1e3:g}-" \
            f"{ring * 1e3:g} mm, last frame"  # fmt: skip
        records += [
            Record(quantity=f"kink angle, {label}", ours=angle, paper=paper["angle"], unit="deg",
                   note=note, **angle_ref, **common),
            Record(quantity=f"critical stress, {label}", ours=critical, paper=paper["critical"],
                   unit="Pa", reference=None, reference_source=None, **common),
        ]  # fmt: skip
        maps.append((f"{label}: {'no kink' if angle is None else f'{angle:.1f} deg'}", damage))
        if seed is not None:
            angles.append(np.nan if angle is None else angle)
            loads.append(np.nan if critical is None else critical)
            walls.append(wall)
    common = dict(case=name, dx=dx, solver=case.solver.type, wall_time_s=float(np.sum(walls)))
    seeds = ", ".join(str(s) for s in PERTURBED_SEEDS)
    spread = f"over seeds {seeds} of perturbation {PERTURBATION:g} dx: spread (max - min)"
    records += [
        Record(quantity="kink angle, perturbed, mean", ours=float(np.mean(angles)),
               paper=paper["angle"], unit="deg",
               note=f"{spread} {np.ptp(angles):.1f} deg, sample standard deviation "
               f"{np.std(angles, ddof=1):.1f} deg", **angle_ref, **common),
        Record(quantity="critical stress, perturbed, mean", ours=float(np.mean(loads)),
               paper=paper["critical"], unit="Pa", reference=None, reference_source=None,
               note=f"{spread} {np.ptp(loads) / 1e6:.3g} MPa", **common),
    ]  # fmt: skip
    damage_maps(
        ctx.figure(f"{name}_perturbed.png"),
        sites,
        maps,
        f"{style.run_label(name, dx, 3)} on the lattice and perturbed by up to "
        f"{PERTURBATION:g} dx\n(Eq. 31: {mode2_kink_angle():.1f} deg; paper: "
        f"{paper['angle']:g} deg)",
        scene=overlay.scene(case),
    )
    return records
