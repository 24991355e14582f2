# Two commands on a fresh machine: `make run` and `make test`.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp

.PHONY: run test test-petsc petsc petsc-mumps test-petsc-mumps verify gallery bench bench-peers lint format clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -e ".[test]"
	touch $(STAMP)

run: $(STAMP)
	$(BIN)/perifrac run examples/cantilever_elastic.yaml --out runs/cantilever_elastic --overwrite

# two pytest-xdist workers, a test file each at a time (a module's fixtures stay in one
# worker); `$(BIN)/python -m pytest -q` runs the same tests in one process
test: $(STAMP)
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/python -m pytest -q -n 2 --dist loadfile

# PETSc for the static solver on many MPI ranks (docs/parallel.md): PETSc and petsc4py built
# from their sources on PyPI (neither has wheels), with the virtual environment's MPICH (its
# mpicc) and MKL (pypardiso's libmkl_rt, as BLAS and LAPACK), without Fortran (so without
# MUMPS); about 30 minutes on 2 cores (benchmarks/README.md). `make test` does not need it.
PETSC_SERIES := 3.26
PETSC_STAMP  := $(VENV)/.petsc-stamp
MKL_RT        = $(firstword $(wildcard $(abspath $(VENV))/lib/libmkl_rt.so*))

$(PETSC_STAMP): $(STAMP)
	test -n "$(MKL_RT)" || (echo "make petsc: no libmkl_rt in $(VENV)/lib (pypardiso's MKL, x86_64)"; exit 2)
	MPICC=$(abspath $(BIN))/mpicc \
	PETSC_CONFIGURE_OPTIONS="--with-fc=0 --with-cxx=0 --with-x=0 --with-blaslapack-lib=$(MKL_RT)" \
	  $(BIN)/python -m pip install --disable-pip-version-check "petsc~=$(PETSC_SERIES).0"
	$(BIN)/python -m pip install --quiet --disable-pip-version-check "cython>=3.0"
	PETSC_DIR=$$($(BIN)/python -c "import petsc; print(petsc.get_petsc_dir())") \
	  $(BIN)/python -m pip install --disable-pip-version-check --no-build-isolation --no-deps \
	  "petsc4py~=$(PETSC_SERIES).0"
	touch $(PETSC_STAMP)

petsc: $(PETSC_STAMP)

# the tests of the PETSc path (pytest -m petsc: serial and 2 MPI ranks against PARDISO)
test-petsc: $(PETSC_STAMP)
	$(BIN)/python -m pytest -q -m petsc

# PETSc with MUMPS, the distributed direct solver (`linear_solver: petsc-mumps`,
# docs/parallel.md): MUMPS is Fortran, and PyPI's MPICH wheel has no Fortran bindings, so
# this takes Debian's PETSc, built with MUMPS on Open MPI (apt, as root), into a second
# virtual environment whose mpi4py and petsc4py are built from PyPI's sources against it.
# About 10 minutes on 2 cores (docs/parallel.md). `make test` does not need it.
MUMPS_VENV   := .venv-mumps
MUMPS_BIN    := $(MUMPS_VENV)/bin
MUMPS_STAMP  := $(MUMPS_VENV)/.installed-stamp
DEBIAN_PETSC := /usr/lib/petsc
# OpenBLAS (one thread: one per rank) in place of the reference BLAS that petsc-dev brings
# alone; the 1 mm cantilever's MUMPS solve took 48.9 s on the reference BLAS, 16.9 s on it
DEBIAN_PACKAGES := petsc-dev libmumps-dev libopenblas0-serial
OPEN_MPI_ROOT = OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

$(MUMPS_STAMP): pyproject.toml
	dpkg -s $(DEBIAN_PACKAGES) >/dev/null 2>&1 || (apt-get update -qq && \
	  apt-get install -y -qq --no-install-recommends $(DEBIAN_PACKAGES))
	test -x $(MUMPS_BIN)/python || $(PYTHON) -m venv $(MUMPS_VENV)
	$(MUMPS_BIN)/python -m pip install --quiet --disable-pip-version-check -e ".[check]" "cython>=3.0"
	MPICC=/usr/bin/mpicc $(MUMPS_BIN)/python -m pip install --quiet --disable-pip-version-check \
	  --no-binary mpi4py --no-build-isolation "mpi4py>=4.0"
	PETSC_DIR=$(DEBIAN_PETSC) $(MUMPS_BIN)/python -m pip install --quiet --disable-pip-version-check \
	  --no-binary petsc4py --no-build-isolation --no-deps \
	  "petsc4py==$$(dpkg-query -W -f='$${Version}' petsc-dev | cut -d+ -f1)"
	ln -sf /usr/bin/mpiexec.openmpi $(MUMPS_BIN)/mpiexec  # the launcher of its mpi4py's MPI
	touch $(MUMPS_STAMP)

petsc-mumps: $(MUMPS_STAMP)

# the tests of the PETSc path on the MUMPS stack (as test-petsc, with petsc-mumps too)
test-petsc-mumps: $(MUMPS_STAMP)
	$(OPEN_MPI_ROOT) $(MUMPS_BIN)/python -m pytest -q -m petsc

# the paper's section 4 at dx = 1 mm (runs/verify/REPORT.md), then the slow tests
verify: $(STAMP)
	$(BIN)/perifrac verify --out runs/verify
	$(BIN)/python -m pytest -q -m slow

# docs/figures.md: the figures of `make run` and `perifrac verify --fast`, regenerated
gallery: $(STAMP)
	$(BIN)/python docs/figures/make_gallery.py --regenerate

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_explicit.py
	$(BIN)/python benchmarks/bench_memory_setup.py
	$(BIN)/python benchmarks/quasistatic.py
	$(BIN)/python benchmarks/bench_crack_growth.py
	$(BIN)/python benchmarks/bench_mpi.py
	$(BIN)/python benchmarks/bench_branching.py
	$(BIN)/python benchmarks/bench_lps_static.py
	$(BIN)/python benchmarks/bench_path.py --iteration condensed full
	$(BIN)/python benchmarks/bench_growth.py
	$(BIN)/python benchmarks/bench_petsc.py

# the peer code for the throughput comparison: LAMMPS with PERI and Open MPI, from Debian
bench-peers:
	command -v lmp >/dev/null || (apt-get update -qq && apt-get install -y -qq lammps)

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/ruff format --check src tests benchmarks

format: $(STAMP)
	$(BIN)/ruff format src tests benchmarks

clean:
	rm -rf runs .pytest_cache
