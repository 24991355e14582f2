"""REPORT.md: the records as a table, the figures, and where perifrac differs and why."""

from __future__ import annotations

import math
from pathlib import Path

from perifrac.material.calibration import (
    axial_modulus,
    continuum_moduli,
    discrete_fracture_energy,
    discrete_moduli,
)
from perifrac.material.constants import critical_stretch
from perifrac.material.kernels import get_kernel
from perifrac.output.writers import write_atomic
from perifrac.verify.records import Record


def _num(value, unit: str = "") -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    if unit in ("deg", "1") and abs(value) >= 1e-2:
        return f"{value:.2f}"
    return f"{value:.4g}"


def _pct(value) -> str:
    return "-" if value is None else f"{100.0 * value:+.2f} %"


def _anisotropy() -> str:
    """The lattice's own moduli at m = 3, computed now (perifrac.material.calibration)."""
    rows = []
    for kernel in ("quartic", "constant"):
        d = discrete_moduli(get_kernel(kernel), "plane_stress", 3.0, "paper-current")
        c = continuum_moduli("plane_stress", 1.0)
        rows.append(
            f"| {kernel} | {axial_modulus(d, 2):.3f} | {d['C66'] / c['C66']:.3f} | "
            f"{d['C12'] / d['C11']:.3f} |"
        )
    return "\n".join(
        [
            "| kernel | E_x / E | G / G_continuum | Poisson's ratio C12/C11 (continuum 1/3) |",
            "|---|---|---|---|",
            *rows,
        ]
    )


def _fracture_energy() -> dict[str, str]:
    """G of the bonds across a lattice line over G0, quartic, m = 3, by s0 source, computed now."""
    quartic = get_kernel("quartic")
    e, g0 = 22e9, 110.0  # paper section 4 (the ratio depends on neither)
    out = {}
    for src in ("paper", "energy"):
        s0 = critical_stretch(
            src, kernel=quartic, dimension="plane_stress", youngs_modulus=e, horizon=3e-3,
            fracture_energy=g0, tensile_strength=None, value=None,
        )  # fmt: skip
        g = discrete_fracture_energy(quartic, "plane_stress", 3.0, s0, youngs_modulus=e, dx=1e-3)
        out[f"g_{src}"] = f"{g / g0:.3f}"
    return out


WHY = """\
## Where perifrac differs from the paper, and why we think so

- **Elastic displacements (slab, cantilever).** With m = 3 the square lattice is not isotropic.
  The discrete moduli of an interior particle (c0 from the continuum energy match, Eq. 21
  partial volumes), computed by `perifrac.material.calibration`:

{anisotropy}

  The quartic kernel is 3.7 % stiff along the axes and its shear modulus and Poisson's ratio
  are low. So the cantilever deflects about 2.5 % less than FEM, and the slab's lateral
  contraction (max |uy|) is smaller than FEM's by about as much as the Poisson's ratio is.
  `material.calibration: lattice` scales c0 so that E_x = E; it fixes the beam (its bending is
  axial) but cannot fix the Poisson's ratio or the shear modulus, a property of bond-based PD on
  this lattice. Both variants are in the table. The paper reports 1 % agreement with ANSYS; we
  do not reproduce that with its stated model at m = 3, and we do not know its m. A larger m
  (the table's m = 5 rows, full mode) brings the lattice near isotropy: E_x = 1.010 E,
  G = 0.979 G, nu = 0.325. Measured at dx = 1 mm it puts the cantilever tip at +0.5 % and
  max |ux| at +0.4 % from FEM, and the slab's max |uy| at -2.2 % (the Poisson's ratio again).
  The slab at m = 8 (nu = 0.331) is within 0.4 % (+0.36 % in tension, +0.39 % in
  compression); there Eq. 14's s0, which falls as delta^(-1/2), breaks 54 bonds at the corners
  of the two held ends in tension.
- **Surfaces.** A particle within delta of a free surface misses part of its family and is
  softer than the bulk; on the beam this softening grows with delta / H, which is why the
  plain model's grid study runs from +3.4 % at dx = 10 mm (delta = 30 mm on H = 200 mm) to
  -2.4 % at 1 mm, where the bulk's E_x = 1.037 E dominates. `material.surface_correction:
  energy` (the energy method of Madenci and Oterkus, one of those Le and Bobaru 2018 compare)
  stiffens the bonds near surfaces so that each particle stores the bulk's energy under
  uniaxial strains, and leaves complete families alone. With the lattice-calibrated c0 beside
  it the grid study is within 1 % of FEM at every dx (the rows marked *surface-corrected*:
  -0.86 / -0.77 / -0.30 / +0.09 / +0.33 % at 10 / 8 / 4 / 2 / 1 mm). What is left has two
  parts: the lattice's low shear modulus (0.862 G with the calibrated c0) adds +0.6 % by Eq.
  26's shear term on this L / H = 5 beam, and the correction, which is approximate (a bond
  takes the mean of its two ends' factors), leaves the surfaces a little stiff, most at
  coarse dx. The correction does not mend the slab: its lateral contraction is the bulk's
  Poisson's ratio, and stiffer surface rows make max |uy| 0.4 % smaller still at 1 mm (2 % at
  5 mm). On the mode I plate (2 mm, m = 3) it moves the critical stress from 0.80 to 0.81 MPa
  (0.79 with the lattice-calibrated c0): the surfaces are not what makes the plate strong.
- **Cantilever failure.** With the strength s0 = ft / E and a fully fixed clamp, the top corner
  of the clamp is a stress singularity, which Eq. 27 (beam theory) leaves out. The bond stretch
  there grows as dx shrinks, so the first-damage load falls with dx (measured: 8.7 kN at dx = 10
  mm, 6.7 kN at 2 mm, 5.8 kN at 1 mm, against Eq. 27's 10.67 kN; at 10 mm the bonds from the top
  row into the fixed layer are stretched 1.23 times beam theory's top-fibre strain). The rows
  marked *symmetric root* take the corner away and keep everything else: the beam mirrored about
  its root, the reaction applied as beam theory's parabolic shear, so the root section stays
  plane as Eq. 27 assumes. Then first damage comes at 10.7 / 10.6 / 10.5 / 10.4 kN at dx = 10 /
  5 / 2 / 1 mm, within 2.5 % of Eq. 27, at the top of the root, and the beam fails at the same
  load. So the PD beam reproduces Eq. 27 when its root is Eq. 27's, and the clamp's corner is
  what lowers it. The paper's 10.8-10.9 kN suggests its clamp did not have that corner either;
  its text does not say how it held the beam.
- **Notched plates.** Eq. 30 takes W = 2.84, the long-strip factor (Tada's handbook gives 2.83
  at a / b = 0.5). The paper's plate is square, and it bends more: FEM P2 gives W = 3.00 for it
  (`perifrac.reference.fem.edge_crack_energy_release`, the energy release rate), so its own LEFM
  critical stress is 0.654 MPa, not 0.691. The table gives both. The PD plate is stronger than
  either. It is not the lattice's fracture energy: the bonds that cross a lattice line, each at
  s0, hold {g_paper} G0 at the paper's s0 (m = 3; {g_energy} G0 with the exact Eq. 13 integral),
  which would make the plate weaker, not stronger. Nor the moduli: E_x = 1.037 E raises the
  critical stress by 1.8 % only. What does change it is the horizon factor: at dx = 1 mm the
  plate runs at 0.81 MPa with m = 3 (first damage 0.79) and at 0.72 MPa with m = 5 (first damage
  0.62, then stable growth), +4.2 % over Eq. 30 and +10 % over the plate's own LEFM; at 2 mm, m
  = 5 gives 0.61 / 0.70 MPa. So most of the m = 3 excess comes from the few bonds across the tip
  (a lattice-trapping effect: the discrete tip needs more than Griffith's load to advance by a
  bond), and the paper's 0.6 / 0.7 MPa, with its stable growth between them, look like a horizon
  larger than m = 3, which its text does not state. The horizon study (full mode, dx = 4 mm,
  `horizon_study_mode1_plate.png`) shows that the fall with m has no plateau: 0.78 / 0.72 /
  0.69 / 0.66 / 0.60 MPa at m = 3 / 4 / 5 / 6 / 8 (first damage 0.78 / 0.68 / 0.61 / 0.55 /
  0.46), while at a fixed m the dx changes little (m = 3: 0.78 / 0.80 / 0.81 MPa at 4 / 2 / 1
  mm; m = 5: 0.69 / 0.70 / 0.72). At m = 8 the plate is weaker than both LEFM values: with
  delta = 32 mm, 16 % of the crack, the horizon itself enters the answer, and first damage
  parts from the critical load as m grows. So Eq. 30 is crossed near m = 5 at every dx we ran,
  not converged to; we do not pick m to hit it, and the table keeps m = 3 and 5, chosen
  before the runs. The mode II kink is measured on a ring of
  delta to delta + max(10 dx, 20 mm) around the tip; the crack turns downward (K_II > 0) but
  less steeply than Eq. 31 near the tip. The pure shear on all four sides (our choice) is
  antisymmetric about the crack line, so the tip is in pure mode II with no T-stress (sigma_xx
  on the ligament vanishes by that antisymmetry) and Eq. 31 applies as it stands. The measured
  crack leaves the tip shallower and steepens (the table's *crack direction* rows, the same
  measure on rings farther out): at dx = 2 mm -41 deg on the ring 6-12 mm, -53 deg on 20-30
  mm, -58 deg on 50-80 mm; at dx = 1 mm -52, -65 and -66 deg on 6-12, 20-30 and 30-50 mm. In
  LEFM the path would do the opposite under remote pure shear: leave at Eq. 31's angle, then
  turn towards -45 deg, normal to the remote principal tension. The path approaches Eq. 31 as
  dx shrinks, and the shallow start lies within a few horizons of the tip, where the damage
  field is smeared over delta; the ring of the table's kink angle (fixed before any run) lies
  mostly there. At m = 5 the mode II plate fails earlier (1.26 MPa at 1 mm), and when the run
  ends its crack has grown only about 8 mm, along the lattice diagonal (-45 deg): that kink
  angle is not a converged measurement.
- **Dynamic branching.** The paper does not say which s0 it used. With the fracture-energy s0
  (Eq. 13) a 20 mm edge notch needs about 5 MPa by LEFM, and nothing breaks by 1.4 MPa; with
  the strength s0 = ft / E the crack starts near 0.3 MPa and fragments. The case uses the
  strength s0; the first-damage stress is therefore not comparable with the paper's 1.08 MPa.
- **Resolution.** Every study records its dx. At the paper's dx = 1 mm a break-and-re-solve
  round of the static solver takes a few seconds on 2 cores (320k unknowns); the plates took 5
  to 22 min each at 1 mm (m = 3 and 5). `--dx` sets one spacing for a quicker look; the table
  says which dx each number has.
"""


def write_report(path: Path, records: list[Record], meta: dict, figures: list[Path]) -> None:
    lines = [
        "# perifrac verify: the paper's section 4",
        "",
        f"Mode: **{meta['mode']}** ({'coarse grids' if meta['mode'] == 'fast' else 'dx = 1 mm'}"
        f"), cases: {', '.join(meta['cases'])}; wall time {meta['wall_time_s']:.0f} s.",
        "Columns: ours; the paper's value; the independent reference and its source; our error "
        "against the reference (relative, or the difference for angles and positions), and "
        "against the paper.",
        "",
        "| case | quantity | dx (mm) | ours | paper | reference | source | error | vs paper "
        "| solver | wall (s) |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in records:
        if r.rel_error is not None and r.unit not in ("deg",):
            err = _pct(r.rel_error)
        elif r.abs_error is not None:
            err = _num(r.abs_error, r.unit) + ("" if r.unit == "1" else f" {r.unit}")
        else:
            err = "-"
        unit = "" if r.unit == "1" else f" {r.unit}"
        lines.append(
            f"| {r.case} | {r.quantity} | {r.dx * 1e3:g} | {_num(r.ours, r.unit)}{unit} | "
            f"{_num(r.paper, r.unit)} | {_num(r.reference, r.unit)} | {r.reference_source or '-'}"
            f" | {err} | {_pct(r.paper_error) if r.unit != 'deg' else '-'} | {r.solver} | "
            f"{r.wall_time_s:.1f} |"
        )
    lines += ["", WHY.format(anisotropy=_anisotropy(), **_fracture_energy()), "## Figures", ""]
    for fig in figures:
        lines += [f"![{fig.stem}](figures/{fig.name})", ""]
    write_atomic(path, "\n".join(lines))
