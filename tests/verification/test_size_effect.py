"""The size effect of notched concrete beams under the static path (issue 30).

Geometrically similar three-point-bend beams, depth D = 0.1, 0.2, 0.4 and 0.8 m, span
S = 4 D, notch a0 = D / 2, thickness 0.05 m, Petersson's concrete (E = 30 GPa, ft = 3.33 MPa,
G0 = 124 J/m^2; examples/petersson_beam.yaml), bilinear softening bonds at one lattice
(dx = 10 mm, the same material for every size), each followed on its CMOD through the peak.
The nominal strength sigma_N = 1.5 P S / (t D^2) of each is set beside

- the cohesive reference (perifrac.reference.cohesive, Hillerborg's crack on the symmetry
  plane, P2, h = D / 128) run with the traction-separation curve these bonds carry across a
  plane, from its peak on;
- the LEFM limit of the SENB formula (perifrac.reference.closed_forms.senb_critical_load,
  K_Ic = sqrt(E G0), plane stress),

and fitted by Bazant's size-effect law sigma_N = B ft / sqrt(1 + D / D0) (Bazant and Planas,
Fracture and Size Effect in Concrete and Other Quasibrittle Materials, 1998, eq. 1.4.10).

``python -m tests.verification.test_size_effect`` prints the table of docs/verification.md.
"""

from __future__ import annotations

import numpy as np
import pytest

from perifrac.case import from_mapping

#: the beams' depths, m (issue 30)
DEPTHS = (0.1, 0.2, 0.4, 0.8)
#: Petersson (1981), as examples/petersson_beam.yaml
E, FT, G0, NU, THICKNESS = 30.0e9, 3.33e6, 124.0, 0.2, 0.05
DX = 0.01  # the Petersson example's lattice
HORIZON_FACTOR = 3


def beam_case(depth: float, dx: float = DX) -> dict:
    """The notched beam of depth ``depth`` as a case mapping (examples/petersson_beam.yaml
    scaled: S = 4 D, a0 = D / 2), under CMOD control up to the load's fall to 0.7 of its
    peak."""
    span = 4.0 * depth
    mid = 0.5 * span
    control = {
        "type": "gauge",
        "gauge": "cmod",
        "increment": 5.0e-5 * depth,  # 10 um at D = 0.2 m, as the Petersson example
        "max": 2.5e-3 * depth,
        "load_fraction": 0.7,
    }
    return {
        "name": f"size_effect_{depth:g}",
        "dimension": "plane_stress",
        "geometry": {
            "size": [span, depth],
            "thickness": THICKNESS,
            "cracks": [{"points": [[mid, 0.0], [mid, 0.5 * depth]]}],
        },
        "discretization": {"dx": dx, "horizon_factor": HORIZON_FACTOR},
        "material": {
            "youngs_modulus": E,
            "density": 2400.0,
            "kernel": "quartic",
            "partial_volume": "paper-current",
            "fracture_energy": G0,
            "tensile_strength": FT,
            "damage": {"law": "bilinear"},
            "no_fail": ["left", "right"],
        },
        "sets": {
            "load": {
                "box": {"lower": [mid - 1.5 * dx, depth - dx], "upper": [mid + 1.5 * dx, depth]}
            },
            "left": {"box": {"lower": [0.0, 0.0], "upper": [dx, dx]}},
            "right": {"box": {"lower": [span - dx, 0.0], "upper": [span, dx]}},
        },
        "gauges": [
            {
                "name": "cmod",
                "type": "distance",
                "points": [[mid - 0.5 * dx, 0.5 * dx], [mid + 0.5 * dx, 0.5 * dx]],
            }
        ],  # fmt: skip
        "boundary_conditions": [
            {"type": "displacement", "set": "left", "ux": 0.0, "uy": 0.0, "scale": "none"},
            {"type": "displacement", "set": "right", "uy": 0.0, "scale": "none"},
            {"type": "displacement", "set": "load", "uy": -1.0e-3},
        ],
        "solver": {"type": "static", "control": control},
        "output": {"vtk": False, "plots": False},
    }


def nominal_strength(load: float, depth: float) -> float:
    """sigma_N = 1.5 P S / (t D^2), Pa (S = 4 D)."""
    return 1.5 * load * 4.0 * depth / (THICKNESS * depth * depth)


def bazant_fit(depths, strengths) -> tuple[float, float]:
    """(B ft, D0) of sigma_N = B ft / sqrt(1 + D / D0) by least squares on its linear form
    (ft / sigma_N)^2 = (1 + D / D0) / B^2 (Bazant and Planas 1998, section 1.4)."""
    y = 1.0 / np.asarray(strengths, dtype=float) ** 2
    slope, intercept = np.polyfit(np.asarray(depths, dtype=float), y, 1)
    return 1.0 / np.sqrt(intercept), intercept / slope


def measure(depth: float) -> dict:
    """The PD path of the beam of depth ``depth``, its cohesive reference and its LEFM load."""
    from perifrac.material.softening import family, traction_separation
    from perifrac.reference.closed_forms import senb_critical_load
    from perifrac.reference.cohesive import NotchedBeam, cohesive_beam
    from perifrac.run import run_case

    result = run_case(from_mapping(beam_case(depth)), None)
    cmod = result.history["gauge:cmod"]
    load = -result.history["reaction_load_y"]  # pushed down: the reaction is negative
    mat = result.model.material
    law = mat.damage
    w = np.linspace(0.0, 1.1 * law.critical * HORIZON_FACTOR**2 * DX, 4001)
    t = traction_separation(mat, family(mat, 2, HORIZON_FACTOR), law, HORIZON_FACTOR, w)
    k = int(np.argmax(t))
    beam = NotchedBeam(span=4.0 * depth, depth=depth, thickness=THICKNESS, notch=0.5 * depth,
                       youngs_modulus=E, poissons_ratio=NU)  # fmt: skip
    ref = cohesive_beam(beam, (w[k:] - w[k], t[k:]), h=depth / 128, cmods=cmod[1:])
    lefm = senb_critical_load(E, G0, depth, 4.0 * depth, 0.5 * depth, THICKNESS)
    return {
        "depth": depth,
        "peak": float(load.max()),
        "reference": ref.peak_load,
        "lefm": lefm,
        "stop": result.state.extra.get("stop_reason"),
        "steps": int(result.state.extra["path"]["steps"]),
        "wall": float(result.summary["wall_time_s"]),
    }


#: the sizes the slow test runs (about 2 minutes on 2 cores); D = 0.8 m takes 15-30 minutes
#: (25.6k particles, 99 steps) and is run by ``main`` for docs/verification.md only
TESTED = DEPTHS[:3]


@pytest.mark.slow
def test_the_size_effect_series_follows_its_cohesive_reference():
    """Each beam's peak within 5 % of its cohesive reference (the issue's bound; measured
    -4.0, -3.1 and -0.6 % at D = 0.1, 0.2 and 0.4 m, and +1.9 % at 0.8 m by ``main``), each
    path past its peak; sigma_N falls with D, below the LEFM limit and towards it (its
    ratio to it rises: 0.42, 0.52, 0.62); the Bazant fit has a positive D0."""
    rows = [measure(d) for d in TESTED]
    for row in rows:
        assert row["stop"] is not None and "fell below" in row["stop"], row  # past the peak
        assert row["peak"] == pytest.approx(row["reference"], rel=0.05), row
    sigma = [nominal_strength(r["peak"], r["depth"]) for r in rows]
    lefm = [nominal_strength(r["lefm"], r["depth"]) for r in rows]
    assert np.all(np.diff(sigma) < 0.0)  # the size effect
    ratio = np.array(sigma) / np.array(lefm)
    assert np.all(ratio < 1.0) and np.all(np.diff(ratio) > 0.0)  # towards LEFM from below
    _, d0 = bazant_fit(TESTED, sigma)
    assert 0.0 < d0


def main() -> None:  # pragma: no cover - the docs' table
    rows = []
    for d in DEPTHS:
        rows.append(measure(d))
        print(rows[-1], flush=True)
    sigma = [nominal_strength(r["peak"], r["depth"]) for r in rows]
    bft, d0 = bazant_fit(DEPTHS, sigma)
    print(
        "| D (m) | P PD (N) | P cohesive (N) | PD / cohesive | sigma_N PD (MPa) | "
        "sigma_N cohesive | sigma_N LEFM | Bazant fit | D / D0 | steps | wall (s) |"
    )
    for r, s in zip(rows, sigma, strict=True):
        sr = nominal_strength(r["reference"], r["depth"])
        sl = nominal_strength(r["lefm"], r["depth"])
        fit = bft / np.sqrt(1.0 + r["depth"] / d0)
        print(
            f"| {r['depth']:g} | {r['peak']:.1f} | {r['reference']:.1f} | "
            f"{r['peak'] / r['reference'] - 1:+.1%} | {s / 1e6:.3f} | {sr / 1e6:.3f} | "
            f"{sl / 1e6:.3f} | {fit / 1e6:.3f} | {r['depth'] / d0:.2f} | {r['steps']} | "
            f"{r['wall']:.0f} |"
        )
    print(
        f"Bazant fit: B ft = {bft / 1e6:.3f} MPa (B = {bft / FT:.3f}), D0 = {d0:.3f} m; "
        f"stops: {[r['stop'] for r in rows]}"
    )


if __name__ == "__main__":  # pragma: no cover
    main()
