"""Path following (analysis.type = "continuation"): pseudo-arclength continuation through
bifurcations and limit points, branch switching, the path's files, against closed forms
(the elliptic-integral column, the extensible Euler load) and load control."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest
from scenes import cantilever, cli, solve, strip_stiffness, to_toml

from fenics_rods.errors import SceneError
from fenics_rods.references.closed_forms import column_postbuckling
from fenics_rods.scene import parse_scene
from fenics_rods.scene.examples import deep_arch
from fenics_rods.scene.examples import euler_column as column

#: Euler's load of the clamped-free column (EI = L = 1)
P_CR = math.pi**2 / 4


def extensible_critical_factor(EA: float) -> float:
    """lambda_cr of the extensible column: P (1 - P/EA) = P_cr (test_buckling's reference)."""
    return EA * (1.0 - math.sqrt(1.0 - 4.0 * P_CR / EA)) / 2.0 / P_CR


@pytest.fixture(scope="module")
def postbuckled(tmp_path_factory):
    """The column followed onto its buckled branch up to a tip rotation beyond 170 degrees."""
    out = tmp_path_factory.mktemp("column")
    data = column(64, 1e8, lambda_max=6.0, branch="bifurcated", ds=0.03, ds_max=0.1)
    return solve(data, out_dir=out), out


def test_column_switches_onto_the_buckled_branch_and_follows_the_elastica(postbuckled) -> None:
    """The bifurcation at the extensible Euler load (1e-8 relative), then every state of the
    buckled branch, tip rotations from below 10 to beyond 170 degrees, against the
    elliptic-integral solution at its load: tip within 1e-6 L (64 elements; the
    extensibility EA L^2/EI = 1e8 moves it by < 2e-7); the branch is stable, the straight
    states before the bifurcation too."""
    result, _ = postbuckled
    summary = result.summary
    assert summary["converged"] and summary["continuation"]["end"] == "lambda_max"
    assert summary["continuation"]["switched_branch"] is True
    [critical] = summary["critical_points"]
    assert critical["kind"] == "bifurcation"
    assert critical["negative_eigenvalues"] == {"before": 0, "after": 1}
    exact = extensible_critical_factor(1e8)
    assert critical["load_factor"] == pytest.approx(exact, rel=1e-8)
    rows = result.history
    kinds = [r["kind"] for r in rows]
    split = kinds.index("critical")
    assert all(r["stable"] and abs(r["tip_y"]) < 1e-12 for r in rows[:split])
    buckled = rows[split + 1 :]
    assert kinds[split + 1] == "switch" and len(buckled) > 20
    angles, errors = [], []
    for r in buckled:
        alpha, x, y = column_postbuckling(r["load_factor"] * P_CR, 1.0, 1.0)
        angles.append(math.degrees(alpha))
        errors.append(max(abs(r["tip_x"] - x), abs(r["tip_y"] - y)))
        assert r["stable"], r
    assert min(angles) < 10.0 and max(angles) > 170.0
    assert max(errors) < 1e-6
    assert rows[-1]["load_factor"] == pytest.approx(6.0, rel=1e-14)


def test_path_files(postbuckled) -> None:
    """path.csv holds every state of the path (the located critical point among them),
    rod.xdmf a series over it, critical_modes.xdmf the critical mode; path.png is drawn."""
    result, out = postbuckled
    with open(out / "path.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(result.history)
    assert list(rows[0]) == [
        "step",
        "kind",
        "load_factor",
        "arclength",
        "tip_x",
        "tip_y",
        "tip_z",
        "twist",
        "energy",
        "stable",
        "negative_eigenvalues",
        "lowest_eigenvalue",
        "newton_iterations",
    ]
    arclength = [float(r["arclength"]) for r in rows]
    assert np.all(np.diff(arclength) > 0)
    for name in ("rod.xdmf", "rod.h5", "critical_modes.xdmf", "path.png", "summary.json"):
        assert (out / name).exists(), name
    summary = json.loads((out / "summary.json").read_text())
    assert summary["model"]["principle"] == "four-field"


@pytest.mark.parametrize("direction", [1, -1])
def test_primary_branch_and_branch_direction(direction: int) -> None:
    """On the primary branch the column stays straight past the bifurcation, with one
    unstable mode; branch_direction = -1 mirrors the buckled branch of +1."""
    straight = solve(column(32, 1e6, lambda_max=1.5)).history
    assert all(abs(r["tip_y"]) < 1e-12 for r in straight)
    assert [r["negative_eigenvalues"] for r in straight if r["load_factor"] > 1.001][-1] == 1
    bent = solve(
        column(32, 1e6, lambda_max=2.0, branch="bifurcated", branch_direction=direction)
    ).summary["tip"]["position"]
    _, x, y = column_postbuckling(2.0 * P_CR, 1.0, 1.0)
    assert bent[0] == pytest.approx(x, abs=1e-4)
    assert bent[1] == pytest.approx(direction * y, abs=1e-4)


def test_continuation_lands_on_the_load_controlled_state() -> None:
    """Without critical points, the path's end at lambda_max = 1 is the state load control
    reaches (the elastica, P L^2/EI = 3), whatever the arclength step (invariance)."""
    loads = [{"type": "force", "end": "end", "value": [0.0, 3.0, 0.0]}]
    static = solve(cantilever(32, loads=loads, analysis={"load_steps": 4}))
    target = np.array(static.summary["tip"]["position"])
    for ds in (0.05, 0.3):
        path = solve(cantilever(32, loads=loads, analysis={"type": "continuation", "ds": ds}))
        assert path.summary["continuation"]["end"] == "lambda_max"
        assert np.allclose(path.summary["tip"]["position"], target, rtol=0, atol=1e-10)
        assert path.summary["stability"]["stable"]
        assert path.summary["critical_points"] == []


@pytest.mark.parametrize(
    ("analysis", "key"),
    [
        ({"type": "static", "ds": 0.1}, "analysis.ds"),
        ({"type": "continuation", "load_steps": 4}, "analysis.load_steps"),
        ({"type": "continuation", "ds": 1.0, "ds_max": 0.5}, "analysis.ds"),
        ({"type": "continuation", "lambda_max": -1.0}, "analysis.lambda_max"),
        ({"type": "continuation", "lambda_min": 0.5}, "analysis.lambda_min"),
        ({"type": "continuation", "branch": "other"}, "analysis.branch"),
        ({"type": "continuation", "branch_direction": 1}, "analysis.branch_direction"),
        (
            {"type": "continuation", "branch": "bifurcated", "stability": "off"},
            "analysis.stability",
        ),
        ({"type": "continuation", "max_steps": 0}, "analysis.max_steps"),
    ],
)
def test_bad_continuation_keys_are_named(analysis: dict, key: str) -> None:
    data = column(8, 1e4) | {"analysis": analysis}
    with pytest.raises(SceneError) as err:
        parse_scene(data)
    assert err.value.key == key


def test_plane_normal_must_hold_the_scene() -> None:
    """effects.planar as a normal: the rod and its forces must lie in the plane."""
    data = column(8, 1e4)
    data["effects"] = {"planar": [1.0, 0.0, 0.0]}
    with pytest.raises(SceneError) as err:
        parse_scene(data)
    assert err.value.key == "rod.direction"
    data = column(8, 1e4) | {"output": {"path_plot": "tip_q"}}
    with pytest.raises(SceneError) as err:
        parse_scene(data)
    assert err.value.key == "output.path_plot"


def test_deep_arch_snaps_through_its_limit_point() -> None:
    """DaDeppo and Schmidt's deep arch (R = 100, 215 degrees, clamped and hinged, EI = 1e6,
    EA R^2/EI = 1e6, a dead crown force): the limit load against the shooting reference of
    the same extensible arch (fenics_rods.references.arch) to 1e-5 (128 el.: 1.3e-6
    measured; the literature's inextensible P R^2/EI = 8.97), located as a limit point with
    one unstable mode after it, and the path beyond it: the load factor falls."""
    from fenics_rods.references.arch import arch_limit_load

    reference = arch_limit_load(EA=1e8).P_lim / 1000.0
    result = solve(deep_arch(128, lambda_max=1.5, max_steps=26))
    assert result.summary["model"]["principle"] == "mixed"
    [point] = result.summary["critical_points"]
    assert point["kind"] == "limit point"
    assert point["negative_eigenvalues"] == {"before": 0, "after": 1}
    assert point["load_factor"] == pytest.approx(reference, rel=1e-5)
    rows = result.history
    split = [r["kind"] for r in rows].index("critical")
    before, after = rows[1:split], rows[split + 1 :]
    assert all(r["negative_eigenvalues"] == 0 for r in before)
    assert len(after) >= 4 and all(r["negative_eigenvalues"] == 1 for r in after)
    lams = [r["load_factor"] for r in after]
    assert all(b < a for a, b in zip(lams, lams[1:], strict=False))
    assert max(r["load_factor"] for r in rows) <= point["load_factor"] * (1 + 1e-12)


def test_load_control_past_the_limit_point_points_to_continuation(tmp_path) -> None:
    """The same arch by load control up to 1.1 times its limit load: the steps are cut and
    the run stops with exit 1, its message naming type = "continuation"."""
    data = deep_arch(32, 1100.0)
    data["analysis"] = {"load_steps": 4, "max_step_cuts": 3}
    data["output"] = {"png": False, "xdmf": False}
    toml = tmp_path / "arch.toml"
    toml.write_text(to_toml(data))
    proc = cli("run", str(toml), "--out", str(tmp_path / "out"))
    assert proc.returncode == 1, proc.stderr
    assert 'analysis.type = "continuation"' in proc.stderr + proc.stdout


def test_greenhill_rod_leaves_the_straight_branch_with_less_energy() -> None:
    """The rod clamped at both ends (mixed principle, EI = 1, GJ = 0.7) turned to 1.3 times
    Greenhill's critical rotation: the straight branch bifurcates at Phi_cr (32 el.: 1e-5),
    the switched branch leaves the axis and holds less energy than the straight state at the
    same end rotation; its states have no unstable mode, only the neutral one of the branch's
    symmetry (turning the buckled rod about its axis against a uniform twist)."""
    from fenics_rods.io import gather_centreline
    from fenics_rods.references.kirchhoff_cases import greenhill_clamped_critical_moment

    gj = 0.7
    critical = greenhill_clamped_critical_moment(1.0, 1.0) / gj
    results = {}
    for branch in ("primary", "bifurcated"):
        data = cantilever(32, GJ=gj, analysis={"type": "continuation", "branch": branch})
        data["bc"] = [
            {"end": "start", "type": "clamped"},
            {"end": "end", "type": "clamped", "rotation": [1.3 * critical, 0.0, 0.0]},
        ]
        results[branch] = solve(data)
    straight, buckled = results["primary"], results["bifurcated"]
    for result in (straight, buckled):
        assert result.summary["model"]["principle"] == "mixed"
        first = result.summary["critical_points"][0]
        assert first["kind"] == "bifurcation"
        assert first["load_factor"] * 1.3 == pytest.approx(1.0, rel=2e-5)
    assert straight.history[-1]["negative_eigenvalues"] == 2
    assert buckled.summary["continuation"]["switched_branch"] is True
    rows = buckled.history[[r["kind"] for r in buckled.history].index("switch") :]
    assert all(r["negative_eigenvalues"] == 0 for r in rows)
    assert buckled.history[-1]["load_factor"] == straight.history[-1]["load_factor"] == 1.0
    assert buckled.history[-1]["energy"] < straight.history[-1]["energy"] - 1e-3
    r = gather_centreline(buckled.model, buckled.model.rod.comm)
    if r is not None:
        assert np.max(np.hypot(r["r"][:, 1], r["r"][:, 2])) > 0.01  # the ends keep their distance


def test_imperfect_column_follows_the_buckled_branch_without_a_critical_point() -> None:
    """The column with its first buckling mode (EI1 = 1 < EI2 = 1.3: a simple one) added to
    its stress-free shape at an amplitude of 1e-4 L (mixed principle: the imperfect rod is
    curved): the path bends smoothly onto the buckled branch, stable all the way (no
    critical point: the imperfection breaks the bifurcation), and at three times the Euler
    load the tip lies within 1e-4 L of the perfect elastica's (elliptic integrals)."""
    data = column(32, 1e8, lambda_max=3.0, ds=0.03, ds_max=0.1)
    data["effects"] = {}
    data["rod"]["stiffness"] = {"EA": 1e8, "EI1": 1.0, "EI2": 1.3, "GJ": 1.0}
    data["imperfection"] = {"mode": 1, "amplitude": 1e-4}
    result = solve(data)
    summary = result.summary
    assert summary["model"]["principle"] == "mixed"
    assert summary["imperfection"]["mode"] == 1
    assert summary["imperfection"]["critical_load_factor"] == pytest.approx(1.0, rel=1e-6)
    assert summary["critical_points"] == []
    assert all(r["negative_eigenvalues"] == 0 for r in result.history)
    _, x, y = column_postbuckling(3.0 * P_CR, 1.0, 1.0)
    tip = summary["tip"]["position"]
    assert tip[0] == pytest.approx(x, abs=1e-4)
    assert math.hypot(tip[1], tip[2]) == pytest.approx(y, abs=1e-4)


@pytest.mark.parametrize(
    ("imperfection", "analysis", "key"),
    [
        ({"mode": 1, "amplitude": 0.0}, {"type": "continuation"}, "imperfection.amplitude"),
        ({"mode": 0, "amplitude": 1e-3}, {"type": "continuation"}, "imperfection.mode"),
        ({"amplitude": 1e-3, "shape": 2}, {"type": "continuation"}, "imperfection.shape"),
        ({"amplitude": 1e-3}, {"type": "modal"}, "imperfection"),
        ({"amplitude": 1e-3}, {"type": "static", "principle": "four-field"}, "imperfection"),
    ],
)
def test_bad_imperfections_are_named(imperfection: dict, analysis: dict, key: str) -> None:
    data = column(8, 1e4)
    data["effects"] = {}
    data["rod"]["stiffness"]["GJ"] = 1.0
    data["imperfection"] = imperfection
    data["analysis"] = analysis
    with pytest.raises(SceneError) as err:
        parse_scene(data)
    assert err.value.key == key


def test_both_principles_locate_the_same_critical_load() -> None:
    """The column (transversely isotropic) on the path by continuation: the four-field
    principle in its plane (one critical mode) and the mixed principle in 3D (two) locate the
    same bifurcation to 1e-8 (64 el.; measured 1.8e-10)."""
    factors = {}
    for principle in ("four-field", "mixed"):
        data = column(64, 1e8, lambda_max=1.2, ds=0.1)
        data["rod"]["stiffness"]["GJ"] = 1.0
        if principle == "mixed":
            data["effects"] = {}
            data["analysis"]["principle"] = "mixed"
        [point] = solve(data).summary["critical_points"]
        assert point["kind"] == "bifurcation"
        factors[principle] = point["load_factor"]
    assert factors["mixed"] == pytest.approx(factors["four-field"], rel=1e-8)


@pytest.mark.parametrize("ratio", [10.0, 100.0])
def test_nonlinear_lateral_torsional_buckling_against_shooting(ratio: float) -> None:
    """A cantilever strip (EI_weak = GJ = 1, EI_strong = ratio, EA = 1e4 ratio) under a dead
    tip force in its stiff plane, by continuation (mixed principle): the bifurcation with the
    in-plane pre-buckling bending included, against the shooting reference of the same rod
    (the planar state's out-of-plane shooting Jacobian singular,
    fenics_rods.references.lateral_torsional) to 1e-5 (32 el.: 1.3e-7 and 1.4e-7 measured,
    order 4 from 16 to 64)."""
    from fenics_rods.references.lateral_torsional import lateral_torsional_critical_load

    reference = lateral_torsional_critical_load(ratio, EA=1e4 * ratio)
    force = 1.2 * reference
    data = cantilever(
        32,
        loads=[{"type": "force", "end": "end", "value": [0.0, -force, 0.0]}],
        analysis={"type": "continuation", "ds": 0.1},
    )
    data["rod"]["stiffness"] = strip_stiffness(ratio)
    result = solve(data)
    assert result.summary["model"]["principle"] == "mixed"
    [point] = result.summary["critical_points"]
    assert point["kind"] == "bifurcation"
    assert point["negative_eigenvalues"] == {"before": 0, "after": 1}
    assert point["load_factor"] * force == pytest.approx(reference, rel=1e-5)
