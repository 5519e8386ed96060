"""Rods whose stress-free start is singular but whose loaded state is stable: a heavy rod
hanging from a pin (pseudo-transient continuation), its vibration about its own weight and its
release in that mode; and the sliding clamp (Greenhill's end condition with tension)."""

from __future__ import annotations

import logging
import math

import numpy as np
import pytest
from scenes import solve, vertex_fields
from scipy.optimize import brentq

from fenics_rods.errors import SceneError
from fenics_rods.references.greenhill import greenhill_clamped_tension_critical_moment
from fenics_rods.references.hanging import hanging_rod, hanging_rod_frequencies
from fenics_rods.runner import run
from fenics_rods.scene import parse_scene

G = 9.81


def hanging(elements: int, EI: float = 1.0, P: float = 0.0, EA: float = 1e6, **extra) -> dict:
    """A rod of length 1 hanging from a pin at the origin along -e_y, rhoA = 1 under gravity
    g e_y (g = 1 unless given), with a dead force P e_x at the free end."""
    g = extra.pop("g", 1.0)
    loads = [{"type": "gravity", "value": [0.0, -g, 0.0]}]
    if P:
        loads.append({"type": "force", "end": "end", "value": [P, 0.0, 0.0]})
    data = {
        "rod": {
            "length": 1.0,
            "elements": elements,
            "direction": [0.0, -1.0, 0.0],
            "stiffness": {"EA": EA, "EI": EI},
            "inertia": {"rhoA": 1.0},
        },
        "bc": [{"end": "start", "type": "pinned"}],
        "load": loads,
    }
    return data | extra


def test_straight_hanging_rod_carries_the_weight_below_each_section() -> None:
    """No side force: straight, tension n.d = rhoA g (L - S) to 1e-8 (the contact force from
    the balance of forces), stable (no negative eigenvalue; 3D: the two pendulum planes)."""
    result = solve(hanging(32, output={"resultants": True}))
    f = vertex_fields(result)
    d = np.array([0.0, -1.0, 0.0])
    tension = f["contact_force"] @ d
    assert np.abs(tension - (1.0 - f["S"])).max() < 1e-8
    assert np.abs(result.model.nodal_arrays()["r"][:, [0, 2]]).max() < 1e-12
    stability = result.summary["stability"]
    assert stability["stable"] and stability["negative_eigenvalues"] == 0
    assert stability["lowest_eigenvalues"][0] > 0


@pytest.mark.parametrize("EI", [1.0, 0.05])
def test_hanging_rod_with_a_side_force_matches_shooting(EI: float) -> None:
    """Side force P at the free end: the equilibrium against the extensible shooting
    reference (fenics_rods.references.hanging) to 1e-8 at 64 elements, in one load step from
    the singular start; reported stable."""
    P = 0.3
    result = solve(hanging(64, EI=EI, P=P))
    reference = hanging_rod(1.0, EI, 1e6, 1.0, P)
    tip = np.array(result.summary["tip"]["position"][:2])
    error = np.abs(tip - reference.tip).max()
    print(f"EI = {EI}: tip error {error:.1e}, {result.summary['newton_iterations']} iterations")
    assert error < 1e-8
    assert result.summary["stability"]["stable"]


def test_stiff_hanging_rod_turns_like_a_rigid_pendulum() -> None:
    """As EI grows the rod turns rigidly about the pin by tan(theta) = 2 P/(rhoA g L): the
    angle error falls like 1/EI."""
    P = 0.5
    rigid = math.atan(2 * P / 1.0)
    errors = []
    for EI in (1e1, 1e2, 1e3):
        tip = np.array(solve(hanging(16, EI=EI, P=P, EA=1e8)).summary["tip"]["position"])
        errors.append(abs(math.atan2(tip[0], -tip[1]) - rigid))
    print(f"rigid pendulum angle errors {errors}")
    assert errors[0] / errors[1] == pytest.approx(10.0, rel=0.05)
    assert errors[1] / errors[2] == pytest.approx(10.0, rel=0.05)
    assert errors[2] < 1e-5


def test_modes_of_the_hanging_rod_about_its_weight() -> None:
    """Modal analysis about the hanging state: the pendulum pair (two planes) at the first
    frequency of the heavy rod with bending, then the next pair."""
    EI = 0.1
    data = hanging(64, EI=EI, EA=1e8, g=G, analysis={"type": "modal", "modes": 4})
    result = solve(data)
    modes = result.summary["modes"]
    assert modes["about"] == "static state"
    omega = np.array(modes["omega"])
    expected = np.repeat(hanging_rod_frequencies(1.0, EI, 1.0, G, 2), 2)
    print(f"hanging rod modes {omega} vs {expected}")
    assert np.allclose(omega, expected, rtol=1e-6)


def test_hanging_rod_released_in_its_pendulum_mode() -> None:
    """Released from its own weight's equilibrium in its first (pre-stressed) mode with a
    small amplitude: the period of the tip's swing is 2 pi/omega_1 of the heavy rod with
    bending, to 1e-4 (energy scheme, dt = T/400)."""
    EI = 0.1
    omega = hanging_rod_frequencies(1.0, EI, 1.0, G, 1)[0]
    period = 2 * math.pi / omega
    gravity = {"type": "gravity", "value": [0.0, -G, 0.0]}
    data = hanging(32, EI=EI, EA=1e7, g=G)
    data["initial"] = {"state": "static", "load": [gravity], "mode": 1, "amplitude": 1e-4}
    data["analysis"] = {"type": "dynamic", "t_end": 2.5 * period, "dt": period / 400}
    result = run(parse_scene(data))
    assert result.converged, result.summary["message"]
    t = np.array([row["t"] for row in result.history])
    swing = np.array([[row["tip_x"], row["tip_z"]] for row in result.history])
    s = swing @ (swing[0] / np.linalg.norm(swing[0]))
    crossings = [
        t[k] - s[k] * (t[k + 1] - t[k]) / (s[k + 1] - s[k])
        for k in range(len(s) - 1)
        if s[k] * s[k + 1] < 0
    ]
    measured = 2 * np.mean(np.diff(crossings))
    print(f"pendulum mode period {measured} vs {period}: {abs(measured / period - 1):.1e}")
    assert len(crossings) >= 4
    assert measured == pytest.approx(period, rel=1e-4)


def greenhill(phi: float, tension: float, elements: int) -> dict:
    """A rod clamped at the start, its end clamped but sliding along the axis under a dead
    tension, turned about the axis by phi (the mixed principle)."""
    return {
        "rod": {
            "length": 1.0,
            "elements": elements,
            "stiffness": {"EA": 1e8, "EI": 1.0, "GJ": 1.0},
        },
        "bc": [
            {"end": "start", "type": "clamped"},
            {"end": "end", "type": "clamped", "slide": True, "twist": phi},
        ],
        "load": [{"type": "force", "end": "end", "value": [tension, 0.0, 0.0]}],
    }


def test_sliding_clamp_lets_the_end_slide_under_tension() -> None:
    """Below the critical twist: the end slides by N L/EA under the tension, stays on the axis,
    and the rod is uniformly twisted and stable."""
    N, EA = 5.0, 1e8
    result = solve(greenhill(3.0, N, 16))
    tip = np.array(result.summary["tip"]["position"])
    assert tip[0] == pytest.approx(1.0 + N / EA, rel=1e-12)
    assert np.abs(tip[1:]).max() < 1e-12
    assert result.summary["tip"]["twist"] == pytest.approx(3.0, rel=1e-10)
    assert result.summary["stability"]["stable"]


def test_greenhill_with_tension_through_a_sliding_clamp() -> None:
    """The critical twist of the clamped rod under tension N: where the lowest eigenvalue of
    the twisted, tensioned straight state changes sign, against the closed-form determinant
    (fenics_rods.references.greenhill), to 1e-6 at 96 elements; above it two unstable modes
    (the isotropic pair)."""
    logging.disable(logging.WARNING)  # the unstable states above critical warn
    try:
        N = 5.0
        critical = greenhill_clamped_tension_critical_moment(1.0, 1.0, N)  # GJ = 1: Phi = M

        def lowest(phi: float) -> float:
            result = solve(greenhill(phi, N, 96))
            return result.summary["stability"]["lowest_eigenvalues"][0]

        found = brentq(lowest, 0.99 * critical, 1.01 * critical, xtol=1e-10)
        above = solve(greenhill(1.05 * critical, N, 32)).summary["stability"]
    finally:
        logging.disable(logging.NOTSET)
    print(f"Greenhill with tension: {found} vs {critical}: {abs(found / critical - 1):.1e}")
    assert found == pytest.approx(critical, rel=1e-6)
    assert not above["stable"] and above["negative_eigenvalues"] == 2


@pytest.mark.parametrize(
    ("change", "key", "words"),
    [
        ({"direction": [0.0, 1.0, 0.0]}, "bc[1].direction", "must not turn"),
        ({"rotation": [0.0, 1.0, 0.0]}, "bc[1].rotation", "only about its axis"),
        ({"type": "free"}, "bc[1].slide", 'only a "clamped" or "pinned" end'),
    ],
)
def test_sliding_clamp_is_refused_where_its_axis_is_not_held(change, key, words) -> None:
    data = greenhill(1.0, 1.0, 4)
    data["bc"][1].pop("twist")
    data["bc"][1] |= change
    with pytest.raises(SceneError, match=words) as err:
        parse_scene(data)
    assert err.value.key == key


def test_a_rod_sliding_at_both_ends_is_refused() -> None:
    data = greenhill(1.0, 1.0, 4)
    data["bc"][0]["slide"] = True
    with pytest.raises(SceneError, match="slide as a whole"):
        parse_scene(data)
