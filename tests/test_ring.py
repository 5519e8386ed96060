"""Closed rings (rod.shape = "ring", a periodic mesh without constraint equations) and point
loads inside the rod (load.at), against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scenes import cantilever, solve

from fenics_rods.cli import main as cli_main
from fenics_rods.rotations import rotation_matrix


def ring(elements: int, **extra) -> dict:
    data = {
        "rod": {
            "shape": "ring",
            "radius": 1.0,
            "elements": elements,
            "stiffness": {"EA": 1e6, "EI": 1.0, "GJ": 0.7},
        },
        "bc": [{"end": "start", "type": "clamped"}],
        "load": [],
    }
    return data | extra


def test_unloaded_ring_is_an_equilibrium() -> None:
    result = solve(ring(16), orientation="alternate")
    assert result.summary["model"]["principle"] == "mixed"
    assert result.summary["newton_iterations"] == 0
    nodes = result.model.nodal_arrays()
    assert np.abs(np.linalg.norm(nodes["r"] - [0.0, 1.0, 0.0], axis=1) - 1.0).max() < 1e-14


@pytest.mark.parametrize("orientation", ["forward", "alternate"])
def test_ring_under_a_diametral_force(orientation: str) -> None:
    """Clamped at the seam, pushed at the opposite point towards it: by symmetry the pair of
    diametral loads of a thin ring, whose points approach by P R^3/EI (pi/4 - 2/pi)
    (inextensible, linear; the load P R^2/EI = 1e-3 makes the nonlinear part ~1e-4)."""
    load = 1e-3
    errors = []
    for n in (16, 32):
        data = ring(n, load=[{"type": "force", "at": math.pi, "value": [0.0, -load, 0.0]}])
        result = solve(data, orientation=orientation)
        nodes = result.model.nodal_arrays()
        k = int(np.argmin(np.abs(nodes["S"] - math.pi)))
        approach = 2.0 - nodes["r"][k][1]
        exact = load * (math.pi / 4 - 2 / math.pi)
        errors.append(abs(approach / exact - 1))
        # the seam: the clamp holds the start's position (the ring closes through it)
        assert np.allclose(result.summary["tip"]["position"], [0, 0, 0], atol=1e-12)
    print(f"ring, diametral load ({orientation}): relative errors {errors[0]:.1e}, {errors[1]:.1e}")
    assert errors[1] < 2e-4


def test_ring_turned_by_three_half_turns_about_its_tangent_turns_rigidly() -> None:
    """The clamp at the seam turned by 3 pi about the ring's tangent there: the closed ring
    turns rigidly about that line (rotations of any size, through the seam)."""
    turn = 3 * math.pi
    data = ring(24, analysis={"load_steps": 12})
    data["bc"][0]["rotation"] = [turn, 0.0, 0.0]
    result = solve(data, orientation="alternate")
    nodes = result.model.nodal_arrays()
    reference = result.model.rod.curve.position(nodes["S"])
    exact = reference @ rotation_matrix(np.array([1.0, 0.0, 0.0]), turn).T
    assert np.abs(nodes["r"] - exact).max() < 1e-8


def test_point_force_inside_an_open_rod() -> None:
    """A cantilever with a force P at S = a (four-field path, small load): the tip deflects
    by P a^2 (3L - a) / (6 EI) (linear Euler-Bernoulli)."""
    load, a = 1e-4, 0.25
    data = cantilever(16, loads=[{"type": "force", "at": a, "value": [0.0, load, 0.0]}])
    result = solve(data)
    assert result.summary["model"]["principle"] == "four-field"
    tip_y = result.summary["tip"]["position"][1]
    exact = load * a**2 * (3 - a) / 6
    assert tip_y == pytest.approx(exact, rel=1e-5)


@pytest.mark.parametrize(
    ("change", "key"),
    [
        ({"load": [{"type": "force", "end": "end", "value": [0, 1, 0]}]}, "load[0].end"),
        ({"load": [{"type": "force", "at": 1.0, "value": [0, 1, 0]}]}, "load[0].at"),
        ({"load": [{"type": "torque", "at": 0.0, "value": 1.0}]}, "load[0].at"),
        ({"bc": [{"end": "end", "type": "clamped"}]}, "bc"),
        ({"output": {"resultants": True}}, "output.resultants"),
    ],
)
def test_bad_ring_input_is_refused(tmp_path, change: dict, key: str, capsys) -> None:
    data = ring(16) | change
    lines = [
        "[rod]",
        'shape = "ring"',
        "radius = 1.0",
        "elements = 16",
        "stiffness = { EA = 1e6, EI = 1.0, GJ = 0.7 }",
    ]
    for bc in data["bc"]:
        lines += ["[[bc]]", f'end = "{bc["end"]}"', f'type = "{bc["type"]}"']
    for load in data["load"]:
        lines += ["[[load]]"] + [f"{k} = {_toml(v)}" for k, v in load.items()]
    if "output" in data:
        lines += ["[output]", "resultants = true"]
    scene = tmp_path / "ring.toml"
    scene.write_text("\n".join(lines) + "\n")
    assert cli_main(["run", str(scene), "--out", str(tmp_path / "out")]) == 2
    assert key in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def _toml(value) -> str:
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return repr(value)


def test_ring_picture_closes_the_loop(tmp_path) -> None:
    pytest.importorskip("pyvista")
    from scenes import run

    from fenics_rods.scene import parse_scene

    data = ring(16, load=[{"type": "force", "at": math.pi, "value": [0.0, -0.2, 0.0]}])
    result = run(parse_scene(data), out_dir=tmp_path / "out")
    assert result.converged
    assert (tmp_path / "out" / "rod.png").stat().st_size > 10_000


def test_free_ring_vibrates_at_the_classical_ring_frequencies() -> None:
    """No supports: six rigid-body modes at omega = 0, then the thin-ring flexural pairs
    (inextensible, translational inertia): out of plane omega^2 = EI n^2 (n^2 - 1)^2 /
    (rho A R^4 (n^2 + EI/GJ)), in plane omega^2 = EI n^2 (n^2 - 1)^2 / (rho A R^4 (n^2 + 1))."""
    from scenes import run

    from fenics_rods.scene import parse_scene

    ei, gj = 1.0, 0.7
    data = ring(64, analysis={"type": "modal", "modes": 14})
    data["bc"] = []
    data["rod"]["inertia"] = {"rhoA": 1.0}
    result = run(parse_scene(data))
    assert result.converged
    modes = result.summary["modes"]
    assert modes["kind"][:6] == ["rigid"] * 6 and modes["omega"][:6] == [0.0] * 6
    assert "6 of the 14 modes are rigid" in modes["free"]
    omega = np.array(modes["omega"][6:])
    exact = []
    for n in (2, 3):
        k = n**2 * (n**2 - 1) ** 2
        exact += [math.sqrt(k / (n**2 + ei / gj))] * 2 + [math.sqrt(k / (n**2 + 1))] * 2
    errors = np.abs(omega / np.array(exact) - 1)
    print(f"free ring, 64 el.: frequency errors {errors.max():.1e}")
    assert errors.max() < 1e-5
