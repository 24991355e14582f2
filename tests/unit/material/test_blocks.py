"""Material blocks (perifrac.material.blocks): per-block and interface constants, no-fail
blocks, the per-entry critical stretch's force against the bond-based one, and the errors."""

import dataclasses

import meshio
import numpy as np
import pytest
import yaml

from perifrac.bonds.arrays import BROKEN, UNBREAKABLE
from perifrac.build import build_model
from perifrac.case import from_mapping
from perifrac.cli import main
from perifrac.damage.critical_stretch import CriticalStretch
from perifrac.errors import CaseError
from perifrac.kernels.forces import break_bonds
from perifrac.material.blocks import interface_constants
from perifrac.material.bond_based import BondBased
from perifrac.solvers.forcing import evaluate_force
from tests.conftest import PAPER_MATERIAL, plate_case

E, FT = PAPER_MATERIAL["youngs_modulus"], 1.6e6  # the paper's concrete (section 4)
# the plate's right half, x >= 20 mm: 10 of its 20 columns at dx = 2 mm
RIGHT = {"box": {"lower": [0.02, 0.0], "upper": [0.04, 0.02]}}


def two_blocks(block: dict | None = None, interface: dict | None = None, **extra) -> dict:
    """The conftest plate, s0 = ft / E, with a block ``right`` of the keys ``block`` on its
    right half."""
    material = dict(PAPER_MATERIAL, kernel="quartic", tensile_strength=FT,
                    critical_stretch={"source": "strength"})  # fmt: skip
    data = plate_case(material=material, sets={"right": RIGHT})
    data["blocks"] = [dict({"name": "right", "set": "right"}, **(block or {}))]
    if interface is not None:
        data["interface"] = interface
    data.update(extra)
    return data


def _model(data):
    return build_model(from_mapping(data))


def _ends(model):
    rows = model.bonds.rows()
    ids = model.blocks.ids
    return ids[rows], ids[model.bonds.indices]


def test_interface_rules_by_hand():
    ca, cb = np.array([1.0, 4.0]), np.array([3.0, 1.0])
    sa, sb = np.array([2.0, 1.0]), np.array([1.0, np.inf])
    # weaker: the end of the smaller c s0 (1 * 2 < 3 * 1; 4 * 1 < 1 * inf)
    cv, s0 = interface_constants("weaker", (ca, cb), (sa, sb))
    assert cv.tolist() == [1.0, 4.0] and s0.tolist() == [2.0, 1.0]
    # mean: springs in series, 2 c_a c_b / (c_a + c_b), and the mean s0
    cv, s0 = interface_constants("mean", (ca, cb), (sa, sb))
    assert cv.tolist() == [1.5, 1.6] and s0.tolist() == [1.5, np.inf]
    cv, s0 = interface_constants("given", (ca, cb), (sa, sb), np.array([0.5, 0.5]))
    assert cv.tolist() == [1.5, 1.6] and s0.tolist() == [0.5, 0.5]
    # a kernel that vanishes at the horizon: 0 in both blocks is 0 in series
    assert interface_constants("mean", (np.zeros(1), np.zeros(1)), (sa[:1], sb[:1]))[0][0] == 0.0


def test_a_block_scales_its_bonds_and_the_interface_is_in_series():
    base = _model(plate_case())
    # s0 = ft / E: twice E and twice ft keep the body's s0
    stiff = {"youngs_modulus": 2 * E, "tensile_strength": 2 * FT}
    model = _model(two_blocks({"material": stiff}, {"rule": "mean"}))
    a, b = _ends(model)
    live = base.bonds.cv > 0.0  # the quartic kernel is 0 on the bonds of length delta
    assert np.all(model.bonds.cv[~live] == 0.0)
    a, b = a[live], b[live]
    ratio = model.bonds.cv[live] / base.bonds.cv[live]  # the same lattice and bonds
    np.testing.assert_allclose(ratio[(a == 0) & (b == 0)], 1.0, rtol=1e-14)
    np.testing.assert_allclose(ratio[(a == 1) & (b == 1)], 2.0, rtol=1e-14)
    # c0 is proportional to E: the series of E and 2E is 4/3 E
    np.testing.assert_allclose(ratio[a != b], 4.0 / 3.0, rtol=1e-14)
    # only the stiffness differs: one s0, the bond-based params and kernel
    assert type(model.material) is BondBased and model.material.damage.s0 == FT / E
    assert model.blocks.names == ("(none)", "right")
    assert np.bincount(model.blocks.ids).tolist() == [100, 100]


def test_blocks_of_different_s0_carry_it_per_entry():
    block = {"material": {"tensile_strength": 2 * FT}}
    model = _model(two_blocks(block, {"rule": "mean"}))
    assert model.material.damage.per_entry
    s0 = model.material.damage.s0
    a, b = _ends(model)
    assert np.all(s0[(a == 0) & (b == 0)] == FT / E)
    assert np.all(s0[(a == 1) & (b == 1)] == 2 * FT / E)
    assert np.allclose(s0[a != b], 1.5 * FT / E, rtol=1e-15)
    assert model.material.critical_stretch == FT / E  # the smallest, for the increment bounds
    weaker = _model(two_blocks(block, {"rule": "weaker"}))
    assert np.all(weaker.material.damage.s0[a != b] == FT / E)
    # given: its own ft, s0 = ft / E with E the series modulus (here E: both blocks' E)
    given = _model(two_blocks(block, {"rule": "given", "tensile_strength": 0.5 * FT}))
    assert np.allclose(given.material.damage.s0[a != b], 0.5 * FT / E, rtol=1e-15)


def test_the_per_entry_force_is_the_bond_based_one():
    """With every entry's s0 the body's, s0 per entry gives the one-s0 force bit for bit."""
    model = _model(plate_case(material=dict(PAPER_MATERIAL, kernel="quartic")))
    mat = model.material
    entry = np.full(model.bonds.n_entries, mat.critical_stretch)
    blocks = dataclasses.replace(mat, damage=CriticalStretch(entry, mat.critical_stretch))
    rng = np.random.default_rng(4)
    u = 1e-4 * model.lattice.dx * rng.standard_normal((model.n, model.dim))
    f_bond = evaluate_force(model, u, model.bonds.state0)
    model.material = blocks
    f_block = evaluate_force(model, u, model.bonds.state0)
    assert np.array_equal(f_bond, f_block)
    assert np.abs(f_bond).max() > 0.0


@pytest.mark.parametrize("rule", ["weaker", "mean"])
def test_bonds_break_at_their_own_s0(rule):
    """A uniform stretch between the two blocks' s0 breaks the bonds of the weak block only,
    and the interface bonds where their s0 is below it; forces still sum to zero."""
    model = _model(two_blocks({"material": {"tensile_strength": 2 * FT}}, {"rule": rule}))
    s0 = model.material.damage.s0
    strain = 1.2 * FT / E  # between s0 = ft / E and 1.5 ft / E
    u = strain * model.lattice.points  # every bond stretched by the same s
    state = model.bonds.state0.copy()
    f = evaluate_force(model, u, state)
    assert np.all(np.abs(f.sum(axis=0)) <= 1e-12 * np.abs(f).sum(axis=0))
    nbroke = np.zeros(model.n, dtype=np.int64)
    break_bonds(model.lattice.points, u, model.bonds.arrays, state, model.material.law({}),
                nbroke, model.workspace())  # fmt: skip
    assert np.array_equal(state == BROKEN, s0 <= strain * (1 + 1e-12))
    a, b = _ends(model)
    assert np.all(state[(a == 0) & (b == 0)] == BROKEN)
    assert not np.any(state[(a == 1) & (b == 1)] == BROKEN)


def test_an_unbreakable_block_makes_its_bonds_so():
    model = _model(two_blocks({"breakable": False}))
    a, b = _ends(model)
    touches = (a == 1) | (b == 1)
    assert np.all(model.bonds.state0[touches] == UNBREAKABLE)
    assert not np.any(model.bonds.state0[~touches] == UNBREAKABLE)
    assert type(model.material) is BondBased  # one s0 among the breakable bonds


@pytest.mark.parametrize(
    ("change", "key", "says"),
    [
        ({"blocks": [{"name": "r", "set": "nowhere"}]}, "blocks[0].set", "must name a set"),
        ({"blocks": [{"name": "r", "set": "right"}, {"name": "s", "set": "all"}]},
         "blocks[1].set", "blocks must be disjoint"),
        ({"blocks": [{"name": "r", "set": "right"}, {"name": "r", "set": "all"}]},
         "blocks[1].name", "must be unique"),
        ({"blocks": [{"name": "r", "set": "right", "material": {"youngs_modulo": 1e9}}]},
         "blocks[0].material.youngs_modulo", "unknown key; did you mean 'youngs_modulus'"),
        ({"blocks": [{"name": "r", "set": "right", "material": {"density": 3000.0}}]},
         "blocks[0].material", "density cannot differ per block"),
        ({"blocks": [{"name": "r", "set": "right", "material": {"kernel": "cubic"}}]},
         "blocks[0].material", "must be one of"),
        ({"blocks": [{"name": "r", "set": "right"}], "interface": {"rule": "given"}},
         "interface", "rule 'given' needs"),
        ({"blocks": [], "interface": {"rule": "mean"}}, "interface", "is for blocks"),
    ],
)  # fmt: skip
def test_bad_blocks_are_one_line_errors(change, key, says):
    data = dict(two_blocks(), **change)
    with pytest.raises(CaseError) as err:
        _model(data)
    text = str(err.value)
    assert text.startswith(key + ":") and says in text and "\n" not in text


def test_blocks_need_the_bond_based_model():
    data = two_blocks()
    data["material"] = dict(data["material"], model="lps", poissons_ratio=0.25)
    with pytest.raises(CaseError, match=r"^blocks: .*material.model: bond"):
        _model(data)


def _write(tmp_path, data) -> str:
    path = tmp_path / "blocks.yaml"
    path.write_text(yaml.safe_dump(data))
    return str(path)


def test_frames_carry_the_block_id_and_info_reports_the_blocks(tmp_path, capsys):
    data = two_blocks({"material": {"youngs_modulus": 2 * E}, "breakable": False})
    data["output"] = {"vtk": True, "vtk_frames": 1, "plots": False}
    path = _write(tmp_path, data)
    assert main(["run", path, "--out", str(tmp_path / "run"), "--quiet"]) == 0
    frame = meshio.read(sorted((tmp_path / "run" / "vtk").glob("*.vtu"))[-1])
    block = frame.point_data["block"]
    x = frame.points[:, 0]
    assert np.all(block[x > 0.02] == 1) and np.all(block[x < 0.02] == 0)  # RIGHT's columns
    capsys.readouterr()
    assert main(["info", path]) == 0
    out = capsys.readouterr().out
    # the plate's 20 x 10 particles, half in each block; m = 3 at dx = 2 mm
    assert "blocks         1 (interface: weaker, " in out
    assert "(none)  100 particles, " in out
    assert "right   100 particles, " in out and "unbreakable" in out


def test_a_bad_block_exits_2_with_one_line(tmp_path, capsys):
    data = two_blocks()
    data["blocks"][0]["set"] = "nowhere"
    assert main(["validate", _write(tmp_path, data)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "blocks[0].set: got 'nowhere'; must name a set" in err


def test_blocks_on_a_point_file_take_its_block_column_and_each_volume(tmp_path):
    """The plate's lattice written as a point file whose block column marks the right half: a
    block on the file's set ``block_1`` doubles E on the bonds inside it, in series across the
    interface (``mean``), as on the lattice; the volumes and partial volumes are the file's
    (cv = c V_j V_ij / V_j), so the ratio to the one-material body is what is compared."""
    pv = {"material__partial_volume": "paper-reference"}  # paper-current is for lattices
    lattice = _model(plate_case())
    dx, t = 0.002, 1.0  # plate_case's spacing and thickness
    pts = lattice.lattice.points
    right = pts[:, 0] > 0.02  # RIGHT's columns
    rows = "\n".join(
        f"{x!r} {y!r} {dx * dx * t!r} {int(r)}"
        for (x, y), r in zip(pts.tolist(), right, strict=True)
    )
    path = tmp_path / "p.txt"
    path.write_text(rows + "\n")
    one = _model(plate_case(geometry={"points": str(path)}, **pv))
    data = plate_case(geometry={"points": str(path)}, **pv)
    data["blocks"] = [{"name": "stiff", "set": "block_1", "material": {"youngs_modulus": 2 * E}}]
    data["interface"] = {"rule": "mean"}
    two = _model(data)
    a, b = two.blocks.ids[two.bonds.rows()], two.blocks.ids[two.bonds.indices]
    np.testing.assert_array_equal(two.blocks.ids, right.astype(two.blocks.ids.dtype))
    acting = one.bonds.cv > 0.0  # not the entries the partial volume leaves out
    a, b = a[acting], b[acting]
    ratio = two.bonds.cv[acting] / one.bonds.cv[acting]
    assert np.all(two.bonds.cv[~acting] == 0.0)
    np.testing.assert_allclose(ratio[(a == 1) & (b == 1)], 2.0, rtol=1e-14)
    np.testing.assert_allclose(ratio[(a == 0) & (b == 0)], 1.0, rtol=1e-14)
    # two half-bonds in series, 2 c_a c_b / (c_a + c_b) = 2 * 1 * 2 / 3 of the one-material c
    np.testing.assert_allclose(ratio[a != b], 4.0 / 3.0, rtol=1e-14)
