"""The examples with material blocks (not in the paper): the L-shaped panel of Winkler et al.
(2001) against its experiment, and aggregate in mortar, whose crack must go round the
aggregates (docs/case-files.md#blocks)."""

from __future__ import annotations

import math

import numpy as np

from perifrac.bonds.arrays import BROKEN
from perifrac.verify.context import Context
from perifrac.verify.records import Record

L_PANEL = "l_panel_brittle"
AGGREGATE = "aggregate_mortar"
#: the re-entrant corner of the L-shaped panel, m (examples/l_panel_brittle.yaml)
CORNER = (0.25, 0.25)
#: the peak load of test series A's mean curve, kN (Winkler's thesis, Abb. 7.12; the tests'
#: peaks range over about 6.0 to 8.2 kN)
WINKLER_PEAK = 7.22


def l_panel(ctx: Context) -> list[Record]:
    dx = ctx.resolution(10.0e-3, 5.0e-3)  # fast: 25 particles across a leg; full: the file's
    case = ctx.case(L_PANEL, {"discretization.dx": dx})
    res, wall = ctx.run(case, L_PANEL)
    found = res.summary["critical_load"]
    region = found["first_damage_region"]
    common = dict(case=L_PANEL, paper=None, dx=dx, solver=case.solver.type, wall_time_s=wall)
    return [
        Record(
            quantity="peak load",
            ours=found["value"],
            reference=WINKLER_PEAK,
            reference_source="Winkler et al. (2001), test series A's mean curve; the tests' "
            "peaks range over about 6.0 to 8.2 kN",
            unit="kN",
            note="the failing load of the force-controlled search, s0 calibrated",
            **common,
        ),
        Record(
            quantity="first-damage load",
            ours=found["first_damage"],
            reference=None,
            reference_source=None,
            unit="kN",
            **common,
        ),
        Record(
            quantity="first damage centroid, distance from the re-entrant corner",
            ours=None if region is None else math.dist(region["centroid"], CORNER),
            reference=0.0,
            reference_source="the crack starts at the re-entrant corner (the experiment)",
            unit="m",
            **common,
        ),
    ]


def aggregate(ctx: Context) -> list[Record]:
    dx = ctx.resolution(1.0e-3, 0.5e-3)  # fast: 6 particles across the smallest radius
    case = ctx.case(AGGREGATE, {"discretization.dx": dx})
    res, wall = ctx.run(case, AGGREGATE)
    m, state = res.model, res.state
    ids = m.blocks.ids
    a, b = ids[m.bonds.rows()], ids[m.bonds.indices]
    broken = state.bond_state == BROKEN
    common = dict(case=AGGREGATE, paper=None, dx=dx, solver=case.solver.type, wall_time_s=wall)
    return [
        Record(
            quantity="bonds broken inside the aggregates",
            ours=float(np.count_nonzero(broken & (a == 1) & (b == 1)) // 2),
            reference=0.0,
            reference_source="the crack runs round the tougher aggregates, through the weak "
            "interface",
            note=f"{np.count_nonzero(broken & (a != b)) // 2} interface bonds broken, "
            f"{np.count_nonzero(broken & (a == 0) & (b == 0)) // 2} in the mortar",
            **common,
        ),
        Record(
            quantity="critical stress",
            ours=res.summary["critical_load"]["value"],
            reference=None,
            reference_source=None,
            unit="MPa",
            **common,
        ),
    ]
