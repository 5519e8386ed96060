#!/usr/bin/env bash
# The long scene fuzz: 10,000 mutated scenes parsed and 200 small valid scenes solved
# (tests/test_fuzz.py with FENICS_RODS_FUZZ=long; the suite runs 300 and 8). Its findings are
# fixed in the code and kept as regression cases in the tests.
set -euo pipefail
cd -- "$(dirname -- "${BASH_SOURCE[0]}")/.."
FENICS_RODS_FUZZ=long OMP_NUM_THREADS=1 "${FENICS_RODS_VENV:-.venv}/bin/python" -m pytest -q -s \
    -p no:cacheprovider tests/test_fuzz.py "$@"
