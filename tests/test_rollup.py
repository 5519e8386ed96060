"""Roll-up by a dead end moment: the exact circle of radius EI/M, through full turns."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scenes import cantilever, solve, tip

from fenics_rods.references import rollup_centreline, rollup_tip


def rolled(turns_or_t: float, elements: int, steps: int, **kw) -> object:
    t = turns_or_t
    data = cantilever(
        elements,
        loads=[{"type": "moment", "end": "end", "value": [0.0, 0.0, t]}],
        analysis={"load_steps": steps},
        **kw,
    )
    return solve(data)


@pytest.mark.parametrize(
    ("t", "elements", "steps"), [(2 * math.pi, 64, 16), (4 * math.pi, 128, 32)]
)
def test_closes_into_circles(t, elements, steps):
    """M L/EI = 2 pi and 4 pi: tip back at the clamp with the clamp's director."""
    result = rolled(t, elements, steps)
    gap = np.linalg.norm(tip(result))
    director = np.array(result.summary["tip"]["director"])
    print(f"roll-up t = {t:.4f}, {elements} elements: |r(L) - r(0)| = {gap:.3e}")
    assert gap <= 1e-6
    assert np.linalg.norm(director - [1.0, 0.0, 0.0]) <= 1e-5
    assert result.summary["model"]["planar"]


def test_closure_gap_converges():
    """One circle at 64, 128, 256 elements: measured rates 3.2 and 3.7 (reduced axial rule)."""
    gaps = [np.linalg.norm(tip(rolled(2 * math.pi, n, 16))) for n in (64, 128, 256)]
    rates = [math.log2(gaps[i] / gaps[i + 1]) for i in range(2)]
    print(f"one circle: gaps {gaps}, rates {rates}")
    assert min(rates) > 3.0


@pytest.mark.parametrize("t", [0.7, 3.0])
def test_arbitrary_moment_gives_circle_of_radius_EI_over_M(t):
    """Every vertex lies on the exact arc; in a plane that is no coordinate plane."""
    a = np.array([1.0, 2.0, 2.0]) / 3.0
    n = np.array([2.0, -2.0, 1.0]) / 3.0  # normal to a
    data = cantilever(
        64,
        direction=tuple(a),
        loads=[{"type": "moment", "end": "end", "value": (t * n).tolist()}],
        analysis={"load_steps": 4},
        EA=1e6,
    )
    result = solve(data)
    from fenics_rods.io import gather_centreline

    nodal = gather_centreline(result.model, result.model.rod.comm)
    b = np.cross(n, a)
    exact = rollup_centreline(t, 1.0, 1.0, nodal["S"])
    exact_global = exact[:, :1] * a + exact[:, 1:2] * b
    err = np.max(np.linalg.norm(nodal["r"] - exact_global, axis=1))
    x, y, theta = rollup_tip(t, 1.0, 1.0)
    print(f"roll-up t = {t}: max vertex error {err:.2e}")
    assert err <= 1e-7
    assert np.allclose(tip(result), x * a + y * b, atol=1e-7)
    director = np.array(result.summary["tip"]["director"])
    assert np.allclose(director, math.cos(theta) * a + math.sin(theta) * b, atol=1e-7)


@pytest.mark.parametrize("elements", [4, 6, 7])
def test_coarse_meshes_refuse_the_reduced_rules_spurious_states(elements):
    """One circle in one load step on 4, 6, 7 elements: Newton once "converged" to spurious
    equilibria (cells stretched 2.5-4.7 times between the reduced rule's Gauss points, closure
    gaps 0.11-0.14 L); such states are refused, the step is cut, and the circle is found."""
    result = rolled(2 * math.pi, elements, 1)
    gap = np.linalg.norm(tip(result))
    stretch = result.model.nodal_arrays()["d"]  # unit tangents: the nodal angles below
    angles = np.unwrap(np.arctan2(stretch[:, 1], stretch[:, 0]))
    print(
        f"{elements} elements, one step: closure gap {gap:.1e}, "
        f"{result.static.rejected_steps} steps refused"
    )
    assert gap < 2e-3
    assert abs(np.ptp(angles) - 2 * math.pi) < 1e-2


def test_state_check_names_the_spurious_mode():
    """The check itself, on a state built by hand: every cell's slope doubled at its vertices
    while the vertices stay put stretches the cubic between the reduced rule's points."""
    from fenics_rods.runner import build_model
    from fenics_rods.scene import parse_scene

    model = build_model(parse_scene(cantilever(4, loads=[])))
    assert model.state_check() is None  # the reference state
    values = model.u.x.array.reshape(-1, model.layout.block_size)
    values[:, model.layout.q] *= 4.0
    model.u.x.scatter_forward()
    reason = model.state_check()
    assert reason is not None and "reduced axial rule" in reason


def test_newton_iterations_do_not_grow_with_the_mesh():
    """Issue 14's target: the two-circle roll-up (M L/EI = 4 pi, 20 load steps as a new user
    would set it) takes at 1024 and 4096 elements at most 1.5 times the Newton iterations it
    takes at 64, without a step cut, and closes (tip at the clamp).

    Before the slopes' polar tangent (fenics_rods.solvers.polar) the first load step diverged
    at the finer meshes: 142, 410, 383 iterations with 0, 3, 3 cuts (measured); with it 146,
    121, 121 and none."""
    its = {}
    for elements in (64, 1024, 4096):
        result = rolled(4 * math.pi, elements, 20)
        summary = result.summary
        its[elements] = summary["newton_iterations"]
        gap = np.linalg.norm(tip(result))
        print(f"{elements} elements: {its[elements]} Newton iterations, gap {gap:.2e}")
        assert summary["converged"]
        assert summary["rejected_steps"] == 0
        assert gap <= 2e-6
    assert its[1024] <= 1.5 * its[64]
    assert its[4096] <= 1.5 * its[64]
