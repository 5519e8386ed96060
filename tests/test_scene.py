"""Tests of fenics_rods.scene: parsing, defaults, section formulas and every rejected input."""

from __future__ import annotations

import copy
import dataclasses
import json
import math
from pathlib import Path
from typing import Any

import pytest

from fenics_rods.errors import SceneError
from fenics_rods.scene import BC, Load, Scene, Stiffness, load_scene, parse_scene

DELETE = object()


def base() -> dict[str, Any]:
    """A minimal valid scene: a clamped cantilever with a tip force."""
    return {
        "rod": {"length": 1.0, "elements": 8, "stiffness": {"EA": 1e4, "EI": 1.0, "GJ": 0.7}},
        "bc": [{"end": "start", "type": "clamped"}],
        "load": [{"type": "force", "end": "end", "value": [0, 1, 0]}],
    }


def edited(*edits: tuple[tuple[str | int, ...], Any]) -> dict[str, Any]:
    """The base scene with values set (or deleted with DELETE) at the given paths."""
    data = copy.deepcopy(base())
    for path, value in edits:
        node: Any = data
        for step in path[:-1]:
            if isinstance(node, dict) and step not in node:
                node[step] = {}
            node = node[step]
        if value is DELETE:
            del node[path[-1]]
        else:
            node[path[-1]] = value
    return data


def with_section(section: dict[str, Any], material: dict[str, Any]) -> dict[str, Any]:
    data = base()
    del data["rod"]["stiffness"]
    data["rod"]["section"] = section
    data["rod"]["material"] = material
    return data


def raises(data: Any, key: str, *fragments: str) -> SceneError:
    with pytest.raises(SceneError) as info:
        parse_scene(data)
    err = info.value
    assert err.key == key, str(err)
    for fragment in fragments:
        assert fragment in err.message, err.message
    assert str(err) == (f"{key}: {err.message}" if key else err.message)
    return err


# --------------------------------------------------------------------------- valid scenes


def test_minimal_scene_defaults() -> None:
    scene = parse_scene(base())
    assert isinstance(scene, Scene)
    rod = scene.rod
    assert rod.length == 1.0 and rod.elements == 8
    assert rod.origin == (0.0, 0.0, 0.0)
    assert rod.direction == (1.0, 0.0, 0.0)
    assert rod.grading == 1.0
    assert rod.stiffness == Stiffness(EA=1e4, EI=1.0, GJ=0.7)
    assert rod.rhoA is None and rod.radius is None
    assert scene.bcs == (
        BC("start", "clamped", None, None, None),
        BC("end", "free", None, None, None),
    )
    assert scene.bc("start") is scene.bcs[0] and scene.bc("end") is scene.bcs[1]
    assert scene.loads == (Load("force", "end", (0.0, 1.0, 0.0)),)
    assert all(isinstance(x, float) for x in scene.loads[0].value)
    assert scene.effects.torsion == "auto" and scene.torsion_active is False
    assert (scene.analysis.type, scene.analysis.load_steps, scene.analysis.max_step_cuts) == (
        "static",
        1,
        10,
    )
    assert scene.discretisation.axial == "reduced"
    assert scene.discretisation.quadrature_degree == 4
    assert (scene.output.dir, scene.output.xdmf, scene.output.png) == (None, True, True)
    assert dict(scene.solver_options) == {} and scene.petsc_options == {}
    assert scene.source == "<dict>"


def test_scene_is_immutable() -> None:
    scene = parse_scene(edited((("solver", "snes_rtol"), 1e-10)))
    with pytest.raises(dataclasses.FrozenInstanceError):
        scene.rod.length = 2.0  # type: ignore[misc]
    with pytest.raises(TypeError):
        scene.solver_options["snes_rtol"] = 1.0  # type: ignore[index]
    options = scene.petsc_options
    options["snes_rtol"] = 1.0
    assert scene.solver_options["snes_rtol"] == 1e-10
    assert scene.petsc_options is not scene.petsc_options
    hash(scene)


def test_input_dict_is_not_aliased() -> None:
    data = edited((("solver", "ksp_type"), "preonly"))
    scene = parse_scene(data)
    data["solver"]["ksp_type"] = "gmres"
    data["rod"]["length"] = 5.0
    assert scene.solver_options["ksp_type"] == "preonly"
    assert scene.rod.length == 1.0


def test_full_scene_values() -> None:
    data = edited(
        (("rod", "origin"), [1, 2, 3]),
        (("rod", "direction"), [0, 3, 4]),
        (("rod", "grading"), 2.5),
        (("rod", "inertia", "rhoA"), 0.5),
        (("bc",), [{"end": "end", "type": "pinned"}, {"end": "start", "type": "pinned"}]),
        (("effects", "torsion"), False),
        (("analysis",), {"type": "static", "load_steps": 4, "max_step_cuts": 0}),
        (("discretisation",), {"axial": "full", "quadrature_degree": 30}),
        (("solver",), {"snes_rtol": 1e-10, "snes_max_it": 50, "ksp_type": "preonly", "x": True}),
        (("output",), {"dir": "results", "xdmf": False, "png": True}),
        (("load",), [{"type": "gravity", "value": [1, 0, 0]}]),
    )
    scene = parse_scene(data, source="demo.toml")
    assert scene.rod.origin == (1.0, 2.0, 3.0)
    assert scene.rod.direction == pytest.approx((0.0, 0.6, 0.8))
    assert scene.rod.grading == 2.5 and scene.rod.rhoA == 0.5
    assert [bc.type for bc in scene.bcs] == ["pinned", "pinned"]
    assert [bc.end for bc in scene.bcs] == ["start", "end"]
    assert scene.effects.torsion is False and scene.torsion_active is False
    assert scene.analysis.load_steps == 4 and scene.analysis.max_step_cuts == 0
    assert scene.discretisation.axial == "full"
    assert scene.discretisation.quadrature_degree == 30
    assert scene.petsc_options == {
        "snes_rtol": 1e-10,
        "snes_max_it": 50,
        "ksp_type": "preonly",
        "x": True,
    }
    assert scene.output.dir == "results" and scene.output.xdmf is False
    assert scene.loads[0] == Load("gravity", None, (1.0, 0.0, 0.0))
    assert scene.source == "demo.toml"


def test_moving_clamped_end() -> None:
    data = edited(
        (
            ("bc",),
            [
                {"end": "start", "type": "clamped"},
                {
                    "end": "end",
                    "type": "clamped",
                    "position": [0.5, 0.5, 0],
                    "direction": [0, 2, 0],
                    "twist": 0.3,
                },
            ],
        ),
    )
    scene = parse_scene(data)
    end = scene.bc("end")
    assert end.position == (0.5, 0.5, 0.0)
    assert end.direction == (0.0, 1.0, 0.0)
    assert end.twist == 0.3
    assert scene.torsion_active is True


def test_pinned_end_may_move() -> None:
    data = edited(
        (
            ("bc",),
            [
                {"end": "start", "type": "pinned"},
                {"end": "end", "type": "pinned", "position": [0.9, 0, 0]},
            ],
        ),
    )
    assert parse_scene(data).bc("end").position == (0.9, 0.0, 0.0)


def test_bc_lookup_rejects_unknown_end() -> None:
    with pytest.raises(ValueError, match="start"):
        parse_scene(base()).bc("middle")


def test_circle_section_stiffness() -> None:
    r, young, nu, rho = 0.01, 2.1e11, 0.3, 7850.0
    scene = parse_scene(
        with_section({"shape": "circle", "radius": r}, {"E": young, "nu": nu, "density": rho})
    )
    area = math.pi * r * r
    second = math.pi * r**4 / 4
    shear = young / (2 * (1 + nu))
    assert scene.rod.stiffness.EA == pytest.approx(young * area, rel=1e-14)
    assert scene.rod.stiffness.EI == pytest.approx(young * second, rel=1e-14)
    assert scene.rod.stiffness.GJ == pytest.approx(shear * 2 * second, rel=1e-14)
    # by hand: A = pi 1e-4 m^2, EA = 6.5973e7 N, EI = 1649.34 N m^2, GJ = EI / (1 + nu) (circle)
    assert scene.rod.stiffness.EA == pytest.approx(6.597344572538566e7, rel=1e-12)
    assert scene.rod.stiffness.EI == pytest.approx(1649.3361431346415, rel=1e-12)
    assert scene.rod.stiffness.GJ == pytest.approx(1649.3361431346415 / 1.3, rel=1e-12)
    assert scene.rod.rhoA == pytest.approx(rho * area, rel=1e-14)
    assert scene.rod.radius == r


def test_annulus_section_with_shear_modulus() -> None:
    ro, ri = 0.02, 0.015
    scene = parse_scene(
        with_section(
            {"shape": "annulus", "outer_radius": ro, "inner_radius": ri}, {"E": 100.0, "G": 40.0}
        )
    )
    second = math.pi * (ro**4 - ri**4) / 4
    assert scene.rod.stiffness.EA == pytest.approx(100.0 * math.pi * (ro**2 - ri**2))
    assert scene.rod.stiffness.EI == pytest.approx(100.0 * second)
    assert scene.rod.stiffness.GJ == pytest.approx(40.0 * 2 * second)
    assert scene.rod.radius == ro and scene.rod.rhoA is None


@pytest.mark.parametrize(
    "section",
    [{"shape": "square", "side": 0.1}, {"shape": "rectangle", "width": 0.1, "height": 0.1}],
)
def test_square_section(section: dict[str, Any]) -> None:
    scene = parse_scene(with_section(section, {"E": 12.0, "nu": 0.0, "density": 2.0}))
    a = 0.1
    assert scene.rod.stiffness.EA == pytest.approx(12.0 * a**2)
    assert scene.rod.stiffness.EI == pytest.approx(a**4)
    assert scene.rod.stiffness.GJ == pytest.approx(6.0 * 0.140577014955 * a**4)
    assert scene.rod.rhoA == pytest.approx(2.0 * a**2)
    assert scene.rod.radius == pytest.approx(a / 2)


def test_explicit_rho_a_wins_over_density() -> None:
    data = with_section({"shape": "circle", "radius": 0.1}, {"E": 1.0, "nu": 0.3, "density": 5.0})
    data["rod"]["inertia"] = {"rhoA": 3.0}
    assert parse_scene(data).rod.rhoA == 3.0


def test_gravity_with_section_density() -> None:
    data = with_section({"shape": "circle", "radius": 0.1}, {"E": 1.0, "nu": 0.3, "density": 5.0})
    data["load"] = [{"type": "gravity", "value": [0, -9.81, 0]}]
    assert parse_scene(data).rod.rhoA == pytest.approx(5.0 * math.pi * 0.01)


@pytest.mark.parametrize(
    ("edits", "active"),
    [
        ([], False),
        ([(("effects", "torsion"), True)], True),
        ([(("load",), [{"type": "torque", "end": "end", "value": 1.0}])], True),
        ([(("load",), [{"type": "distributed_torque", "value": 0.5}])], True),
        ([(("bc", 0, "twist"), 0.1)], True),
    ],
)
def test_torsion_resolution(edits: list[Any], active: bool) -> None:
    assert parse_scene(edited(*edits)).torsion_active is active


def test_torsion_without_gj_is_fine_when_inactive() -> None:
    scene = parse_scene(edited((("rod", "stiffness", "GJ"), DELETE)))
    assert scene.rod.stiffness.GJ is None and not scene.torsion_active


def test_both_ends_pinned_fix_r() -> None:
    data = edited(
        (("bc",), [{"end": "start", "type": "pinned"}, {"end": "end", "type": "pinned"}]),
        (("load",), [{"type": "distributed_force", "value": [0, -1, 0]}]),
    )
    scene = parse_scene(data)
    assert scene.loads[0].end is None and not scene.torsion_active


def test_describe_is_json() -> None:
    data = edited(
        (
            ("load",),
            [
                {"type": "force", "end": "end", "value": [0, 1, 0]},
                {"type": "torque", "end": "end", "value": 2.0},
            ],
        ),
        (("solver", "snes_rtol"), 1e-9),
    )
    summary = parse_scene(data, source="x.toml").describe()
    again = json.loads(json.dumps(summary))
    assert again == summary
    assert summary["source"] == "x.toml"
    assert summary["rod"]["direction"] == [1.0, 0.0, 0.0]
    assert summary["rod"]["stiffness"] == {"EA": 1e4, "EI": 1.0, "GJ": 0.7}
    assert [bc["type"] for bc in summary["bcs"]] == ["clamped", "free"]
    assert summary["loads"][0]["value"] == [0.0, 1.0, 0.0]
    assert summary["loads"][1] == {"type": "torque", "end": "end", "value": 2.0}
    assert summary["effects"] == {
        "torsion": "auto",
        "torsion_active": True,
        "planar": "auto",
        "plane_normal": [0.0, 0.0, 1.0],
        "inertia": None,
        "damping": None,
    }
    assert summary["solver"] == {"snes_rtol": 1e-9}
    assert summary["analysis"]["type"] == "static"


# --------------------------------------------------------------------------- planar moments


def moment_scene(*loads: dict[str, Any], direction: Any = (1, 0, 0)) -> dict[str, Any]:
    return edited((("load",), list(loads)), (("rod", "direction"), list(direction)))


def test_moment_in_plane_accepted() -> None:
    scene = parse_scene(
        moment_scene(
            {"type": "moment", "end": "end", "value": [0, 0, 1]},
            {"type": "force", "end": "end", "value": [0, 1, 0]},
            {"type": "moment", "end": "start", "value": [0, 0, -3]},
            {"type": "distributed_force", "value": [1, 2, 0]},
        )
    )
    assert scene.loads[0].value == (0.0, 0.0, 1.0)


def test_torque_accepted_beside_moment() -> None:
    scene = parse_scene(
        moment_scene(
            {"type": "moment", "end": "end", "value": [0, 0, 1]},
            {"type": "torque", "end": "end", "value": 0.5},
        )
    )
    assert scene.torsion_active


def test_moment_in_oblique_plane_within_tolerance() -> None:
    parse_scene(
        moment_scene({"type": "moment", "end": "end", "value": [-2, 1, 0]}, direction=(1, 2, 0))
    )


def test_zero_moment_is_ignored() -> None:
    parse_scene(
        moment_scene(
            {"type": "moment", "end": "end", "value": [0, 0, 0]},
            {"type": "force", "end": "end", "value": [0, 0, 1]},
        )
    )


@pytest.mark.parametrize(
    ("loads", "bcs", "key", "fragment"),
    [
        (
            [{"type": "moment", "end": "end", "value": [2, 1, 4]}],
            None,
            "load[0].value",
            "rod direction",
        ),
        (
            [
                {"type": "force", "end": "end", "value": [0, 1, 0]},
                {"type": "moment", "end": "end", "value": [0, 0, 1]},
                {"type": "moment", "end": "start", "value": [0, 1, 1]},
            ],
            None,
            "load[2].value",
            "not parallel",
        ),
        (
            [
                {"type": "moment", "end": "end", "value": [0, 0, 1]},
                {"type": "force", "end": "end", "value": [0, 1, 1e-6]},
            ],
            None,
            "load[0].value",
            "load[1]",
        ),
        (
            [
                {"type": "moment", "end": "end", "value": [0, 0, 1]},
                {"type": "gravity", "value": [0, 0, -9.81]},
            ],
            None,
            "load[0].value",
            "gravity",
        ),
        (
            [{"type": "moment", "end": "end", "value": [0, 0, 1]}],
            [
                {"end": "start", "type": "clamped"},
                {"end": "end", "type": "pinned", "position": [1, 0, 0.1]},
            ],
            "load[0].value",
            "position",
        ),
        (
            [{"type": "moment", "end": "end", "value": [0, 0, 1]}],
            [{"end": "start", "type": "clamped", "direction": [1, 0, 1]}],
            "load[0].value",
            "direction",
        ),
    ],
)
def test_moment_out_of_plane_rejected(
    loads: list[dict[str, Any]], bcs: list[dict[str, Any]] | None, key: str, fragment: str
) -> None:
    """Forced four-field: refused with the reason; under "auto" the mixed principle takes it."""
    data = edited(
        (("load",), loads),
        (("rod", "inertia", "rhoA"), 1.0),
        (("analysis", "principle"), "four-field"),
    )
    if bcs is not None:
        data["bc"] = bcs
    raises(data, key, fragment, "four-field (r, psi)", 'type = "torque"')
    data["analysis"]["principle"] = "auto"
    scene = parse_scene(data)
    assert scene.principle == "mixed"
    assert fragment in scene.principle_reason


# --------------------------------------------------------------------------- bad input

BAD = [
    # unknown keys at every level
    ("top", [(("rods",), {})], "rods", "allowed keys of the top level", "rod, bc, load"),
    ("rod", [(("rod", "lenght"), 1.0)], "rod.lenght", "allowed keys of [rod]", "length"),
    ("stiffness", [(("rod", "stiffness", "EB"), 1.0)], "rod.stiffness.EB", "EA, EI, EI1, EI2, GJ"),
    ("inertia", [(("rod", "inertia", "mass"), 1.0)], "rod.inertia.mass", "rhoA"),
    ("bc", [(("bc", 0, "postion"), [0, 0, 0])], "bc[0].postion", "end, type, position"),
    ("load", [(("load", 0, "val"), 1.0)], "load[0].val", "type, end, value"),
    ("effects", [(("effects", "bending"), True)], "effects.bending", "torsion"),
    ("analysis", [(("analysis", "steps"), 2)], "analysis.steps", "load_steps"),
    ("discr", [(("discretisation", "degree"), 2)], "discretisation.degree", "quadrature_degree"),
    ("output", [(("output", "vtk"), True)], "output.vtk", "dir, xdmf, png"),
    # types and ranges of numbers
    ("length str", [(("rod", "length"), "1")], "rod.length", "positive number", 'got "1"'),
    ("length bool", [(("rod", "length"), True)], "rod.length", "positive number", "got true"),
    ("length neg", [(("rod", "length"), -1)], "rod.length", "must be a positive number, got -1"),
    ("length zero", [(("rod", "length"), 0.0)], "rod.length", "positive number"),
    ("length inf", [(("rod", "length"), math.inf)], "rod.length", "positive number"),
    ("length nan", [(("rod", "length"), math.nan)], "rod.length", "positive number"),
    ("length missing", [(("rod", "length"), DELETE)], "rod.length", "required"),
    ("elements 0", [(("rod", "elements"), 0)], "rod.elements", "integer >= 1", "got 0"),
    ("elements 2.5", [(("rod", "elements"), 2.5)], "rod.elements", "integer >= 1", "got 2.5"),
    ("elements bool", [(("rod", "elements"), True)], "rod.elements", "integer >= 1"),
    ("elements missing", [(("rod", "elements"), DELETE)], "rod.elements", "required"),
    ("grading", [(("rod", "grading"), 0)], "rod.grading", "positive number"),
    ("EA", [(("rod", "stiffness", "EA"), -3.0)], "rod.stiffness.EA", "positive number"),
    ("EI bool", [(("rod", "stiffness", "EI"), False)], "rod.stiffness.EI", "positive number"),
    ("EI missing", [(("rod", "stiffness", "EI"), DELETE)], "rod.stiffness.EI", "required"),
    ("GJ", [(("rod", "stiffness", "GJ"), 0)], "rod.stiffness.GJ", "positive number"),
    ("rhoA", [(("rod", "inertia", "rhoA"), -1)], "rod.inertia.rhoA", "positive number"),
    # vectors
    ("origin 2", [(("rod", "origin"), [0, 0])], "rod.origin", "list of 3 finite numbers"),
    ("origin str", [(("rod", "origin"), [0, "0", 0])], "rod.origin", "list of 3 finite numbers"),
    ("origin bool", [(("rod", "origin"), [0, True, 0])], "rod.origin", "3 finite numbers"),
    ("origin num", [(("rod", "origin"), 0.0)], "rod.origin", "3 finite numbers"),
    ("dir zero", [(("rod", "direction"), [0, 0, 0])], "rod.direction", "not the zero vector"),
    ("dir nan", [(("rod", "direction"), [1, math.nan, 0])], "rod.direction", "finite numbers"),
    ("force 4", [(("load", 0, "value"), [0, 1, 0, 0])], "load[0].value", "3 finite numbers"),
    ("force num", [(("load", 0, "value"), 1.0)], "load[0].value", "3 finite numbers"),
    # tables
    ("rod missing", [(("rod",), DELETE)], "rod", "required"),
    ("rod not table", [(("rod",), 1.0)], "rod", "must be a table"),
    ("stiff not table", [(("rod", "stiffness"), 1.0)], "rod.stiffness", "must be a table"),
    ("bc table", [(("bc",), {"end": "start", "type": "clamped"})], "bc", "[[bc]]"),
    ("load entry", [(("load",), [1.0])], "load[0]", "must be a table"),
    ("no stiffness", [(("rod", "stiffness"), DELETE)], "rod.stiffness", "rod.section"),
    (
        "both",
        [(("rod", "section"), {"shape": "circle", "radius": 0.1})],
        "rod.stiffness",
        "not both",
    ),
    (
        "material w/o section",
        [(("rod", "material"), {"E": 1.0, "nu": 0.3})],
        "rod.material",
        "rod.inertia.rhoA",
    ),
    # bc entries
    ("bc end", [(("bc", 0, "end"), "middle")], "bc[0].end", '"start", "end"', 'got "middle"'),
    ("bc end missing", [(("bc", 0, "end"), DELETE)], "bc[0].end", "required"),
    ("bc type", [(("bc", 0, "type"), "fixed")], "bc[0].type", '"clamped", "pinned", "free"'),
    ("bc type missing", [(("bc", 0, "type"), DELETE)], "bc[0].type", "required"),
    (
        "bc duplicate",
        [(("bc",), [{"end": "start", "type": "clamped"}, {"end": "start", "type": "pinned"}])],
        "bc[1].end",
        "at most one",
    ),
    (
        "free moves",
        [
            (
                ("bc",),
                [
                    {"end": "start", "type": "clamped"},
                    {"end": "end", "type": "free", "position": [1, 0, 0]},
                ],
            )
        ],
        "bc[1].position",
        '"clamped" or "pinned"',
    ),
    (
        "pinned turns",
        [
            (
                ("bc",),
                [
                    {"end": "start", "type": "clamped"},
                    {"end": "end", "type": "pinned", "direction": [1, 0, 0]},
                ],
            )
        ],
        "bc[1].direction",
        'only a "clamped" end',
    ),
    (
        "pinned twists",
        [
            (
                ("bc",),
                [
                    {"end": "start", "type": "clamped"},
                    {"end": "end", "type": "pinned", "twist": 0.1},
                ],
            )
        ],
        "bc[1].twist",
        'only a "clamped" end',
    ),
    ("bc position", [(("bc", 0, "position"), [0, 0])], "bc[0].position", "3 finite numbers"),
    ("bc direction", [(("bc", 0, "direction"), [0, 0, 0])], "bc[0].direction", "zero vector"),
    ("bc twist", [(("bc", 0, "twist"), "0.1")], "bc[0].twist", "finite number"),
    # load entries
    ("load type", [(("load", 0, "type"), "pressure")], "load[0].type", '"force", "moment"'),
    ("load type missing", [(("load", 0, "type"), DELETE)], "load[0].type", "required"),
    ("load end missing", [(("load", 0, "end"), DELETE)], "load[0].end", "required"),
    ("load end bad", [(("load", 0, "end"), "tip")], "load[0].end", '"start", "end"'),
    (
        "distributed with end",
        [(("load", 0, "type"), "distributed_force")],
        "load[0].end",
        "only for the point loads",
    ),
    ("load value missing", [(("load", 0, "value"), DELETE)], "load[0].value", "required"),
    (
        "torque vector",
        [(("load", 0, "type"), "torque")],
        "load[0].value",
        "finite number",
        "got [0, 1, 0]",
    ),
    # effects, analysis, discretisation, solver, output
    ("torsion yes", [(("effects", "torsion"), "yes")], "effects.torsion", '"auto", true or false'),
    (
        "dynamic without dt",
        [(("analysis", "type"), "dynamic"), (("analysis", "t_end"), 1.0)],
        "analysis.dt",
        "required",
    ),
    (
        "unknown analysis",
        [(("analysis", "type"), "transient")],
        "analysis.type",
        '"static", "modal", "dynamic"',
    ),
    ("steps 0", [(("analysis", "load_steps"), 0)], "analysis.load_steps", "integer >= 1"),
    ("steps float", [(("analysis", "load_steps"), 2.0)], "analysis.load_steps", "integer >= 1"),
    ("cuts", [(("analysis", "max_step_cuts"), -1)], "analysis.max_step_cuts", "integer >= 0"),
    ("axial", [(("discretisation", "axial"), "half")], "discretisation.axial", '"reduced", "full"'),
    (
        "degree 1",
        [(("discretisation", "quadrature_degree"), 1)],
        "discretisation.quadrature_degree",
        "integer in [2, 30]",
    ),
    (
        "degree 31",
        [(("discretisation", "quadrature_degree"), 31)],
        "discretisation.quadrature_degree",
        "integer in [2, 30]",
    ),
    ("solver dash", [(("solver", "-snes_rtol"), 1e-8)], "solver.-snes_rtol", "leading '-'"),
    ("solver list", [(("solver", "snes_rtol"), [1])], "solver.snes_rtol", "string, integer"),
    ("solver table", [(("solver", "snes"), {"rtol": 1})], "solver.snes", "string, integer"),
    ("solver nan", [(("solver", "snes_rtol"), math.nan)], "solver.snes_rtol", "finite float"),
    ("solver not table", [(("solver",), "snes")], "solver", "must be a table"),
    ("xdmf", [(("output", "xdmf"), "yes")], "output.xdmf", "true or false"),
    ("png", [(("output", "png"), 1)], "output.png", "true or false"),
    ("dir", [(("output", "dir"), 3)], "output.dir", "non-empty string"),
    # rigid-body modes and torsion
    ("no bc", [(("bc",), DELETE)], "bc", "no end is supported", "clamp an end or pin one"),
    ("free bcs", [(("bc", 0, "type"), "free")], "bc", "no end is supported"),
    (
        "one pin and a torque",
        [
            (("bc", 0, "type"), "pinned"),
            (("load",), [{"type": "torque", "end": "end", "value": 1.0}]),
        ],
        "bc",
        "twist psi is free at both ends",
        "clamp an end",
    ),
    (
        "pins with torque",
        [
            (("bc",), [{"end": "start", "type": "pinned"}, {"end": "end", "type": "pinned"}]),
            (("load",), [{"type": "distributed_torque", "value": 1.0}]),
        ],
        "bc",
        "twist psi is free at both ends",
        "clamp an end",
    ),
    (
        "pins with torsion",
        [
            (("bc",), [{"end": "start", "type": "pinned"}, {"end": "end", "type": "pinned"}]),
            (("effects", "torsion"), True),
        ],
        "bc",
        "twist psi",
    ),
    (
        "torsion without GJ",
        [(("rod", "stiffness", "GJ"), DELETE), (("effects", "torsion"), True)],
        "rod.stiffness.GJ",
        "positive torsional stiffness",
    ),
    (
        "torque without GJ",
        [
            (("rod", "stiffness", "GJ"), DELETE),
            (("load",), [{"type": "torque", "end": "end", "value": 1.0}]),
        ],
        "rod.stiffness.GJ",
        "load[0] is a torque",
    ),
    (
        "torsion false with torque",
        [
            (("effects", "torsion"), False),
            (("load",), [{"type": "torque", "end": "end", "value": 1.0}]),
        ],
        "effects.torsion",
        "is false",
    ),
    (
        "torsion false with twist",
        [(("effects", "torsion"), False), (("bc", 0, "twist"), 0.5)],
        "effects.torsion",
        "twist",
    ),
    (
        "gravity without mass",
        [
            (
                ("load",),
                [
                    {"type": "force", "end": "end", "value": [0, 1, 0]},
                    {"type": "gravity", "value": [0, -9.81, 0]},
                ],
            )
        ],
        "load[1].type",
        "rod.inertia.rhoA",
    ),
]


@pytest.mark.parametrize(
    ("edits", "key", "fragments"),
    [pytest.param(case[1], case[2], case[3:], id=case[0]) for case in BAD],
)
def test_bad_input(edits: list[Any], key: str, fragments: tuple[str, ...]) -> None:
    raises(edited(*edits), key, *fragments)


SECTION_BAD = [
    ("no shape", {"radius": 0.1}, {"E": 1.0, "nu": 0.3}, "rod.section.shape", "required"),
    (
        "shape",
        {"shape": "triangle"},
        {"E": 1.0, "nu": 0.3},
        "rod.section.shape",
        '"circle", "annulus", "rectangle", "ellipse", "square"',
    ),
    (
        "key for shape",
        {"shape": "square", "radius": 0.1},
        {"E": 1.0, "nu": 0.3},
        "rod.section.radius",
        'shape = "square"',
        "shape, side",
    ),
    (
        "radius",
        {"shape": "circle", "radius": -0.1},
        {"E": 1.0, "nu": 0.3},
        "rod.section.radius",
        "positive number",
    ),
    (
        "radius missing",
        {"shape": "circle"},
        {"E": 1.0, "nu": 0.3},
        "rod.section.radius",
        "required",
    ),
    (
        "annulus",
        {"shape": "annulus", "outer_radius": 0.1, "inner_radius": 0.1},
        {"E": 1.0, "nu": 0.3},
        "rod.section.inner_radius",
        "smaller than outer_radius",
    ),
    (
        "E",
        {"shape": "square", "side": 0.1},
        {"E": 0, "nu": 0.3},
        "rod.material.E",
        "positive number",
    ),
    ("E missing", {"shape": "square", "side": 0.1}, {"nu": 0.3}, "rod.material.E", "required"),
    ("nu", {"shape": "square", "side": 0.1}, {"E": 1.0, "nu": 0.6}, "rod.material.nu", "(-1, 0.5]"),
    (
        "nu -1",
        {"shape": "square", "side": 0.1},
        {"E": 1.0, "nu": -1},
        "rod.material.nu",
        "(-1, 0.5]",
    ),
    (
        "nu and G",
        {"shape": "square", "side": 0.1},
        {"E": 1.0, "nu": 0.3, "G": 0.4},
        "rod.material.G",
        "exactly one of nu or G",
    ),
    (
        "no nu or G",
        {"shape": "square", "side": 0.1},
        {"E": 1.0},
        "rod.material.nu",
        "exactly one of nu",
    ),
    (
        "density",
        {"shape": "square", "side": 0.1},
        {"E": 1.0, "G": 1.0, "density": -1},
        "rod.material.density",
        "positive number",
    ),
    (
        "material key",
        {"shape": "square", "side": 0.1},
        {"E": 1.0, "G": 1.0, "rho": 1},
        "rod.material.rho",
        "E, nu, G, density",
    ),
]


@pytest.mark.parametrize(
    ("section", "material", "key", "fragments"),
    [pytest.param(case[1], case[2], case[3], case[4:], id=case[0]) for case in SECTION_BAD],
)
def test_bad_section(
    section: dict[str, Any], material: dict[str, Any], key: str, fragments: tuple[str, ...]
) -> None:
    raises(with_section(section, material), key, *fragments)


def test_section_without_material() -> None:
    data = with_section({"shape": "circle", "radius": 0.1}, {})
    del data["rod"]["material"]
    raises(data, "rod.material", "required with rod.section")


def test_not_a_dict() -> None:
    raises([1, 2], "", "table")


# --------------------------------------------------------------------------- files

GOOD_TOML = """
[rod]
length = 2.0
elements = 16
direction = [0, 1, 0]
[rod.section]
shape = "circle"
radius = 0.01
[rod.material]
E = 2.1e11
nu = 0.3
density = 7850.0

[[bc]]
end = "start"
type = "clamped"

[[load]]
type = "gravity"
value = [0, 0, -9.81]

[[load]]
type = "moment"
end = "end"
value = [1, 0, 0]

[solver]
snes_rtol = 1e-10
snes_linesearch_type = "bt"
"""


def test_load_scene(tmp_path: Path) -> None:
    """The moment (1, 0, 0) is normal to the plane of the rod (e2) and gravity (e3)."""
    path = tmp_path / "scene.toml"
    path.write_text(GOOD_TOML)
    scene = load_scene(path)
    assert scene.source == str(path)
    assert scene.rod.length == 2.0 and scene.rod.elements == 16
    assert scene.rod.direction == (0.0, 1.0, 0.0)
    assert scene.rod.rhoA == pytest.approx(7850.0 * math.pi * 1e-4)
    assert [ld.type for ld in scene.loads] == ["gravity", "moment"]
    assert scene.petsc_options == {"snes_rtol": 1e-10, "snes_linesearch_type": "bt"}
    assert load_scene(str(path)) == scene


def test_load_scene_validates(tmp_path: Path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(GOOD_TOML.replace("length = 2.0", "length = -2.0"))
    with pytest.raises(SceneError) as info:
        load_scene(path)
    assert info.value.key == "rod.length"


@pytest.mark.parametrize("name", ["missing.toml", "."])
def test_load_scene_unreadable(tmp_path: Path, name: str) -> None:
    path = tmp_path / name
    with pytest.raises(SceneError) as info:
        load_scene(path)
    assert info.value.key == "file"
    assert "cannot read scene file" in info.value.message
    assert str(path) in info.value.message
    assert "\n" not in str(info.value)


@pytest.mark.parametrize(
    "text", ["[rod\nlength = 1\n", "[rod]\nlength = \n", "[rod]\nlength = 1\nlength = 2\n"]
)
def test_load_scene_syntax_error(tmp_path: Path, text: str) -> None:
    path = tmp_path / "broken.toml"
    path.write_text(text)
    with pytest.raises(SceneError) as info:
        load_scene(path)
    assert info.value.key == "file"
    assert "TOML syntax error" in info.value.message
    assert str(path) in info.value.message
    assert "\n" not in str(info.value)


def test_load_scene_not_utf8(tmp_path: Path) -> None:
    path = tmp_path / "latin1.toml"
    path.write_bytes(b'[output]\ndir = "\xe9"\n')
    with pytest.raises(SceneError) as info:
        load_scene(path)
    assert info.value.key == "file"


TWO_FORCES = [
    {"type": "force", "end": "end", "value": [0, 1, 0]},
    {"type": "gravity", "value": [0, 0, -9.81]},
]
MOMENT_DOWN = [{"type": "moment", "end": "end", "value": [0.0, 0.0, -2.0]}]


@pytest.mark.parametrize(
    ("edits", "normal"),
    [
        ([], (0.0, 0.0, 1.0)),  # rod along e1, tip force along e2
        ([(("load", 0, "value"), [3.0, 0.0, 0.0])], None),  # axial pull: no plane
        ([(("load",), [])], None),
        ([(("effects", "planar"), False)], None),
        ([(("load", 0, "value"), [0.0, 0.0, 2.0])], (0.0, -1.0, 0.0)),
        ([(("load",), MOMENT_DOWN)], (0.0, 0.0, -1.0)),
        ([(("load",), TWO_FORCES), (("rod", "inertia"), {"rhoA": 1.0})], None),
    ],
)
def test_plane_of_the_scene(edits, normal):
    """Rod, forces and targets in one plane that they determine; moments normal to it."""
    scene = parse_scene(edited(*edits))
    if normal is None:
        assert scene.plane_normal is None
    else:
        assert scene.plane_normal == pytest.approx(normal, abs=1e-15)


def test_planar_effect_contradictions():
    moment = {"type": "moment", "end": "end", "value": [0.0, 0.0, 1.0]}
    raises(edited((("load",), [moment]), (("effects", "planar"), False)), "effects.planar", "dead")
    raises(edited((("load",), []), (("effects", "planar"), True)), "effects.planar", "no plane")
    raises(
        edited(
            (("effects", "planar"), "yes"),
        ),
        "effects.planar",
        '"auto", true, false or a plane normal',
    )


def test_dynamics_may_swing_or_fly_freely():
    """A pinned-only or free rod has rigid motions: fine in time integration from the
    reference state (the mass regularises each step). A pinned rod may also be solved
    statically, in a static pre-solve too (its loads hold it; the solver regularises the
    singular start, Scene.free_rotation); a free one may not."""
    dyn = {"type": "dynamic", "t_end": 1.0, "dt": 0.1}
    rho = (("rod", "inertia"), {"rhoA": 1.0})
    scene = parse_scene(
        edited((("bc",), [{"end": "start", "type": "pinned"}]), (("analysis",), dyn), rho)
    )
    assert scene.bc("start").type == "pinned"
    parse_scene(edited((("bc",), []), (("analysis",), dyn), rho))
    static_pre = dyn | {}
    data = edited((("bc",), [{"end": "start", "type": "pinned"}]), (("analysis",), static_pre), rho)
    data["initial"] = {
        "state": "static",
        "load": [{"type": "force", "end": "end", "value": [0, 1, 0]}],
    }
    assert parse_scene(data).free_rotation
    assert parse_scene(edited((("bc",), [{"end": "start", "type": "pinned"}]))).free_rotation
    data["bc"] = []
    raises(data, "bc", "no end is supported")


def test_prescribed_motion_keys():
    dyn = (("analysis",), {"type": "dynamic", "t_end": 1.0, "dt": 0.1})
    rho = (("rod", "inertia"), {"rhoA": 1.0})
    shake = {"amplitude": [0.0, 1e-3, 0.0], "frequency": 2.0}
    clamp = {"end": "start", "type": "clamped", "motion": shake}
    scene = parse_scene(edited((("bc",), [clamp]), dyn, rho))
    assert scene.bc("start").motion == ((0.0, 1e-3, 0.0), 2.0)
    raises(edited((("bc",), [clamp])), "bc", "dynamic")  # static scene
    free = {"end": "end", "type": "free", "motion": shake}
    raises(edited((("bc",), [clamp | {"motion": shake}, free]), dyn, rho), "bc[1].motion", "free")
    both = clamp | {"position": [0.0, 0.1, 0.0]}
    raises(edited((("bc",), [both]), dyn, rho), "bc[0].motion", "not both")
    bad = clamp | {"motion": {"amplitude": [0.0, 1.0, 0.0], "frequency": -1.0}}
    raises(edited((("bc",), [bad]), dyn, rho), "bc[0].motion.frequency", "positive")


def test_rectangle_with_unequal_sides_has_two_bending_stiffnesses() -> None:
    """width along e1, height along e2: EI1 = E w h^3/12, EI2 = E h w^3/12, Saint-Venant J;
    the section is not transversely isotropic, so the mixed principle solves it."""
    data = edited()
    data["rod"].pop("stiffness")
    data["rod"]["section"] = {
        "shape": "rectangle",
        "width": 0.1,
        "height": 0.2,
        "orientation": [0, 0, 1],
    }
    data["rod"]["material"] = {"E": 2.0, "G": 1.0}
    scene = parse_scene(data)
    st = scene.rod.stiffness
    assert st.EI == pytest.approx(2.0 * 0.1 * 0.2**3 / 12, rel=1e-14)
    assert st.EI2 == pytest.approx(2.0 * 0.2 * 0.1**3 / 12, rel=1e-14)
    # J of a 1:2 rectangle: 0.2287 a^3 b (Timoshenko & Goodier's table: beta = 0.229)
    assert st.GJ == pytest.approx(1.0 * 0.228682 * 0.1**3 * 0.2, rel=1e-5)
    assert st.orientation == (0.0, 0.0, 1.0)
    assert scene.principle == "mixed"
