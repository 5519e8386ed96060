"""The scene: reading, validating and holding a rod problem given as TOML (no DOLFINx)."""

from __future__ import annotations

import dataclasses
import os
import tomllib
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

from fenics_rods.errors import SceneError
from fenics_rods.scene.analysis_table import parse_analysis
from fenics_rods.scene.checks import (
    allows_rigid_motion,
    check_buckling,
    check_inertia,
    check_mass,
    check_planar_effect,
    check_points,
    check_slide,
    check_supports,
    check_torsion,
    free_modal,
)
from fenics_rods.scene.derived import resolve_inertia, resolve_plane_normal
from fenics_rods.scene.load_table import parse_loads
from fenics_rods.scene.motion import check_motion
from fenics_rods.scene.principle import canonical_obstacle, choose_principle, uses_directors
from fenics_rods.scene.problem import Scene
from fenics_rods.scene.reference import check_reference, parse_reference
from fenics_rods.scene.rod_table import parse_rod
from fenics_rods.scene.schema import (
    BC,
    Analysis,
    Discretisation,
    Effects,
    Initial,
    Load,
    Output,
    ReferenceSpec,
    Rod,
    Stiffness,
)
from fenics_rods.scene.tables import (
    TOP_KEYS,
    parse_bcs,
    parse_discretisation,
    parse_effects,
    parse_imperfection,
    parse_initial,
    parse_output,
    parse_solver,
)
from fenics_rods.scene.values import (
    SolverValue,
    Vec3,
    check_keys,
    cross,
    norm,
    show,
)

__all__ = [
    "BC",
    "Analysis",
    "Discretisation",
    "Effects",
    "Initial",
    "Load",
    "Output",
    "ReferenceSpec",
    "Rod",
    "Scene",
    "SolverValue",
    "Stiffness",
    "Vec3",
    "load_scene",
    "parse_scene",
]


# --------------------------------------------------------------------------- entry points


def load_scene(path: str | os.PathLike[str]) -> Scene:
    """Read a scene from a TOML file and validate it.

    Args:
        path: the TOML file.

    Returns:
        The validated scene; its source is the file name.

    Raises:
        SceneError: if the file cannot be read, is not valid TOML, or the scene is invalid.
    """
    name = os.fspath(path)
    try:
        with open(name, "rb") as stream:
            data = tomllib.load(stream)
    except OSError as err:
        reason = err.strerror or type(err).__name__
        raise SceneError("file", f"cannot read scene file {name}: {reason}") from err
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as err:
        detail = " ".join(str(err).split())
        raise SceneError("file", f"TOML syntax error in {name}: {detail}") from err
    return parse_scene(data, source=name)


def parse_scene(data: Mapping[str, Any], source: str = "<dict>") -> Scene:
    """Validate a scene given as a dict (as tomllib returns it).

    Args:
        data: the scene tables.
        source: where the data came from, kept in Scene.source.

    Returns:
        The validated, immutable scene.

    Raises:
        SceneError: naming the first offending key, what is allowed and what was given.
    """
    if not isinstance(data, Mapping):
        raise SceneError("", f"a scene must be a table of tables, got {show(data)}")
    check_keys(data, "", TOP_KEYS)
    if "rod" not in data:
        raise SceneError(
            "rod",
            "required: a [rod] table with length, elements and either "
            "[rod.stiffness] or [rod.section] with [rod.material]",
        )
    rod = parse_rod(data["rod"])
    bcs = parse_bcs(data.get("bc", []))
    loads = parse_loads(data.get("load", []))
    initial = parse_initial(data.get("initial", {}))
    effects = parse_effects(data.get("effects", {}))
    analysis = parse_analysis(data.get("analysis", {}))
    discretisation = parse_discretisation(data.get("discretisation", {}))
    solver_options = parse_solver(data.get("solver", {}))
    output = parse_output(data.get("output", {}))
    reference = parse_reference(data.get("reference"))
    imperfection = parse_imperfection(data["imperfection"]) if "imperfection" in data else None
    if imperfection is not None:
        if analysis.type not in ("static", "continuation"):
            raise SceneError("imperfection", 'is for analysis.type = "static" or "continuation"')
        if rod.shape.kind != "straight":
            raise SceneError("imperfection", "is added to a straight rod's centreline (rod.shape)")

    for bc in bcs:
        if bc.motion is not None and analysis.type != "dynamic":
            raise SceneError(
                "bc",
                f'the {bc.end} motion is used only with analysis.type = "dynamic"',
            )
    if output.animation and analysis.type != "dynamic":
        raise SceneError("output.animation", 'is the motion of analysis.type = "dynamic"')
    if "path_plot" in data.get("output", {}) and analysis.type != "continuation":
        raise SceneError("output.path_plot", 'is used only with analysis.type = "continuation"')
    if output.checkpoint_every is not None and analysis.type not in ("dynamic", "continuation"):
        raise SceneError(
            "output.checkpoint_every",
            'is used only with analysis.type = "dynamic" or "continuation" (the state of a '
            "time step or of a path step)",
        )
    if output.resultants and analysis.type == "dynamic":
        raise SceneError(
            "output.resultants",
            "is for static and modal scenes (the contact force is recovered from the balance "
            "of forces at equilibrium); remove it or set it to false for a dynamic scene",
        )
    for k, load in enumerate(loads):
        if load.type == "centrifugal" and analysis.type == "dynamic":
            raise SceneError(
                f"load[{k}].type",
                "a centrifugal load is the force of the co-rotating frame, for statics; a "
                "dynamic run is in the inertial frame: spin the rod with initial.angular_velocity"
                " (and release it from its steady state with a centrifugal [[initial.load]])",
            )
        if load.time_factor is not None and analysis.type != "dynamic":
            raise SceneError(
                f"load[{k}].time_factor",
                'is a factor over time: it is used only with analysis.type = "dynamic" (the '
                "load factor of a static path is analysis.load_steps)",
            )
    for k, load in enumerate(initial.loads):
        if load.time_factor is not None:
            raise SceneError(
                f"initial.load[{k}].time_factor", "the initial static state has no time"
            )
    every_load = loads + initial.loads
    check_points(rod, bcs, every_load, output.resultants)
    if initial != Initial() and analysis.type != "dynamic":
        raise SceneError("initial", 'is used only with analysis.type = "dynamic"')
    raw_analysis = data.get("analysis", {})
    if analysis.type == "dynamic" and "integrator" not in raw_analysis:
        # the default follows the principle: the energy-momentum step for the four-field
        # model and, with the canonical kinetic energy, for the director model (conservative
        # scenes it takes, rho_inf not given); generalised-alpha for the rest of the mixed
        probe = dataclasses.replace(analysis, integrator="alpha")
        if choose_principle(rod, bcs, every_load, effects, probe)[0] == "mixed" and (
            "rho_inf" in raw_analysis
            or initial.mode is not None
            or canonical_obstacle(rod, bcs, every_load, effects) is not None
        ):
            analysis = probe
    principle, principle_reason = choose_principle(
        rod, bcs, every_load, effects, analysis, imperfection is not None
    )
    if uses_directors(principle, analysis) and initial.mode is not None:
        raise SceneError(
            "initial.mode",
            'the director model (integrator = "energy" with the canonical kinetic energy) '
            'has no modal solve: its tangent is a saddle point (use integrator = "alpha")',
        )
    torsion = check_torsion(rod, bcs, every_load, effects) or principle == "mixed"
    inertia = resolve_inertia(rod, effects, analysis, principle, torsion)
    if not free_modal(rod, bcs, every_load, analysis, torsion):
        check_supports(
            bcs,
            torsion,
            rigid_motion_allowed=allows_rigid_motion(analysis, initial),
            twist_inertia=inertia in ("rotary+spin", "full"),
        )
    check_mass(rod, every_load)
    check_slide(rod, bcs)
    check_buckling(rod, bcs, loads, analysis)
    if principle == "four-field":
        check_planar_effect(rod, bcs, every_load, effects)
    check_inertia(rod, effects, analysis, torsion)

    scene = Scene(
        rod=rod,
        bcs=bcs,
        loads=loads,
        effects=effects,
        analysis=analysis,
        discretisation=discretisation,
        solver_options=MappingProxyType(solver_options),
        output=output,
        source=str(source),
        initial=initial,
        principle=principle,
        principle_reason=principle_reason,
        reference=reference,
        imperfection=imperfection,
        torsion_active=torsion,
        plane_normal=resolve_plane_normal(rod, bcs, every_load, effects, analysis, principle),
        inertia=inertia,
    )
    check_motion(bcs, every_load, analysis, principle, scene.inertia)
    omega = initial.angular_velocity
    if omega is not None and scene.plane_normal is not None:
        n = scene.plane_normal
        if norm(cross(omega, n)) > 1e-12 * max(norm(omega), 1e-300):
            raise SceneError(
                "initial.angular_velocity",
                f"the scene is solved in the plane normal to {show(n)}: a rotation must be "
                "about that normal (or set effects.planar = false)",
            )
    if reference is not None:
        check_reference(reference, scene)
    return scene
