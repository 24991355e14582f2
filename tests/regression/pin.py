"""Fingerprints of every example at a coarse dx, pinned before the architecture change.

``python -m tests.regression.pin`` rewrites ``pinned.json`` from the current tree; it was run
once, at the commit named in that file, before the material and solver interfaces were
introduced, and ``test_pinned.py`` compares every later tree with it. The fingerprint is the
summary's numbers (timings left out) and a sha256 of the final displacements, bond states and
history columns: bitwise equality, on the CPU the pin was made on.

Re-pinned once since, for a deliberate change of the numbers: the static solver's low-rank
update for broken bonds (issue 20) moved the displacements of the five static cases in which
bonds break by round-off (relative 1e-16 to 1e-10), with the same loads and broken-bond
counts; every other case kept its fingerprint bit for bit (the CHANGELOG has the comparison).
The summaries then gained two keys, ``model`` and ``poissons_ratio`` (issue 16: every summary
names its material), with every field and history hash unchanged. ``senb-static`` was
re-pinned for the SENB's new supports and notch (issue 31); pinned on another CPU than the
file's, it names its own in ``cpu_of``, and its hashes are compared bitwise on that CPU only.
"""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

PINNED = Path(__file__).with_name("pinned.json")
EXAMPLES = Path(__file__).resolve().parents[2] / "src" / "perifrac" / "examples"

#: the summary keys that measure the machine, not the result
TIMING = ("wall_time_s", "peak_rss_mb")

#: each example at a coarse dx, with its own solver, and the quasi-static integrators that an
#: example does not use by default (damped, adr) on two of them; explicit dynamics is cut to a
#: short window so that the whole set runs in well under a minute
#: the plate's search (examples/mode1_plate.yaml) at 0.05 MPa after the first damage, with a
#: short post-failure window
_SEARCH = (
    "load_control: {coarse: 0.1, fine: 0.05, max: 3.0}, "
    "post_failure: {duration: 2.0e-5, snapshots: [2.0e-5]}"
)

CASES: dict[str, tuple[str, list[str]]] = {
    "cantilever_elastic-static": ("cantilever_elastic", ["discretization.dx=0.01"]),
    "cantilever_failure-static": ("cantilever_failure", ["discretization.dx=0.01"]),
    "cantilever_elastic-adr": (
        "cantilever_elastic",
        ["discretization.dx=0.01", "solver.type=adr"],
    ),
    "mode1_plate-static": (
        "mode1_plate",
        [
            "discretization.dx=0.01",
            "solver.post_failure.duration=2.0e-5",
            "solver.post_failure.snapshots=[1.0e-5, 2.0e-5]",
        ],
    ),
    "mode2_plate-static": (
        "mode2_plate",
        [
            "discretization.dx=0.01",
            "solver.post_failure.duration=2.0e-5",
            "solver.post_failure.snapshots=[1.0e-5, 2.0e-5]",
        ],
    ),
    "mode1_plate-adr": (
        "mode1_plate",
        ["discretization.dx=0.02", f"solver={{type: adr, {_SEARCH}}}"],
    ),
    "mode1_plate-damped": (
        "mode1_plate",
        ["discretization.dx=0.02", f"solver={{type: damped, damping: 1.0e6, {_SEARCH}}}"],
    ),
    "senb-static": ("senb", ["discretization.dx=0.004"]),
    "slab_tension-static": ("slab_tension", ["discretization.dx=0.005"]),
    "slab_compression-static": ("slab_compression", ["discretization.dx=0.005"]),
    "dynamic_branching-explicit": (
        "dynamic_branching",
        ["discretization.dx=0.004", "solver.duration=3.0e-4", "solver.load_factor.rate=5000.0"],
    ),
    # pinned at 5fe1874 before the material layer's damage seam (issue 28): LPS (its force
    # loop with breaking, static and explicit), blocks (s0 per entry; no-fail blocks), the
    # LAMMPS rule with contact and an indenter, perifrac's rule with contact, a mesh body
    "mode1_plate-lps-static": (
        "mode1_plate",
        [
            "discretization.dx=0.01",
            "material.model=lps",
            "material.poissons_ratio=0.3333333333333333",
            "solver.post_failure.duration=2.0e-5",
            "solver.post_failure.snapshots=[2.0e-5]",
        ],
    ),
    "dynamic_branching-lps-explicit": (
        "dynamic_branching",
        [
            "discretization.dx=0.004",
            "material.model=lps",
            "material.poissons_ratio=0.25",
            "solver.duration=2.0e-4",
            "solver.load_factor.rate=5000.0",
        ],
    ),
    "aggregate_mortar-static": ("aggregate_mortar", ["discretization.dx=0.002"]),
    "l_panel-static": (  # the brittle panel (examples/l_panel.yaml softens since issue 29)
        "l_panel_brittle",
        [
            "discretization.dx=0.01",
            "solver.post_failure.duration=5.0e-5",
            "solver.post_failure.snapshots=[5.0e-5]",
        ],
    ),
    "peri_indenter-lammps-explicit": ("peri_indenter", ["solver.steps=200"]),
    "peri_indenter-perifrac-explicit": (
        "peri_indenter",
        ["solver.steps=200", "material.breaking=perifrac", "material.alpha=null"],
    ),
    "bar_mesh_3d-static": ("bar_mesh_3d", []),
}


def _digest(*arrays: np.ndarray) -> str:
    h = hashlib.sha256()
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(str((a.dtype.str, a.shape)).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _numbers(node):
    """The summary without its timings."""
    if isinstance(node, dict):
        return {k: _numbers(v) for k, v in node.items() if k not in TIMING}
    if isinstance(node, list):
        return [_numbers(v) for v in node]
    return node


def fingerprint(name: str) -> dict:
    """Run one pinned case (no run directory) and fingerprint its result."""
    from perifrac.case import load_case
    from perifrac.run import run_case

    example, overrides = CASES[name]
    result = run_case(load_case(EXAMPLES / f"{example}.yaml", overrides), None)
    state = result.state
    columns = [np.asarray(result.history[k], dtype=float) for k in sorted(result.history)]
    return {
        "summary": json.loads(json.dumps(_numbers(result.summary), default=str)),
        "fields": _digest(state.u, state.bond_state),
        "history": _digest(*columns),
    }


def host_cpu() -> str:
    """LLVM's name for this CPU: the bitwise pin holds for code compiled for it."""
    from llvmlite import binding

    return binding.get_host_cpu_name()


def main(argv: list[str] | None = None) -> int:
    """Pin every case, or with names only those (the others' pins and commits kept)."""
    names = sys.argv[1:] if argv is None else argv
    commit = subprocess.run(
        ["git", "rev-parse", "HEAD"], capture_output=True, text=True, check=True
    ).stdout.strip()
    old = json.loads(PINNED.read_text()) if names and PINNED.exists() else {}
    pins = dict(old.get("cases", {}))
    origin = dict(old.get("origin", {}))
    cpu_of = dict(old.get("cpu_of", {}))
    cpu = host_cpu()
    for name in names or list(CASES):
        pins[name] = fingerprint(name)
        origin[name] = commit
        cpu_of[name] = cpu
    data = {"commit": old.get("commit", commit), "cpu": old.get("cpu", cpu), "cases": pins}
    data["origin"] = {k: v for k, v in origin.items() if v != data["commit"]}
    # a case pinned on another CPU than the file's names its own (its hashes are that CPU's)
    data["cpu_of"] = {k: v for k, v in cpu_of.items() if v != data["cpu"]}
    PINNED.write_text(json.dumps(data, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
