"""Numeric inputs, loads, impactors and gauges under hostile input (issue 33): every
refusal is one line with exit status 2 that names the real cause and writes nothing, a run
that diverges says so in one line, and a case that cannot move says so."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import yaml

from perifrac.case import from_mapping
from perifrac.cli import EXIT_BAD_INPUT, EXIT_RUN_FAILED, main
from perifrac.errors import DivergenceError
from perifrac.geometry.shapes import polygon_crossing
from perifrac.run import prepare
from perifrac.solvers.explicit import ExplicitDynamics
from perifrac.solvers.forcing import check_finite
from tests.conftest import end_loaded_plate, plate_case
from tests.robustness.conftest import EXPLICIT, notched_bar

#: the plate of plate_case: 40 x 20 mm at dx = 2 mm, top particles at y = 19 mm
TOP = 0.019


def _file(tmp_path, data, name: str = "case.yaml"):
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data))
    return path


def _cli(capsys, *args):
    rc = main([str(a) for a in args])
    return rc, capsys.readouterr().err.strip().splitlines()


def _refused(capsys, *args, key: str) -> str:
    """Run the CLI, assert one error line naming ``key`` and exit status 2; the line."""
    rc, err = _cli(capsys, *args)
    assert rc == EXIT_BAD_INPUT, err
    assert len(err) == 1, err
    assert err[0].startswith(f"perifrac: error: {key}"), err[0]
    return err[0]


def _run_refused(tmp_path, capsys, data, key: str) -> str:
    """``perifrac run`` of ``data`` refused in one line naming ``key``, with no run
    directory made."""
    out = tmp_path / "run"
    line = _refused(capsys, "run", _file(tmp_path, data), "--out", out, "--quiet", key=key)
    assert not out.exists()
    return line


# -- item 1: dx = 1e-300 makes a NaN estimate ---------------------------------------------


@pytest.mark.parametrize("command", ["validate", "info", "run"])
def test_a_tiny_dx_is_refused_by_the_size_guard_not_a_nan(tmp_path, capsys, command):
    # the explicit solver stores no matrix (0 bytes per entry): 0 x inf entries was NaN
    data = plate_case(discretization={"dx": 1e-300, "horizon_factor": 3})
    out = tmp_path / "run"
    args = [command, _file(tmp_path, data)] + (["--out", out] if command == "run" else [])
    line = _refused(capsys, *args, key="discretization.dx")
    assert "bond entries" in line
    assert not out.exists()


# -- item 2: --set indices in ASCII digits only ---------------------------------------------


@pytest.mark.parametrize("index", ["\u00b2", "\u0660", "1\u0661"])  # '²', Arabic-Indic 0 and 1
def test_a_non_ascii_index_is_refused(tmp_path, capsys, index):
    data = plate_case(probes=[{"name": "p", "point": [0.01, 0.01]}])
    path = _file(tmp_path, data)
    line = _refused(
        capsys, "validate", path, "--set", f"probes.{index}.point=[0.02,0.01]", key="--set"
    )
    assert "ASCII" in line and index in line


def test_an_ascii_index_still_works(tmp_path, capsys):
    data = plate_case(probes=[{"name": "p", "point": [0.01, 0.01]}])
    rc, err = _cli(
        capsys, "validate", _file(tmp_path, data), "--set", "probes[0].point=[0.02,0.01]"
    )
    assert rc == 0, err


# -- item 3: polygons far out ---------------------------------------------------------------


def test_a_polygon_of_1e200_is_refused_in_one_line(tmp_path, capsys):
    square = [[0.0, 0.0], [1e200, 0.0], [1e200, 1e200], [0.0, 1e200]]
    data = plate_case(geometry={"polygon": square})
    line = _refused(capsys, "validate", _file(tmp_path, data), key="discretization.dx")
    assert "bond entries" in line  # the body is too large, not an OverflowError


def test_polygon_crossing_is_scale_free():
    bowtie = np.array([[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]])
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    for scale in (1e-200, 1.0, 1e200):
        assert polygon_crossing(bowtie * scale) == polygon_crossing(bowtie) == (0, 2)
        assert polygon_crossing(square * scale) is None


# -- item 4: a kernel that vanishes at every bond -------------------------------------------


@pytest.mark.parametrize(
    "material",
    [{"calibration": "lattice"}, {"surface_correction": "energy"}, {}],
    ids=["lattice", "energy", "continuum"],
)
def test_quartic_kernel_at_horizon_factor_1_is_refused(tmp_path, capsys, material):
    # every bond of length dx sits at the horizon, where (1 - x^2)^2 = 0: the lattice
    # calibration divided by C11 = 0, the energy correction by a zero bulk energy, and the
    # continuum c0 ran a body without stiffness to `completed`
    data = plate_case(discretization={"dx": 0.002, "horizon_factor": 1})
    data["material"].update(material)
    line = _run_refused(tmp_path, capsys, data, key="discretization.horizon_factor")
    assert "quartic" in line and "larger horizon_factor" in line


def test_constant_kernel_at_horizon_factor_1_is_valid(tmp_path, capsys):
    data = plate_case(discretization={"dx": 0.002, "horizon_factor": 1})
    data["material"].update(kernel="constant", calibration="lattice")
    rc, err = _cli(capsys, "validate", _file(tmp_path, data))
    assert rc == 0, err


# -- item 5: the real cause of a non-finite model, and one-line divergence -----------------


@pytest.mark.parametrize(
    ("override", "key"),
    [
        ({"material__youngs_modulus": 1e308}, "material.youngs_modulus"),
        ({"geometry": {"size": [0.04, 0.02], "thickness": 1e-300}}, "geometry.thickness"),
    ],
)
@pytest.mark.parametrize("model", ["bond", "lps"])
def test_an_out_of_scale_input_is_named_not_solver_safety(tmp_path, capsys, override, key, model):
    data = plate_case(**override)
    if model == "lps":
        data["material"].pop("kernel")
        data["material"].update(model="lps", poissons_ratio=0.3)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        line = _run_refused(tmp_path, capsys, data, key=key)
    assert "plausible range" in line
    assert not [w for w in caught if issubclass(w.category, RuntimeWarning)]


def test_an_overflowing_force_is_refused_before_the_run(tmp_path, capsys):
    data = end_loaded_plate({"type": "explicit", "steps": 10})
    data["boundary_conditions"][1]["total"] = [1e305, 0.0]  # / (10 particles x 4e-6 m^3)
    line = _run_refused(tmp_path, capsys, data, key="boundary_conditions[1].total")
    assert "inf" in line


def test_a_divergence_is_one_line_without_runtime_warnings(tmp_path, capsys):
    data = notched_bar(EXPLICIT, dx=0.005, ux=1e200)  # overflows within a few steps
    data["solver"] = {"type": "explicit", "steps": 20}
    out = tmp_path / "run"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        rc, err = _cli(capsys, "run", _file(tmp_path, data), "--out", out, "--quiet")
    assert rc == EXIT_RUN_FAILED
    assert len(err) == 1 and "diverged at step" in err[0], err
    assert not [w for w in caught if issubclass(w.category, RuntimeWarning)]


# -- item 6: YAML tags that are not a case's ------------------------------------------------


@pytest.mark.parametrize(
    ("old", "new", "key"),
    [
        ("  size:\n  - 0.04\n  - 0.02\n", "  size: !!set {0.04, 0.02}\n", "geometry.size"),
        ("name: plate", "name: !!binary cGxhdGU=", "name"),
        ("name: plate", "name: 2001-01-01", "name"),  # an implicit !!timestamp
    ],
)
def test_yaml_set_binary_and_timestamp_are_refused(tmp_path, capsys, old, new, key):
    text = yaml.safe_dump(plate_case())
    assert old in text
    line = _refused(capsys, "validate", _file(tmp_path, text.replace(old, new)), key=key)
    assert "YAML tag" in line


# -- item 7: loads that cannot move anything ------------------------------------------------


@pytest.mark.parametrize(
    "load_factor",
    [
        {"type": "constant", "value": 0.0},
        {"type": "table", "points": [[0.0, 0.0], [1.0e-3, 0.0]]},
    ],
)
def test_a_load_factor_of_zero_throughout_is_warned(tmp_path, capsys, load_factor):
    data = end_loaded_plate({"type": "explicit", "steps": 10, "load_factor": load_factor})
    rc, err = _cli(capsys, "validate", _file(tmp_path, data))
    assert rc == 0
    assert [line for line in err if line.startswith("perifrac: warning: solver.load_factor")]


def test_a_zero_load_factor_with_an_unscaled_load_is_not_warned(tmp_path, capsys):
    data = end_loaded_plate(
        {"type": "explicit", "steps": 10, "load_factor": {"type": "constant", "value": 0.0}}
    )
    data["boundary_conditions"][1]["scale"] = "none"
    rc, err = _cli(capsys, "validate", _file(tmp_path, data))
    assert rc == 0 and not [line for line in err if "warning" in line], err


def test_a_force_on_a_clamped_set_is_refused(tmp_path, capsys):
    data = end_loaded_plate({"type": "explicit", "steps": 10})
    data["boundary_conditions"][1]["set"] = "clamp"  # ux and uy held there
    line = _run_refused(tmp_path, capsys, data, key="boundary_conditions[1].set")
    assert "supports take it all" in line


def test_a_force_along_a_free_axis_of_a_support_is_valid(tmp_path, capsys):
    data = end_loaded_plate({"type": "explicit", "steps": 10})
    data["boundary_conditions"][0] = {"type": "displacement", "set": "clamp", "ux": 0.0}
    data["boundary_conditions"][1] = {"type": "force", "set": "clamp", "total": [0.0, 1.0e3]}
    rc, err = _cli(capsys, "validate", _file(tmp_path, data))
    assert rc == 0, err


# -- item 8: impactors ----------------------------------------------------------------------


def _impacted(**impactor) -> dict:
    """The plate under a circle of 5 mm radius starting 1.5 mm above its top particles."""
    data = plate_case(solver={"type": "explicit", "steps": 20})
    ball = {"name": "ball", "shape": "circle", "center": [0.02, TOP + 0.0065], "radius": 0.005}
    data["impactors"] = [{**ball, "velocity": [0.0, -5.0], **impactor}]
    return data


@pytest.mark.parametrize(
    ("impactor", "key", "words"),
    [
        ({"velocity": [0.0, -1.0e9]}, "impactors[0].velocity", "solver.dt at most"),
        ({"mass": 1e-300}, "impactors[0].mass", "one particle"),
        ({"center": [0.02, 0.01]}, "impactors[0].center", "deep in the body"),
    ],
    ids=["tunnels", "featherweight", "inside"],
)
def test_an_implausible_impactor_is_refused(tmp_path, capsys, impactor, key, words):
    line = _run_refused(tmp_path, capsys, _impacted(**impactor), key=key)
    assert words in line and "ball" in line


def test_a_touching_impactor_is_valid(tmp_path, capsys):
    # the circle touches the top particle below its centre, to round-off
    rc, err = _cli(capsys, "validate", _file(tmp_path, _impacted(center=[0.021, TOP + 0.005])))
    assert rc == 0, err


@pytest.mark.parametrize("where", ["flung", "nan"])
def test_a_runaway_free_impactor_stops_the_run(where):
    model, dt = prepare(from_mapping(_impacted(mass=0.5)))
    state = ExplicitDynamics.init(model, dt)
    state.step = 10
    # 1e6 m: the 1e-300 kg impactor of the report flew to 1e291 m; the bound here is
    # RUNAWAY_FACTOR (5 m/s x 10 steps x dt + the plate's diagonal), under half a metre
    state.impactors[0, 1] = np.nan if where == "nan" else 1.0e6
    with pytest.raises(DivergenceError, match="impactor 'ball'"):
        check_finite(model, state)


# -- item 9: gauges whose columns collide ---------------------------------------------------


def test_gauges_writing_the_same_column_are_refused(tmp_path, capsys):
    data = plate_case(sets={"left": {"boundary": "left"}})
    data["gauges"] = [
        {"name": "f", "type": "force", "set": "left"},  # writes gauge:f_x and gauge:f_y
        {"name": "f_x", "type": "distance", "points": [[0.001, 0.001], [0.039, 0.001]]},
    ]
    line = _refused(capsys, "validate", _file(tmp_path, data), key="gauges[1].name")
    assert "'gauge:f_x'" in line and "gauges[0] ('f'" in line
