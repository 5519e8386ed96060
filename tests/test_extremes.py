"""Scale extremes: the elastica (P L^2/EI = 2) with lengths from 1e-6 to 1e6 and EA L^2/EI from
1 to 1e12 converges to the shooting reference with the accuracy of its mesh, and the same
dimensionless answer at every length (unit scaling); one element on more ranks than elements.

Found by this table: with L = 1e6 (EI = 1, so forces of 1e-12) the fixed SNES atol = 1e-12
accepted the unsolved start after 0 iterations as converged, and PETSc's LU took the entries
EI/h^3 = 1e-18 for zero pivots; both are scale-free now (fenics_rods.solvers.statics)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scenes import cantilever, solve

from fenics_rods.references import extensible_elastica
from fenics_rods.runner import run
from fenics_rods.scene import parse_scene

#: the elastica's tip error against shooting at 64 elements (measured 1.1e-8 at EA L^2/EI = 1,
#: 1.1e-9 at 1e4, 5.6e-9 at 1e8 and 1e12: the reduced axial rule near inextensibility)
ACCURACY_64 = 3e-8


def elastica(length: float, slenderness: float, elements: int = 64) -> dict:
    ei = 1.0
    data = cantilever(
        elements,
        EA=slenderness * ei / length**2,
        EI=ei,
        loads=[{"type": "force", "end": "end", "value": [0.0, 2.0 * ei / length**2, 0.0]}],
        analysis={"load_steps": 4},
    )
    data["rod"]["length"] = length
    return data


@pytest.mark.parametrize("slenderness", [1.0, 1e4, 1e12])
def test_any_length_gives_the_same_dimensionless_elastica(slenderness: float) -> None:
    ref = extensible_elastica(2.0, slenderness)
    tips = {}
    for length in (1e-6, 1.0, 1e6):
        result = solve(elastica(length, slenderness))
        tips[length] = np.array(result.summary["tip"]["position"][:2]) / length
    print(f"EA L^2/EI = {slenderness:g}: tips {tips}")
    for tip in tips.values():
        assert np.linalg.norm(tip - [ref.x_tip, ref.y_tip]) < ACCURACY_64
        assert np.abs(tip - tips[1.0]).max() < 1e-10


def test_one_element(tmp_path) -> None:
    """A single element converges to its coarse answer (8e-3 from the reference at
    EA L^2/EI = 1e4) at any length."""
    ref = extensible_elastica(2.0, 1e4)
    for length in (1e-6, 1e6):
        result = solve(elastica(length, 1e4, elements=1))
        tip = np.array(result.summary["tip"]["position"][:2]) / length
        assert np.linalg.norm(tip - [ref.x_tip, ref.y_tip]) < 1e-2


@pytest.mark.mpi
def test_more_ranks_than_elements(tmp_path, run_mpi) -> None:
    """One element on 2 ranks gives the serial answer."""
    scene = tmp_path / "one.toml"
    scene.write_text(
        "[rod]\nlength = 1.0\nelements = 1\n[rod.stiffness]\nEA = 1e4\nEI = 1.0\n"
        '[[bc]]\nend = "start"\ntype = "clamped"\n'
        '[[load]]\ntype = "force"\nend = "end"\nvalue = [0.0, 2.0, 0.0]\n[output]\npng = false\n'
    )
    proc = run_mpi(["-m", "fenics_rods", "run", str(scene), "--out", str(tmp_path / "two")])
    assert proc.returncode == 0, proc.stderr
    parallel = json.loads((tmp_path / "two" / "summary.json").read_text())["tip"]["position"]
    serial = solve(elastica(1.0, 1e4, elements=1)).summary["tip"]["position"]
    assert np.allclose(parallel, serial, rtol=0, atol=1e-10)


def test_a_mesh_too_fine_for_double_precision_says_so() -> None:
    """10^5 elements: the stiffness of this fourth-order problem has a condition number of
    about 1e20 (~N^4), and the LU of the straight rod's tangent leaves ||J du + F|| = 33 ||F||
    (measured; 0.68 at 16384 elements, which converge). The run is not converged, says why and
    what to do, and stops at the first failed step instead of halving it ten times (halving
    cannot help; the advice to take more load steps would be wrong)."""
    data = cantilever(
        100_000,
        loads=[{"type": "moment", "end": "end", "value": [0.0, 0.0, np.pi / 2]}],
        analysis={"load_steps": 4},
    )
    summary = run(parse_scene(data)).summary
    print(summary["message"])
    assert not summary["converged"]
    assert "not accurate in double precision" in summary["message"]
    assert "rod.elements" in summary["message"]
    assert summary["rejected_steps"] == 1


def test_a_load_path_that_only_crawls_ends() -> None:
    """The elastica P L^2/EI = 10 on one element in one load step converges only in ever
    smaller steps past lambda = 0.57 (each success at 26-28 Newton iterations, so the step
    never grows back): it went on for over ten minutes in steps of 2^-15. The step is not cut
    below 2^-max_step_cuts of the nominal one: the path ends, not converged, saying so."""
    data = cantilever(1, loads=[{"type": "force", "end": "end", "value": [0.0, 10.0, 0.0]}])
    result = run(parse_scene(data | {"analysis": {"load_steps": 1}}))
    assert not result.converged
    message = result.summary["message"]
    assert "did not converge" in message and "2^-10 of the nominal" in message, message
    assert result.summary["newton_iterations"] < 2000


def test_a_diverging_secant_predictor_is_abandoned_early() -> None:
    """The mixed model under a tip force and a torque (64 elements, 2 load steps): the second
    step's secant predictor, extrapolated from the straight state, starts Newton at 1.7e3
    times standing still's residual and diverges (to 1e13). It ran to the 30-iteration cap
    before standing still converged in 7 (44 iterations in all); abandoned once its residual
    passes SECANT_CEILING times its start's, it costs a few. The answer is the same either
    way: the tip against a run in 8 load steps, whose secants all converge."""
    loads = [
        {"type": "force", "end": "end", "value": [0.0, 1.0, 1.5]},
        {"type": "torque", "end": "end", "value": 0.8},
    ]

    def scene(steps: int) -> dict:
        data = cantilever(64, GJ=0.7, loads=loads, effects={"planar": False})
        return data | {"analysis": {"load_steps": steps, "principle": "mixed"}}

    two = run(parse_scene(scene(2))).summary
    assert two["converged"], two["message"]
    in_steps = sum(step["iterations"] for step in two["load_steps"])
    assert two["newton_iterations"] - in_steps <= 10, (two["newton_iterations"], in_steps)
    eight = run(parse_scene(scene(8))).summary
    tip = np.array(two["tip"]["position"])
    assert np.allclose(tip, eight["tip"]["position"], atol=1e-9)
