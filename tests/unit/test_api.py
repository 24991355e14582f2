"""What run_case returns to a Python caller, with and without a run directory."""

import csv

import meshio
import numpy as np

from perifrac.case import from_mapping
from perifrac.run import run_case
from tests.robustness.conftest import DAMPED, notched_bar


def test_run_result_carries_damage_and_history_without_out_dir(tmp_path):
    """With out_dir=None the result holds the damage and history arrays that a run directory
    would hold in its last VTK frame and history.csv."""
    data = notched_bar(DAMPED, dx=0.004)  # 125 particles: a fast case that breaks bonds
    bare = run_case(from_mapping(data), None)
    out = tmp_path / "bar"
    written = run_case(from_mapping(data), out)

    assert bare.out_dir is None
    n = bare.model.n
    assert bare.damage.shape == (n,)
    assert bare.damage.max() > 0.0  # the notched bar breaks bonds: damage is not all zeros
    frames = sorted((out / "vtk").glob("frame_*.vtu"))
    np.testing.assert_array_equal(bare.damage, meshio.read(frames[-1]).point_data["damage"])
    np.testing.assert_array_equal(bare.damage, written.damage)

    with open(out / "history.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert list(bare.history) == list(rows[0])
    for key, column in bare.history.items():
        assert column.shape == (len(rows),), key
        np.testing.assert_array_equal(column, [float(r[key]) for r in rows], err_msg=key)
        np.testing.assert_array_equal(column, written.history[key], err_msg=key)
