"""Run several ``perifrac run`` commands in one MPI launch (one interpreter start per rank
for all of them): ``mpiexec -n 2 python mpi_driver.py CASE OUT [CASE OUT ...]``."""

import sys

from perifrac.cli import main

if __name__ == "__main__":
    args = sys.argv[1:]
    codes = [
        main(["run", case, "--out", out, "--quiet", "--overwrite"])
        for case, out in zip(args[::2], args[1::2], strict=True)
    ]
    sys.exit(max(codes))
