"""Checkpoints: the full state of a run in one ``.npz`` file, written atomically.

Format (numpy ``.npz``, no pickle): the arrays ``u``, ``u_prev``, ``bond_state`` and any
solver arrays (``adr_v``, ``saved_u`` ...), plus ``meta``, a JSON string holding the step,
load factor, bond-break count, the solver's loop position, the history rows and VTK frames
written so far, and the perifrac version. The file is written to ``checkpoint.npz.tmp`` and
renamed over ``checkpoint.npz``, so a crash mid-write leaves the previous checkpoint intact.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

NAME = "checkpoint.npz"


@dataclass
class Checkpoint:
    """A loaded checkpoint."""

    arrays: dict[str, np.ndarray]
    meta: dict = field(default_factory=dict)


def save(run_dir: Path, arrays: dict[str, np.ndarray], meta: dict) -> Path:
    """Write ``run_dir/checkpoint.npz`` atomically and return its path."""
    path = Path(run_dir) / NAME
    tmp = path.with_name(NAME + ".tmp")
    with open(tmp, "wb") as f:
        np.savez(f, meta=np.array(json.dumps(meta)), **arrays)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    return path


def load(run_dir: Path) -> Checkpoint:
    """Read ``run_dir/checkpoint.npz`` (no pickle)."""
    with np.load(Path(run_dir) / NAME, allow_pickle=False) as data:
        arrays = {k: data[k].copy() for k in data.files if k != "meta"}
        meta = json.loads(str(data["meta"]))
    return Checkpoint(arrays, meta)
