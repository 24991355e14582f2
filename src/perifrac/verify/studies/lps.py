"""The linear peridynamic solid (``material.model: lps``) beside the paper's bond-based model
(issue 16): the slab and the cantilever against FEM with LPS's own Poisson's ratio, the mode I
plate's loads, and the mode II plate's kink angle against Eq. (31).

LPS runs with its defaults (constant influence, ``influence_correction: isotropic``). The
plates and the cantilever take nu = 1/3, the bond-based model's plane-stress value, so that
only the law differs from the paper's model; the slab takes the issue's nu = 0.2 and 1/3 and
the must-show's 0.25.
"""

from __future__ import annotations

import numpy as np

from perifrac.reference import fem
from perifrac.reference.closed_forms import mode1_critical_stress, mode2_kink_angle
from perifrac.verify import crack_paths
from perifrac.verify.context import Context, read_frames
from perifrac.verify.records import Record
from perifrac.verify.studies import cantilever as beam
from perifrac.verify.studies import plates
from perifrac.verify.studies import slab as slabs

#: the bond-based model's Poisson's ratio in plane stress (perifrac.material.bond_based.POISSON)
BOND_NU = 1.0 / 3.0
#: the slab's Poisson's ratios: the issue's 0.2 and 1/3, and the must-show's 0.25
SLAB_NU = (0.2, 0.25, BOND_NU)
#: the slab's spacings: fast the slab study's 5 mm; full the must-show's 2 and 1 mm
SLAB_DX = {"fast": (5.0e-3,), "full": (2.0e-3, 1.0e-3)}
#: the cantilever's spacing: fast the cantilever studies' 10 mm; full their 1 mm, which the
#: static solver's default LPS tangent (newton-krylov: the bond-based majorant's factor) runs in
#: 91 s on 2 cores (measured: tip uy 1.6 % below FEM; -10.6 % at 10 mm, -3.8 % at 2.5 mm)
BEAM_DX = {"fast": 10.0e-3, "full": 1.0e-3}
#: the mode II kink angle's spacings (issue 16: 2 and 1 mm; fast: the plates' 10 mm)
KINK_DX = {"fast": (10.0e-3,), "full": (2.0e-3, 1.0e-3)}


def _mode(ctx: Context) -> str:
    return "fast" if ctx.fast else "full"


def _lps(nu: float) -> dict:
    return {"material.model": "lps", "material.poissons_ratio": nu}


def _nu(nu: float) -> str:
    return "1/3" if nu == BOND_NU else f"{nu:g}"


def _mm(dx: float) -> str:
    return f"{dx * 1e3:g} mm"


def slab(ctx: Context) -> list[Record]:
    """max |uy| and the L2 error of uy of the LPS slab against P2 FEM with the same nu."""
    name = "slab_tension"
    records = []
    spacings = (ctx.dx,) if ctx.dx is not None else SLAB_DX[_mode(ctx)]
    for nu in SLAB_NU:
        for dx in spacings:
            case = ctx.case(name, {"discretization.dx": dx, **_lps(nu)})
            res, wall = ctx.run(case, f"{name}_lps_nu{nu:.3f}_{dx * 1e3:g}mm")
            keep = res.model.lattice.physical_mask()
            pts = res.model.lattice.points[keep]
            u = res.state.u[keep]
            length, height = case.geometry.size
            d = next(bc.ux for bc in case.boundary_conditions if bc.set == "pull")
            cells = slabs.FEM_CELLS[_mode(ctx)]
            ref = fem.slab(length, height, d, case.material.youngs_modulus, nu, cells_across=cells)
            u_fem = ref.at(pts)
            source = f"FEM P2 plane stress, nu = {_nu(nu)}, {ref.dofs} DOF"
            tag = f", lps nu = {_nu(nu)}, dx = {_mm(dx)}"
            common = dict(case=name, dx=dx, solver=case.solver.type, wall_time_s=wall)
            uy_l2 = np.linalg.norm(u[:, 1] - u_fem[:, 1]) / np.linalg.norm(u_fem[:, 1])
            records += [
                Record(quantity="max |uy|" + tag, ours=float(np.abs(u[:, 1]).max()), paper=None,
                       reference=float(np.abs(u_fem[:, 1]).max()),
                       reference_source=source + " (at the particles)", unit="m", **common),
                Record(quantity="L2 error of uy" + tag, ours=float(uy_l2), paper=None,
                       reference=None, reference_source=source, unit="1",
                       note="relative L2 over the particles", **common),
            ]  # fmt: skip
    return records


def cantilever(ctx: Context) -> list[Record]:
    """Tip uy and max |ux| of the LPS cantilever (nu = 1/3) at 1 kN against P2 FEM."""
    name = "cantilever_elastic"
    dx = ctx.resolution(BEAM_DX["fast"], BEAM_DX["full"])
    case = ctx.case(name, {"discretization.dx": dx, **_lps(BOND_NU)})
    res, wall = ctx.run(case, f"{name}_lps")
    force = next(bc.total[1] for bc in case.boundary_conditions if bc.type == "force")
    length, height = case.geometry.size
    ref = fem.cantilever(
        length, height, force, case.material.youngs_modulus, BOND_NU,
        cells_across=beam.FEM_CELLS[_mode(ctx)],
    )  # fmt: skip
    source = f"FEM P2 plane stress, nu = 1/3, {ref.dofs} DOF"
    keep = res.model.lattice.physical_mask()
    u_fem = ref.at(res.model.lattice.points[keep])
    tip_fem = float(ref.at(np.array([[length, 0.5 * height]]))[0, 1])  # the case's probe
    common = dict(case=name, dx=dx, solver=case.solver.type, wall_time_s=wall, unit="m")
    return [
        Record(quantity="tip uy (lps nu = 1/3)", ours=res.summary["probes"]["tip"]["uy"],
               paper=None, reference=tip_fem, reference_source=source, **common),
        Record(quantity="max |ux| (lps nu = 1/3)",
               ours=float(np.abs(res.state.u[keep, 0]).max()), paper=None,
               reference=float(np.abs(u_fem[:, 0]).max()),
               reference_source=source + " (at the particles)", **common),
    ]  # fmt: skip


def _kink(ctx: Context, dx: float, changes: dict, tag: str) -> Record:
    """Run the mode II plate, the paper's model where ``changes`` is empty; the kink angle's
    Record (the paper's angle beside the paper's model only)."""
    name = "mode2_plate"
    case = ctx.case(name, {"discretization.dx": dx, **changes})
    run_tag = f"{name}_{'lps' if changes else 'bond'}_{dx * 1e3:g}mm"
    res, wall = ctx.run(case, run_tag)
    frames = read_frames(res.out_dir)
    pts = frames[0][1][:, :2]
    horizon = res.model.horizon
    r_max = horizon + max(plates.RING_DX * dx, plates.RING_MIN)
    angle = crack_paths.crack_angle(pts, frames[-1][2]["damage"], np.array(plates.TIP), horizon,
                                    r_max)  # fmt: skip
    return Record(
        quantity="kink angle" + tag, ours=angle, paper=None if changes else
        plates.PAPER[name]["angle"], reference=mode2_kink_angle(),
        reference_source="Eq. 31, K_I = 0", unit="deg", dx=dx, solver=case.solver.type,
        wall_time_s=wall, case=name, note=f"damage-weighted direction from the notch tip, "
        f"ring {horizon * 1e3:g}-{r_max * 1e3:g} mm",
    )  # fmt: skip


def mode1_plate(ctx: Context) -> list[Record]:
    """The mode I plate with LPS (nu = 1/3) at the plate study's dx: the loads against
    Eq. (30), beside the bond-based records of the plate study, with the example's s0 (the
    LPS energy integral) and with ``critical_stretch.source: calibrated`` (that s0 over the
    LPS toughness factor, :mod:`perifrac.material.lps_toughness`); and the calibrated s0 on a
    grown tip (its own factor) against the plate's own LEFM (W by FEM), as the fracture
    study's bond-based grown plate. The loads only (no dynamics after failure, as the
    horizon study): the crack runs straight on by symmetry."""
    name = "mode1_plate"
    dx = ctx.resolution(10.0e-3, 1.0e-3)  # plates.run's spacings
    records = []
    variants = (("paper", "cut", ""), ("calibrated", "cut", ", calibrated s0"))
    variants += (("calibrated", "grown", ", calibrated s0, grown tip"),)
    for source, tip, suffix in variants:
        tag = ", lps nu = 1/3" + suffix
        changes = {"discretization.dx": dx, "solver.post_failure": None, **_lps(BOND_NU)}
        changes["material.critical_stretch.source"] = source
        if tip == "grown":
            changes["geometry.cracks"] = [{"points": [[0.0, 0.2], [0.2, 0.2]], "tip": tip}]
        case = ctx.case(name, changes)
        run_tag = f"{name}_lps{'_calibrated' if suffix else ''}"
        run_tag += f"{'_grown' if tip == 'grown' else ''}_{dx * 1e3:g}mm"
        res, wall = ctx.run(case, run_tag)
        cl = res.summary["critical_load"]
        mat = case.material
        sigma = mode1_critical_stress(mat.youngs_modulus, mat.fracture_energy, plates.TIP[0])
        factor = res.summary.get("toughness_factor")
        common = dict(
            case=name,
            dx=dx,
            solver=case.solver.type,
            wall_time_s=wall,
            unit="Pa",
            paper=None,
            reference=sigma,
            reference_source="Eq. 30: LEFM, W = 2.84",
            note="" if factor is None else f"s0 over the LPS toughness factor {factor:.4g}",
        )
        if tip == "grown":  # against this plate's own LEFM, as the fracture study's
            lefm = plates.plate_lefm(case, ctx.fast)
            common["reference"] = lefm.sigma
            common["reference_source"] = (
                f"LEFM, W = {lefm.w:.3f} of this plate by FEM P2 ({plates.fem_note(lefm)})"
            )
        records += [
            Record(quantity="critical stress" + tag, ours=cl["value"], **common),
            Record(quantity="first-damage stress" + tag, ours=cl["first_damage"], **common),
        ]
    return records


def mode2_kink(ctx: Context) -> list[Record]:
    """The mode II plate's kink angle against Eq. (31) with LPS (nu = 1/3) at each of
    :data:`KINK_DX`, and bond-based where the plate study does not run that dx."""
    spacings = (ctx.dx,) if ctx.dx is not None else KINK_DX[_mode(ctx)]
    plate_dx = ctx.resolution(10.0e-3, 1.0e-3)  # plates.run's: its "kink angle" record
    records = []
    for dx in spacings:
        records.append(_kink(ctx, dx, _lps(BOND_NU), f", lps nu = 1/3, dx = {_mm(dx)}"))
        if dx != plate_dx:
            records.append(_kink(ctx, dx, {}, f", dx = {_mm(dx)}"))
    return records
