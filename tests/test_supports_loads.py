"""Axial pull, end torque, distributed loads, gravity and moving supports against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scenes import cantilever, solve, tip

from fenics_rods.references import axial_pull_tip, end_torque_twist

A = np.array([2.0, -1.0, 2.0]) / 3.0  # a rod direction that is no coordinate axis


def test_axial_pull_along_a_skew_axis():
    """The clamp leaves |r'| free: the tip reaches L (1 + P/EA) along the rod exactly."""
    P, EA = 30.0, 1e3
    data = cantilever(
        16,
        EA=EA,
        direction=tuple(A),
        loads=[{"type": "force", "end": "end", "value": (P * A).tolist()}],
    )
    result = solve(data)
    assert np.allclose(tip(result), axial_pull_tip(P, 1.0, EA) * A, rtol=0, atol=1e-12)
    assert result.summary["tip"]["director"] == pytest.approx(A.tolist(), abs=1e-12)


def test_end_torque_twists_and_leaves_r_alone():
    T, GJ = 0.35, 0.7
    data = cantilever(16, GJ=GJ, loads=[{"type": "torque", "end": "end", "value": T}])
    result = solve(data)
    assert result.summary["tip"]["twist"] == pytest.approx(end_torque_twist(T, 1.0, GJ), rel=1e-12)
    assert np.allclose(tip(result), [1.0, 0.0, 0.0], atol=1e-14)
    assert any(f.startswith("psi") for f in result.summary["model"]["fields"])


def test_only_the_effects_asked_for_are_solved():
    """No torque: no psi. A planar scene: planar unknowns, unless effects.planar = false."""
    force = [{"type": "force", "end": "end", "value": [0.0, 0.3, 0.4]}]
    planar = solve(cantilever(8, loads=force))
    full = solve(cantilever(8, loads=force, effects={"planar": False}))
    twisted = solve(
        cantilever(8, GJ=1.0, loads=force + [{"type": "torque", "end": "end", "value": 0.1}])
    )
    assert planar.summary["model"]["dofs"] == 9 * 4  # (rho, q) in the plane
    assert full.summary["model"]["dofs"] == 9 * 6
    assert twisted.summary["model"]["dofs"] == 9 * 6  # + (psi, psi')
    assert planar.summary["tip"]["twist"] == full.summary["tip"]["twist"] == 0.0
    assert np.allclose(tip(planar), tip(full), atol=1e-12)
    assert np.allclose(tip(planar), tip(twisted), atol=1e-12)  # psi decouples from r here
    assert twisted.summary["tip"]["twist"] == pytest.approx(0.1, rel=1e-12)


def test_distributed_torque():
    """GJ psi'' = -m, psi(0) = 0, psi'(L) = 0: psi(L) = m L^2/(2 GJ).

    psi is a quadratic here, which the cubic Hermite twist represents exactly.
    """
    m, GJ = 0.2, 0.5
    data = cantilever(8, GJ=GJ, loads=[{"type": "distributed_torque", "value": m}])
    assert solve(data).summary["tip"]["twist"] == pytest.approx(m / (2 * GJ), rel=1e-12)


@pytest.mark.parametrize("kind", ["distributed_force", "gravity"])
def test_small_uniform_load_matches_beam_theory(kind):
    """Tip deflection q L^4/(8 EI); q = 1e-5 keeps the nonlinear correction below 1e-9."""
    q = 1e-5
    e = np.cross(A, [0.0, 0.0, 1.0])
    e /= np.linalg.norm(e)
    if kind == "gravity":
        rho_a = 2.0
        load = {"type": "gravity", "value": (q / rho_a * e).tolist()}
        extra = {"rod": {"inertia": {"rhoA": rho_a}}}
    else:
        load = {"type": "distributed_force", "value": (q * e).tolist()}
        extra = {}
    data = cantilever(16, EA=1e8, direction=tuple(A), loads=[load])
    if extra:
        data["rod"] |= extra["rod"]
    deflection = (tip(solve(data)) - A) @ e
    assert deflection == pytest.approx(q / 8.0, rel=1e-6)


def test_moving_clamp_translates_and_turns_a_free_rod_rigidly():
    """Clamp moved to p and turned to b over the load steps: the rod follows rigidly."""
    p = np.array([0.3, -0.2, 0.5])
    b = np.array([0.0, 0.6, 0.8])
    data = cantilever(16, analysis={"load_steps": 4})
    data["bc"] = [
        {"end": "start", "type": "clamped", "position": p.tolist(), "direction": b.tolist()}
    ]
    result = solve(data)
    assert np.allclose(tip(result), p + b, atol=1e-10)
    assert np.allclose(result.summary["tip"]["director"], b, atol=1e-10)


def test_clamped_clamped_end_pulled_apart():
    """Both ends clamped, the end moved by delta along the rod: N = EA delta/L, straight."""
    delta, EA = 0.01, 50.0
    data = cantilever(8, EA=EA)
    data["bc"].append({"end": "end", "type": "clamped", "position": [1.0 + delta, 0.0, 0.0]})
    result = solve(data)
    nodal = result.model.nodal_arrays()
    assert np.allclose(nodal["r"][:, 0], nodal["S"] * (1 + delta), atol=1e-12)


def test_prescribed_end_twist():
    """A clamp turned by phi about the tangent: psi linear, psi(L) = phi, no torque needed.

    Four-field forced (its psi-conjugate twist); "auto" takes the mixed principle, since an end
    rotation about the tangent couples twist and writhe: the same straight, uniformly twisted
    state, the section axis at the end turned by phi."""
    data = cantilever(8, GJ=1.0)
    data["bc"].append({"end": "end", "type": "clamped", "twist": 2.5})
    data["analysis"] = {"principle": "four-field"}
    result = solve(data)
    nodal = result.model.nodal_arrays()
    assert np.allclose(nodal["psi"], 2.5 * nodal["S"], atol=1e-12)
    data["analysis"] = {"load_steps": 2}
    mixed = solve(data)
    assert mixed.summary["model"]["principle"] == "mixed"
    tip_state = mixed.model.end_state("end")
    assert tip_state["twist"] == pytest.approx(2.5, rel=1e-6)
    assert np.allclose(tip_state["e1"], [0.0, math.cos(2.5), math.sin(2.5)], atol=1e-12)
    assert np.abs(mixed.model.nodal_arrays()["r"][:, 1:]).max() < 1e-12


def test_pinned_pinned_cable_sags_symmetrically():
    """A pinned-pinned rod under its weight: symmetric sag, energy balance of a beam at small q."""
    q = 1e-6
    data = cantilever(32, EA=1e8, loads=[{"type": "gravity", "value": [0.0, -q, 0.0]}])
    data["rod"]["inertia"] = {"rhoA": 1.0}
    data["bc"] = [{"end": "start", "type": "pinned"}, {"end": "end", "type": "pinned"}]
    result = solve(data)
    nodal = result.model.nodal_arrays()
    mid = np.argmin(abs(nodal["S"] - 0.5))
    # simply supported beam: w(L/2) = 5 q L^4/(384 EI)
    assert -nodal["r"][mid, 1] == pytest.approx(5 * q / 384, rel=1e-6)
    assert math.isclose(nodal["r"][-1, 0], 1.0, abs_tol=1e-14)
