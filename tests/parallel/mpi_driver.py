"""Run several ``perifrac`` commands in one MPI launch (one interpreter start per rank for
all of them): ``mpiexec -n 2 python mpi_driver.py CMD ARGS... -- CMD ARGS... -- ...``.

Prints, on rank 0, one JSON line with the exit status of each command.
"""

import json
import sys

from perifrac.cli import main
from perifrac.parallel.comm import world

if __name__ == "__main__":
    commands, current = [], []
    for arg in sys.argv[1:]:
        if arg == "--":
            commands.append(current)
            current = []
        else:
            current.append(arg)
    commands.append(current)
    codes = [main(cmd) for cmd in commands if cmd]
    if world().rank == 0:
        print(json.dumps({"codes": codes}))
