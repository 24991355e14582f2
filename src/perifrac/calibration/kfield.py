"""The K-field problem that measures the toughness factor K_PD / sqrt(E' G0).

The paper's model (any kernel, m and partial-volume rule, s0 from Eq. 13 / 14) breaks at a
stress intensity above the LEFM toughness K_Ic = sqrt(E' G0), by a factor that does not depend
on dx: the problem below is self-similar in dx at fixed m (s0 ~ delta^-1/2, K ~ s0 delta^1/2),
so the overshoot is a property of the discrete model, measured once and divided out.

The calibration problem: a square of half-width R centred on the crack tip, with a straight
pre-crack from its left side to the centre along y = 0 (between two lattice rows). Its outer
rows carry the tractions of Williams' isotropic K-field (the leading term; mode I or II),
scaled by the load factor: load control, as in the specimens, so that a crack that starts to
run keeps running (under prescribed K-field displacements it grows stably instead, and the
search finds no failing load). The critical load factor that the quasi-static critical-load
search (:func:`perifrac.loading.critical_load_search`) finds with the implicit static solver is
K_PD / K_ref, with K_ref = sqrt(E' G0). Williams' field: Anderson, Fracture Mechanics (3rd
ed.), Tables 2.1 and 2.2.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from perifrac.choices import SURFACE_CORRECTIONS
from perifrac.damage.critical_stretch import CriticalStretch
from perifrac.material.constants import POISSON
from perifrac.material.lps_toughness import (
    LPS_TABLE,
    LPS_TABLE_DESCRIPTION,
    LPS_TABLE_SETUP,
)
from perifrac.material.toughness import (
    TABLE,
    TABLE_DESCRIPTION,
    TABLE_SETUP,
    effective_modulus,
    setup_for,
)

#: the paper's material, section 4: E = 22 GPa, G0 = 110 J/m^2 (any E and G0 give the same
#: factor: the problem is linear in the load until a bond breaks, and s0 ~ sqrt(G0 / E))
YOUNGS = 22.0e9
FRACTURE_ENERGY = 110.0
DENSITY = 2400.0  # kg/m^3, paper section 4 (the static solver does not use it)


def williams_displacement(
    points: np.ndarray, mode: str, k: float, youngs_modulus: float, dimension: str
) -> np.ndarray:
    """The leading-term crack-tip displacement field, tip at the origin, crack along -x.

    Parameters
    ----------
    points
        Positions, shape (n, 2), m.
    mode
        ``"I"`` or ``"II"``.
    k
        Stress intensity factor, Pa m^1/2.

    Returns
    -------
    Displacements, shape (n, 2), m (Anderson, Table 2.2, with theta in (-pi, pi)).
    """
    nu = POISSON[dimension]
    mu = youngs_modulus / (2.0 * (1.0 + nu))
    kappa = (3.0 - nu) / (1.0 + nu) if dimension == "plane_stress" else 3.0 - 4.0 * nu
    r = np.hypot(points[:, 0], points[:, 1])
    theta = np.arctan2(points[:, 1], points[:, 0])
    amp = k / (2.0 * mu) * np.sqrt(r / (2.0 * math.pi))
    c, s = np.cos(0.5 * theta), np.sin(0.5 * theta)
    if mode == "I":
        ux = amp * c * (kappa - 1.0 + 2.0 * s * s)
        uy = amp * s * (kappa + 1.0 - 2.0 * c * c)
    elif mode == "II":
        ux = amp * s * (kappa + 1.0 + 2.0 * c * c)
        uy = -amp * c * (kappa - 1.0 - 2.0 * s * s)
    else:
        raise ValueError(f"mode must be 'I' or 'II', got {mode!r}")
    return np.column_stack([ux, uy])


def williams_stress(points: np.ndarray, mode: str, k: float) -> np.ndarray:
    """The leading-term crack-tip stress field, tip at the origin, crack along -x.

    Returns
    -------
    sigma_xx, sigma_yy, sigma_xy, shape (n, 3), Pa (Anderson, Table 2.1 and 2.2).
    """
    r = np.hypot(points[:, 0], points[:, 1])
    theta = np.arctan2(points[:, 1], points[:, 0])
    amp = k / np.sqrt(2.0 * math.pi * r)
    c, s = np.cos(0.5 * theta), np.sin(0.5 * theta)
    c3, s3 = np.cos(1.5 * theta), np.sin(1.5 * theta)
    if mode == "I":
        return amp[:, None] * np.column_stack([c * (1 - s * s3), c * (1 + s * s3), c * s * c3])
    if mode == "II":
        return amp[:, None] * np.column_stack([-s * (2 + c * c3), s * c * c3, c * (1 - s * s3)])
    raise ValueError(f"mode must be 'I' or 'II', got {mode!r}")


def balanced(forces: np.ndarray, points: np.ndarray) -> np.ndarray:
    """``forces`` (n, 2) less their net force and moment about the centroid: the sampled
    tractions of an equilibrium field balance only to O(dx / R)."""
    from perifrac.solvers.static import rigid_modes

    modes = rigid_modes(points)  # (2 n, 3): x, y, rotation
    f = forces.ravel()
    coeff = np.linalg.lstsq(modes, f, rcond=None)[0]
    return (f - modes @ coeff).reshape(forces.shape)


@dataclass(frozen=True)
class KFieldProblem:
    """One calibration run's set-up.

    Attributes
    ----------
    radius_horizons
        R / delta: the distance from the tip to the inner edge of the boundary band.
    fine
        Load-factor resolution of the search after the first damage (K / K_ref).
    """

    kernel: str = "quartic"
    horizon_factor: float = 3.0
    dimension: str = "plane_stress"
    partial_volume: str = "paper-current"
    source: str = "paper"
    mode: str = "I"
    radius_horizons: float = 40.0
    dx: float = 0.002
    coarse: float = 0.05
    fine: float = 0.002
    max_load: float = 3.0
    stretch_divisor: float = 1.0
    model: str = "bond"
    poissons_ratio: float | None = None
    influence: str | None = None
    influence_correction: str | None = None
    #: the crack's angle to the lattice's x axis, degrees (0 to 45)
    angle: float = 0.0
    #: the pre-crack's tip: ``cut`` or ``grown`` (perifrac.build.growth), grown over
    #: ``growth`` horizons (None: the default, perifrac.build.cracks.GROWTH_HORIZONS)
    tip: str = "cut"
    growth: float | None = None
    #: bond-based: ``material.surface_correction`` (perifrac.material.surface), which the
    #: crack's faces and the square's sides take
    surface_correction: str = "none"

    @property
    def tip_point(self) -> np.ndarray:
        """The crack tip, m: the centre of the square, moved a quarter dx across the crack
        line where it is not along the lattice (the line through the centre at 45 degrees
        would run through particles)."""
        return np.array([0.0, 0.0 if self.angle == 0.0 else 0.25 * self.dx])

    def crack_points(self, half: float) -> list[list[float]]:
        """The pre-crack from the square's left side to the tip along the crack's angle."""
        if not 0.0 <= self.angle <= 45.0:
            raise ValueError(f"angle must lie in [0, 45] degrees, got {self.angle}")
        tip = self.tip_point
        start = tip - (half + tip[0]) * np.array([1.0, math.tan(math.radians(self.angle))])
        return [[float(v) for v in start], [float(v) for v in tip]]

    @property
    def effective_modulus(self) -> float:
        """E' of K_ref = sqrt(E' G0): the model's own nu (bond-based: fixed per dimension)."""
        return effective_modulus(self.dimension, YOUNGS, self.poissons_ratio)

    def crack_spec(self, half: float) -> dict:
        spec = {"points": self.crack_points(half)}
        if self.tip == "grown":
            spec["tip"] = "grown"
            if self.growth is not None:
                spec["growth"] = self.growth * self.horizon_factor * self.dx
        return spec

    def case(self) -> dict:
        """The case mapping (the K-field goes on afterwards, see :func:`build`)."""
        # half-width R, a whole number of dx so that x = 0 and y = 0 fall between lattice
        # rows and columns
        half = math.ceil(self.radius_horizons * self.horizon_factor) * self.dx
        stretch = {"source": self.source}
        material = {}
        if self.surface_correction != "none":
            material["surface_correction"] = self.surface_correction
        if self.model == "lps":  # LPS's s0 of source paper is its energy integral
            material = {
                "model": "lps",
                "poissons_ratio": self.poissons_ratio,
                "influence": self.influence,
                "influence_correction": self.influence_correction,
            }
        return {
            "name": f"kfield_{self.mode}_{self.model}_{self.kernel}_m{self.horizon_factor:g}",
            "dimension": self.dimension,
            "geometry": {
                "origin": [-half, -half],
                "size": [2.0 * half, 2.0 * half],
                "cracks": [self.crack_spec(half)],
            },
            "discretization": {"dx": self.dx, "horizon_factor": self.horizon_factor},
            "material": {
                "youngs_modulus": YOUNGS,
                "density": DENSITY,
                "fracture_energy": FRACTURE_ENERGY,
                "kernel": self.kernel,
                "partial_volume": self.partial_volume,
                "critical_stretch": stretch,
                **material,
            },
            "solver": {
                "type": "static",
                "load_control": {
                    "coarse": self.coarse,
                    "fine": self.fine,
                    "max": self.max_load,
                },
            },
            "output": {"vtk": False, "plots": False},
        }


@dataclass
class KFieldResult:
    """The critical stress intensity of one run, as multiples of K_ref = sqrt(E' G0)."""

    problem: KFieldProblem
    critical: float | None
    last_stable: float | None
    first_damage: float | None
    particles: int
    s0: float
    wall_s: float
    #: what growing a grown tip did (perifrac.build.growth.Growth.summary); None for a cut
    growth: dict | None = None

    def as_dict(self) -> dict:
        out = asdict(self)
        out["problem"] = asdict(self.problem)
        return out


def build(problem: KFieldProblem):
    """The prepared model and dt, loaded on its outer rows by the tractions of the K-field at
    K = K_ref per unit load factor (balanced, :func:`balanced`)."""
    from perifrac.build.cracks import case_cracks
    from perifrac.build.growth import grow_tips
    from perifrac.case import from_mapping
    from perifrac.run import prepare

    case = from_mapping(problem.case())
    model, dt = prepare(case, grow=False)
    if problem.stretch_divisor != 1.0:
        s0 = model.material.critical_stretch / problem.stretch_divisor
        model.material = replace(model.material, damage=CriticalStretch(s0))
    model.conditions.b_load[:] = kfield_load(problem, model.lattice)
    model.growth = grow_tips(model, case_cracks(case, model.lattice)[1])  # under the K-field
    return case, model, dt


def kfield_load(problem: KFieldProblem, lat, tip: np.ndarray | None = None) -> np.ndarray:
    """The body force (n, 2) of the K-field's tractions at K = K_ref on the square's outer
    rows, about ``tip`` (default the problem's) along the crack's angle, balanced."""
    from perifrac.geometry.regions import select_boundary

    k_ref = math.sqrt(problem.effective_modulus * FRACTURE_ENERGY)
    tip = problem.tip_point if tip is None else tip
    angle = math.radians(problem.angle)
    rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    local = williams_stress((lat.points - tip) @ rot, problem.mode, k_ref)
    tensors = np.empty((lat.n, 2, 2))
    tensors[:, 0, 0], tensors[:, 1, 1] = local[:, 0], local[:, 1]
    tensors[:, 0, 1] = tensors[:, 1, 0] = local[:, 2]
    tensors = rot @ tensors @ rot.T  # sigma in the lattice's axes
    xx, yy, xy = tensors[:, 0, 0], tensors[:, 1, 1], tensors[:, 0, 1]
    force = np.zeros_like(lat.points)  # per particle, N / m^3 times volume later
    for side, normal in (
        ("left", (-1, 0)),
        ("right", (1, 0)),
        ("bottom", (0, -1)),
        ("top", (0, 1)),
    ):
        rows = select_boundary(lat, side, 1)
        nx, ny = normal
        # traction t = sigma . n on the side's outer row, as the traction condition spreads
        # it: a body force t / dx on a row one dx deep
        force[rows, 0] += (xx[rows] * nx + xy[rows] * ny) / lat.dx
        force[rows, 1] += (xy[rows] * nx + yy[rows] * ny) / lat.dx
    return balanced(force, lat.points)


def solve(problem: KFieldProblem) -> KFieldResult:
    """Run the critical-load search of one K-field problem."""
    import time

    from perifrac.run import run_case

    t0 = time.perf_counter()
    case, model, dt = build(problem)
    result = run_case(case, None, prepared=(model, dt))
    cl = result.summary["critical_load"]
    return KFieldResult(
        problem,
        cl["value"],
        cl["last_stable"],
        cl["first_damage"],
        model.n,
        model.material.critical_stretch,
        time.perf_counter() - t0,
        model.growth[0].summary() if model.growth else None,
    )


#: how far the R-curve grows the crack past its tip, in horizons
R_CURVE_HORIZONS = 3.0


def r_curve(problem: KFieldProblem, horizons: float = R_CURVE_HORIZONS) -> dict:
    """K / K_ref against crack extension from the problem's tip (cut or grown), by the linear
    stage of :mod:`perifrac.build.growth` with the K-field about the crack's current tip.

    The crack grows event by event along its line for ``horizons`` horizons past the tip;
    before each event the K-field's tractions are put about the tip moved by the extension so
    far (the fracture energy of the broken bonds over G0's), so that the load factor of each
    event is the K at which it breaks, whatever the extension. The saw teeth
    (:func:`perifrac.build.growth.teeth`) are the R-curve a running crack meets.

    Returns
    -------
    ``{"events": (n, 2) [extension / delta, K / K_ref], "teeth": (k, 2), "arrest": K / K_ref
    of the first event, "wall_s"}``.
    """
    import time

    from perifrac.build.cracks import GrownTip
    from perifrac.build.growth import stage_for, teeth
    from perifrac.geometry.cracks import Crack

    t0 = time.perf_counter()
    case, model, dt = build(problem)
    half = -float(case.geometry.origin[0])
    crack = Crack(tuple(tuple(p) for p in problem.crack_points(half)))
    delta, dx = model.horizon, model.lattice.dx
    length = horizons * delta
    ahead = GrownTip(
        0,
        length,
        crack.along(1.0, 1.0 + length / crack.length),
        crack.along(1.0, 1.0 + (length + delta + dx) / crack.length),
    )
    stage = stage_for(model, (ahead,))
    tip = problem.tip_point
    direction = (tip - np.asarray(crack.points[0])) / crack.length

    def load_at(grown: float) -> np.ndarray:
        force = kfield_load(problem, model.lattice, tip + grown * direction)
        return force.ravel()[stage.solver.free]

    series, _ = stage.advance(ahead, lambda grown, _c: grown >= length, load_at)
    events = np.column_stack([series[:, 1] / delta, series[:, 2]])
    tooth = teeth(series, dx)
    return {
        "events": events,
        "teeth": events[tooth],
        "arrest": float(events[0, 1]) if events.size else None,
        "wall_s": time.perf_counter() - t0,
    }


def _entry(result: KFieldResult) -> dict:
    p = result.problem
    lps = {}
    if p.model == "lps":
        lps = {
            "model": "lps",
            "poissons_ratio": p.poissons_ratio,
            "influence": p.influence,
            "influence_correction": p.influence_correction,
        }
    entry = {
        "dimension": p.dimension,
        **lps,
        "kernel": p.kernel,
        "horizon_factor": p.horizon_factor,
        "partial_volume": p.partial_volume,
        "mode": p.mode,
        **({} if p.surface_correction == "none" else {"surface_correction": p.surface_correction}),
        "tip": p.tip,
        "angle": p.angle,
        "factor": result.critical,
        "first_damage": result.first_damage,
        "last_stable": result.last_stable,
        "radius_horizons": p.radius_horizons,
        "dx": p.dx,
        "fine": p.fine,
        "particles": result.particles,
        "wall_s": round(result.wall_s, 1),
    }
    if result.growth is not None:
        g = result.growth
        entry["growth"] = {k: g[k] for k in ("length", "grown", "bonds", "events", "wall_s")}
    if p.model == "lps":  # LPS reads no kernel
        del entry["kernel"]
    return entry


def richardson(small: float, large: float, r_small: float, r_large: float) -> float:
    """The factor at R -> infinity from the factors at two radii, for an error that falls as
    1 / R: f(R) = f_inf - c / R, so f_inf = (R f(R) - r f(r)) / (R - r) (2 f(R) - f(R / 2)).

    Why 1 / R: under the K-field's tractions a crack that has grown by da sees K rise by
    about K da / R, so the load at which the search's crack runs away, part way up its own
    resistance curve, approaches the curve's top as 1 / R (LPS grown tips, nu = 1/3: 1.175 /
    1.20 / 1.215 / 1.2225 at 10 / 20 / 40 / 80 delta; docs/verification.md)."""
    return (r_large * large - r_small * small) / (r_large - r_small)


def _extrapolated(entry: dict, small: dict) -> dict:
    """``entry`` (the run at the table's R) with its factor the Richardson limit of it and
    ``small`` (the run at ``extrapolate_from``), the measured criticals kept beside it."""
    r_small, r_large = small["radius_horizons"], entry["radius_horizons"]
    limit = richardson(small["factor"], entry["factor"], r_small, r_large)
    return {
        **entry,
        "factor": round(limit, 6),
        "measured": {f"{r_small:g}": small["factor"], f"{r_large:g}": entry["factor"]},
    }


def _same_run(a: dict, b: dict) -> bool:
    keys = ("dimension", "kernel", "horizon_factor", "partial_volume", "mode")
    keys += ("radius_horizons", "dx", "model", "poissons_ratio", "influence")
    keys += ("influence_correction",)
    # the runs before grown tips and angles were cut tips along the lattice
    tip = a.get("tip", "cut") == b.get("tip", "cut")
    surface = a.get("surface_correction", "none") == b.get("surface_correction", "none")
    return (
        tip
        and surface
        and a.get("angle", 0.0) == b.get("angle", 0.0)
        and all(a.get(k) == b.get(k) for k in keys)
    )


def merge(table: dict, entry: dict) -> dict:
    """``table`` with ``entry`` added, replacing the run of the same settings. An entry at the
    table's own R and dx for its tip (:func:`perifrac.material.toughness.setup_for`) goes to
    ``entries`` (the factors cases use); any other R or dx is an independence check and goes
    to ``checks``."""
    setup = setup_for(table["setup"], entry.get("tip", "cut"))
    own = entry["radius_horizons"] == setup["radius_horizons"] and entry["dx"] == setup["dx"]
    own = own and entry.get("angle", 0.0) == 0.0  # cases read the factor along the lattice
    group = "entries" if own else "checks"
    kept = [e for e in table.get(group, []) if not _same_run(e, entry)]
    return {**table, group: [*kept, entry]}


def main(argv: list[str] | None = None) -> int:
    """Add runs to the table: ``python -m perifrac.calibration.kfield [--out FILE] ...``.

    Each finished run is merged into ``--out`` at once (replacing the run of the same
    settings), so a long sweep that is stopped keeps the runs it finished.
    """
    import argparse

    parser = argparse.ArgumentParser(prog="python -m perifrac.calibration.kfield")
    parser.add_argument("--model", default="bond", choices=["bond", "lps"])
    parser.add_argument("--out", help="table file (default: the model's shipped table)")
    parser.add_argument("--kernels", nargs="+", help="bond: default quartic constant")
    parser.add_argument("--m", nargs="+", type=float, help="bond: default 3 4 5; lps: 3")
    parser.add_argument("--modes", nargs="+", default=["I"], choices=["I", "II"])
    parser.add_argument("--dimension", default="plane_stress")
    parser.add_argument("--partial-volume", default="paper-current")
    parser.add_argument("--nu", nargs="+", type=float, help="lps: Poisson's ratios (required)")
    parser.add_argument("--influences", nargs="+", default=["constant"], help="lps")
    parser.add_argument("--corrections", nargs="+", default=["isotropic"], help="lps")
    parser.add_argument("--radius", type=float, help="R / delta (default: the table's)")
    parser.add_argument("--dx", type=float, help="spacing, m (default: the table's)")
    parser.add_argument("--tip", default="cut", choices=["cut", "grown"])
    parser.add_argument(
        "--surface-correction",
        default="none",
        choices=list(SURFACE_CORRECTIONS),
        help="bond: material.surface_correction of the runs (default none)",
    )
    parser.add_argument(
        "--r-curve",
        metavar="FILE",
        help="instead of the table: K against crack extension (r_curve) for the cut and the "
        "grown tip of each run, into FILE (JSON) and FILE's .png",
    )
    parser.add_argument("--angles", nargs="+", type=float, default=[0.0], help="degrees")
    args = parser.parse_args(argv)
    lps = args.model == "lps"
    if lps and not args.nu:
        parser.error("--model lps needs --nu")
    if lps and args.surface_correction != "none":
        parser.error("--surface-correction is bond-based; LPS takes none")
    own_setup, description, default_out = (
        (LPS_TABLE_SETUP, LPS_TABLE_DESCRIPTION, LPS_TABLE)
        if lps
        else (TABLE_SETUP, TABLE_DESCRIPTION, TABLE)
    )
    out = Path(args.out or default_out)
    tip_setup = setup_for(own_setup, args.tip)
    setup = {
        **tip_setup,
        "radius_horizons": args.radius or tip_setup["radius_horizons"],
        "dx": args.dx or tip_setup["dx"],
    }
    if lps:  # LPS reads no kernel: its influence function is the material's
        variants = [
            {
                "model": "lps",
                "poissons_ratio": nu,
                "influence": w,
                "influence_correction": c,
            }
            for w in args.influences
            for c in args.corrections
            for nu in args.nu
        ]
        ms = args.m or [3.0]
    else:
        variants = [
            {"kernel": k, "surface_correction": args.surface_correction}
            for k in args.kernels or ["quartic", "constant"]
        ]
        ms = args.m or [3.0, 4.0, 5.0]
    runs = [
        (v, m, mode, a) for v in variants for m in ms for mode in args.modes for a in args.angles
    ]
    # a tip whose factors are extrapolated in R (setup["extrapolate_from"]): each run at the
    # table's R is run again at that R, and the entry's factor is their limit (richardson)
    small_radius = setup.pop("extrapolate_from", None)
    if args.radius is not None:
        small_radius = None  # a check at another R is that R's measurement
    if args.r_curve:
        return _r_curves(Path(args.r_curve), runs, args, setup)
    for run in runs:
        entries = []
        if small_radius is not None:
            small_setup = {**setup, "radius_horizons": small_radius}
            entries.append(_entry(solve(_problem(args, small_setup, run, args.tip))))
        entry = _entry(solve(_problem(args, setup, run, args.tip)))
        entries.append(entry if small_radius is None else _extrapolated(entry, entries[0]))
        for entry in entries:
            print(json.dumps(entry), flush=True)
            table = (
                json.loads(out.read_text())
                if out.exists()
                else {"description": description, "setup": own_setup}
            )
            out.write_text(json.dumps(merge(table, entry), indent=1) + "\n")
    return 0


def _problem(args, setup: dict, run: tuple, tip: str) -> KFieldProblem:
    """The problem of one (variant, m, mode, angle) of the command line, with ``tip``."""
    variant, m, mode, angle = run
    return KFieldProblem(
        horizon_factor=m,
        dimension=args.dimension,
        partial_volume=args.partial_volume,
        mode=mode,
        angle=angle,
        tip=tip,
        **variant,
        **setup,
    )


def _r_curves(path: Path, runs: list, args, setup: dict) -> int:
    """``--r-curve``: each run's R-curve for the cut and the grown tip, printed, into
    ``path`` (JSON) and a figure beside it."""
    from perifrac.verify.figures import curves

    out, series = [], []
    for run in runs:
        for tip in ("cut", "grown"):
            problem = _problem(args, setup, run, tip)
            curve = r_curve(problem)
            label = f"m = {problem.horizon_factor:g}, {problem.angle:g} deg, {tip} tip"
            record = {
                "problem": asdict(problem),
                "first_event": curve["arrest"],
                "teeth": curve["teeth"].round(5).tolist(),
                "events": curve["events"].round(5).tolist(),
                "wall_s": round(curve["wall_s"], 1),
            }
            print(json.dumps({k: record[k] for k in ("first_event", "teeth")} | {"run": label}))
            out.append(record)
            teeth = curve["teeth"]
            start = np.array([[0.0, curve["arrest"]]])
            points = np.vstack([start, teeth]) if teeth.size else start
            style = "o-" if tip == "cut" else "s--"
            series.append((label, points[:, 0], points[:, 1], style))
    path.write_text(json.dumps(out, indent=1) + "\n")
    curves(
        path.with_suffix(".png"),
        series,
        "crack extension / horizon",
        "K / sqrt(E' G0) to break the next tooth",
        "R-curve of the K-field problem: first event, then the saw teeth",
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
