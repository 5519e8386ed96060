# fenics_rods developer tasks.  `make test` is what CI runs (.ci/run).
VENV ?= .venv
PY := $(VENV)/bin/python

# Keep BLAS/OpenMP single-threaded: MPI tests run several ranks on few cores.
export OMP_NUM_THREADS ?= 1
export OPENBLAS_NUM_THREADS ?= 1

.PHONY: help setup test demo lint bench clean

help:
	@echo "make setup  - create $(VENV) with DOLFINx 0.11, pyvista, pytest, ruff"
	@echo "make test   - run the whole test suite (serial + mpirun -n 2 tests)"
	@echo "make demo   - run demos/elastica.toml into out/demo"
	@echo "make lint   - ruff check + ruff format --check"
	@echo "make bench  - run benchmarks/run_all.py"
	@echo "make clean  - remove out/ and caches (keeps $(VENV))"

setup:
	FENICS_RODS_VENV="$(VENV)" bash scripts/setup.sh

test: setup
	$(PY) -m pytest -q

demo: setup
	$(VENV)/bin/fenics-rods run demos/elastica.toml --out out/demo
	@echo "results in out/demo/: summary.json, rod.xdmf, rod.png"

lint:
	$(VENV)/bin/ruff check . && $(VENV)/bin/ruff format --check .

bench: setup
	$(PY) benchmarks/run_all.py

clean:
	rm -rf out/ .pytest_cache/ .ruff_cache/ build/ dist/ ./*.egg-info
	find . -path ./$(VENV) -prune -o -path ./.git -prune -o \
		-type d -name __pycache__ -prune -exec rm -rf {} +
