"""The scene: reading, validating and holding a rod problem given as TOML (no DOLFINx)."""

from __future__ import annotations

import dataclasses
import os
import tomllib
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any

from fenics_rods.errors import SceneError
from fenics_rods.scene.checks import (
    _check_inertia,
    _check_mass,
    _check_planar_effect,
    _check_points,
    _check_slide,
    _check_supports,
    _check_torsion,
    _rigid_motion_allowed,
    free_modal,
)
from fenics_rods.scene.principle import choose_principle
from fenics_rods.scene.reference import ReferenceSpec, check_reference, parse_reference
from fenics_rods.scene.rod_table import _parse_rod
from fenics_rods.scene.schema import (
    BC,
    Analysis,
    Discretisation,
    Effects,
    Initial,
    Load,
    Output,
    Rod,
    Scene,
    Stiffness,
)
from fenics_rods.scene.tables import (
    _TOP_KEYS,
    _parse_analysis,
    _parse_bcs,
    _parse_discretisation,
    _parse_effects,
    _parse_initial,
    _parse_loads,
    _parse_output,
    _parse_solver,
)
from fenics_rods.scene.values import (
    SolverValue,
    Vec3,
    _check_keys,
    _show,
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
        raise SceneError("", f"a scene must be a table of tables, got {_show(data)}")
    _check_keys(data, "", _TOP_KEYS)
    if "rod" not in data:
        raise SceneError(
            "rod",
            "required: a [rod] table with length, elements and either "
            "[rod.stiffness] or [rod.section] with [rod.material]",
        )
    rod = _parse_rod(data["rod"])
    bcs = _parse_bcs(data.get("bc", []))
    loads = _parse_loads(data.get("load", []))
    initial = _parse_initial(data.get("initial", {}))
    effects = _parse_effects(data.get("effects", {}))
    analysis = _parse_analysis(data.get("analysis", {}))
    discretisation = _parse_discretisation(data.get("discretisation", {}))
    solver_options = _parse_solver(data.get("solver", {}))
    output = _parse_output(data.get("output", {}))
    reference = parse_reference(data.get("reference"))

    for bc in bcs:
        if bc.motion is not None and analysis.type != "dynamic":
            raise SceneError(
                "bc",
                f'the {bc.end} motion is used only with analysis.type = "dynamic"',
            )
    if output.resultants and analysis.type == "dynamic":
        raise SceneError(
            "output.resultants",
            "is for static and modal scenes (the contact force is recovered from the balance "
            "of forces at equilibrium); remove it or set it to false for a dynamic scene",
        )
    every_load = loads + initial.loads
    _check_points(rod, bcs, every_load, output.resultants)
    if initial != Initial() and analysis.type != "dynamic":
        raise SceneError("initial", 'is used only with analysis.type = "dynamic"')
    raw_analysis = data.get("analysis", {})
    if analysis.type == "dynamic" and "integrator" not in raw_analysis:
        # generalised-alpha is the mixed model's integrator: the default follows the principle
        probe = dataclasses.replace(analysis, integrator="alpha")
        if choose_principle(rod, bcs, every_load, effects, probe)[0] == "mixed":
            analysis = probe
    principle, principle_reason = choose_principle(rod, bcs, every_load, effects, analysis)
    torsion = _check_torsion(rod, bcs, every_load, effects) or principle == "mixed"
    if not free_modal(rod, bcs, every_load, analysis, torsion):
        _check_supports(bcs, torsion, rigid_motion_allowed=_rigid_motion_allowed(analysis, initial))
    _check_mass(rod, every_load)
    _check_slide(rod, bcs)
    if principle == "four-field":
        _check_planar_effect(rod, bcs, every_load, effects)
    _check_inertia(rod, effects, analysis, torsion)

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
    )
    if reference is not None:
        check_reference(reference, scene)
    return scene
