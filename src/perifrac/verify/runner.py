"""Which studies each example runs, and the run of them all."""

from __future__ import annotations

import json
import math
import sys
import time
from collections.abc import Callable
from pathlib import Path

from perifrac.errors import CaseError
from perifrac.output.rundir import RunDir
from perifrac.output.writers import jsonable, write_atomic
from perifrac.verify.context import Context
from perifrac.verify.records import Record
from perifrac.verify.report import write_report
from perifrac.verify.studies import (
    blocks,
    branching,
    cantilever,
    disc,
    fracture,
    lps,
    plates,
    slab,
    softening,
)

#: what verify writes in its folder (glob patterns, as a run directory's RUN_OUTPUTS): a file
#: there that perifrac did not write is refused (output/rundir.py); ``runs/<tag>`` are run
#: directories of their own
VERIFY_OUTPUTS = ("verify.json", "REPORT.md", "figures", "figures/*", "states", "states/*")
VERIFY_OUTPUTS += ("runs", "runs/*")
#: the run directories inside verify's folder
VERIFY_NESTED = ("runs/*",)

#: the example case files and the studies each one runs (issue 4's table)
CASES: dict[str, list[Callable[[Context], list[Record]]]] = {
    "slab_tension": [lambda ctx: slab.run(ctx, "slab_tension"), lps.slab],
    "slab_compression": [lambda ctx: slab.run(ctx, "slab_compression")],
    "cantilever_elastic": [
        cantilever.elastic,
        cantilever.load_displacement,
        cantilever.grid,
        lps.cantilever,
    ],
    "cantilever_failure": [cantilever.failure, cantilever.failure_symmetric_root],
    "mode1_plate": [
        lambda ctx: plates.run(ctx, "mode1_plate"),
        plates.horizon_study,
        fracture.mode1_plate,
        fracture.other_notch,
        fracture.fixed_horizon,
        lps.mode1_plate,
    ],
    "mode2_plate": [
        lambda ctx: plates.run(ctx, "mode2_plate"),
        plates.perturbed,
        lps.mode2_kink,
    ],
    "dynamic_branching": [branching.run],
    "senb": [fracture.senb],
    "brazilian_disc": [disc.run],
    "l_panel_brittle": [blocks.l_panel],
    "l_panel": [softening.l_panel, softening.l_panel_lps],
    "softening_bar": [softening.bar],
    "aggregate_mortar": [blocks.aggregate],
}


def run_verify(
    cases: list[str] | None = None,
    *,
    fast: bool = False,
    out: Path | str = "runs/verify",
    quiet: bool = True,
    reuse: bool = False,
    dx: float | None = None,
    progress: bool = False,
) -> list[Record]:
    """Run the studies of ``cases`` (default: all) and write verify.json, REPORT.md, figures.

    ``reuse`` reads back the completed runs of an earlier verify in ``out`` (same case files)
    instead of running them again. ``dx`` replaces the grid spacing of every study but the
    grid study and the fixed-horizon study (whose spacings are the study).

    ``out`` is claimed as a folder that verify updates in place
    (:meth:`perifrac.output.rundir.RunDir.claim` with ``update``): locked while verify runs,
    its manifest names what verify wrote, and a file named like its outputs that perifrac did
    not write, or that changed since (a REPORT.md of the user's), is refused, as is an earlier
    ``verify.json`` that cannot be read back, all before any study runs.

    ``progress``: a line on stderr as each study starts and ends (its number among all,
    its case, its name, its seconds and its records), as the command prints them.

    Raises
    ------
    CaseError
        On a bad argument or ``out``, before anything is written.
    """
    names = list(cases) if cases else list(CASES)
    for k, name in enumerate(names):
        if name not in CASES:
            raise CaseError(f"CASE[{k}]", name, f"must be one of {list(CASES)}")
    import importlib.util

    if importlib.util.find_spec("skfem") is None:
        raise CaseError("verify", "scikit-fem", "is needed: pip install 'perifrac[verify]'")
    if dx is not None and not (isinstance(dx, int | float) and math.isfinite(dx) and dx > 0.0):
        raise CaseError("--dx", dx, "must be a positive grid spacing in m")
    out = Path(out)
    mode = "fast" if fast else "full"
    with RunDir.claim(out, update=True, outputs=VERIFY_OUTPUTS, nested=VERIFY_NESTED) as folder:
        kept = _earlier(out / "verify.json", mode, names)  # before any study runs
        ctx = Context(out, fast, quiet, reuse, dx, folder=folder)
        t0 = time.perf_counter()
        records: list[Record] = []
        studies = [(name, study) for name in names for study in CASES[name]]
        for k, (name, study) in enumerate(studies, start=1):
            label = f"verify [{k}/{len(studies)}] {name}: {_study_name(study)}"
            if progress:
                print(f"{label} ...", file=sys.stderr, flush=True)
            t_study = time.perf_counter()
            got = study(ctx)
            records += got
            if progress:
                took = time.perf_counter() - t_study
                print(f"{label}: {len(got)} quantities, {took:.1f} s", file=sys.stderr, flush=True)
        wall = time.perf_counter() - t0
        order = [c for c in CASES if c in names or any(r.case == c for r in kept)]
        everything = sorted(kept + records, key=lambda r: order.index(r.case))
        meta = {"mode": mode, "cases": order, "wall_time_s": wall}
        text = json.dumps(
            jsonable({**meta, "records": [r.as_dict() for r in everything]}), indent=1
        )
        write_atomic(folder.path("verify.json"), text)
        figures = [p for p in ctx.figures.glob("*.png") if f"figures/{p.name}" in folder.files]
        write_report(folder.path("REPORT.md"), everything, meta, sorted(figures))
    return records


def _study_name(study: Callable) -> str:
    """A study's name for the progress lines: its module and function (``plates.run`` for
    the lambdas that call one with the case's name)."""
    name = getattr(study, "__name__", "study")
    module = getattr(study, "__module__", "").rsplit(".", 1)[-1]
    if name == "<lambda>":
        code = study.__code__
        called = [n for n in code.co_names if n not in ("run",)] or ["run"]
        return f"{called[0]}.run"
    return f"{module}.{name}"


def _earlier(path: Path, mode: str, rerun: list[str]) -> list[Record]:
    """Records of an earlier verify in the same folder and mode, for the cases not rerun now:
    ``perifrac verify CASE`` updates one case of a report and keeps the others.

    Raises
    ------
    CaseError
        When ``path`` is there but is not a verify.json that can be read back (not JSON, or a
        record without the fields of :class:`Record` or with values of the wrong kind).
    """
    if not path.is_file():
        return []
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise _unreadable(path, f"not JSON ({exc})") from None
    if not isinstance(data, dict) or not isinstance(data.get("records", []), list):
        raise _unreadable(path, "not an object holding a list of records")
    if data.get("mode") != mode:
        return []
    kept = []
    for k, r in enumerate(data.get("records", [])):
        why = _bad_record(r)
        if why:
            raise _unreadable(path, f"records[{k}] {why}")
        if r["case"] not in rerun and r["case"] in CASES:
            kept.append(Record(**{f: r[f] for f in _FIELDS if f in r}))
    return kept


#: the fields of a record and the kinds of value each may hold (verify.json's layout)
_NUMBER = (int, float)
_FIELDS: dict[str, tuple[type, ...]] = {
    "case": (str,),
    "quantity": (str,),
    "ours": (*_NUMBER, type(None)),
    "paper": (*_NUMBER, type(None)),
    "reference": (*_NUMBER, type(None)),
    "reference_source": (str, type(None)),
    "dx": _NUMBER,
    "solver": (str,),
    "wall_time_s": _NUMBER,
    "unit": (str,),
    "note": (str,),
    "paper_statement": (str,),
}
#: the fields a record may leave out (they have defaults)
_OPTIONAL = ("unit", "note", "paper_statement")


def _bad_record(r: object) -> str:
    """What is wrong with the record ``r`` of a verify.json; empty when nothing is."""
    if not isinstance(r, dict):
        return "is not an object"
    missing = [f for f in _FIELDS if f not in r and f not in _OPTIONAL]
    if missing:
        return f"lacks {', '.join(missing)}"
    for f, kinds in _FIELDS.items():
        if f in r and (not isinstance(r[f], kinds) or isinstance(r[f], bool)):
            return f"has {f} = {r[f]!r}"
    return ""


def _unreadable(path: Path, why: str) -> CaseError:
    return CaseError(
        "--out",
        str(path.parent),
        f"holds a {path.name} that cannot be read back: {why}; remove it to start a new report, "
        "or choose another --out",
    )
