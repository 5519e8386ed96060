"""Stability of static states: the count of negative eigenvalues of the tangent (the inertia
of its LDL^T factorisation), against the closed-form critical loads of the Euler column and
of Greenhill's clamped rod; converged but unstable states are reported as such."""

from __future__ import annotations

import logging
import math

import pytest
from scenes import cantilever, solve

from fenics_rods.references.kirchhoff import greenhill_clamped_critical_moment

#: Euler's critical load of a clamped-free column, pi^2 EI / (4 L^2) (EI = L = 1)
EULER_CANTILEVER = math.pi**2 / 4


def column(ratio: float, planar: bool) -> dict:
    """The issue's column: clamped, a dead compressive tip force ratio * P_cr, 32 elements,
    10 load steps, solved in 3D, or in the plane that a lateral force of 1e-9 P_cr fixes
    (an axial load alone determines no plane)."""
    load = [{"type": "force", "end": "end", "value": [-ratio * EULER_CANTILEVER, 0.0, 0.0]}]
    if planar:
        load.append({"type": "force", "end": "end", "value": [0.0, 1e-9 * EULER_CANTILEVER, 0.0]})
    effects = {"planar": planar}
    return cantilever(32, loads=load, effects=effects, analysis={"load_steps": 10})


@pytest.mark.parametrize(("planar", "unstable_modes"), [(True, 1), (False, 2)])
def test_compressed_column_above_euler_load_is_reported_unstable(
    planar: bool, unstable_modes: int, caplog: pytest.LogCaptureFixture
) -> None:
    """At 1.39 P_cr Newton converges to the straight state, which is an equilibrium but not a
    stable one: one unstable mode in the plane, two in 3D (the two bending planes), a warning
    naming them; at 0.9 P_cr the same scene is stable."""
    with caplog.at_level(logging.WARNING):
        above = solve(column(1.39, planar))
    stability = above.summary["stability"]
    assert abs(above.summary["tip"]["position"][1]) < 1e-6  # the straight, unstable state
    assert not stability["stable"]
    assert stability["negative_eigenvalues"] == unstable_modes
    assert stability["lowest_eigenvalues"][0] < 0
    assert any("unstable" in r.getMessage() for r in caplog.records)
    below = solve(column(0.9, planar)).summary["stability"]
    assert below["stable"] and below["negative_eigenvalues"] == 0
    assert below["lowest_eigenvalues"][0] > 0


@pytest.mark.parametrize(("ratio", "unstable_modes"), [(0.9, 0), (1.2, 2)])
def test_greenhill_rod_twisted_by_its_end_rotation(ratio: float, unstable_modes: int) -> None:
    """Both ends clamped, EI = 1, GJ = 0.7, the end turned by ratio * Phi_cr about the axis
    (Phi_cr = M_cr L / GJ, M_cr from tan(x/2) = x/2): straight and stable below, straight and
    unstable in two planes above (at 1.2 Phi_cr = 15.4 rad: the issue's case)."""
    gj = 0.7
    phi = ratio * greenhill_clamped_critical_moment(1.0, 1.0) / gj
    data = cantilever(32, GJ=gj, analysis={"load_steps": 12})
    data["bc"] = [
        {"end": "start", "type": "clamped"},
        {"end": "end", "type": "clamped", "rotation": [phi, 0.0, 0.0]},
    ]
    logging.disable(logging.WARNING)  # the unstable state warns
    try:
        result = solve(data)
    finally:
        logging.disable(logging.NOTSET)
    assert result.summary["tip"]["twist"] == pytest.approx(phi, rel=1e-8)
    stability = result.summary["stability"]
    assert stability["negative_eigenvalues"] == unstable_modes
    assert stability["stable"] == (unstable_modes == 0)


def test_elastica_and_rollup_are_stable_at_every_load_step() -> None:
    """The benchmarks' elastica (P L^2/EI = 2) and roll-up (M L/EI = 2 pi) with
    stability = "steps": every accepted state is stable, and history.csv's rows say so."""
    elastica = cantilever(
        32,
        loads=[{"type": "force", "end": "end", "value": [0.0, 2.0, 0.0]}],
        analysis={"load_steps": 4, "stability": "steps"},
    )
    rollup = cantilever(
        32,
        GJ=1.0,
        loads=[{"type": "moment", "end": "end", "value": [0.0, 0.0, 2 * math.pi]}],
        analysis={"load_steps": 8, "stability": "steps"},
    )
    for data in (elastica, rollup):
        result = solve(data)
        rows = result.history
        assert len(rows) >= 4
        assert all(row["stable"] for row in rows)
        assert all(row["negative_eigenvalues"] == 0 for row in rows)
        assert result.summary["stability"]["stable"]
