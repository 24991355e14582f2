"""The benchmark command writes the records the performance issue asks for (no timing is
asserted: speed is measured in benchmarks, not tests)."""

import json
import math
import shutil

import pytest

from perifrac.bench import lammps_input
from perifrac.cli import main

KEYS = {
    "dimension",
    "threads",
    "n_particles",
    "bond_entries",
    "steps",
    "wall_s",
    "bond_entries_per_s",
}


def test_lammps_input_matches_the_block():
    text = lammps_input((100, 100, 10), 100, 3.015)
    assert "pair_style peri/pmb" in text
    assert "region box block -0.5 99.5 -0.5 99.5 -0.5 9.5" in text  # 100 x 100 x 10 particles
    assert "timestep 1e-08" in text and "run 100" in text
    coeff = next(line for line in text.splitlines() if line.startswith("pair_coeff")).split()
    # c = 12 E / (pi delta^4) with E = 22 GPa, delta = 3.015 mm (docs/theory.md section 1)
    expected = 12 * 22e9 / (math.pi * 3.015e-3**4)
    assert abs(float(coeff[3]) / expected - 1) < 1e-9
    assert float(coeff[4]) == 3.015e-3


def test_bench_quick_json(tmp_path, capsys):
    out = tmp_path / "bench.json"
    assert main(["bench", "--quick", "--json", str(out)]) == 0
    records = json.loads(out.read_text())
    ours = [r for r in records if r["code"] == "perifrac"]
    assert {(r["dimension"], r["threads"]) for r in ours} >= {("plane_stress", 1), ("3d", 1)}
    # LPS beside the bond-based model, on the same particles (issue 16)
    # and softening bonds (issue 29)
    lps = [r for r in ours if r["model"] == "lps"]
    soft = [r for r in ours if r["damage"].startswith("softening")]
    assert {(r["dimension"], r["threads"]) for r in lps} >= {("plane_stress", 1), ("3d", 1)}
    assert {(r["dimension"], r["threads"]) for r in soft} >= {("plane_stress", 1), ("3d", 1)}
    for r in lps + soft:
        bond = next(
            b
            for b in ours
            if b["model"] == "bond"
            and b["damage"] == "critical-stretch"
            and (b["dimension"], b["threads"]) == (r["dimension"], r["threads"])
        )
        assert (
            r["n_particles"] == bond["n_particles"] and r["bond_entries"] == bond["bond_entries"]
        )
        assert r["ratio_vs_bond"] == pytest.approx(
            r["bond_entries_per_s"] / bond["bond_entries_per_s"], rel=1e-12
        )
    for r in records:
        assert KEYS <= set(r)
        # the rate is the record's own entries x steps over its wall time, not another timer
        assert r["steps"] >= 1 and r["wall_s"] > 0.0
        assert r["bond_entries_per_s"] == pytest.approx(
            r["bond_entries"] * r["steps"] / r["wall_s"], rel=1e-12
        )
    if shutil.which("lmp"):
        peers = [r for r in records if r["code"] != "perifrac"]
        assert peers and all(r["bond_entries"] == ours[-1]["bond_entries"] for r in peers)
        assert all(
            "ratio_vs_peer" in r for r in ours if r["dimension"] == "3d" and r["model"] == "bond"
        )
