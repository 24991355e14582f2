"""Checkpoints: the full state of a run in one ``.npz`` file, written atomically.

Format (numpy ``.npz``, no pickle): the arrays ``u``, ``u_prev``, ``bond_state`` and any
solver arrays (``adr_v``, ``saved_u`` ...), plus ``meta``, a JSON string holding the step,
load factor, bond-break count, the solver's loop position, the history rows and VTK frames
written so far, and the perifrac version. The file is written to ``checkpoint.npz.tmp`` and
renamed over ``checkpoint.npz``, so a crash mid-write leaves the previous checkpoint intact.

A run on P > 1 MPI ranks writes one file per rank, ``checkpoint_rank0003_of_0008.npz``, each
holding that rank's rows; it resumes on the same P only, since the decomposition depends on P.
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

NAME = "checkpoint.npz"
_RANK_NAME = re.compile(r"checkpoint_rank\d{4}_of_\d{4}\.npz")


def name(rank: int = 0, size: int = 1) -> str:
    """The checkpoint file of ``rank`` in a run on ``size`` ranks."""
    return NAME if size == 1 else f"checkpoint_rank{rank:04d}_of_{size:04d}.npz"


def is_checkpoint(filename: str) -> bool:
    """Whether a file name is a checkpoint, serial or per rank."""
    return filename == NAME or _RANK_NAME.fullmatch(filename) is not None


@dataclass
class Checkpoint:
    """A loaded checkpoint."""

    arrays: dict[str, np.ndarray]
    meta: dict = field(default_factory=dict)


def save(run_dir: Path, arrays: dict[str, np.ndarray], meta: dict, filename: str = NAME) -> Path:
    """Write ``run_dir/filename`` atomically and return its path."""
    path = Path(run_dir) / filename
    tmp = path.with_name(filename + ".tmp")
    with open(tmp, "wb") as f:
        np.savez(f, meta=np.array(json.dumps(meta)), **arrays)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    return path


def load(run_dir: Path, filename: str = NAME) -> Checkpoint:
    """Read ``run_dir/filename`` (no pickle)."""
    with np.load(Path(run_dir) / filename, allow_pickle=False) as data:
        arrays = {k: data[k].copy() for k in data.files if k != "meta"}
        meta = json.loads(str(data["meta"]))
    return Checkpoint(arrays, meta)
