"""The scene: reading, validating and holding a rod problem given as TOML."""

from __future__ import annotations

import math
import os
import re
import tomllib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from fenics_rods.errors import SceneError

__all__ = [
    "BC",
    "Analysis",
    "Discretisation",
    "Effects",
    "Load",
    "Output",
    "Rod",
    "Scene",
    "SolverValue",
    "Stiffness",
    "Vec3",
    "load_scene",
    "parse_scene",
]

Vec3 = tuple[float, float, float]
SolverValue = str | int | float | bool

ENDS = ("start", "end")
BC_TYPES = ("clamped", "pinned", "free")
POINT_LOADS = ("force", "moment", "torque")
LOAD_TYPES = (*POINT_LOADS, "distributed_force", "distributed_torque", "gravity")
VECTOR_LOADS = ("force", "moment", "distributed_force", "gravity")
TORSION_LOADS = ("torque", "distributed_torque")
SHAPES = ("circle", "annulus", "rectangle", "square")
AXIAL = ("reduced", "full")
ANALYSES = ("static", "modal", "dynamic")
INTEGRATORS = ("energy", "alpha")
INITIAL_STATES = ("reference", "static")
INERTIA = ("auto", "translational", "rotary", "rotary+spin")
QUADRATURE_DEGREES = (2, 30)
#: 3 Gauss points per cell: as accurate as 5 on the elastica and the roll-up (measured), and
#: exact for the quadratic energy of a straight cell; UFL's own estimate (~134) costs 6x.
DEFAULT_QUADRATURE_DEGREE = 4

#: Saint-Venant torsion constant of a square of side a, divided by a^4.
SQUARE_TORSION = 0.140577014955
#: Relative tolerance of the planarity test that admits dead end moments.
PLANAR_TOL = 1e-12

_TOP_KEYS = (
    "rod",
    "bc",
    "load",
    "initial",
    "effects",
    "analysis",
    "discretisation",
    "solver",
    "output",
)
_INITIAL_KEYS = ("state", "load", "velocity", "mode", "amplitude")
_ROD_KEYS = (
    "length",
    "elements",
    "origin",
    "direction",
    "grading",
    "stiffness",
    "section",
    "material",
    "inertia",
)
_STIFFNESS_KEYS = ("EA", "EI", "GJ")
_SECTION_KEYS = {
    "circle": ("shape", "radius"),
    "annulus": ("shape", "outer_radius", "inner_radius"),
    "rectangle": ("shape", "width", "height"),
    "square": ("shape", "side"),
}
_MATERIAL_KEYS = ("E", "nu", "G", "density")
_INERTIA_KEYS = ("rhoA", "i_perp", "i_par")
_BC_KEYS = ("end", "type", "position", "direction", "twist", "motion")
_MOTION_KEYS = ("amplitude", "frequency")
_LOAD_KEYS = ("type", "end", "value")
_EFFECTS_KEYS = ("torsion", "planar", "inertia", "damping")
_DAMPING_KEYS = ("mass", "stiffness")
_ANALYSIS_KEYS = (
    "type",
    "load_steps",
    "max_step_cuts",
    "modes",
    "t_end",
    "dt",
    "integrator",
    "rho_inf",
    "output_every",
)
_DISCRETISATION_KEYS = ("axial", "quadrature_degree")
_OUTPUT_KEYS = ("dir", "xdmf", "png")
_OPTION_NAME = re.compile(r"[A-Za-z0-9_]+")

_POSITIVE = "a positive number"
_VECTOR = "a list of 3 finite numbers"
_DIRECTION = "a list of 3 finite numbers that is not the zero vector"
_PLANAR_MESSAGE = (
    "a dead end moment that is not normal to the plane holding the rod and its loads couples "
    "twist and writhe; the four-field (r, psi) principle cannot represent it. It needs the "
    "section rotation of the mixed (issue 4) or canonical principle, not available yet. "
    'A tangent moment conjugate to the twist psi (the paper\'s eq-ti-v) is type = "torque".'
)


# --------------------------------------------------------------------------- dataclasses


@dataclass(frozen=True, slots=True)
class Stiffness:
    """Cross-section stiffnesses of the rod.

    Attributes:
        EA: axial stiffness.
        EI: bending stiffness (the same about both principal axes).
        GJ: torsional stiffness, or None if none was given.
    """

    EA: float
    EI: float
    GJ: float | None


@dataclass(frozen=True, slots=True)
class Rod:
    """The rod's reference (straight) configuration and its section properties.

    Attributes:
        length: reference length.
        elements: number of cells.
        origin: position of the start end.
        direction: unit tangent of the straight reference rod.
        grading: ratio of the last to the first cell length (geometric grading).
        stiffness: section stiffnesses.
        rhoA: mass per length, or None if unknown.
        radius: representative section radius for pictures, or None without a section.
        i_perp: rotary inertia per length of the section about a bending axis, rho I.
        i_par: spin inertia per length about the tangent, rho (I1 + I2).
    """

    length: float
    elements: int
    origin: Vec3
    direction: Vec3
    grading: float
    stiffness: Stiffness
    rhoA: float | None  # noqa: N815 - mass per length, the conventional name
    radius: float | None
    i_perp: float | None = None
    i_par: float | None = None


@dataclass(frozen=True, slots=True)
class BC:
    """The support of one end of the rod.

    Attributes:
        end: "start" or "end".
        type: "clamped", "pinned" or "free".
        position: where the end moves to over the load steps, or None (stays put).
        direction: unit tangent the clamp turns to over the load steps, or None.
        twist: end twist angle psi [rad] reached over the load steps, or None.
        motion: (amplitude vector, frequency [Hz]) of a prescribed harmonic motion
            p(t) = p0 + amplitude sin(2 pi frequency t) of a supported end in a dynamic
            analysis, or None.
    """

    end: str
    type: str
    position: Vec3 | None
    direction: Vec3 | None
    twist: float | None
    motion: tuple[Vec3, float] | None = None


@dataclass(frozen=True, slots=True)
class Load:
    """One load, scaled with the load factor over the load steps.

    Attributes:
        type: one of "force", "moment", "torque", "distributed_force",
            "distributed_torque", "gravity".
        end: "start" or "end" for point loads, None for distributed loads and gravity.
        value: 3-vector (force, moment, distributed_force, gravity acceleration) or a
            number (torque, distributed_torque).
    """

    type: str
    end: str | None
    value: Vec3 | float


@dataclass(frozen=True, slots=True)
class Effects:
    """Which physical effects are modelled.

    Attributes:
        torsion: "auto", True or False, as given.
        inertia: "auto", "translational", "rotary" or "rotary+spin": the kinetic energy of a
            modal or dynamic analysis (paper Section 5.3).
        damping: Rayleigh damping (mass coefficient, stiffness coefficient) of a dynamic
            analysis, or None (undamped).
        planar: "auto", True or False, as given: whether a scene whose rod, loads and support
            targets lie in one plane is solved with planar unknowns (out-of-plane
            bifurcations are then excluded).
    """

    torsion: str | bool
    planar: str | bool = "auto"
    inertia: str = "auto"
    damping: tuple[float, float] | None = None


@dataclass(frozen=True, slots=True)
class Analysis:
    """The kind of analysis and its load stepping.

    Attributes:
        type: "static" or "modal" (vibration modes about the reference state, or about the
            static state the loads and moving supports lead to).
        load_steps: number of load steps.
        max_step_cuts: how often a diverged load step may be halved.
        modes: number of modes of a modal analysis.
    """

    type: str
    load_steps: int
    max_step_cuts: int
    modes: int = 6
    t_end: float | None = None
    dt: float | None = None
    integrator: str = "energy"
    rho_inf: float = 0.8
    output_every: int = 1


@dataclass(frozen=True, slots=True)
class Initial:
    """Initial conditions of a dynamic analysis.

    Attributes:
        state: "reference", or "static": the static equilibrium under ``loads`` (released at
            t = 0, when the scene's own loads act instead).
        loads: the loads of the static pre-solve.
        velocity: a uniform initial velocity of the centreline, or None (at rest).
        mode: release in the shape of this vibration mode (1 = first) about the reference,
            or None.
        amplitude: the largest nodal displacement of that mode shape.
    """

    state: str = "reference"
    loads: tuple[Load, ...] = ()
    velocity: Vec3 | None = None
    mode: int | None = None
    amplitude: float | None = None


@dataclass(frozen=True, slots=True)
class Discretisation:
    """Choices of the finite element discretisation.

    Attributes:
        axial: "reduced" (stabilised reduced integration of the axial energy) or "full".
        quadrature_degree: quadrature degree of the energy integrals.
    """

    axial: str
    quadrature_degree: int


@dataclass(frozen=True, slots=True)
class Output:
    """What is written where.

    Attributes:
        dir: output directory, or None for the caller's default.
        xdmf: whether to write XDMF files.
        png: whether to write pictures.
    """

    dir: str | None
    xdmf: bool
    png: bool


@dataclass(frozen=True, slots=True)
class Scene:
    """A validated rod problem.

    Attributes:
        rod: the rod.
        bcs: the supports of the start (index 0) and the end (index 1).
        loads: the loads in the order given.
        effects: the modelled effects, as given.
        analysis: analysis type and load stepping.
        discretisation: discretisation choices.
        solver_options: PETSc options (names without leading '-'), read-only.
        output: output choices.
        source: where the scene came from (a file name or "<dict>").
    """

    rod: Rod
    bcs: tuple[BC, BC]
    loads: tuple[Load, ...]
    effects: Effects
    analysis: Analysis
    discretisation: Discretisation
    solver_options: Mapping[str, SolverValue] = field(hash=False)
    output: Output
    source: str = "<dict>"
    initial: Initial = Initial()

    @property
    def torsion_active(self) -> bool:
        """Whether the twist psi is a field of the problem (effects.torsion resolved)."""
        if isinstance(self.effects.torsion, bool):
            return self.effects.torsion
        return _torsion_demand(self.loads + self.initial.loads, self.bcs) is not None

    @property
    def plane_normal(self) -> Vec3 | None:
        """Unit normal of the plane the scene is solved in, or None for a 3D solve.

        With effects.planar = "auto" a scene is planar when its rod, forces, support targets
        and moments lie in (moments: normal to) one plane that they determine; a dead moment
        always makes it planar, since the four-field principle represents it only there.
        """
        if self.effects.planar is False:
            return None
        loads = self.loads + self.initial.loads
        has_moment = any(ld.type == "moment" for ld in loads)
        moving = self.analysis.type in ("modal", "dynamic")
        if moving and self.effects.planar == "auto" and not has_moment:
            return None  # vibration modes and motions are three-dimensional
        return _scene_plane(self.rod, self.bcs, loads)

    @property
    def inertia(self) -> str | None:
        """The kinetic energy of a modal analysis (effects.inertia resolved), None for statics.

        auto: "rotary+spin" with a twist field and rod.inertia.i_par, else "rotary" with
        i_perp, else "translational".
        """
        if self.analysis.type == "static":
            return None
        if self.effects.inertia != "auto":
            return self.effects.inertia
        if self.analysis.type == "dynamic" and self.analysis.integrator == "energy":
            return "translational"
        if self.torsion_active and self.rod.i_par is not None and self.rod.i_perp is not None:
            return "rotary+spin"
        return "rotary" if self.rod.i_perp is not None else "translational"

    @property
    def petsc_options(self) -> dict[str, SolverValue]:
        """A fresh, mutable copy of the PETSc options."""
        return dict(self.solver_options)

    def bc(self, end: str) -> BC:
        """The support of one end.

        Args:
            end: "start" or "end".

        Returns:
            The BC of that end (type "free" if the scene gave none).

        Raises:
            ValueError: if end is neither "start" nor "end".
        """
        if end not in ENDS:
            raise ValueError(f'end must be "start" or "end", got {end!r}')
        return self.bcs[ENDS.index(end)]

    def describe(self) -> dict[str, Any]:
        """A JSON-able dict of the resolved scene, e.g. for summary.json.

        Returns:
            Nested dicts, lists, strings, numbers, booleans and None.
        """
        rod = self.rod
        return {
            "source": self.source,
            "rod": {
                "length": rod.length,
                "elements": rod.elements,
                "origin": list(rod.origin),
                "direction": list(rod.direction),
                "grading": rod.grading,
                "stiffness": {
                    "EA": rod.stiffness.EA,
                    "EI": rod.stiffness.EI,
                    "GJ": rod.stiffness.GJ,
                },
                "rhoA": rod.rhoA,
                "i_perp": rod.i_perp,
                "i_par": rod.i_par,
                "radius": rod.radius,
            },
            "bcs": [
                {
                    "end": bc.end,
                    "type": bc.type,
                    "position": _listed(bc.position),
                    "direction": _listed(bc.direction),
                    "twist": bc.twist,
                    "motion": None
                    if bc.motion is None
                    else {"amplitude": list(bc.motion[0]), "frequency": bc.motion[1]},
                }
                for bc in self.bcs
            ],
            "loads": [
                {"type": ld.type, "end": ld.end, "value": _listed(ld.value)} for ld in self.loads
            ],
            "effects": {
                "torsion": self.effects.torsion,
                "torsion_active": self.torsion_active,
                "planar": self.effects.planar,
                "plane_normal": _listed(self.plane_normal),
                "inertia": self.inertia,
                "damping": None if self.effects.damping is None else list(self.effects.damping),
            },
            "analysis": {
                "type": self.analysis.type,
                "load_steps": self.analysis.load_steps,
                "max_step_cuts": self.analysis.max_step_cuts,
            }
            | ({"modes": self.analysis.modes} if self.analysis.type == "modal" else {}),
            "discretisation": {
                "axial": self.discretisation.axial,
                "quadrature_degree": self.discretisation.quadrature_degree,
            },
            "solver": dict(self.solver_options),
            "output": {"dir": self.output.dir, "xdmf": self.output.xdmf, "png": self.output.png},
        }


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

    for bc in bcs:
        if bc.motion is not None and analysis.type != "dynamic":
            raise SceneError(
                "bc",
                f'the {bc.end} motion is used only with analysis.type = "dynamic"',
            )
    every_load = loads + initial.loads
    if initial != Initial() and analysis.type != "dynamic":
        raise SceneError("initial", 'is used only with analysis.type = "dynamic"')
    torsion = _check_torsion(rod, bcs, every_load, effects)
    _check_supports(bcs, torsion, rigid_motion_allowed=_rigid_motion_allowed(analysis, initial))
    _check_mass(rod, every_load)
    _check_planar(rod, bcs, every_load)
    _check_planar_effect(rod, bcs, every_load, effects)
    _check_inertia(rod, effects, analysis, torsion)

    return Scene(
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
    )


# --------------------------------------------------------------------------- tables


def _parse_rod(value: object) -> Rod:
    rod = _table(value, "rod")
    _check_keys(rod, "rod", _ROD_KEYS)
    length = _real(_required(rod, "length", "rod", _POSITIVE), "rod.length", _POSITIVE, _pos)
    elements = _integer(
        _required(rod, "elements", "rod", "an integer >= 1"),
        "rod.elements",
        "an integer >= 1",
        lambda n: n >= 1,
    )
    origin = _vector(rod.get("origin", (0.0, 0.0, 0.0)), "rod.origin")
    direction = _direction(rod.get("direction", (1.0, 0.0, 0.0)), "rod.direction")
    grading = _real(rod.get("grading", 1.0), "rod.grading", _POSITIVE, _pos)

    has_stiffness = "stiffness" in rod
    has_section = "section" in rod
    if has_stiffness and has_section:
        raise SceneError(
            "rod.stiffness",
            "give either rod.stiffness or rod.section (with rod.material), not both",
        )
    if not has_stiffness and not has_section:
        raise SceneError(
            "rod.stiffness",
            "required: give either rod.stiffness (EA, EI, GJ) or rod.section with rod.material",
        )

    inertia = _table(rod.get("inertia", {}), "rod.inertia")
    _check_keys(inertia, "rod.inertia", _INERTIA_KEYS)
    rho_a: float | None = None
    if "rhoA" in inertia:
        rho_a = _real(inertia["rhoA"], "rod.inertia.rhoA", _POSITIVE, _pos)
    i_perp = (
        _real(inertia["i_perp"], "rod.inertia.i_perp", _POSITIVE, _pos)
        if ("i_perp" in inertia)
        else None
    )
    i_par = (
        _real(inertia["i_par"], "rod.inertia.i_par", _POSITIVE, _pos)
        if ("i_par" in inertia)
        else None
    )

    radius: float | None = None
    if has_stiffness:
        if "material" in rod:
            raise SceneError(
                "rod.material",
                "is used only with rod.section; with rod.stiffness give the mass per length "
                "as rod.inertia.rhoA",
            )
        stiffness = _parse_stiffness(rod["stiffness"])
    else:
        area, inertia_moment, torsion_constant, radius = _parse_section(rod["section"])
        if "material" not in rod:
            raise SceneError(
                "rod.material", "required with rod.section: a table with E, nu or G, density"
            )
        young, shear, density = _parse_material(rod["material"])
        stiffness = Stiffness(
            EA=young * area, EI=young * inertia_moment, GJ=shear * torsion_constant
        )
        if density is not None:
            rho_a = density * area if rho_a is None else rho_a
            i_perp = density * inertia_moment if i_perp is None else i_perp
            i_par = 2.0 * density * inertia_moment if i_par is None else i_par

    return Rod(
        length=length,
        elements=elements,
        origin=origin,
        direction=direction,
        grading=grading,
        stiffness=stiffness,
        rhoA=rho_a,
        radius=radius,
        i_perp=i_perp,
        i_par=i_par,
    )


def _parse_stiffness(value: object) -> Stiffness:
    table = _table(value, "rod.stiffness")
    _check_keys(table, "rod.stiffness", _STIFFNESS_KEYS)
    ea = _real(
        _required(table, "EA", "rod.stiffness", _POSITIVE), "rod.stiffness.EA", _POSITIVE, _pos
    )
    ei = _real(
        _required(table, "EI", "rod.stiffness", _POSITIVE), "rod.stiffness.EI", _POSITIVE, _pos
    )
    gj = None
    if "GJ" in table:
        gj = _real(table["GJ"], "rod.stiffness.GJ", _POSITIVE, _pos)
    return Stiffness(EA=ea, EI=ei, GJ=gj)


def _parse_section(value: object) -> tuple[float, float, float, float]:
    """Return area A, second moment I, torsion constant J and a picture radius."""
    key = "rod.section"
    table = _table(value, key)
    shapes = ", ".join(f'"{s}"' for s in SHAPES)
    if "shape" not in table:
        raise SceneError(f"{key}.shape", f"required: one of {shapes}")
    shape = _choice(table["shape"], f"{key}.shape", SHAPES)
    _check_keys(table, key, _SECTION_KEYS[shape], f'[{key}] with shape = "{shape}"')

    def length(name: str) -> float:
        raw = _required(table, name, key, _POSITIVE)
        return _real(raw, f"{key}.{name}", _POSITIVE, _pos)

    if shape == "circle":
        r = length("radius")
        return math.pi * r**2, math.pi * r**4 / 4.0, math.pi * r**4 / 2.0, r
    if shape == "annulus":
        ro = length("outer_radius")
        ri = length("inner_radius")
        if ri >= ro:
            raise SceneError(
                f"{key}.inner_radius",
                f"must be a positive number smaller than outer_radius = {_show(ro)}, "
                f"got {_show(table['inner_radius'])}",
            )
        second = math.pi * (ro**4 - ri**4) / 4.0
        return math.pi * (ro**2 - ri**2), second, 2.0 * second, ro
    if shape == "rectangle":
        width = length("width")
        height = length("height")
        if height != width:
            raise SceneError(
                f"{key}.height",
                f"must equal width = {_show(width)} for now, got {_show(table['height'])}: a "
                "rectangle with unequal sides has two bending stiffnesses and needs the mixed "
                "principle, not available yet",
            )
        side = width
    else:
        side = length("side")
    return side**2, side**4 / 12.0, SQUARE_TORSION * side**4, side / 2.0


def _parse_material(value: object) -> tuple[float, float, float | None]:
    """Return Young's modulus E, shear modulus G and density (or None)."""
    key = "rod.material"
    table = _table(value, key)
    _check_keys(table, key, _MATERIAL_KEYS)
    young = _real(_required(table, "E", key, _POSITIVE), f"{key}.E", _POSITIVE, _pos)
    if "nu" in table and "G" in table:
        raise SceneError(f"{key}.G", "give exactly one of nu or G, got both")
    if "nu" in table:
        nu = _real(table["nu"], f"{key}.nu", "a number in (-1, 0.5]", lambda x: -1.0 < x <= 0.5)
        shear = young / (2.0 * (1.0 + nu))
    elif "G" in table:
        shear = _real(table["G"], f"{key}.G", _POSITIVE, _pos)
    else:
        raise SceneError(f"{key}.nu", "required: give exactly one of nu (in (-1, 0.5]) or G (> 0)")
    density = None
    if "density" in table:
        density = _real(table["density"], f"{key}.density", _POSITIVE, _pos)
    return young, shear, density


def _parse_bcs(value: object) -> tuple[BC, BC]:
    entries = _array_of_tables(value, "bc")
    found: dict[str, BC] = {}
    for k, raw in enumerate(entries):
        key = f"bc[{k}]"
        table = _table(raw, key)
        _check_keys(table, key, _BC_KEYS)
        ends = ", ".join(f'"{e}"' for e in ENDS)
        end = _choice(_required(table, "end", key, f"one of {ends}"), f"{key}.end", ENDS)
        if end in found:
            raise SceneError(
                f"{key}.end", f'each end may have at most one [[bc]]; "{end}" is given twice'
            )
        types = ", ".join(f'"{t}"' for t in BC_TYPES)
        kind = _choice(_required(table, "type", key, f"one of {types}"), f"{key}.type", BC_TYPES)
        position = direction = twist = None
        if "position" in table:
            if kind == "free":
                raise SceneError(
                    f"{key}.position",
                    'only a "clamped" or "pinned" end can be moved; this end is "free"',
                )
            position = _vector(table["position"], f"{key}.position")
        if "direction" in table:
            if kind != "clamped":
                raise SceneError(
                    f"{key}.direction",
                    f'only a "clamped" end has a prescribed direction; this end is "{kind}"',
                )
            direction = _direction(table["direction"], f"{key}.direction")
        if "twist" in table:
            if kind != "clamped":
                raise SceneError(
                    f"{key}.twist",
                    f'only a "clamped" end has a prescribed twist; this end is "{kind}"',
                )
            twist = _real(table["twist"], f"{key}.twist", "a finite number (an angle in rad)")
        motion = None
        if "motion" in table:
            if kind == "free":
                raise SceneError(
                    f"{key}.motion",
                    'only a "clamped" or "pinned" end can be shaken; this end is "free"',
                )
            mtable = _table(table["motion"], f"{key}.motion")
            _check_keys(mtable, f"{key}.motion", _MOTION_KEYS)
            amplitude = _vector(
                _required(mtable, "amplitude", f"{key}.motion", "a vector"),
                f"{key}.motion.amplitude",
            )
            frequency = _real(
                _required(mtable, "frequency", f"{key}.motion", _POSITIVE),
                f"{key}.motion.frequency",
                _POSITIVE,
                _pos,
            )
            motion = (amplitude, frequency)
            if position is not None:
                raise SceneError(
                    f"{key}.motion",
                    "shakes the end about its reference position: give motion or position, "
                    "not both",
                )
        found[end] = BC(
            end=end, type=kind, position=position, direction=direction, twist=twist, motion=motion
        )
    free = {e: BC(e, "free", None, None, None) for e in ENDS}
    return found.get("start", free["start"]), found.get("end", free["end"])


def _parse_initial(value: object) -> Initial:
    table = _table(value, "initial")
    _check_keys(table, "initial", _INITIAL_KEYS)
    state = _choice(table.get("state", "reference"), "initial.state", INITIAL_STATES)
    loads = _parse_loads(table.get("load", []), "initial.load")
    if loads and state != "static":
        raise SceneError("initial.load", 'is used only with initial.state = "static"')
    velocity = None
    if "velocity" in table:
        velocity = _vector(table["velocity"], "initial.velocity")
    mode = amplitude = None
    if "mode" in table:
        mode = _integer(table["mode"], "initial.mode", "an integer >= 1", lambda n: n >= 1)
        if state != "reference":
            raise SceneError("initial.mode", 'is used only with initial.state = "reference"')
        amplitude = _real(
            _required(table, "amplitude", "initial", _POSITIVE),
            "initial.amplitude",
            _POSITIVE,
            _pos,
        )
    elif "amplitude" in table:
        raise SceneError("initial.amplitude", "is used only with initial.mode")
    return Initial(state=state, loads=loads, velocity=velocity, mode=mode, amplitude=amplitude)


def _parse_loads(value: object, prefix: str = "load") -> tuple[Load, ...]:
    entries = _array_of_tables(value, prefix)
    loads = []
    types = ", ".join(f'"{t}"' for t in LOAD_TYPES)
    ends = ", ".join(f'"{e}"' for e in ENDS)
    for k, raw in enumerate(entries):
        key = f"{prefix}[{k}]"
        table = _table(raw, key)
        _check_keys(table, key, _LOAD_KEYS)
        kind = _choice(_required(table, "type", key, f"one of {types}"), f"{key}.type", LOAD_TYPES)
        end = None
        if kind in POINT_LOADS:
            end = _choice(
                _required(table, "end", key, f"one of {ends} for a {kind}"), f"{key}.end", ENDS
            )
        elif "end" in table:
            raise SceneError(
                f"{key}.end",
                f"is allowed only for the point loads force, moment and torque, not for {kind}",
            )
        load_value: Vec3 | float
        if kind in VECTOR_LOADS:
            load_value = _vector(_required(table, "value", key, _VECTOR), f"{key}.value")
        else:
            load_value = _real(_required(table, "value", key, "a finite number"), f"{key}.value")
        loads.append(Load(type=kind, end=end, value=load_value))
    return tuple(loads)


def _parse_effects(value: object) -> Effects:
    table = _table(value, "effects")
    _check_keys(table, "effects", _EFFECTS_KEYS)
    torsion = table.get("torsion", "auto")
    if not (isinstance(torsion, bool) or torsion == "auto"):
        raise SceneError("effects.torsion", f'must be "auto", true or false, got {_show(torsion)}')
    planar = table.get("planar", "auto")
    if not (isinstance(planar, bool) or planar == "auto"):
        raise SceneError("effects.planar", f'must be "auto", true or false, got {_show(planar)}')
    inertia = _choice(table.get("inertia", "auto"), "effects.inertia", INERTIA)
    damping = None
    if "damping" in table:
        dtable = _table(table["damping"], "effects.damping")
        _check_keys(dtable, "effects.damping", _DAMPING_KEYS)
        coeffs = tuple(
            _real(dtable.get(k, 0.0), f"effects.damping.{k}", "a number >= 0", lambda x: x >= 0)
            for k in _DAMPING_KEYS
        )
        damping = coeffs if any(c > 0 for c in coeffs) else None
    return Effects(torsion=torsion, planar=planar, inertia=inertia, damping=damping)


def _parse_analysis(value: object) -> Analysis:
    table = _table(value, "analysis")
    _check_keys(table, "analysis", _ANALYSIS_KEYS)
    kind = table.get("type", "static")
    if not isinstance(kind, str) or kind not in ANALYSES:
        allowed = ", ".join(f'"{a}"' for a in ANALYSES)
        raise SceneError("analysis.type", f"must be {allowed}, got {_show(kind)}")
    steps = _integer(
        table.get("load_steps", 1), "analysis.load_steps", "an integer >= 1", lambda n: n >= 1
    )
    cuts = _integer(
        table.get("max_step_cuts", 10),
        "analysis.max_step_cuts",
        "an integer >= 0",
        lambda n: n >= 0,
    )
    modes = _integer(table.get("modes", 6), "analysis.modes", "an integer >= 1", lambda n: n >= 1)
    if "modes" in table and kind != "modal":
        raise SceneError("analysis.modes", 'is used only with analysis.type = "modal"')
    dynamic = {}
    if kind == "dynamic":
        for name in ("t_end", "dt"):
            dynamic[name] = _real(
                _required(table, name, "analysis", _POSITIVE), f"analysis.{name}", _POSITIVE, _pos
            )
        dynamic["integrator"] = _choice(
            table.get("integrator", "energy"), "analysis.integrator", INTEGRATORS
        )
        dynamic["rho_inf"] = _real(
            table.get("rho_inf", 0.8),
            "analysis.rho_inf",
            "a number in [0, 1]",
            lambda x: 0.0 <= x <= 1.0,
        )
        dynamic["output_every"] = _integer(
            table.get("output_every", 1),
            "analysis.output_every",
            "an integer >= 1",
            lambda n: n >= 1,
        )
        if dynamic["dt"] > dynamic["t_end"]:
            raise SceneError("analysis.dt", f"must not exceed t_end = {_show(dynamic['t_end'])}")
    else:
        for name in ("t_end", "dt", "integrator", "rho_inf", "output_every"):
            if name in table:
                raise SceneError(f"analysis.{name}", 'is used only with analysis.type = "dynamic"')
    return Analysis(type=kind, load_steps=steps, max_step_cuts=cuts, modes=modes, **dynamic)


def _parse_discretisation(value: object) -> Discretisation:
    table = _table(value, "discretisation")
    _check_keys(table, "discretisation", _DISCRETISATION_KEYS)
    axial = _choice(table.get("axial", "reduced"), "discretisation.axial", AXIAL)
    lo, hi = QUADRATURE_DEGREES
    degree = _integer(
        table.get("quadrature_degree", DEFAULT_QUADRATURE_DEGREE),
        "discretisation.quadrature_degree",
        f"an integer in [{lo}, {hi}]",
        lambda n: lo <= n <= hi,
    )
    return Discretisation(axial=axial, quadrature_degree=degree)


def _parse_solver(value: object) -> dict[str, SolverValue]:
    table = _table(value, "solver")
    options: dict[str, SolverValue] = {}
    for name, option in table.items():
        key = f"solver.{name}"
        if not isinstance(name, str) or _OPTION_NAME.fullmatch(name) is None:
            raise SceneError(
                key,
                "a PETSc option name must consist of letters, digits and '_' only (written "
                f"without the leading '-'), got {_show(name)}",
            )
        if isinstance(option, bool | str | int):
            options[name] = option
        elif isinstance(option, float) and math.isfinite(option):
            options[name] = float(option)
        else:
            raise SceneError(
                key, f"must be a string, integer, finite float or boolean, got {_show(option)}"
            )
    return options


def _parse_output(value: object) -> Output:
    table = _table(value, "output")
    _check_keys(table, "output", _OUTPUT_KEYS)
    directory = table.get("dir")
    if directory is not None and (not isinstance(directory, str) or not directory):
        raise SceneError("output.dir", f"must be a non-empty string, got {_show(directory)}")
    return Output(
        dir=directory,
        xdmf=_bool(table.get("xdmf", True), "output.xdmf"),
        png=_bool(table.get("png", True), "output.png"),
    )


# --------------------------------------------------------------------------- physics checks


def _torsion_demand(loads: Sequence[Load], bcs: Sequence[BC]) -> str | None:
    """Describe the first input that needs the twist field, or None if nothing does."""
    for k, load in enumerate(loads):
        if load.type in TORSION_LOADS:
            return f"load[{k}] is a {load.type}"
    for bc in bcs:
        if bc.twist is not None:
            return f"the {bc.end} bc prescribes a twist"
    return None


def _check_torsion(rod: Rod, bcs: Sequence[BC], loads: Sequence[Load], effects: Effects) -> bool:
    """Resolve effects.torsion against the loads and supports; return whether it is active."""
    demand = _torsion_demand(loads, bcs)
    if effects.torsion is False:
        if demand is not None:
            raise SceneError(
                "effects.torsion",
                f"is false, but {demand}: a torque or a prescribed twist needs the torsion field; "
                'set torsion = true or "auto", or remove the torque/twist',
            )
        return False
    if effects.torsion is True:
        active, reason = True, "effects.torsion = true"
    else:
        active, reason = demand is not None, demand
    if active and rod.stiffness.GJ is None:
        raise SceneError(
            "rod.stiffness.GJ",
            f"required: the torsion field is active ({reason}) and needs a positive torsional "
            "stiffness GJ",
        )
    return active


def _rigid_motion_allowed(analysis: Analysis, initial: Initial) -> bool:
    """Motion may swing or fly freely: the mass regularises the step's Newton matrix.

    Not with a static pre-solve, and not for the massless twist of "translational" or
    "rotary" inertia (checked by the twist rule below).
    """
    return analysis.type == "dynamic" and initial.state == "reference"


def _check_supports(bcs: tuple[BC, BC], torsion: bool, rigid_motion_allowed: bool = False) -> None:
    """Reject scenes with a rigid-body mode left free by the supports."""
    kinds = tuple(bc.type for bc in bcs)
    if rigid_motion_allowed and not torsion:
        return
    if "clamped" not in kinds and not rigid_motion_allowed:
        if kinds == ("free", "free"):
            raise SceneError(
                "bc",
                "no end is supported: the rod can translate and rotate freely; clamp an end or "
                'pin both ends ([[bc]] with type = "clamped" or "pinned")',
            )
        if "free" in kinds:
            pinned = ENDS[kinds.index("pinned")]
            raise SceneError(
                "bc",
                f"the rod can rotate about its pinned {pinned}: clamp an end or pin both ends",
            )
    if "clamped" not in kinds and torsion:
        raise SceneError(
            "bc",
            "the twist psi is free at both ends (a pinned end does not hold twist) while the "
            "torsion field is active: clamp an end",
        )


def _check_mass(rod: Rod, loads: Sequence[Load]) -> None:
    for k, load in enumerate(loads):
        if load.type == "gravity" and rod.rhoA is None:
            raise SceneError(
                f"load[{k}].type",
                "gravity needs a mass per length: give rod.inertia.rhoA, or rod.section with "
                "rod.material.density",
            )


def _scene_plane(rod: Rod, bcs: Sequence[BC], loads: Sequence[Load]) -> Vec3 | None:
    """The plane normal determined by the scene's moments, or else by its in-plane vectors."""
    for load in loads:
        if load.type == "moment" and _norm(load.value) > 0:
            n = _norm(load.value)
            return (load.value[0] / n, load.value[1] / n, load.value[2] / n)
    vectors = [ld.value for ld in loads if ld.type in VECTOR_LOADS and ld.type != "moment"]
    for bc in bcs:
        if bc.position is not None:
            vectors.append(tuple(p - o for p, o in zip(bc.position, rod.origin, strict=True)))
        if bc.direction is not None:
            vectors.append(bc.direction)
    normal = None
    for v in vectors:
        c = _cross(rod.direction, v)
        if _norm(c) > 1e-9 * max(_norm(v), 1e-300):
            normal = tuple(x / _norm(c) for x in c)
            break
    if normal is None:
        return None
    for v in vectors:
        if abs(_dot(v, normal)) > PLANAR_TOL * max(_norm(v), rod.length):
            return None
    return normal


def _check_inertia(rod: Rod, effects: Effects, analysis: Analysis, torsion: bool) -> None:
    if effects.damping is not None and analysis.type != "dynamic":
        raise SceneError("effects.damping", 'is used only with analysis.type = "dynamic"')
    if analysis.type == "static":
        return
    if (
        analysis.type == "dynamic"
        and analysis.integrator == "energy"
        and effects.inertia not in ("auto", "translational")
    ):
        raise SceneError(
            "effects.inertia",
            'integrator = "energy" conserves energy with the constant mass of inertia = '
            f'"translational"; for "{effects.inertia}" use analysis.integrator = "alpha"',
        )
    if rod.rhoA is None:
        raise SceneError(
            "rod.inertia.rhoA",
            f'required by analysis.type = "{analysis.type}": give the mass per length, or '
            "rod.section with rod.material.density",
        )
    if effects.inertia in ("rotary", "rotary+spin") and rod.i_perp is None:
        raise SceneError(
            "rod.inertia.i_perp",
            f'required by effects.inertia = "{effects.inertia}": the rotary inertia rho I',
        )
    if effects.inertia == "rotary+spin":
        if rod.i_par is None:
            raise SceneError(
                "rod.inertia.i_par",
                'required by effects.inertia = "rotary+spin": the spin inertia rho (I1 + I2)',
            )
        if not torsion:
            raise SceneError(
                "effects.inertia",
                '"rotary+spin" gives the twist psi a rate, but psi is not a field: set '
                "effects.torsion = true",
            )


def _check_planar_effect(
    rod: Rod, bcs: Sequence[BC], loads: Sequence[Load], effects: Effects
) -> None:
    has_moment = any(ld.type == "moment" and _norm(ld.value) > 0 for ld in loads)
    if effects.planar is False and has_moment:
        raise SceneError(
            "effects.planar",
            "must not be false with a dead end moment: the four-field principle represents a "
            "dead moment only for a rod that stays in the plane normal to it",
        )
    if effects.planar is True and _scene_plane(rod, bcs, loads) is None:
        raise SceneError(
            "effects.planar",
            "is true, but the rod and its loads and targets determine no plane (all along the "
            'rod, or out of one plane): use "auto" or false',
        )


def _check_planar(rod: Rod, bcs: Sequence[BC], loads: Sequence[Load]) -> None:
    """Admit dead end moments only in a planar scene normal to them."""
    moments = [
        (k, load.value)
        for k, load in enumerate(loads)
        if load.type == "moment" and isinstance(load.value, tuple) and _norm(load.value) > 0.0
    ]
    if not moments:
        return
    k0, m0 = moments[0]
    normal = _scaled(m0, 1.0 / _norm(m0))

    def reject(k: int, reason: str) -> None:
        raise SceneError(f"load[{k}].value", f"{reason}; {_PLANAR_MESSAGE}")

    what = f"the moment load[{k0}].value = {_show(m0)}"
    if abs(_dot(rod.direction, normal)) > PLANAR_TOL:
        reject(k0, f"{what} is not normal to the rod direction {_show(rod.direction)}")
    for k, m in moments[1:]:
        if _norm(_cross(m, normal)) > PLANAR_TOL * _norm(m):
            reject(k, f"the moment {_show(m)} is not parallel to {what}")
    for k, load in enumerate(loads):
        f = load.value
        if load.type in ("force", "distributed_force", "gravity") and isinstance(f, tuple):
            if abs(_dot(f, normal)) > PLANAR_TOL * max(_norm(f), 1.0):
                reject(k0, f"load[{k}] ({load.type} {_show(f)}) has a component along {what}")
    for bc in bcs:
        if bc.position is not None:
            p = tuple(a - b for a, b in zip(bc.position, rod.origin, strict=True))
            if abs(_dot(p, normal)) > PLANAR_TOL * max(_norm(p), rod.length):
                reject(
                    k0,
                    f"the {bc.end} bc position {_show(bc.position)} leaves the plane through "
                    f"rod.origin normal to {what}",
                )
        if bc.direction is not None and abs(_dot(bc.direction, normal)) > PLANAR_TOL:
            reject(k0, f"the {bc.end} bc direction {_show(bc.direction)} is not normal to {what}")


# --------------------------------------------------------------------------- helpers


def _pos(x: float) -> bool:
    return x > 0.0


def _show(value: object) -> str:
    """Show a value the way it would be written in TOML."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, Mapping):
        return "a table"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_show(v) for v in value) + "]"
    return repr(value)


def _listed(value: Vec3 | float | None) -> list[float] | float | None:
    return list(value) if isinstance(value, tuple) else value


def _join(prefix: str, name: object) -> str:
    return f"{prefix}.{name}" if prefix else str(name)


def _table(value: object, key: str) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise SceneError(key, f"must be a table, got {_show(value)}")
    return value


def _array_of_tables(value: object, key: str) -> Sequence[object]:
    if not isinstance(value, list | tuple):
        raise SceneError(key, f"must be an array of tables (written [[{key}]]), got {_show(value)}")
    return value


def _check_keys(
    table: Mapping[str, Any], key: str, allowed: Sequence[str], where: str | None = None
) -> None:
    for name in table:
        if name not in allowed:
            place = where or (f"[{key}]" if key else "the top level")
            raise SceneError(
                _join(key, name),
                f"unknown key; the allowed keys of {place} are: {', '.join(allowed)}",
            )


def _required(table: Mapping[str, Any], name: str, key: str, requirement: str) -> Any:
    if name not in table:
        raise SceneError(_join(key, name), f"required: must be {requirement}")
    return table[name]


def _real(
    value: object,
    key: str,
    requirement: str = "a finite number",
    ok: Callable[[float], bool] | None = None,
) -> float:
    """Check for a finite real number (not a bool) that satisfies ok."""
    if not isinstance(value, bool) and isinstance(value, int | float):
        try:
            x = float(value)
        except OverflowError:
            x = math.inf
        if math.isfinite(x) and (ok is None or ok(x)):
            return x
    raise SceneError(key, f"must be {requirement}, got {_show(value)}")


def _integer(value: object, key: str, requirement: str, ok: Callable[[int], bool]) -> int:
    """Check for an integer (not a bool) that satisfies ok."""
    if not isinstance(value, bool) and isinstance(value, int) and ok(value):
        return int(value)
    raise SceneError(key, f"must be {requirement}, got {_show(value)}")


def _bool(value: object, key: str) -> bool:
    if not isinstance(value, bool):
        raise SceneError(key, f"must be true or false, got {_show(value)}")
    return value


def _choice(value: object, key: str, allowed: Sequence[str]) -> str:
    if not isinstance(value, str) or value not in allowed:
        options = ", ".join(f'"{a}"' for a in allowed)
        raise SceneError(key, f"must be one of {options}, got {_show(value)}")
    return value


def _vector(value: object, key: str, requirement: str = _VECTOR) -> Vec3:
    if isinstance(value, list | tuple) and len(value) == 3:
        try:
            x, y, z = (_real(v, key) for v in value)
        except SceneError:
            pass
        else:
            return (x, y, z)
    raise SceneError(key, f"must be {requirement}, got {_show(value)}")


def _direction(value: object, key: str) -> Vec3:
    v = _vector(value, key, _DIRECTION)
    size = _norm(v)
    if not size > 0.0 or not math.isfinite(size):
        raise SceneError(key, f"must be {_DIRECTION}, got {_show(value)}")
    return _scaled(v, 1.0 / size)


def _dot(a: Sequence[float], b: Sequence[float]) -> float:
    return math.fsum(x * y for x, y in zip(a, b, strict=True))


def _norm(a: Sequence[float]) -> float:
    return math.hypot(*a)


def _cross(a: Sequence[float], b: Sequence[float]) -> Vec3:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _scaled(a: Sequence[float], s: float) -> Vec3:
    return (a[0] * s, a[1] * s, a[2] * s)
