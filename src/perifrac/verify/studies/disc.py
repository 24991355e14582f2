"""The Brazilian disc (examples/brazilian_disc.yaml): the load of first damage as the split
tensile stress sigma = 2 P / (pi D t), against a maximum-strain criterion on Hondros' field."""

from __future__ import annotations

import math

from perifrac.reference.closed_forms import brazilian_tension, hondros_strain_peak
from perifrac.verify.context import Context
from perifrac.verify.records import Record

NAME = "brazilian_disc"


def run(ctx: Context) -> list[Record]:
    dx = ctx.resolution(2.0e-3, 1.0e-3)  # fast: 50 particles across D; full: the example's
    case = ctx.case(NAME, {"discretization.dx": dx})
    res, wall = ctx.run(case, NAME)
    found = res.summary["critical_load"]
    disc = case.geometry.region.intersection
    diameter = 2.0 * disc[0].circle.radius
    flat = disc[1].box.upper[1]  # the flats' height above the centre, m
    peak, rho = hondros_strain_peak(math.acos(flat / (0.5 * diameter)), 1.0 / 3.0)
    strength = case.material.tensile_strength
    first = found["first_damage"]
    region = found["first_damage_region"]
    common = dict(case=NAME, paper=None, dx=dx, solver=case.solver.type, wall_time_s=wall)
    return [
        Record(
            quantity="first damage, 2 P / (pi D t)",
            ours=None
            if first is None
            else brazilian_tension(first, diameter, case.geometry.thickness),
            reference=strength / peak,
            reference_source=f"Hondros (1959): peak hoop strain {peak:.3f} sigma / E at "
            f"r = {rho:.2f} R on the loaded diameter, broken at ft / E",
            unit="Pa",
            note="the split tensile stress at the centre, Timoshenko and Goodier section 41",
            **common,
        ),
        Record(
            quantity="first damage centroid, distance from the centre",
            ours=None if region is None else math.hypot(*region["centroid"]),
            reference=0.0,
            reference_source="the split along the loaded diameter, symmetric about the centre",
            unit="m",
            **common,
        ),
    ]
