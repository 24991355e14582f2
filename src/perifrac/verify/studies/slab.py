"""Slab under uniaxial tension and compression (paper section 4.1, Figs. 4-6), against FEM."""

from __future__ import annotations

import numpy as np

from perifrac.output import overlay, style
from perifrac.reference import fem
from perifrac.verify.context import Context
from perifrac.verify.figures import contour_pairs
from perifrac.verify.records import Record
from perifrac.verify.studies import lattice
from perifrac.verify.studies.cantilever import larger_m, variant_label, variant_tag

#: FEM mesh cells across the 100 mm height; 80 cells (P2, 103k DOF) changes max |uy| by less
#: than 1e-3 relative from 40 cells (convergence run in tests/unit/reference/test_fem.py)
FEM_CELLS = {"fast": 20, "full": 80}
#: full mode runs the slab at m = 8 too: the quartic lattice's Poisson's ratio C12 / C11 is
#: 0.295 / 0.325 / 0.331 at m = 3 / 5 / 8 (perifrac.material.calibration), and the slab's
#: lateral contraction follows it
SLAB_LARGEST_M = 8
#: paper section 4.1 on the slab's displacements, in words (no number given)
PAPER_STATEMENT = "within 1 % of its FEM (ANSYS)"
FIGURE = {
    "slab_tension": "fig05_slab_tension.png",
    "slab_compression": "fig06_slab_compression.png",
}


def _relative_l2(ours: np.ndarray, ref: np.ndarray) -> float:
    return float(np.linalg.norm(ours - ref) / np.linalg.norm(ref))


def run(ctx: Context, name: str) -> list[Record]:
    records = []
    dx = ctx.resolution(5.0e-3, 1.0e-3)  # fast: 40 x 20 particles; full: the paper's 1 mm
    # the paper's plain model (m = 3), the lattice-calibrated c0 without and with the surface
    # correction, and the "larger m"
    variants = [
        ("continuum", "none", 3),
        ("lattice", "none", 3),
        ("lattice", "energy", 3),
        *(("continuum", "none", m) for m in larger_m(ctx)),
        *(() if ctx.fast else (("continuum", "none", SLAB_LARGEST_M),)),
    ]
    for calibration, surface, m in variants:
        case = ctx.case(
            name,
            {
                "discretization.dx": dx,
                "discretization.horizon_factor": m,
                "material.calibration": calibration,
                "material.surface_correction": surface,
            },
        )
        res, wall = ctx.run(case, name + variant_tag(calibration, surface, m))
        model = res.model
        keep = model.lattice.physical_mask()
        pts = model.lattice.points[keep]
        u = res.state.u[keep]
        length, height = case.geometry.size
        d = next(bc.ux for bc in case.boundary_conditions if bc.set == "pull")
        ref = fem.slab(
            length,
            height,
            d,
            case.material.youngs_modulus,
            cells_across=FEM_CELLS["fast" if ctx.fast else "full"],
        )
        u_fem = ref.at(pts)
        source = f"FEM P2 plane stress, nu = 1/3, {ref.dofs} DOF"
        variant = variant_label(calibration, surface, m)
        # Eq. (14)'s s0 falls as delta^(-1/2): at m = 8 bonds at the held ends' corners break
        broken = int(res.summary.get("broken_bonds") or 0)
        common = dict(case=name, dx=dx, solver=case.solver.type, wall_time_s=wall)
        records += [
            Record(
                quantity=f"max |uy|{variant}",
                ours=float(np.abs(u[:, 1]).max()),
                paper=None,
                reference=float(np.abs(u_fem[:, 1]).max()),
                reference_source=source + " (at the particles)",
                unit="m",
                note=f"{broken} bonds broke" if broken else "",
                paper_statement=PAPER_STATEMENT,
                **common,
            ),
            Record(
                quantity=f"L2 error of ux{variant}",
                ours=_relative_l2(u[:, 0], u_fem[:, 0]),
                paper=None,
                reference=None,
                reference_source=source,
                unit="1",
                note="relative L2 over the particles",
                **common,
            ),
            Record(
                quantity=f"L2 error of uy{variant}",
                ours=_relative_l2(u[:, 1], u_fem[:, 1]),
                paper=None,
                reference=None,
                reference_source=source,
                unit="1",
                note="relative L2 over the particles",
                **common,
            ),
        ]
        if (calibration, surface) == ("continuum", "none"):
            records += lattice.moduli(name, case)
        if (calibration, surface, m) == ("continuum", "none", 3):
            contour_pairs(
                ctx.figure(FIGURE[name]),
                pts,
                {"ux (m)": (u[:, 0], u_fem[:, 0]), "uy (m)": (u[:, 1], u_fem[:, 1])},
                f"{style.run_label(name, dx, m)}, d = {style.si(d, 'm')}: PD above, FEM below "
                f"(paper Fig. {FIGURE[name][4]}; paper: uy {PAPER_STATEMENT})",
                scene=overlay.scene(case),
            )
    return records
