"""``verify --reuse`` reads back a run's final state, bond states included (issue 19, item 10:
it returned the initial bond states, against its own summary)."""

from pathlib import Path

import numpy as np
import pytest

from perifrac.solvers.forcing import count_broken
from perifrac.verify.context import Context, load_state, read_frames


@pytest.fixture(scope="module")
def plate(tmp_path_factory):
    """The mode I plate on a 20 x 20 grid (dx = 20 mm, about 2 s), run to its critical load;
    no post-failure dynamics, so its last frame is its final state."""
    out = tmp_path_factory.mktemp("verify")
    ctx = Context(out, fast=True)
    case = ctx.case("mode1_plate", {"discretization.dx": 0.02, "solver.post_failure": None})
    fresh, _ = ctx.run(case, "plate")
    return out, case, fresh


def test_reuse_returns_the_final_state_of_the_run(plate):
    out, case, fresh = plate
    reused, _ = Context(out, fast=True, reuse=True).run(case, "plate")
    assert reused.summary == fresh.summary
    assert reused.summary["broken_bonds"] > 0  # the plate cracked: the check has teeth
    # the state agrees with its summary: as many broken bonds, bit for bit the same arrays
    assert count_broken(reused.model, reused.state) == reused.summary["broken_bonds"]
    np.testing.assert_array_equal(reused.state.bond_state, fresh.state.bond_state)
    np.testing.assert_array_equal(reused.state.u, fresh.state.u)
    assert (reused.state.step, reused.state.load_factor) == (
        fresh.state.step,
        fresh.state.load_factor,
    )
    # and with the run's own last VTK frame
    last = read_frames(Path(reused.out_dir))[-1][2]
    np.testing.assert_allclose(last["displacement"][:, :2], reused.state.u, rtol=0, atol=1e-15)


def test_a_saved_state_is_read_back_for_its_own_case_only(plate):
    out, case, fresh = plate
    saved = Context(out, fast=True).states / "plate.npz"
    own = load_state(saved, case, fresh.model)
    np.testing.assert_array_equal(own.bond_state, fresh.state.bond_state)
    # another case with the same particles (the post-failure run left on) gets nothing back
    other = Context(out, fast=True).case("mode1_plate", {"discretization.dx": 0.02})
    assert load_state(saved, other, fresh.model) is None
