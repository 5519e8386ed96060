"""Parsers of the scene's TOML tables, one function a table (no DOLFINx)."""

from __future__ import annotations

import math
import re

from fenics_rods.errors import SceneError
from fenics_rods.scene.load_table import parse_loads
from fenics_rods.scene.schema import (
    AXIAL,
    BC,
    BC_TYPES,
    DEFAULT_QUADRATURE_DEGREE,
    ENDS,
    INERTIA,
    INITIAL_STATES,
    PATH_PLOTS,
    QUADRATURE_DEGREES,
    Discretisation,
    Effects,
    Imperfection,
    Initial,
    Output,
)
from fenics_rods.scene.values import (
    POSITIVE,
    SolverValue,
    Vec3,
    check_keys,
    is_positive,
    norm,
    read_array_of_tables,
    read_bool,
    read_choice,
    read_direction,
    read_integer,
    read_real,
    read_table,
    read_vector,
    require,
    scaled,
    show,
)

TOP_KEYS = (
    "rod",
    "bc",
    "load",
    "initial",
    "effects",
    "analysis",
    "discretisation",
    "solver",
    "output",
    "reference",  # read by fenics_rods.scene.reference (used by `fenics-rods study`)
    "imperfection",
)
_IMPERFECTION_KEYS = ("mode", "amplitude")
_INITIAL_KEYS = ("state", "load", "velocity", "mode", "amplitude", "angular_velocity", "center")
_BC_KEYS = ("end", "type", "position", "direction", "twist", "rotation", "motion", "slide")
_MOTION_KEYS = ("amplitude", "frequency")
#: [[bc]] targets: the support types that may have them, and what they do
_BC_TARGETS = {
    "position": (("clamped", "pinned"), "can be moved"),
    "direction": (("clamped",), "has a prescribed direction"),
    "twist": (("clamped",), "has a prescribed twist"),
    "rotation": (("clamped",), "has a prescribed rotation"),
    "motion": (("clamped", "pinned"), "can be shaken"),
    "slide": (("clamped", "pinned"), "can slide along its axis"),
}
_EFFECTS_KEYS = ("torsion", "planar", "inertia", "damping")
_DAMPING_KEYS = ("mass", "stiffness")
_DISCRETISATION_KEYS = ("axial", "quadrature_degree")
_OUTPUT_KEYS = (
    "dir",
    "xdmf",
    "png",
    "resultants",
    "checkpoint_every",
    "path_plot",
    "animation",
)
_OPTION_NAME = re.compile(r"[A-Za-z0-9_]+")


# --------------------------------------------------------------------------- tables


def parse_bcs(value: object) -> tuple[BC, BC]:
    entries = read_array_of_tables(value, "bc")
    found: dict[str, BC] = {}
    for k, raw in enumerate(entries):
        key = f"bc[{k}]"
        table = read_table(raw, key)
        check_keys(table, key, _BC_KEYS)
        ends = ", ".join(f'"{e}"' for e in ENDS)
        end = read_choice(require(table, "end", key, f"one of {ends}"), f"{key}.end", ENDS)
        if end in found:
            raise SceneError(
                f"{key}.end", f'each end may have at most one [[bc]]; "{end}" is given twice'
            )
        types = ", ".join(f'"{t}"' for t in BC_TYPES)
        kind = read_choice(require(table, "type", key, f"one of {types}"), f"{key}.type", BC_TYPES)
        for name, (kinds, verb) in _BC_TARGETS.items():
            if name in table and kind not in kinds:
                allowed = " or ".join(f'"{k}"' for k in kinds)
                raise SceneError(
                    f"{key}.{name}", f'only a {allowed} end {verb}; this end is "{kind}"'
                )
        position = direction = twist = None
        if "position" in table:
            position = read_vector(table["position"], f"{key}.position")
        if "direction" in table:
            direction = read_direction(table["direction"], f"{key}.direction")
        if "twist" in table:
            twist = read_real(table["twist"], f"{key}.twist", "a finite number (an angle in rad)")
        rotation = None
        if "rotation" in table:
            rotation = read_vector(table["rotation"], f"{key}.rotation")
            if "direction" in table or "twist" in table:
                raise SceneError(
                    f"{key}.rotation",
                    "turns the whole section (tangent and axes): give rotation, or direction "
                    "and twist, not both",
                )
        motion = None
        if "motion" in table:
            mtable = read_table(table["motion"], f"{key}.motion")
            check_keys(mtable, f"{key}.motion", _MOTION_KEYS)
            amplitude = read_vector(
                require(mtable, "amplitude", f"{key}.motion", "a vector"),
                f"{key}.motion.amplitude",
            )
            frequency = read_real(
                require(mtable, "frequency", f"{key}.motion", POSITIVE),
                f"{key}.motion.frequency",
                POSITIVE,
                is_positive,
            )
            motion = (amplitude, frequency)
            if position is not None:
                raise SceneError(
                    f"{key}.motion",
                    "shakes the end about its reference position: give motion or position, "
                    "not both",
                )
        slide = read_bool(table.get("slide", False), f"{key}.slide")
        if slide:
            _check_slide(key, direction, motion)
        found[end] = BC(
            end=end,
            type=kind,
            position=position,
            direction=direction,
            twist=twist,
            motion=motion,
            rotation=rotation,
            slide=slide,
        )
    free = {e: BC(e, "free", None, None, None) for e in ENDS}
    return found.get("start", free["start"]), found.get("end", free["end"])


def _check_slide(key: str, direction: Vec3 | None, motion: tuple | None) -> None:
    """A sliding clamp's axis is its reference tangent and must stay put: it may turn about
    it (twist, or a rotation along it: scene.checks), not to another direction."""
    if direction is not None:
        raise SceneError(
            f"{key}.direction",
            "a sliding clamp slides along its own axis, which must not turn: remove direction "
            "(a twist about the axis is allowed)",
        )
    if motion is not None:
        raise SceneError(f"{key}.motion", "a sliding clamp cannot be shaken; remove motion")


def parse_initial(value: object) -> Initial:
    table = read_table(value, "initial")
    check_keys(table, "initial", _INITIAL_KEYS)
    state = read_choice(table.get("state", "reference"), "initial.state", INITIAL_STATES)
    loads = parse_loads(table.get("load", []), "initial.load")
    if loads and state != "static":
        raise SceneError("initial.load", 'is used only with initial.state = "static"')
    velocity = None
    if "velocity" in table:
        velocity = read_vector(table["velocity"], "initial.velocity")
    mode = amplitude = None
    if "mode" in table:
        mode = read_integer(table["mode"], "initial.mode", "an integer >= 1", lambda n: n >= 1)
        amplitude = read_real(
            require(table, "amplitude", "initial", POSITIVE),
            "initial.amplitude",
            POSITIVE,
            is_positive,
        )
    elif "amplitude" in table:
        raise SceneError("initial.amplitude", "is used only with initial.mode")
    omega = None
    if "angular_velocity" in table:
        omega = read_vector(table["angular_velocity"], "initial.angular_velocity")
    center = (0.0, 0.0, 0.0)
    if "center" in table:
        if omega is None:
            raise SceneError("initial.center", "is used only with initial.angular_velocity")
        center = read_vector(table["center"], "initial.center")
    return Initial(
        state=state,
        loads=loads,
        velocity=velocity,
        mode=mode,
        amplitude=amplitude,
        angular_velocity=omega,
        center=center,
    )


def parse_effects(value: object) -> Effects:
    table = read_table(value, "effects")
    check_keys(table, "effects", _EFFECTS_KEYS)
    torsion = table.get("torsion", "auto")
    if not (isinstance(torsion, bool) or torsion == "auto"):
        raise SceneError("effects.torsion", f'must be "auto", true or false, got {show(torsion)}')
    planar = table.get("planar", "auto")
    if isinstance(planar, list):  # the plane's normal, given
        normal = read_direction(planar, "effects.planar")
        planar = scaled(normal, 1.0 / norm(normal))
    elif not (isinstance(planar, bool) or planar == "auto"):
        raise SceneError(
            "effects.planar",
            f'must be "auto", true, false or a plane normal [nx, ny, nz], got {show(planar)}',
        )
    inertia = read_choice(table.get("inertia", "auto"), "effects.inertia", INERTIA)
    damping = None
    if "damping" in table:
        dtable = read_table(table["damping"], "effects.damping")
        check_keys(dtable, "effects.damping", _DAMPING_KEYS)
        coeffs = tuple(
            read_real(dtable.get(k, 0.0), f"effects.damping.{k}", "a number >= 0", lambda x: x >= 0)
            for k in _DAMPING_KEYS
        )
        damping = coeffs if any(c > 0 for c in coeffs) else None
    return Effects(torsion=torsion, planar=planar, inertia=inertia, damping=damping)


def parse_discretisation(value: object) -> Discretisation:
    table = read_table(value, "discretisation")
    check_keys(table, "discretisation", _DISCRETISATION_KEYS)
    axial = read_choice(table.get("axial", "reduced"), "discretisation.axial", AXIAL)
    lo, hi = QUADRATURE_DEGREES
    degree = read_integer(
        table.get("quadrature_degree", DEFAULT_QUADRATURE_DEGREE),
        "discretisation.quadrature_degree",
        f"an integer in [{lo}, {hi}]",
        lambda n: lo <= n <= hi,
    )
    return Discretisation(axial=axial, quadrature_degree=degree)


def parse_solver(value: object) -> dict[str, SolverValue]:
    table = read_table(value, "solver")
    options: dict[str, SolverValue] = {}
    for name, option in table.items():
        key = f"solver.{name}"
        if not isinstance(name, str) or _OPTION_NAME.fullmatch(name) is None:
            raise SceneError(
                key,
                "a PETSc option name must consist of letters, digits and '_' only (written "
                f"without the leading '-'), got {show(name)}",
            )
        if isinstance(option, bool | str | int):
            options[name] = option
        elif isinstance(option, float) and math.isfinite(option):
            options[name] = float(option)
        else:
            raise SceneError(
                key, f"must be a string, integer, finite float or boolean, got {show(option)}"
            )
    return options


def parse_imperfection(value: object) -> Imperfection:
    table = read_table(value, "imperfection")
    check_keys(table, "imperfection", _IMPERFECTION_KEYS)
    mode = read_integer(
        table.get("mode", 1), "imperfection.mode", "an integer >= 1", lambda n: n >= 1
    )
    amplitude = read_real(
        require(table, "amplitude", "imperfection", "a nonzero number"),
        "imperfection.amplitude",
        "a nonzero number (the largest nodal displacement of the mode)",
        lambda x: x != 0.0,
    )
    return Imperfection(mode, amplitude)


def parse_output(value: object) -> Output:
    table = read_table(value, "output")
    check_keys(table, "output", _OUTPUT_KEYS)
    directory = table.get("dir")
    if directory is not None and (not isinstance(directory, str) or not directory):
        raise SceneError("output.dir", f"must be a non-empty string, got {show(directory)}")
    return Output(
        dir=directory,
        xdmf=read_bool(table.get("xdmf", True), "output.xdmf"),
        png=read_bool(table.get("png", True), "output.png"),
        resultants=read_bool(table.get("resultants", False), "output.resultants"),
        checkpoint_every=None
        if "checkpoint_every" not in table
        else read_integer(
            table["checkpoint_every"],
            "output.checkpoint_every",
            "an integer >= 1 (steps)",
            lambda n: n >= 1,
        ),
        path_plot=read_choice(table.get("path_plot", "auto"), "output.path_plot", PATH_PLOTS),
        animation=read_bool(table.get("animation", False), "output.animation"),
    )
