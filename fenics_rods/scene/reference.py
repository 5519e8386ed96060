"""The optional [reference] table: the closed form a study compares a scene with (no DOLFINx).

``fenics-rods run`` ignores it; ``fenics-rods study --reference analytic`` evaluates it
(fenics_rods.study.reference). Each kind takes what it needs from the scene itself -- length,
stiffnesses, the load, the clamp -- and is checked here against the scene it describes, so a
scene that is not, say, a cantilever under a transverse tip force cannot claim the elastica.
"""

from __future__ import annotations

from typing import NoReturn

from fenics_rods.errors import SceneError
from fenics_rods.scene.problem import Scene
from fenics_rods.scene.schema import ReferenceSpec
from fenics_rods.scene.values import (
    check_keys,
    dot,
    norm,
    read_choice,
    read_integer,
    read_table,
    read_vector,
    show,
)

#: kind -> (its parameters besides ``kind``, what it is)
KINDS: dict[str, tuple[tuple[str, ...], str]] = {
    "elastica": (
        (),
        "the extensible elastica of a cantilever under a dead tip force normal to it "
        "(shooting, fenics_rods.references.extensible_elastica)",
    ),
    "rollup": ((), "a cantilever rolled up by a dead end moment normal to it: a circle"),
    "helix": ((), "a cantilever under a dead end moment in any direction: a helix about it"),
    "rayleigh": (
        ("frequencies",),
        "bending frequencies of a clamped-free Rayleigh beam (rotary inertia)",
    ),
    "euler-bernoulli": (
        ("frequencies",),
        "bending frequencies of a clamped-free Euler-Bernoulli beam",
    ),
    "tip": (("position",), "a known tip position (e.g. from the literature)"),
}

#: relative tolerance of "normal to the rod"
_NORMAL_TOL = 1e-12


def parse_reference(value: object) -> ReferenceSpec | None:
    """The [reference] table (None if the scene has none), checked on its own.

    Raises:
        SceneError: naming the offending key of [reference].
    """
    if value is None:
        return None
    table = read_table(value, "reference")
    kinds = tuple(KINDS)
    if "kind" not in table:
        listed = ", ".join(f'"{k}"' for k in kinds)
        raise SceneError("reference.kind", f"required: one of {listed}")
    kind = read_choice(table["kind"], "reference.kind", kinds)
    params = KINDS[kind][0]
    check_keys(table, "reference", ("kind", *params), f'[reference] with kind = "{kind}"')
    frequencies = 4
    if "frequencies" in table:
        frequencies = read_integer(
            table["frequencies"], "reference.frequencies", "an integer >= 1", lambda n: n >= 1
        )
    position = None
    if "position" in params:
        if "position" not in table:
            raise SceneError("reference.position", "required: the tip position [x, y, z]")
        position = read_vector(table["position"], "reference.position")
    return ReferenceSpec(kind=kind, frequencies=frequencies, position=position)


def check_reference(spec: ReferenceSpec, scene: Scene) -> None:
    """Check that the scene is the problem ``spec.kind`` solves.

    Raises:
        SceneError: with key ``reference.kind`` (or the parameter) and what does not fit.
    """
    kind = spec.kind
    if kind == "tip":
        if scene.analysis.type != "static":
            _refuse(kind, f'compares a static tip; analysis.type is "{scene.analysis.type}"')
        return
    rod = scene.rod
    if rod.shape.kind != "straight" or rod.pretwist != 0.0:
        _refuse(kind, "is a straight, untwisted rod in its stress-free state")
    if not rod.stiffness.isotropic:
        _refuse(kind, "is a section bending alike about both axes (EI, not EI1 != EI2)")
    start, end = scene.bcs
    targets = (start.position, start.direction, start.twist, start.rotation, start.motion)
    if start.type != "clamped" or any(t is not None for t in targets) or end.type != "free":
        _refuse(kind, "is clamped at the start (in its reference place) and free at the end")
    modal = kind in ("rayleigh", "euler-bernoulli")
    wanted = "modal" if modal else "static"
    if scene.analysis.type != wanted:
        _refuse(kind, f'needs analysis.type = "{wanted}", got "{scene.analysis.type}"')
    if modal:
        _check_modal(spec, scene)
        return
    loads = scene.loads
    load_type = "force" if kind == "elastica" else "moment"
    if len(loads) != 1 or loads[0].type != load_type or loads[0].end != "end":
        given = ", ".join(ld.type for ld in loads) or "none"
        _refuse(kind, f"has exactly one {load_type} load at the end (loads given: {given})")
    load = loads[0]
    if load.follower:
        _refuse(kind, "is a dead moment (follower = false)")
    value = load.value
    assert isinstance(value, tuple)  # force and moment values are vectors
    if kind in ("elastica", "rollup"):
        along = abs(dot(value, rod.direction))
        if along > _NORMAL_TOL * max(norm(value), 1e-300):
            what = "force" if kind == "elastica" else "moment"
            _refuse(
                kind,
                f"has its {what} normal to rod.direction {show(rod.direction)}; "
                f"load[0].value = {show(value)} has a part {along:.3g} along it"
                + ('; use kind = "helix"' if kind == "rollup" else ""),
            )


def _check_modal(spec: ReferenceSpec, scene: Scene) -> None:
    kind = spec.kind
    if scene.loads:
        _refuse(kind, "vibrates about the unloaded reference state: remove the loads")
    inertia = scene.inertia
    if kind == "rayleigh" and inertia not in ("rotary", "rotary+spin"):
        _refuse(kind, f'needs the rotary inertia (effects.inertia = "rotary"), got "{inertia}"')
    if kind == "euler-bernoulli" and inertia != "translational":
        _refuse(kind, f'needs effects.inertia = "translational", got "{inertia}"')
    pairs = 2 if scene.plane_normal is None else 1  # a 3D rod bends in two planes alike
    if scene.analysis.modes < pairs * spec.frequencies:
        raise SceneError(
            "reference.frequencies",
            f"{spec.frequencies} bending frequencies need analysis.modes >= "
            f"{pairs * spec.frequencies}"
            + (" (each is a pair of modes in 3D)" if pairs == 2 else "")
            + f", got analysis.modes = {scene.analysis.modes}",
        )


def _refuse(kind: str, why: str) -> NoReturn:
    raise SceneError("reference.kind", f'"{kind}" ({KINDS[kind][1]}) {why}')


__all__ = ["KINDS", "check_reference", "parse_reference"]
