"""Which studies each example runs, and the run of them all."""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path

from perifrac.errors import CaseError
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
) -> list[Record]:
    """Run the studies of ``cases`` (default: all) and write verify.json, REPORT.md, figures.

    ``reuse`` reads back the completed runs of an earlier verify in ``out`` (same case files)
    instead of running them again. ``dx`` replaces the grid spacing of every study but the
    grid study and the fixed-horizon study (whose spacings are the study).
    """
    names = list(cases) if cases else list(CASES)
    for k, name in enumerate(names):
        if name not in CASES:
            raise CaseError(f"CASE[{k}]", name, f"must be one of {list(CASES)}")
    import importlib.util

    if importlib.util.find_spec("skfem") is None:
        raise CaseError("verify", "scikit-fem", "is needed: pip install 'perifrac[verify]'")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if dx is not None and not dx > 0.0:
        raise CaseError("--dx", dx, "must be a positive grid spacing in m")
    ctx = Context(out, fast, quiet, reuse, dx)
    t0 = time.perf_counter()
    records: list[Record] = []
    for name in names:
        for study in CASES[name]:
            records += study(ctx)
    wall = time.perf_counter() - t0
    mode = "fast" if fast else "full"
    kept = _earlier(out / "verify.json", mode, names)
    order = [c for c in CASES if c in names or any(r.case == c for r in kept)]
    everything = sorted(kept + records, key=lambda r: order.index(r.case))
    meta = {"mode": mode, "cases": order, "wall_time_s": wall}
    write_atomic(
        out / "verify.json",
        json.dumps(jsonable({**meta, "records": [r.as_dict() for r in everything]}), indent=1),
    )
    write_report(out / "REPORT.md", everything, meta, sorted(ctx.figures.glob("*.png")))
    return records


def _earlier(path: Path, mode: str, rerun: list[str]) -> list[Record]:
    """Records of an earlier verify in the same folder and mode, for the cases not rerun now:
    ``perifrac verify CASE`` updates one case of a report and keeps the others."""
    if not path.is_file():
        return []
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return []
    if data.get("mode") != mode:
        return []
    fields = set(Record.__dataclass_fields__)
    return [
        Record(**{k: v for k, v in r.items() if k in fields})
        for r in data.get("records", [])
        if r.get("case") not in rerun and r.get("case") in CASES
    ]
