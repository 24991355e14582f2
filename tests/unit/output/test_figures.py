"""Every figure a run and verify draw, rendered on small cases: the files exist at a size a
slide can use, every field axis carries a unit, and no title, label or legend shows a raw
float of more than 4 significant digits or an issue number (issue 21)."""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

from perifrac.case import from_mapping
from perifrac.output import overlay, style
from perifrac.output.plots import deformation_factor
from perifrac.run import run_case
from perifrac.verify import figures
from tests.conftest import plate_case
from tests.figure_checks import check, recording, significant_digits

ROOT = Path(__file__).resolve().parents[3]


def test_significant_digits():
    assert significant_digits("1090000.0") == 8
    assert significant_digits("2000") == 1
    assert significant_digits("0.0125") == 3
    assert significant_digits("23.76") == 4
    assert significant_digits("1.09e+06") == 3


@pytest.fixture
def rendered(monkeypatch):
    """Every figure saved through :func:`perifrac.output.style.save`, by file name."""
    seen = {}
    monkeypatch.setattr(style, "save", recording(seen))
    return seen


def _notched_plate() -> dict:
    """A 40 x 20 mm plate at dx = 2 mm: a notch, a hole, a clamped left edge and a tip force."""
    data = plate_case(solver={"type": "static", "increments": 2})
    data["name"] = "notched_plate"
    data["geometry"]["cracks"] = [{"points": [[0.02, 0.0], [0.02, 0.006]]}]
    data["geometry"]["holes"] = [{"center": [0.03, 0.01], "radius": 0.003}]
    data["sets"] = {"left": {"boundary": "left"}, "tip": {"boundary": "right"}}
    data["boundary_conditions"] = [
        {"type": "displacement", "set": "left", "ux": 0.0, "uy": 0.0, "scale": "none"},
        {"type": "force", "set": "tip", "total": [0.0, -1.0e3]},
    ]
    data["probes"] = [{"name": "tip", "point": [0.04, 0.01]}]
    data["output"] = {"vtk": False, "plots": True}
    return data


def test_a_2d_run_draws_its_figures(tmp_path, rendered):
    run_case(from_mapping(_notched_plate()), tmp_path / "run")
    check(rendered, ["damage.png", "displacement.png", "load_curve.png"])
    _, texts, _ = rendered["displacement.png"]
    assert any("deformed shape x" in t for t in texts)
    assert any("notched_plate, dx = 2 mm, m = 3" in t for t in texts)


def test_a_region_body_is_outlined_by_its_boundary():
    # the L of 40 x 40 mm less its 20 x 20 mm notch, as a difference of boxes
    notch = {"box": {"lower": [0.02, 0.02], "upper": [0.04, 0.04]}}
    region = {"difference": [{"box": {"lower": [0, 0], "upper": [0.04, 0.04]}}, notch]}
    scene = overlay.scene(from_mapping(plate_case(geometry={"region": region})))
    length = np.linalg.norm(scene.outline[:, 1] - scene.outline[:, 0], axis=1).sum()
    assert length == pytest.approx(0.16)  # the L's perimeter, not the two squares' 0.24 m
    assert scene.upper.tolist() == [0.04, 0.04]
    assert overlay.scene(from_mapping(plate_case())).outline is None  # the size box


def test_a_3d_run_draws_labelled_slices_and_a_damage_scatter(tmp_path, rendered):
    data = plate_case("3d", solver={"type": "explicit", "steps": 20})
    data["sets"] = {"left": {"boundary": "left"}, "right": {"boundary": "right"}}
    data["boundary_conditions"] = [
        {"type": "displacement", "set": "left", "ux": 0.0, "uy": 0.0, "uz": 0.0, "scale": "none"},
        # a pull that breaks the bonds by the right end within the 20 steps
        {"type": "displacement", "set": "right", "ux": 1.0e-4, "scale": "none"},
    ]
    data["material"]["critical_stretch"] = {"source": "strength"}
    data["output"] = {"vtk": False, "plots": True}
    run_case(from_mapping(data), tmp_path / "run")
    check(rendered, ["damage.png", "displacement.png"])
    _, texts, labels = rendered["damage.png"]
    assert "xy-plane at z = 8 mm" in texts and "xz-plane at y = 10 mm" in texts
    assert ["x (mm)", "y (mm)", "z (mm)"] in labels  # the 3D scatter
    assert any(t.startswith("damaged particles") for t in texts)


def test_verify_figures_render_in_the_papers_layouts(tmp_path, rendered):
    case = from_mapping(_notched_plate())
    scene = overlay.scene(case)
    x, y = np.meshgrid(np.arange(0.001, 0.04, 0.002), np.arange(0.001, 0.02, 0.002))
    pts = np.column_stack([x.ravel(), y.ravel()])
    u = 1.0e-6 * pts / 0.04
    figures.contour_pairs(
        tmp_path / "pairs.png",
        pts,
        {"ux (m)": (u[:, 0], 1.01 * u[:, 0]), "uy (m)": (u[:, 1], u[:, 1])},
        "pairs",
        scene=scene,
        paper={"ux (m)": f"max ux = {style.si(1.0e-6, 'm')}"},
    )
    damage = np.clip((pts[:, 0] - 0.02) * 50.0, 0.0, 1.0) * (np.abs(pts[:, 1] - 0.01) < 0.003)
    maps = [(f"{k} us after sigma = 1.09 MPa", damage * k / 5) for k in range(1, 6)]
    figures.damage_maps(tmp_path / "maps.png", pts, maps, "five stages", scene=scene)
    figures.curves(
        tmp_path / "curves.png",
        [("PD", np.arange(3.0), np.arange(3.0), "o-")],
        "tip load F (kN)",
        "tip deflection -uy (um)",
        "curves",
        paper=[("paper's PD at F = 1 kN", 1.0, 23.76), ("paper: runs at 0.7 MPa", None, 0.7)],
    )
    check(rendered, ["pairs.png", "maps.png"], ["curves.png"])
    _, _, labels = rendered["maps.png"]
    assert len(labels) == 5  # five panels, no blank ones (a 2 x 3 grid hides the sixth)


def test_auto_deformation_scale_is_a_round_magnification():
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.2]])
    u = np.array([[0.0, 0.0], [0.0, -2.4e-5], [0.0, -2.4e-5]])
    assert deformation_factor(pts, u, "auto") == 2000.0  # 0.1 m / 2.4e-5 m = 4167 -> 2000
    assert deformation_factor(pts, u, 50.0) == 50.0
    assert deformation_factor(pts, 0.0 * u, "auto") == 1.0
    assert deformation_factor(pts, 1.0e4 * u, "auto") == 1.0  # 0.24 m: true to scale


def test_the_grid_fits_the_panel_count():
    assert style.panel_grid(5, 1.0) == (2, 3)  # the mode II plate's five stages
    assert style.panel_grid(4, 0.2) == (4, 1)  # the cantilever's stages, one per row
    assert style.panel_grid(1, 0.5) == (1, 1)


def test_si_labels():
    assert style.si(1090000.0, "Pa") == "1.09 MPa"
    assert style.si(-2.376e-5, "m") == "-23.8 um"
    assert style.si(10.9e3, "N") == "10.9 kN"
    assert style.si(None, "N") == "n/a"
    assert style.axis_unit(np.array([0.0, 2.4e-5]), "m") == (1.0e6, "um")


def test_no_figure_call_in_verify_names_an_issue():
    """The strings that reach a figure (titles, legends) in verify's studies."""
    calls = {"curves", "damage_maps", "contour_pairs"}
    offenders = []
    for path in sorted((ROOT / "src" / "perifrac" / "verify" / "studies").glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call) and getattr(node.func, "id", None) in calls:
                for sub in ast.walk(node):
                    if isinstance(sub, ast.Constant) and isinstance(sub.value, str):
                        if "issue" in sub.value.lower():
                            offenders.append(f"{path.name}: {sub.value}")
    assert not offenders
