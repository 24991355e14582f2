"""Run several ``perifrac`` commands in one MPI launch (one interpreter start per rank for
all of them): ``mpiexec -n 2 python mpi_driver.py CMD ARGS... -- CMD ARGS... -- ...``.

Prints, on rank 0, one JSON line with the exit status of each command.

Besides the CLI's commands, ``weighted-volume CASE OUT`` builds this rank's piece of CASE
and writes its rows' global ids and LPS weighted volume 1 / m to ``OUT_rankR.npz``.
"""

import json
import sys

import numpy as np

from perifrac.case import load_case
from perifrac.cli import main
from perifrac.parallel.comm import world
from perifrac.parallel.partition import build_local_model
from tests.unit.material import spring  # noqa: F401  (material.model: spring, its conformance)


def weighted_volume(case: str, out: str) -> int:
    comm = world()
    model = build_local_model(load_case(case), comm)
    np.savez(f"{out}_rank{comm.rank}.npz", ids=model.global_ids, m_inv=model.material.m_inv)
    return 0


def run(cmd: list[str]) -> int:
    if cmd[0] == "weighted-volume":
        return weighted_volume(*cmd[1:])
    return main(cmd)


if __name__ == "__main__":
    commands, current = [], []
    for arg in sys.argv[1:]:
        if arg == "--":
            commands.append(current)
            current = []
        else:
            current.append(arg)
    commands.append(current)
    codes = [run(cmd) for cmd in commands if cmd]
    if world().rank == 0:
        print(json.dumps({"codes": codes}))
