"""The centrifugal load of a spinning rod ([[load]] type = "centrifugal"): the steady state in
the co-rotating frame against the exact stretch of a rotating extensible rod, and the rod
released from it with the matching angular velocity (a relative equilibrium) staying steady."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scenes import solve

from fenics_rods.errors import SceneError
from fenics_rods.scene import parse_scene

EA, OMEGA = 1e4, 50.0  # k L = omega L sqrt(rho A/EA) = 0.5 (rho A = 1, L = 1)


def spinning(elements: int, **extra) -> dict:
    """A rod of length 1 along e1, pinned at the origin, spinning at OMEGA about e3."""
    return {
        "rod": {
            "length": 1.0,
            "elements": elements,
            "stiffness": {"EA": EA, "EI": 1.0},
            "inertia": {"rhoA": 1.0},
        },
        "bc": [{"end": "start", "type": "pinned"}],
        "load": [{"type": "centrifugal", "omega": [0.0, 0.0, OMEGA]}],
        "analysis": {"load_steps": 2, "stability": "off"},
        "output": {"png": False, "xdmf": False},
    } | extra


def exact_tip() -> float:
    """EA u'' + rho A omega^2 (s + u) = 0, u(0) = 0, u'(L) = 0: u = sin(ks)/(k cos kL) - s."""
    k = OMEGA * math.sqrt(1.0 / EA)
    return math.tan(k) / k


@pytest.mark.parametrize("planar", ["auto", False])
def test_spinning_rod_stretches_as_the_exact_solution(planar) -> None:
    """The steady state (64 el.): tip at the exact r(L) = tan(kL)/k to 1e-8 relative to its
    displacement, in the plane normal to the spin (planar unknowns) and in 3D alike."""
    result = solve(spinning(64, effects={"planar": planar}))
    tip = result.summary["tip"]["position"]
    assert result.summary["model"]["planar"] == (planar == "auto")
    assert tip[0] == pytest.approx(exact_tip(), rel=0, abs=1e-8 * (exact_tip() - 1))
    assert abs(tip[1]) < 1e-12 and abs(tip[2]) < 1e-12


def test_released_from_its_steady_state_the_rod_keeps_spinning_steadily() -> None:
    """Released from the steady state (an [[initial.load]]) with the matching angular
    velocity, the rod turns as a rigid body at its stretched length: the tip's distance from
    the pin stays within 1e-6 of the steady one over 10 revolutions (energy scheme, 50 steps
    per revolution, 16 el.), and the tip comes round the pin."""
    period = 2 * math.pi / OMEGA
    data = spinning(
        16,
        load=[],
        initial={
            "state": "static",
            "load": [{"type": "centrifugal", "omega": [0.0, 0.0, OMEGA]}],
            "angular_velocity": [0.0, 0.0, OMEGA],
        },
        analysis={"type": "dynamic", "t_end": 10 * period, "dt": period / 50},
    )
    result = solve(data)
    radius = np.array([math.hypot(r["tip_x"], r["tip_y"]) for r in result.history])
    assert len(radius) == 501
    assert np.max(np.abs(radius / radius[0] - 1)) < 1e-6
    angle = np.unwrap([math.atan2(r["tip_y"], r["tip_x"]) for r in result.history])
    assert angle[-1] == pytest.approx(20 * math.pi, rel=2e-2)


@pytest.mark.parametrize(
    ("load", "extra", "key"),
    [
        ({"type": "centrifugal"}, {}, "load[0].omega"),
        ({"type": "centrifugal", "omega": [0, 0, 1], "value": [1, 0, 0]}, {}, "load[0].value"),
        ({"type": "gravity", "value": [0, -1, 0], "omega": [0, 0, 1]}, {}, "load[0].omega"),
        (
            {"type": "centrifugal", "omega": [0, 0, 1]},
            {"analysis": {"type": "dynamic", "t_end": 1.0, "dt": 0.1}},
            "load[0].type",
        ),
    ],
)
def test_bad_centrifugal_loads_are_named(load: dict, extra: dict, key: str) -> None:
    data = spinning(4, load=[load], **extra)
    with pytest.raises(SceneError) as err:
        parse_scene(data)
    assert err.value.key == key


def test_centrifugal_load_needs_a_mass() -> None:
    data = spinning(4)
    del data["rod"]["inertia"]
    with pytest.raises(SceneError) as err:
        parse_scene(data)
    assert err.value.key == "load[0].type"
