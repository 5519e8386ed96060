"""mpirun -n 2 reproduces the serial results (to 1e-10) and the 1D ghost-mode bug stays fixed."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from mpi_cases import CASES, ORBITS, exterior_facets, solve_case

from fenics_rods.references import extensible_elastica

pytestmark = pytest.mark.mpi


@pytest.fixture(scope="module")
def parallel(tmp_path_factory, run_mpi):
    """Results of tests/mpi_cases.py under mpirun -n 2 (one MPI job for the whole module)."""
    out = tmp_path_factory.mktemp("mpi") / "results.json"
    proc = run_mpi(["tests/mpi_cases.py", str(out)], n=2)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return json.loads(out.read_text())


@pytest.mark.parametrize("name", list(CASES))
def test_two_ranks_match_serial(parallel, name):
    serial = solve_case(name)
    par = parallel[name]
    assert serial["converged"] and par["converged"]
    assert parallel["mpi_size"] == 2
    for key in ("position", "director"):
        assert np.allclose(par["tip"][key], serial["tip"][key], rtol=0, atol=1e-10), key
    assert math.isclose(par["tip"]["twist"], serial["tip"]["twist"], abs_tol=1e-10)
    if name in ORBITS:  # unique up to a symmetry: what it leaves unchanged (mpi_cases.ORBITS)
        assert par["energy"] == pytest.approx(serial["energy"], rel=1e-9)
    else:
        diff = np.max(np.abs(np.array(par["vertices"]) - np.array(serial["vertices"])))
        assert diff <= 1e-10
    if serial["stability"] is not None:
        # the same count; the lowest eigenvalues to the round-off of a tangent with
        # EA L^2/EI = 1e8 (measured: 3.4e-8 relative on the graded case)
        assert (
            par["stability"]["negative_eigenvalues"] == serial["stability"]["negative_eigenvalues"]
        )
        assert np.allclose(
            par["stability"]["lowest_eigenvalues"],
            serial["stability"]["lowest_eigenvalues"],
            rtol=1e-6,
        )
    if serial["buckling"] is not None:  # linear buckling: the critical load factors
        assert np.allclose(par["buckling"], serial["buckling"], rtol=1e-10, atol=0)
    # critical points located on the path: both bracket their root to 1e-10 relative
    assert np.allclose(par["critical"], serial["critical"], rtol=1e-9, atol=0)
    assert len(par["critical"]) == len(serial["critical"])
    if serial["tip_history"] is not None:  # 100 time steps
        assert np.allclose(par["tip_history"], serial["tip_history"], rtol=0, atol=1e-9)
    if serial["resultants"] is not None:  # n, m (mu, eta; e1, e2) at both ends
        for end, fields in serial["resultants"].items():
            for name, value in fields.items():
                other = par["resultants"][end][name]
                assert np.allclose(other, value, rtol=0, atol=1e-9), (end, name)
    if serial["omega"] is not None:  # a pre-stressed modal case
        # the pre-stressed states agree to ~1e-10 (Newton's step test), the frequencies to 1e-9
        assert np.allclose(par["omega"], serial["omega"], rtol=1e-9, atol=0)


def test_graded_flipped_mesh_on_two_ranks_is_exact(parallel):
    ref = extensible_elastica(10.0, 1e8)
    r = parallel["graded_flipped"]["tip"]["position"]
    err = math.hypot(r[0] - ref.x_tip, r[1] - ref.y_tip) / math.hypot(ref.x_tip - 1, ref.y_tip)
    assert err <= 1e-6


def test_process_boundaries_are_not_exterior_facets(parallel):
    """With DOLFINx's default GhostMode.none, rank-boundary vertices count as boundary."""
    assert parallel["exterior_facets"] == {"topological": 2, "ds_measure": 2.0, "tagged_ends": 2}
    assert exterior_facets() == {"topological": 2, "ds_measure": 2.0, "tagged_ends": 1}


def test_cli_under_mpirun_matches_serial(tmp_path, run_mpi):
    out = tmp_path / "par"
    proc = run_mpi(["-m", "fenics_rods", "run", "demos/elastica.toml", "--out", str(out)], n=2)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["mpi_size"] == 2 and summary["converged"]
    ref = extensible_elastica(5.0, 1e4)
    r = summary["tip"]["position"]
    assert math.hypot(r[0] - ref.x_tip, r[1] - ref.y_tip) < 1e-6
    assert (out / "rod.xdmf").is_file() and (out / "rod.h5").is_file()
