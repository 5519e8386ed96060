"""Property-based scene fuzzing (hypothesis): scenes over the tables and keys a user writes,
valid ones and ones with a key mutated.

Properties:
- parsing never fails but with SceneError (bad input: exit 2), and a SceneError names a key;
- a mutated key (wrong type, out of range, nan/inf, unknown, missing) is refused, naming the
  mutated key or the table holding it;
- a valid scene solves to converged true or false, never an exception, and "converged: true"
  only with a finite state whose summary says so (checked on a few small scenes).

The suite runs a seeded, bounded number of examples; ``FENICS_RODS_FUZZ=long`` (scripts/fuzz.sh)
runs thousands.
"""

from __future__ import annotations

import copy
import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st

from fenics_rods.errors import ConvergenceError, SceneError
from fenics_rods.scene import parse_scene

LONG = os.environ.get("FENICS_RODS_FUZZ") == "long"
PARSE_EXAMPLES = 10000 if LONG else 300
#: what the mutations met (printed by the last test: a property that never refuses tests little)
OUTCOMES: dict[str, int] = {"refused": 0, "refused elsewhere": 0, "still valid": 0}
OUTCOMES["unknown refused"] = 0
RUN_EXAMPLES = 200 if LONG else 8

finite = st.floats(allow_nan=False, allow_infinity=False)


def decades(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda e: float(10.0**e))


@st.composite
def unit_vectors(draw) -> list[float]:
    v = np.array(draw(st.lists(st.floats(-1, 1), min_size=3, max_size=3)))
    if np.linalg.norm(v) < 1e-3:
        v = np.array([1.0, 0.0, 0.0])
    return [float(x) for x in v / np.linalg.norm(v)]


@st.composite
def scenes(draw, small: bool = False) -> dict:
    """A scene a user could write: straight rods, stiffnesses over decades, supports, loads
    and analyses (small: few elements, for solving)."""
    elements = draw(st.integers(2, 8 if small else 64))
    stiffness = {"EA": draw(decades(1e2, 1e8)), "EI": draw(decades(1e-2, 1e2))}
    torsion = draw(st.booleans())
    if torsion:
        stiffness["GJ"] = draw(decades(1e-2, 1e2))
    rod = {
        "length": draw(decades(1e-2, 1e2)),
        "elements": elements,
        "direction": draw(unit_vectors()),
        "stiffness": stiffness,
    }
    if draw(st.booleans()):
        rod["grading"] = draw(st.floats(0.2, 5.0))
    mass = draw(st.booleans())
    if mass:
        rod["inertia"] = {"rhoA": draw(decades(1e-2, 1e2))}
    supports = draw(
        st.sampled_from(
            [
                [{"end": "start", "type": "clamped"}],
                [{"end": "start", "type": "clamped"}, {"end": "end", "type": "pinned"}],
                [{"end": "start", "type": "pinned"}, {"end": "end", "type": "pinned"}],
                [{"end": "start", "type": "clamped"}, {"end": "end", "type": "clamped"}],
                [{"end": "start", "type": "pinned"}],
            ]
        )
    )
    scale = stiffness["EI"] / rod["length"] ** 2
    loads = []
    for kind in draw(st.lists(st.sampled_from(["force", "distributed", "gravity", "torque"]))):
        vector = [
            float(x) * scale for x in draw(st.lists(st.floats(-2, 2), min_size=3, max_size=3))
        ]
        if kind == "force":
            loads.append({"type": "force", "end": "end", "value": vector})
        elif kind == "distributed":
            loads.append({"type": "distributed_force", "value": vector})
        elif kind == "gravity" and mass:
            loads.append({"type": "gravity", "value": vector})
        elif kind == "torque" and torsion:
            loads.append({"type": "torque", "end": "end", "value": vector[0] * rod["length"]})
    analysis = {"load_steps": draw(st.integers(1, 4 if small else 20))}
    if not small and draw(st.booleans()) and mass:
        analysis |= {"type": "modal", "modes": draw(st.integers(1, 4))}
    return {
        "rod": rod,
        "bc": supports,
        "load": loads,
        "analysis": analysis,
        "output": {"png": False, "xdmf": False},
    }


#: mutations of a valid scene: (what is done, the value put in)
BAD_VALUES = [
    "text",
    [1, 2],
    True,
    -1.0,
    0.0,
    float("nan"),
    float("inf"),
    -float("inf"),
    1e400,
    {"a": 1},
]


def paths(data: dict, prefix: tuple = ()) -> list[tuple]:
    """Every key path into the scene's tables (lists of tables by index)."""
    out = []
    for key, value in data.items():
        here = (*prefix, key)
        out.append(here)
        if isinstance(value, dict):
            out += paths(value, here)
        elif isinstance(value, list) and value and isinstance(value[0], dict):
            for i, item in enumerate(value):
                out += paths(item, (*here, i))
    return out


def name_of(path: tuple) -> str:
    """rod.stiffness.EA, bc[1].type, load[0].value (SceneError's key style)."""
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + part
    return out


def place(data: dict, path: tuple, value: object, delete: bool = False) -> dict:
    data = copy.deepcopy(data)
    node = data
    for part in path[:-1]:
        node = node[part]
    if delete:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return data


def parse_outcome(data: dict) -> SceneError | None:
    """None if the scene parses; its SceneError otherwise; anything else fails the test."""
    try:
        parse_scene(data)
    except SceneError as err:
        assert err.key, f"a SceneError without a key: {err}"
        return err
    return None


@seed(20261218)
@settings(
    max_examples=PARSE_EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(data=scenes(), choice=st.data())
def test_mutated_keys_are_refused_naming_them(data: dict, choice) -> None:
    """A valid scene parses or is refused with a SceneError (never another exception); one
    key mutated to a wrong type, an out-of-range or non-finite number, removed where it is
    required, or an unknown key added: refused, naming the key (or its table) -- or, where
    the mutation is still valid input, parsed."""
    before = parse_outcome(data)  # a generated scene may be refused across tables already
    path = choice.draw(st.sampled_from(paths(data)))
    action = choice.draw(st.sampled_from(["value", "unknown", "delete"]))
    if action == "unknown":
        table = path[:-1]
        mutated = place(data, (*table, "no_such_key"), 1.0)
        err = parse_outcome(mutated)
        assert err is not None, f"unknown key accepted at {name_of(table) or 'top'}"
        assert "no_such_key" in str(err) or err.key.startswith(name_of(table))
        OUTCOMES["unknown refused"] += 1
        return
    if action == "delete":
        err = parse_outcome(place(data, path, None, delete=True))
    else:
        value = choice.draw(st.sampled_from(BAD_VALUES))
        err = parse_outcome(place(data, path, value))
    if err is not None:
        mutated = name_of(path)
        related = err.key.startswith(mutated) or mutated.startswith(err.key)
        # a removed key may be required by another one (rhoA by gravity, GJ by a torque); a
        # scene refused before the mutation may be refused for the same reason after it
        # (found by the 10,000-example run: a pinned-free rod with an end torque, refused at
        # bc before and after its torque's value was changed to -1)
        again = before is not None and err.key == before.key
        assert related or again or action == "delete", (err.key, mutated, str(err))
        OUTCOMES["refused" if related else "refused elsewhere"] += 1
    else:
        OUTCOMES["still valid"] += 1


def test_the_mutations_met_refusals() -> None:
    """The mutation property above saw refusals of each kind (it runs first: file order)."""
    print(f"scene mutations: {OUTCOMES}")
    assert OUTCOMES["refused"] > PARSE_EXAMPLES // 10
    assert OUTCOMES["unknown refused"] > PARSE_EXAMPLES // 10


@seed(20261219)
@settings(max_examples=RUN_EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=scenes(small=True))
def test_valid_scenes_solve_or_say_they_did_not(data: dict, tmp_path_factory) -> None:
    """Small valid scenes solve to converged true or false: never an exception but
    SceneError (refused input) or ConvergenceError; converged true only with a finite state
    and a summary that says so."""
    from fenics_rods.runner import run

    try:
        scene = parse_scene(data)
    except SceneError:
        return
    out = tmp_path_factory.mktemp("fuzz")
    try:
        result = run(scene, out)
    except ConvergenceError:
        return
    summary = result.summary
    assert isinstance(summary["converged"], bool) and summary["converged"] == result.converged
    if result.converged:
        assert np.all(np.isfinite(result.model.u.x.array))
        assert np.all(np.isfinite(summary["tip"]["position"]))
    else:
        assert summary["message"]
    assert (out / "summary.json").exists()


if __name__ == "__main__":  # pragma: no cover
    pytest.main([__file__, "-q"])
