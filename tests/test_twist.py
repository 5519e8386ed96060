"""Prescribed end rotations of any size with the mixed principle: a straight rod clamped at
both ends and turned at one end about its axis by Phi reaches the uniformly twisted straight
state for every load stepping, mesh, grading and direction (no lost turn, no twist hidden in
a cell), and the state checks refuse what is not resolved."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scenes import cantilever

from fenics_rods.runner import run
from fenics_rods.scene import parse_scene


def twisted(
    phi: float,
    elements: int,
    load_steps: int,
    key: str = "twist",
    direction: tuple[float, float, float] = (1.0, 0.0, 0.0),
    grading: float = 1.0,
) -> dict:
    """EA = 1e4, EI = 1, GJ = 0.7 (the external benchmark's rod), both ends clamped, the end
    turned by phi about the rod's axis (``twist`` or a ``rotation`` vector)."""
    axis = np.array(direction) / np.linalg.norm(direction)
    data = cantilever(elements, GJ=0.7, direction=tuple(axis))
    data["rod"]["grading"] = grading
    end = {"end": "end", "type": "clamped"}
    end |= {"twist": phi} if key == "twist" else {"rotation": (phi * axis).tolist()}
    data["bc"].append(end)
    data["analysis"] = {"load_steps": load_steps}
    return data


def check_uniform_twist(data: dict, phi: float) -> dict:
    """Solve; the tip twist is phi to 1e-6 and every vertex lies on the axis (1e-9)."""
    result = run(parse_scene(data))
    assert result.converged, result.summary["message"]
    assert result.summary["model"]["principle"] == "mixed"
    axis = np.array(data["rod"]["direction"])
    nodes = result.model.nodal_arrays()
    off_axis = np.abs(nodes["r"] - np.outer(nodes["S"], axis)).max()
    assert result.summary["tip"]["twist"] == pytest.approx(phi, abs=1e-6)
    assert off_axis < 1e-9
    return result.summary


#: the flagged runs of the external sweep (issue: Phi, elements, load steps), each of which
#: had exited 0 with a wrong twist
FLAGGED = [
    (3, 32, 1),
    (3, 32, 2),
    (6, 16, 1),
    (6, 32, 1),
    (6, 50, 1),
    (6, 64, 1),
    (6, 64, 2),
    (9, 32, 1),
    (9, 50, 5),
    (12, 16, 1),
    (12, 32, 1),
    (12, 50, 1),
    (12, 64, 1),
    (12, 32, 2),
    (12, 32, 10),
    (12, 32, 7),
    (12, 50, 7),
]


@pytest.mark.parametrize(("phi", "elements", "steps"), FLAGGED)
def test_flagged_runs_reach_the_uniform_twist(phi: float, elements: int, steps: int) -> None:
    summary = check_uniform_twist(twisted(phi, elements, steps), phi)
    if phi / steps > math.pi / 4:  # more than 45 degrees per step was asked for
        assert "at most 45 degrees" in summary["load_stepping"]


@pytest.mark.parametrize(
    ("phi", "elements", "steps", "direction", "grading", "key"),
    [
        (6, 16, 1, (2.0, -1.0, 2.0), 1.0, "rotation"),
        (12, 50, 13, (2.0, -1.0, 2.0), 1.0, "rotation"),
        (9, 32, 40, (2.0, -1.0, 2.0), 1.0, "twist"),
        (12, 64, 7, (1.0, 0.0, 0.0), 0.2, "twist"),
        (6, 50, 3, (1.0, 0.0, 0.0), 0.2, "rotation"),
        (3, 16, 1, (0.0, 1.0, 1.0), 5.0, "twist"),
    ],
)
def test_skew_and_graded_rods_reach_the_uniform_twist(
    phi, elements, steps, direction, grading, key
):
    """A rod along a skew direction turned about its own axis, and graded meshes (fine at
    either end), by twist or rotation vector (benchmarks/bench_twist_sweep.py runs the whole
    grid)."""
    check_uniform_twist(twisted(phi, elements, steps, key, direction, grading), phi)


def test_stretched_rod_with_a_section_twisted_near_its_critical_twist() -> None:
    """The external suite's section case: circle r = 0.01, E = 1e6, G = E/3, 50 elements,
    the end moved to x = 1.00025 and turned by 14.079 (0.9 of its critical twist) in 10 load
    steps: the uniform twist, and the lowest bending frequency a double one (isotropy)."""
    data = {
        "rod": {
            "length": 1.0,
            "elements": 50,
            "section": {"shape": "circle", "radius": 0.01},
            "material": {"E": 1e6, "G": 1e6 / 3, "density": 1.0},
        },
        "bc": [
            {"end": "start", "type": "clamped"},
            {"end": "end", "type": "clamped", "position": [1.00025, 0, 0], "twist": 14.079},
        ],
        "analysis": {"type": "modal", "modes": 2, "load_steps": 10},
    }
    result = run(parse_scene(data))
    assert result.converged, result.summary["message"]
    assert result.summary["tip"]["twist"] == pytest.approx(14.079, abs=1e-6)
    assert np.abs(result.model.nodal_arrays()["r"][:, 1:]).max() < 1e-9
    w2 = result.summary["modes"]["omega_squared"]
    assert w2[0] > 0 and w2[1] == pytest.approx(w2[0], rel=1e-8)


def test_a_cell_twisted_by_more_than_a_quarter_turn_is_not_resolved() -> None:
    """4 elements turned by 2.5 turns: each cell would carry 3.9 rad, which its drill angle
    (an atan2) cannot represent: not converged, with the reason (never a wrong twist)."""
    result = run(parse_scene(twisted(5 * math.pi, 4, 20) | {"analysis": {"max_step_cuts": 2}}))
    assert not result.converged
    assert "does not resolve the twist" in result.summary["message"] or (
        "did not converge" in result.summary["message"]
    )
