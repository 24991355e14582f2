"""Issue 32, items 7 and 8: a case's problems in one report, a did-you-mean that knows the
names other codes use, and what a plain install ships for a user without a checkout: the
examples (``perifrac examples``), the documentation (``perifrac docs``) and a hint where a
case file is not there."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from perifrac import examples, manual
from perifrac.case import docs_topic, from_mapping, read_yaml
from perifrac.cli import EXIT_BAD_INPUT, main
from perifrac.errors import MAX_PROBLEMS, CaseError, CaseErrors
from perifrac.schema import Case

CANTILEVER = examples.path("cantilever_elastic")
#: the cantilever at a coarse grid (530 particles), so that validate builds it in a blink
COARSE = "discretization.dx=0.02"


def _cli(capsys, *args) -> tuple[int, list[str], str]:
    rc = main([str(a) for a in args])
    captured = capsys.readouterr()
    return rc, captured.err.strip().splitlines(), captured.out


def _cantilever(tmp_path: Path, old: str, new: str) -> Path:
    """The cantilever's file with the line part ``old`` replaced by ``new``."""
    text = CANTILEVER.read_text()
    assert text.count(old) == 1, old
    path = tmp_path / "case.yaml"
    path.write_text(text.replace(old, new))
    return path


# -- item 8: aliases and did-you-mean ---------------------------------------------------------


def test_an_alias_of_a_required_key_is_one_line_naming_the_alias(tmp_path, capsys):
    """``E:`` for ``youngs_modulus``: before, "material.youngs_modulus: got nothing" alone."""
    case = _cantilever(tmp_path, "  youngs_modulus: 22.0e9", "  E: 22.0e9")
    rc, err, _ = _cli(capsys, "run", case, "--out", tmp_path / "run", "--set", COARSE)
    assert rc == EXIT_BAD_INPUT
    assert err == [
        "perifrac: error: material.E: got 22000000000.0; unknown key; did you mean "
        "'youngs_modulus'? (perifrac docs case-files#material)"
    ]
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize(
    ("old", "new", "key", "hint"),
    [
        ("  density: 2400.0", "  rho: 2400.0", "material.rho", "did you mean 'density'?"),
        ("  fracture_energy: 110.0", "  G0: 110.0", "material.G0", "'fracture_energy'?"),
        ("  fracture_energy: 110.0", "  Gc: 110.0", "material.Gc", "'fracture_energy'?"),
        ("  tensile_strength: 1.6e6", "  ft: 1.6e6", "material.ft", "'tensile_strength'?"),
        ("  tensile_strength: 1.6e6", "  sigma_t: 1.6e6", "material.sigma_t", "strength'?"),
        ("  horizon_factor: 3", "  m: 3", "discretization.m", "'horizon_factor'"),
        ("  dx: 0.001", "  h: 0.001", "discretization.h", "did you mean 'dx'?"),
        ("  thickness: 1.0", "  t: 1.0", "geometry.t", "did you mean 'thickness'?"),
        ("  thickness: 1.0", "  thicknes: 1.0", "geometry.thicknes", "'thickness'?"),
        # the bond model has no Poisson's ratio to give: the line says where one is allowed
        ("  density: 2400.0", "  density: 2400.0\n  nu: 0.2", "material.nu", "model: lps"),
        # a toughness is no key: the line says what to give
        ("  fracture_energy: 110.0", "  K_Ic: 1.0e6", "material.K_Ic", "K_Ic^2 / E"),
    ],
)
def test_aliases_and_misspellings_are_told_the_key(tmp_path, capsys, old, new, key, hint):
    rc, err, _ = _cli(capsys, "validate", _cantilever(tmp_path, old, new), "--set", COARSE)
    assert rc == EXIT_BAD_INPUT
    assert len(err) == 1, err
    assert err[0].startswith(f"perifrac: error: {key}: "), err[0]
    assert hint in err[0]


def test_a_misspelt_key_in_a_list_item_gets_a_did_you_mean(capsys):
    """``radus:`` in a hole: before, "radius: got nothing; is required", no did-you-mean."""
    hole = "geometry.holes=[{center: [0.5, 0.1], radus: 0.02}]"
    rc, err, _ = _cli(capsys, "validate", CANTILEVER, "--set", COARSE, "--set", hole)
    assert rc == EXIT_BAD_INPUT
    assert err == [
        "perifrac: error: geometry.holes[0].radus: got 0.02; unknown key; did you mean "
        "'radius'? (perifrac docs case-files#geometry)"
    ]


def test_an_unknown_top_level_key_points_at_the_top_level_table(capsys):
    rc, err, _ = _cli(capsys, "validate", CANTILEVER, "--set", COARSE, "--set", "bcs=[]")
    assert rc == EXIT_BAD_INPUT
    assert err == [
        "perifrac: error: bcs: got []; unknown key; did you mean 'boundary_conditions'? "
        "(perifrac docs case-files#top-level)"
    ]


def test_every_topic_an_error_names_is_one_perifrac_docs_prints(capsys):
    """An unknown key's line names ``case-files#<its top-level key>`` (or the top-level
    table): each is a section that the installed package prints."""
    topics = {docs_topic((key, "bogus")) for key in Case.model_fields} | {docs_topic(("bogus",))}
    assert "case-files#top-level" in topics and "case-files#material" in topics
    for topic in sorted(topics):
        assert main(["docs", topic]) == 0, topic
        assert capsys.readouterr().out.startswith("## "), topic


# -- item 8: several problems, one line each --------------------------------------------------


def test_several_problems_are_one_line_each_the_first_as_alone(tmp_path, capsys):
    case = _cantilever(tmp_path, "  dx: 0.001", "  dx: -1")
    args = ["--set", "material.rho=2400", "--set", "solver.foo=1"]
    rc, err, _ = _cli(capsys, "run", case, "--out", tmp_path / "run", *args)
    assert rc == EXIT_BAD_INPUT
    assert [line.split(":")[2].strip() for line in err] == [
        "discretization.dx",
        "material.rho",
        "solver.foo",
    ]
    assert err[0] == "perifrac: error: discretization.dx: got -1; input should be greater than 0"
    assert all(line.startswith("perifrac: error: ") for line in err)
    assert not (tmp_path / "run").exists()  # refused before the run directory is claimed


def test_more_problems_than_the_limit_are_counted_in_one_more_line(capsys):
    n = MAX_PROBLEMS + 3  # three past the limit
    sets = [f"solver.bogus_{k}=1" for k in range(n)]
    rc, err, _ = _cli(capsys, "validate", CANTILEVER, *[a for s in sets for a in ("--set", s)])
    assert rc == EXIT_BAD_INPUT
    assert len(err) == MAX_PROBLEMS + 1
    assert err[-1] == (
        f"perifrac: error: case: got {n} problems; the first {MAX_PROBLEMS} are shown"
    )


def test_python_gets_every_problem_and_the_first_as_the_error():
    data = read_yaml(CANTILEVER)
    data["discretization"]["dx"] = -1.0
    data["solver"]["foo"] = 1
    with pytest.raises(CaseErrors) as info:
        from_mapping(data)
    exc = info.value
    assert isinstance(exc, CaseError)
    assert (exc.key, exc.value) == ("discretization.dx", -1.0)
    assert [p.key for p in exc.problems] == ["discretization.dx", "solver.foo"]
    assert str(exc).splitlines() == [str(p) for p in exc.problems]


def test_one_problem_is_still_a_plain_case_error():
    data = read_yaml(CANTILEVER)
    data["solver"]["foo"] = 1
    with pytest.raises(CaseError) as info:
        from_mapping(data)
    assert type(info.value) is CaseError
    assert "\n" not in str(info.value)


def test_perifrac_reads_exponents_without_a_sign_as_numbers():
    """``22.0e9`` is a string to PyYAML (YAML 1.1 wants ``22.0e+9``), a number to perifrac."""
    assert read_yaml(CANTILEVER)["material"]["youngs_modulus"] == 22.0e9


# -- item 7: perifrac examples ----------------------------------------------------------------


def test_examples_lists_every_example_with_its_description(capsys):
    rc, err, out = _cli(capsys, "examples")
    assert rc == 0 and not err
    for name in examples.names():
        assert f"  {name}  " in out
    assert examples.description("cantilever_elastic") in out
    assert examples.description("cantilever_elastic").startswith("Cantilever beam")


def test_examples_name_prints_the_case_file(capsys):
    rc, _, out = _cli(capsys, "examples", "senb")
    assert rc == 0
    assert out == examples.path("senb").read_text()


def test_copy_writes_the_example_and_the_files_it_reads(tmp_path, capsys):
    rc, err, out = _cli(capsys, "examples", "--copy", tmp_path / "ex", "bar_mesh_3d")
    assert rc == 0, err
    written = sorted(p.name for p in (tmp_path / "ex").iterdir())
    assert written == ["bar_mesh_3d.msh", "bar_mesh_3d.py", "bar_mesh_3d.yaml"]
    assert out.split() == [str(tmp_path / "ex" / n) for n in written]
    for name in written:
        assert (tmp_path / "ex" / name).read_bytes() == (examples.folder() / name).read_bytes()
    # the copy runs from its own folder: the mesh is read beside it
    rc, err, _ = _cli(capsys, "validate", tmp_path / "ex" / "bar_mesh_3d.yaml")
    assert rc == 0, err


def test_copy_of_every_example(tmp_path, capsys):
    rc, err, _ = _cli(capsys, "examples", "--copy", tmp_path)
    assert rc == 0, err
    names = {p.name for p in tmp_path.iterdir()}
    assert {n + ".yaml" for n in examples.names()} <= names
    assert "l_panel_winkler_series_a.csv" in names  # the L-panels' reference curve
    assert "__init__.py" not in names


def test_copy_never_overwrites_and_writes_nothing_then(tmp_path, capsys):
    (tmp_path / "senb.yaml").write_text("mine\n")
    rc, err, _ = _cli(capsys, "examples", "--copy", tmp_path)  # all: one is there
    assert rc == EXIT_BAD_INPUT
    assert len(err) == 1
    assert err[0].startswith(f"perifrac: error: --copy: got '{tmp_path / 'senb.yaml'}'; ")
    assert "never overwrites" in err[0]
    assert [p.name for p in tmp_path.iterdir()] == ["senb.yaml"]
    assert (tmp_path / "senb.yaml").read_text() == "mine\n"


def test_copy_never_writes_through_a_symlink(tmp_path, capsys):
    outside = tmp_path / "outside.yaml"
    folder = tmp_path / "ex"
    folder.mkdir()
    (folder / "senb.yaml").symlink_to(outside)  # dangling: writing through it makes outside
    rc, err, _ = _cli(capsys, "examples", "--copy", folder, "senb")
    assert rc == EXIT_BAD_INPUT and len(err) == 1
    assert not outside.exists()
    link = tmp_path / "link"
    link.symlink_to(folder)
    rc, err, _ = _cli(capsys, "examples", "--copy", link, "cantilever_elastic")
    assert rc == EXIT_BAD_INPUT and len(err) == 1
    assert "is a symlink" in err[0]
    assert not (folder / "cantilever_elastic.yaml").exists()


def test_an_unknown_example_is_one_line_with_a_did_you_mean(tmp_path, capsys):
    rc, err, _ = _cli(capsys, "examples", "--copy", tmp_path, "mode1-plate")
    assert rc == EXIT_BAD_INPUT and len(err) == 1
    assert err[0].startswith("perifrac: error: CASE: got 'mode1-plate'; ")
    assert "did you mean 'mode1_plate'?" in err[0]
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize("given", ["mode1_plate", "mode1_plate.yaml", "examples/mode1_plate.yaml"])
def test_a_missing_case_file_named_as_an_example_hints_at_the_copy(
    tmp_path, capsys, monkeypatch, given
):
    monkeypatch.chdir(tmp_path)  # no examples/ here
    rc, err, _ = _cli(capsys, "validate", given)
    assert rc == EXIT_BAD_INPUT
    assert err == [
        f"perifrac: error: case: got '{given}'; must be a readable file (No such file or "
        "directory); shipped examples: perifrac examples (did you mean perifrac examples "
        "--copy . mode1_plate?)"
    ]


def test_a_missing_case_file_points_at_the_examples(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    rc, err, _ = _cli(capsys, "run", "my_beam.yaml")
    assert rc == EXIT_BAD_INPUT
    assert err[0].endswith("(No such file or directory); shipped examples: perifrac examples")


# -- item 7: perifrac docs --------------------------------------------------------------------


def test_docs_lists_the_pages_and_their_sections(capsys):
    rc, err, out = _cli(capsys, "docs")
    assert rc == 0 and not err
    pages = sorted(p.stem for p in (Path(__file__).parents[2] / "docs").glob("*.md"))
    assert manual.pages() == pages
    assert "tutorial" in pages
    for page in pages:
        assert f"\n{page}: " in out
    assert "gauges" in out and "python-equivalence" in out


def test_docs_prints_a_page_and_a_section_by_anchor_title_or_name(capsys):
    rc, _, out = _cli(capsys, "docs", "case-files")
    assert rc == 0
    shown = (manual.folder() / "case-files.md").read_text().splitlines(keepends=True)
    assert out == "".join(ln for ln in shown if not ln.startswith("<!-- "))  # notes to tests
    texts = []
    for topic in ("case-files#gauges", "gauges", "case-files.md#Gauges", "docs/case-files.md"):
        assert main(["docs", topic]) == 0
        texts.append(capsys.readouterr().out)
    assert texts[0] == texts[1] == texts[2]
    assert texts[0].startswith("## gauges\n") and "\n## " not in texts[0][3:]
    assert texts[3] == out
    assert main(["docs", "load_control"]) == 0  # the last part of "solver.load_control"
    assert capsys.readouterr().out.startswith("#### solver.load_control\n")


def test_docs_refuses_an_unknown_or_ambiguous_topic_in_one_line(capsys):
    rc, err, _ = _cli(capsys, "docs", "gauge")
    assert rc == EXIT_BAD_INPUT and len(err) == 1
    assert err[0].startswith("perifrac: error: TOPIC: got 'gauge'; ")
    assert "did you mean 'gauges'?" in err[0]
    rc, err, _ = _cli(capsys, "docs", "outputs")  # case-files and parallel both have one
    assert rc == EXIT_BAD_INPUT and len(err) == 1
    assert "case-files#outputs" in err[0] and "parallel#outputs" in err[0]


def test_docs_come_from_the_package_where_it_ships_them(tmp_path, monkeypatch):
    """An installed package's ``perifrac/docs`` is read before a checkout's ``docs/``."""
    package = tmp_path / "perifrac"
    (package / "docs").mkdir(parents=True)
    (package / "docs" / "case-files.md").write_text("# Case files\n\n## gauges\n\nshipped\n")
    monkeypatch.setattr(manual, "__file__", os.fspath(package / "manual.py"))
    assert manual.folder() == package.resolve() / "docs"
    assert manual.lookup("gauges") == "## gauges\n\nshipped\n"
