"""Michell's twisted ring: a straight isotropic rod closed into a ring and twisted through its
seam (rod.seam_twist, rod.stress_free = "straight") is stable below the total twist
Phi = 2 pi sqrt(3) EI/GJ and unstable above (Michell 1889/90; Goriely 2006): the path of the
twist, followed by continuation on the mixed principle, against that closed form."""

from __future__ import annotations

import math

import pytest
from scenes import solve

from fenics_rods.errors import SceneError
from fenics_rods.scene import parse_scene


def ring(elements: int, GJ: float, ratio: float, **rod) -> dict:
    """The unit ring (EI = 1, EA = 1e4) clamped at its seam (the clamp takes out exactly the
    six rigid motions), twisted through the seam by ``ratio`` times Michell's twist."""
    critical = 2 * math.pi * math.sqrt(3) / GJ
    return {
        "rod": {
            "shape": "ring",
            "radius": 1.0,
            "elements": elements,
            "seam_twist": ratio * critical,
            "stress_free": "straight",
            "stiffness": {"EA": 1e4, "EI": 1.0, "GJ": GJ},
        }
        | rod,
        "bc": [{"end": "start", "type": "clamped"}],
        "analysis": {"type": "continuation", "lambda_max": 1.0},
        "output": {"png": False, "xdmf": False},
    }


@pytest.mark.parametrize("GJ", [1.0, 0.7])
def test_michell_ring_loses_stability_at_its_critical_twist(GJ: float) -> None:
    """Stable at every state below the critical twist (the count 0; the neutral direction of
    the ring's symmetry -- turning it about the seam's tangent against a uniform material
    rotation -- is reported, not counted), two unstable modes above it (Michell's mode and
    its turned copy), the change located within 1e-4 of 2 pi sqrt(3) EI/GJ (32 el.: 1.35e-5
    measured for both); the energy of the ring is EI pi (bent by 1/R) plus GJ Phi^2/(4 pi)
    of twist. The neutral direction's phase is held by the corrector (a phase condition):
    without it Newton drifted along the symmetry's orbit beyond the critical twist."""
    result = solve(ring(32, GJ, 1.2))
    assert result.summary["model"]["principle"] == "mixed"
    [point] = result.summary["critical_points"]
    assert point["kind"] == "bifurcation"
    assert point["negative_eigenvalues"] == {"before": 0, "after": 2}
    assert point["load_factor"] * 1.2 == pytest.approx(1.0, abs=1e-4)
    rows = result.history
    split = [r["kind"] for r in rows].index("critical")
    assert all(r["negative_eigenvalues"] == 0 for r in rows[:split])
    assert all(r["negative_eigenvalues"] == 2 for r in rows[split + 1 :])
    critical = 2 * math.pi * math.sqrt(3) / GJ
    for r in rows[1:split]:
        twist = r["load_factor"] * 1.2 * critical
        assert r["energy"] == pytest.approx(math.pi + GJ * twist**2 / (4 * math.pi), rel=1e-4)


def test_seam_keys() -> None:
    """seam_twist and stress_free belong to a ring."""
    data = ring(8, 1.0, 0.5)
    data["rod"] |= {"shape": "arc", "angle": 90.0}
    with pytest.raises(SceneError) as err:
        parse_scene(data)
    assert err.value.key in ("rod.seam_twist", "rod.stress_free")
    data = ring(8, 1.0, 0.5, stress_free="curved")
    with pytest.raises(SceneError) as err:
        parse_scene(data)
    assert err.value.key == "rod.stress_free"
