"""Dynamic crack branching (paper section 4.3, Fig. 15): explicit dynamics, no damping."""

from __future__ import annotations

import numpy as np

from perifrac.output import overlay, style
from perifrac.verify import crack_paths
from perifrac.verify.context import Context, read_frames, read_history
from perifrac.verify.figures import damage_maps
from perifrac.verify.records import Record

#: paper section 4.3: damage at the notch tip at 1.08 MPa (1.08 ms at 1 GPa/s)
PAPER_FIRST_DAMAGE = 1.08e6
#: paper section 4.3, Fig. 15, in words
PAPER_SYMMETRY = "the crack runs and branches successively and symmetrically"
#: the notch: 20 mm from the middle of the left edge (section 4.3)
TIP = (0.02, 0.2)
#: frames written over the 1.4 ms run: one per 50 us, fine enough to time the branching
FRAMES = 28


def run(ctx: Context) -> list[Record]:
    dx = ctx.resolution(4.0e-3, 1.0e-3)  # fast: 100 x 100 particles; full: the paper's 1 mm
    case = ctx.case(
        "dynamic_branching",
        {"discretization.dx": dx, "output.vtk_frames": FRAMES, "output.history_every": 10},
    )
    res, wall = ctx.run(case, "dynamic_branching")
    rate = case.solver.load_factor.rate * 1.0e6  # Pa/s: the traction is 1 MPa per unit factor
    hist = read_history(res.out_dir)
    broken = hist["broken_bonds"] > 0
    t_first = float(hist["time"][np.argmax(broken)]) if broken.any() else None
    stored = read_frames(res.out_dir)
    frames = [(t, data["damage"]) for t, _, data in stored]
    pts = stored[0][1][:, :2]
    mat = case.material
    bounds = (0.0, 0.0, *case.geometry.size)
    fork = crack_paths.first_branching(pts, frames, np.array(TIP), dx)
    final = frames[-1][1]
    fronts = [crack_paths.crack_front(pts, d, np.array(TIP), dx)[1] for _, d in frames]
    speeds = crack_paths.front_speeds(np.array([t for t, _ in frames]), np.array(fronts))
    c_r = crack_paths.rayleigh_speed(mat.youngs_modulus, 1.0 / 3.0, mat.density)
    common = dict(case="dynamic_branching", dx=dx, solver=case.solver.type, wall_time_s=wall)
    none = dict(reference=None, reference_source=None)
    records = [
        Record(quantity="remote stress at first damage",
               ours=None if t_first is None else t_first * rate, paper=PAPER_FIRST_DAMAGE,
               unit="Pa", **none, **common),
        Record(quantity="time of first branching", ours=fork and fork["time"], paper=None,
               unit="s", note="first frame with two crack bands over 3 columns", **none,
               **common),
        Record(quantity="x of first branching", ours=fork and fork["x"], paper=None, unit="m",
               **none, **common),
        Record(quantity="branches reaching a boundary",
               ours=float(crack_paths.branches_at_boundary(pts, final, np.array(TIP), bounds,
                                                           dx)),
               paper=None, unit="1", note="top, bottom and right sides", **none, **common),
        Record(quantity="symmetry error about the notch line",
               ours=crack_paths.symmetry_error(pts, final, TIP[1], dx), paper=None, reference=0.0,
               reference_source="symmetry of the case", unit="1",
               paper_statement=PAPER_SYMMETRY,
               note="max |damage(x, y) - damage(x, 2 y0 - y)|", **common),
        Record(quantity="max crack-front speed", ours=float(speeds.max()) if speeds.size else None,
               paper=None, reference=c_r,
               reference_source="Rayleigh speed, plane stress, nu = 1/3", unit="m/s",
               note="between frames 50 us apart; must stay below c_R", **common),
    ]  # fmt: skip
    # Fig. 15's four stages, at our own times: first damage, first branching, and two later
    # frames (the paper's 1.08-1.38 ms would show our plate long fragmented, see REPORT.md)
    t_end = frames[-1][0]
    t_fork = fork["time"] if fork else t_end
    stages = [t_first if t_first is not None else 0.0, t_fork, 0.5 * (t_fork + t_end), t_end]
    picks = [next((f for f in frames if f[0] >= t), frames[-1]) for t in stages]
    damage_maps(
        ctx.figure("fig15_dynamic_branching.png"),
        pts,
        [
            (f"t = {style.si(t, 's')}, sigma = {style.si(t * rate, 'Pa', fixed='M')}", d)
            for t, d in picks
        ],
        f"Dynamic branching, {style.run_label(case.name, dx, case.discretization.horizon_factor)}"
        f", s0 = {style.number(res.model.material.critical_stretch)}: first damage, first "
        "branching, two later frames"
        f"\n(paper Fig. 15: damage at {style.si(PAPER_FIRST_DAMAGE, 'Pa', fixed='M')}; "
        "1.08, 1.12, 1.24, 1.38 ms)",
        scene=overlay.scene(case),
    )
    return records
