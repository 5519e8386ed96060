"""Centrelines from gmsh geometry files (.geo, .brep, .step): exact curves, chains, bad files."""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from fenics_rods.errors import SceneError
from fenics_rods.meshes.curves import Arc, Helix
from fenics_rods.meshes.files import read_curve
from fenics_rods.meshes.gmsh_curve import read_gmsh_curve
from fenics_rods.meshes.parametric import ParametricCurve
from fenics_rods.meshes.spline import SplineCurve
from fenics_rods.scene import parse_scene

STIFFNESS = {"EA": 1e4, "EI1": 1.0, "EI2": 3.0, "GJ": 0.7, "orientation": [0.0, 1.0, 0.0]}


@pytest.fixture(scope="module")
def gmsh():
    return pytest.importorskip("gmsh")


def write(path: Path, text: str) -> str:
    path.write_text(text + "\n")  # gmsh skips a last statement without a line end
    return str(path)


def occ_file(gmsh, path: Path, build: Callable) -> str:
    """Write the OpenCASCADE geometry made by build(gmsh.model.occ) to path (.step, .brep)."""
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        build(gmsh.model.occ)
        gmsh.model.occ.synchronize()
        gmsh.write(str(path))
    finally:
        gmsh.finalize()
    return str(path)


def quarter_circle_geo(path: Path, radius: float = 1.0) -> str:
    """The arc of curves.Arc(radius, pi/2): from the origin along e_x, about e_z."""
    return write(
        path,
        f"Point(1) = {{0, 0, 0}};\nPoint(2) = {{0, {radius}, 0}};\n"
        f"Point(3) = {{{radius}, {radius}, 0}};\nCircle(1) = {{1, 2, 3}};\n",
    )


def max_error(curve, reference, s: np.ndarray) -> dict[str, float]:
    return {
        name: float(np.abs(getattr(curve, name)(s) - getattr(reference, name)(s)).max())
        for name in ("position", "tangent", "frame", "curvature")
    }


def test_geo_circle_is_the_exact_arc(gmsh, tmp_path):
    """A built-in kernel Circle (radius 2, in a tilted plane, off the origin) equals
    curves.Arc: length, positions, tangents, frame and K0 = (0, 1/R, 0) to round-off."""
    r, angle = 2.0, 0.4 * math.pi
    arc = Arc(r, angle, origin=(1.0, -2.0, 3.0), start_direction=(1, 1, 0), normal=(-1, 1, 1))
    centre = arc.position(np.zeros(1))[0] + r * arc.bending_direction
    points = [arc.position(np.zeros(1))[0], centre, arc.position(np.array([arc.length]))[0]]
    text = "".join(
        f"Point({i + 1}) = {{{', '.join(repr(float(v)) for v in p)}}};\n"
        for i, p in enumerate(points)
    )
    name = write(tmp_path / "arc.geo", text + "Circle(1) = {1, 2, 3};\n")
    curve = read_gmsh_curve(name, normal=arc.bending_direction)
    assert curve.chain == ((1, False),)
    s = np.linspace(0.0, arc.length, 2001)
    errors = max_error(curve, arc, s)
    print(f"geo Circle vs Arc: length {curve.length - arc.length:.1e}, {errors}")
    assert curve.length == pytest.approx(arc.length, rel=1e-14)
    assert errors["position"] < 1e-14 * r and errors["tangent"] < 1e-12
    assert errors["frame"] < 1e-12 and errors["curvature"] * r < 1e-10


@pytest.mark.parametrize("suffix", [".step", ".brep"])
def test_occ_circle_is_the_exact_arc(gmsh, tmp_path, suffix):
    """An OpenCASCADE circular arc written to STEP or BREP and read back equals curves.Arc."""
    r, angle = 0.5, 1.2 * math.pi
    name = occ_file(
        gmsh,
        tmp_path / f"arc{suffix}",
        lambda occ: occ.addCircle(0, r, 0, r, -1, -math.pi / 2, -math.pi / 2 + angle),
    )
    arc = Arc(r, angle)
    curve = read_gmsh_curve(name, normal=(0, 1, 0))
    s = np.linspace(0.0, arc.length, 2001)
    errors = max_error(curve, arc, s)
    print(f"OCC circle ({suffix}) vs Arc: length {curve.length - arc.length:.1e}, {errors}")
    assert curve.length == pytest.approx(arc.length, rel=1e-12)
    assert errors["position"] < 1e-12 and errors["tangent"] < 1e-11
    assert errors["frame"] < 1e-11 and errors["curvature"] * r < 1e-9


def test_parametric_helix_has_the_exact_bishop_frame():
    """A helix given at a parameter that is not its arc length: length, positions, tangents
    and curvature of curves.Helix, and its rotation-minimising frame, which turns against the
    Frenet frame at the rate -tau: e1 = cos(tau S) n - sin(tau S) b, K0 = kappa (-sin, cos, 0)."""
    helix = Helix(0.3, 0.2, 2.5)
    phi_end = 2 * math.pi * helix.turns

    def r(t: np.ndarray) -> np.ndarray:
        phi = phi_end * (t + 0.2 * t**2) / 1.2
        return np.column_stack([0.3 * np.cos(phi), 0.3 * np.sin(phi), 0.2 * phi / (2 * math.pi)])

    frenet0 = helix.frame(np.zeros(1))[0]
    curve = ParametricCurve([r], normal=frenet0[:, 0])
    s = np.linspace(0.0, helix.length, 1001)
    f = helix.frame(s)
    c, sn = np.cos(helix.tau * s)[:, None], np.sin(helix.tau * s)[:, None]
    e1 = c * f[:, :, 0] - sn * f[:, :, 1]
    k0 = helix.kappa * np.column_stack([-sn[:, 0], c[:, 0], 0 * s])
    errors = {
        "length": abs(curve.length - helix.length),
        "position": np.abs(curve.position(s) - helix.position(s)).max(),
        "tangent": np.abs(curve.tangent(s) - helix.tangent(s)).max(),
        "e1": np.abs(curve.frame(s)[:, :, 0] - e1).max(),
        "curvature": np.abs(curve.curvature(s) - k0).max(),
    }
    print(f"parametric helix ({curve.pieces} pieces) vs Helix and its Bishop frame: {errors}")
    assert errors["length"] < 1e-14 and errors["position"] < 1e-14
    assert errors["tangent"] < 1e-12 and errors["e1"] < 1e-12 and errors["curvature"] < 1e-10


@pytest.mark.parametrize("kind", ["BSpline", "Spline"])
def test_geo_splines_are_cut_at_their_knots(gmsh, tmp_path, kind):
    """Built-in B-spline (C2) and Catmull-Rom spline (C1: the curvature jumps at every point)
    through 21 points of a helix: read without a corner, pieces cut at the knots, and a
    frame without twist."""
    text = (
        "For i In {0:20}\n  Point(i + 1) = {0.3 * Cos(i * Pi / 5), 0.3 * Sin(i * Pi / 5), "
        f"0.02 * i}};\nEndFor\n{kind}(1) = {{1:21}};"
    )
    curve = read_gmsh_curve(write(tmp_path / "spline.geo", text))
    s = np.linspace(0.0, curve.length, 20001)
    twist = np.abs(curve.curvature(s)[:, 2]).max()
    print(f"{kind}: {curve.pieces} pieces, largest twist {twist:.1e}")
    assert curve.pieces <= 40 and twist < 1e-9


def test_straight_line(gmsh, tmp_path):
    a, b = np.array([0.5, -1.0, 2.0]), np.array([2.5, 1.0, 1.0])
    name = write(
        tmp_path / "line.geo",
        f"Point(1) = {{{a[0]}, {a[1]}, {a[2]}}};\n"
        f"Point(2) = {{{b[0]}, {b[1]}, {b[2]}}};\nLine(1) = {{1, 2}};\n",
    )
    curve = read_gmsh_curve(name)
    length = float(np.linalg.norm(b - a))
    s = np.linspace(0.0, length, 101)
    assert curve.length == pytest.approx(length, rel=1e-15)
    assert np.abs(curve.position(s) - (a + np.outer(s / length, b - a))).max() < 1e-14
    assert np.abs(curve.tangent(s) - (b - a) / length).max() < 1e-14
    assert np.abs(curve.curvature(s)).max() < 1e-12
    frame = curve.frame(s)
    assert np.abs(frame - frame[0]).max() < 1e-14


def helix_spline(occ, turns: float = 2.0, points: int = 41) -> None:
    phi = np.linspace(0.0, 2 * math.pi * turns, points)
    tags = [
        occ.addPoint(0.3 * math.cos(p), 0.3 * math.sin(p), 0.2 * p / (2 * math.pi)) for p in phi
    ]
    occ.addSpline(tags)
    occ.remove([(0, t) for t in tags[1:-1]])


@pytest.mark.parametrize("suffix", [".step", ".brep"])
def test_occ_helix_spline_is_sampled_exactly(gmsh, tmp_path, suffix):
    """An OpenCASCADE B-spline through points of a helix: the curve reproduces the CAD curve
    itself (positions at parameters u against arc lengths S(u) by adaptive quadrature of
    |dr/du|, tangents, curvature from gmsh), with a twist-free (Bishop) frame."""
    from scipy.integrate import quad

    name = occ_file(gmsh, tmp_path / f"helix{suffix}", helix_spline)
    curve = read_gmsh_curve(name)
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.merge(name)
        (lo,), (hi,) = gmsh.model.getParametrizationBounds(1, 1)
        u = np.linspace(lo, hi, 301)

        def speed(v: float) -> float:
            return float(np.linalg.norm(gmsh.model.getDerivative(1, 1, [v])))

        steps = [
            quad(speed, a, b, epsabs=1e-15, epsrel=1e-14, limit=200)[0]
            for a, b in zip(u[:-1], u[1:], strict=True)
        ]
        s = np.concatenate([[0.0], np.cumsum(steps)])
        x = np.array(gmsh.model.getValue(1, 1, u)).reshape(-1, 3)
        dx = np.array(gmsh.model.getDerivative(1, 1, u)).reshape(-1, 3)
        kappa = np.array(gmsh.model.getCurvature(1, 1, u))
    finally:
        gmsh.finalize()
    k0 = curve.curvature(s)
    errors = {
        "length": abs(curve.length - s[-1]),
        "position": np.abs(curve.position(s) - x).max(),
        "tangent": np.abs(curve.tangent(s) - dx / np.linalg.norm(dx, axis=1)[:, None]).max(),
        "curvature": np.abs(np.hypot(k0[:, 0], k0[:, 1]) - kappa).max(),
        "twist": np.abs(k0[:, 2]).max(),
    }
    frame = curve.frame(s)
    orthonormal = np.abs(np.einsum("nji,njk->nik", frame, frame) - np.eye(3)).max()
    helix = Helix(0.3, 0.2, 2.0, start=(1, 0, 0))
    near = np.abs(curve.position(s) - helix.position(s)).max()
    print(
        f"OCC helix spline ({suffix}, {curve.pieces} pieces) vs CAD: {errors}; "
        f"orthonormality {orthonormal:.1e}; off the true helix by {near:.1e}"
    )
    assert errors["length"] < 1e-12 and errors["position"] < 1e-12
    # the largest curvature gaps are at the knots (their u are on the grid), placed to ~1e-9
    assert errors["tangent"] < 1e-11 and errors["curvature"] < 5e-8 and errors["twist"] < 1e-10
    assert orthonormal < 1e-13
    assert near < 1e-3  # the interpolating spline is close to the helix it came from


def line_and_arc_geo(path: Path, length: float, radius: float) -> str:
    """A line from (-length, 0, 0) to the origin, then a quarter circle to (R, R, 0), written
    backwards: the arc is curve 1 and runs from (R, R, 0) to the origin."""
    return write(
        path,
        f"Point(1) = {{{-length}, 0, 0}};\nPoint(2) = {{0, 0, 0}};\n"
        f"Point(3) = {{0, {radius}, 0}};\nPoint(4) = {{{radius}, {radius}, 0}};\n"
        "Circle(1) = {4, 3, 2};\nLine(2) = {1, 2};\n",
    )


def test_chain_of_a_line_and_an_arc(gmsh, tmp_path):
    """The chain follows curve 1 (the arc, from (R, R, 0) to the origin), then the line
    reversed; positions, tangents and K0 = (0, 1/R, 0) then 0, to round-off."""
    length, r = 0.7, 0.4
    curve = read_gmsh_curve(line_and_arc_geo(tmp_path / "chain.geo", length, r), normal=(-1, 0, 0))
    assert curve.chain == ((1, False), (2, True))
    arc = Arc(r, math.pi / 2, origin=(r, r, 0), start_direction=(0, -1, 0), towards=(-1, 0, 0))
    assert curve.length == pytest.approx(arc.length + length, rel=1e-15)
    s_arc = np.linspace(0.0, arc.length, 501)[:-1]  # the line starts at arc.length
    errors = max_error(curve, arc, s_arc)
    s_line = arc.length + np.linspace(0.0, length, 201)
    line = np.column_stack([arc.length - s_line, 0 * s_line, 0 * s_line])
    errors["line position"] = np.abs(curve.position(s_line) - line).max()
    errors["line tangent"] = np.abs(curve.tangent(s_line) - (-1, 0, 0)).max()
    line_frame = np.column_stack([(0, 1, 0), (0, 0, -1), (-1, 0, 0)])
    errors["line frame"] = np.abs(curve.frame(s_line[1:]) - line_frame).max()
    errors["line curvature"] = np.abs(curve.curvature(s_line[1:])).max()
    print(f"line + arc chain: {errors}")
    assert max(errors.values()) < 1e-10


def test_gmsh_is_silent_and_leaves_an_open_session_alone(gmsh, tmp_path, capfd):
    """No output on the terminal; two reads in a row; a caller's gmsh session (its current
    model, its entities and its terminal option) is left as it was."""
    name = quarter_circle_geo(tmp_path / "arc.geo")
    bad = write(tmp_path / "bad.geo", "Point(1) = {0, 0;\n")
    step = occ_file(gmsh, tmp_path / "helix.step", helix_spline)
    capfd.readouterr()  # OpenCASCADE reports on writing a STEP file
    lengths = [read_gmsh_curve(name).length for _ in range(2)]
    with pytest.raises(ValueError):
        read_gmsh_curve(bad)
    read_gmsh_curve(step)
    assert lengths[0] == lengths[1] == pytest.approx(math.pi / 2, rel=1e-15)
    assert not gmsh.isInitialized()
    captured = capfd.readouterr()
    assert captured.out == "" and captured.err == ""
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 1)
        gmsh.model.add("mine")
        gmsh.model.geo.addPoint(1.0, 2.0, 3.0)
        gmsh.model.geo.synchronize()
        assert read_gmsh_curve(name).length == lengths[0]
        assert gmsh.isInitialized() and gmsh.model.getCurrent() == "mine"
        assert gmsh.model.getEntities() == [(0, 1)]
        assert gmsh.option.getNumber("General.Terminal") == 1
        gmsh.option.setNumber("General.Terminal", 0)
    finally:
        gmsh.finalize()


def test_read_curve_dispatches_on_the_suffix(gmsh, tmp_path):
    geo = read_curve(quarter_circle_geo(tmp_path / "arc.GEO"))
    assert isinstance(geo, ParametricCurve) and geo.length == pytest.approx(math.pi / 2)
    points = tmp_path / "arc.txt"
    np.savetxt(points, Arc(1.0, math.pi / 2).position(np.linspace(0, math.pi / 2, 40)))
    assert isinstance(read_curve(str(points)), SplineCurve)


BAD_GEO = {
    "branch": (
        "Point(1) = {0, 0, 0}; Point(2) = {1, 0, 0}; Point(3) = {0, 1, 0}; Point(4) = {0, 0, 1};"
        "Line(1) = {1, 2}; Line(2) = {1, 3}; Line(3) = {1, 4};",
        "branch",
    ),
    "gap": (
        "Point(1) = {0, 0, 0}; Point(2) = {1, 0, 0}; Point(3) = {1.1, 0, 0};"
        "Point(4) = {2, 0, 0}; Line(1) = {1, 2}; Line(2) = {3, 4};",
        "do not join",
    ),
    "closed": (
        "Point(1) = {0, 0, 0}; Point(2) = {1, 0, 0}; Point(3) = {0, 1, 0}; Point(4) = {-1, 0, 0};"
        "Point(5) = {0, -1, 0}; Circle(1) = {2, 1, 3}; Circle(2) = {3, 1, 4};"
        "Circle(3) = {4, 1, 5}; Circle(4) = {5, 1, 2};",
        "closed",
    ),
    "corner": (
        "Point(1) = {0, 0, 0}; Point(2) = {1, 0, 0}; Point(3) = {1, 1, 0};"
        "Line(1) = {1, 2}; Line(2) = {2, 3};",
        "corner",
    ),
    "points only": ("Point(1) = {0, 0, 0}; Point(2) = {1, 0, 0};", "no curve"),
    "surface only": (
        "Point(1) = {0, 0, 0}; Point(2) = {1, 0, 0}; Point(3) = {1, 1, 0};"
        "Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 1};"
        "Curve Loop(1) = {1, 2, 3}; Plane Surface(1) = {1};",
        "no curve",
    ),
    "syntax": ("Point(1) = {0, 0;", "cannot read"),
}


@pytest.mark.parametrize("case", BAD_GEO)
def test_bad_geometry_files_say_what_is_wrong(gmsh, tmp_path, case):
    text, words = BAD_GEO[case]
    name = write(tmp_path / f"{case.replace(' ', '_')}.geo", text)
    with pytest.raises(ValueError, match=words) as info:
        read_gmsh_curve(name)
    print(f"{case}: {info.value}")


def test_closed_occ_circle_and_missing_file(gmsh, tmp_path):
    name = occ_file(gmsh, tmp_path / "ring.brep", lambda occ: occ.addCircle(0, 0, 0, 1.0))
    with pytest.raises(ValueError, match="closed"):
        read_gmsh_curve(name)
    with pytest.raises(FileNotFoundError):
        read_gmsh_curve(tmp_path / "missing.step")


def test_missing_gmsh_says_how_to_install_it(tmp_path, monkeypatch):
    name = quarter_circle_geo(tmp_path / "arc.geo")
    monkeypatch.setitem(sys.modules, "gmsh", None)  # import gmsh raises ImportError
    with pytest.raises(ImportError, match=r"pip install fenics_rods\[geometry\]"):
        read_gmsh_curve(name)
    data = {"rod": {"elements": 8, "stiffness": dict(STIFFNESS), "shape": "curve", "file": name}}
    with pytest.raises(SceneError, match=r"pip install fenics_rods\[geometry\]") as info:
        parse_scene(data)
    assert info.value.key == "rod.file"


def arc_scene(rod: dict, load: bool = True) -> dict:
    data = {
        "rod": {"elements": 16, "stiffness": dict(STIFFNESS)} | rod,
        "bc": [{"end": "start", "type": "clamped"}],
        "analysis": {"principle": "mixed"},
    }
    if load:
        data["load"] = [{"type": "force", "end": "end", "value": [0.05, 0.02, -0.1]}]
    return data


def test_quarter_circle_from_a_geo_file_solves_like_the_arc(gmsh, tmp_path):
    """A clamped quarter circle from a .geo file under a tip force (mixed principle, an
    anisotropic section turned to the same axis e1 at the start) reaches the tip of the same
    scene with shape = "arc"; unloaded, it is an equilibrium (no Newton iteration)."""
    from fenics_rods.runner import run

    geo = {"shape": "curve", "file": quarter_circle_geo(tmp_path / "quarter.geo")}
    arc = {"shape": "arc", "radius": 1.0, "angle": 90.0}
    scene = parse_scene(arc_scene(geo))
    assert scene.rod.length == pytest.approx(math.pi / 2, rel=1e-15)
    from_file = run(scene)
    analytic = run(parse_scene(arc_scene(arc)))
    assert from_file.converged and analytic.converged
    assert from_file.summary["model"]["principle"] == "mixed"
    tip = np.array(from_file.summary["tip"]["position"])
    reference = np.array(analytic.summary["tip"]["position"])
    moved = np.linalg.norm(reference - (1.0, 1.0, 0.0))
    gap = np.linalg.norm(tip - reference) / np.linalg.norm(reference)
    print(
        f".geo quarter circle vs shape = 'arc': tip gap {gap:.1e} (relative; tip moved {moved:.3f})"
    )
    assert moved > 0.02 and gap < 1e-8
    free = run(parse_scene(arc_scene(geo, load=False)))
    assert free.converged and free.summary["newton_iterations"] == 0


def test_bad_geometry_file_exits_2_naming_rod_file(gmsh, tmp_path, capsys):
    from fenics_rods.cli import main

    bad = write(tmp_path / "corner.geo", BAD_GEO["corner"][0])
    scene = tmp_path / "scene.toml"
    for name in (bad, str(tmp_path / "missing.step")):
        scene.write_text(
            f'[rod]\nelements = 8\nshape = "curve"\nfile = "{name}"\n'
            "[rod.stiffness]\nEA = 1e4\nEI = 1.0\nGJ = 0.7\n"
            '[[bc]]\nend = "start"\ntype = "clamped"\n'
        )
        assert main(["check", str(scene)]) == 2
        err = capsys.readouterr().err
        assert "rod.file" in err and ".step" in err, err
