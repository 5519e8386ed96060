"""The scene's frozen dataclasses and the allowed values of its keys (no DOLFINx)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from fenics_rods.scene.reference import ReferenceSpec
from fenics_rods.scene.values import SolverValue, Vec3, _listed

ENDS = ("start", "end")
BC_TYPES = ("clamped", "pinned", "free")
POINT_LOADS = ("force", "moment", "torque")
LOAD_TYPES = (*POINT_LOADS, "distributed_force", "distributed_torque", "gravity")
VECTOR_LOADS = ("force", "moment", "distributed_force", "gravity")
TORSION_LOADS = ("torque", "distributed_torque")
SHAPES = ("circle", "annulus", "rectangle", "ellipse", "square")
AXIAL = ("reduced", "full")
ANALYSES = ("static", "modal", "dynamic")
STABILITY = ("final", "steps", "off")
INTEGRATORS = ("energy", "alpha")
INITIAL_STATES = ("reference", "static")
INERTIA = ("auto", "translational", "rotary", "rotary+spin")
PRINCIPLES = ("auto", "four-field", "mixed")
ROD_SHAPES = ("straight", "arc", "ring", "helix", "curve")
HANDEDNESS = ("right", "left")
QUADRATURE_DEGREES = (2, 30)
#: 3 Gauss points per cell: as accurate as 5 on the elastica and the roll-up (measured), and
#: exact for the quadratic energy of a straight cell; UFL's own estimate (~134) costs 6x.
DEFAULT_QUADRATURE_DEGREE = 4

#: Saint-Venant torsion constant of a square of side a, divided by a^4.
SQUARE_TORSION = 0.140577014955
#: Relative tolerance of the planarity test that admits dead end moments.
PLANAR_TOL = 1e-12


# --------------------------------------------------------------------------- dataclasses


@dataclass(frozen=True, slots=True)
class Stiffness:
    """Cross-section stiffnesses of the rod.

    Attributes:
        EA: axial stiffness.
        EI: bending stiffness about the first principal axis e1 (EI1).
        GJ: torsional stiffness, or None if none was given.
        EI2: bending stiffness about the second principal axis e2 = d x e1, or None (= EI).
        orientation: the first principal axis at s = 0 (made normal to the tangent), or None
            (the reference curve's own frame: for a straight rod along e_x, e1 = e_y).
    """

    EA: float
    EI: float
    GJ: float | None
    EI2: float | None = None
    orientation: Vec3 | None = None

    @property
    def isotropic(self) -> bool:
        """Whether EI1 = EI2 (a transversely isotropic section)."""
        return self.EI2 is None or self.EI2 == self.EI


@dataclass(frozen=True, slots=True)
class Shape:
    """The stress-free shape of the rod (see :mod:`fenics_rods.meshes.curves`).

    Attributes:
        kind: "straight", "arc" (circular, from rod.origin along rod.direction, turning about
            ``normal``), "ring" (the closed circle of that arc), "helix" (starting at
            rod.origin, about ``axis``) or "curve".
        radius: arc or helix radius.
        angle: arc angle [rad] (given in degrees in the scene).
        normal: arc plane normal.
        pitch: helix rise per turn.
        turns: helix turns.
        handedness: "right" or "left".
        axis: helix axis.
        file: "curve": a text file of 3D points (3 columns), interpolated by a C2 cubic
            spline, or a gmsh geometry (.geo, .brep, .step/.stp) sampled exactly; either is
            resampled by arc length (the section frame is rotation-minimising).
        length: the arc length of a "curve" (computed when the scene is read).
    """

    kind: str = "straight"
    radius: float | None = None
    angle: float | None = None
    normal: Vec3 = (0.0, 0.0, 1.0)
    pitch: float | None = None
    turns: float | None = None
    handedness: str = "right"
    axis: Vec3 = (0.0, 0.0, 1.0)
    file: str | None = None
    length: float | None = None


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
        pretwist: natural twist rate tau_0 of the straight reference [rad/length].
        shape: the stress-free shape (straight unless given).
        i1, i2: rotary inertias per length rho I1, rho I2 about the section axes e1, e2
            (mixed principle), or None (i_perp about both).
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
    pretwist: float = 0.0
    shape: Shape = Shape()
    i1: float | None = None
    i2: float | None = None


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
        rotation: a rotation vector theta (axis theta/|theta|, angle |theta| [rad], any
            size): the clamped section turns by lambda theta over the load steps, or None.
        slide: a sliding clamp: the section's rotation is prescribed (fixed, or turned by
            twist or a rotation about the clamp's axis), its position free along that axis
            (with a dead axial force: Greenhill's end condition).
    """

    end: str
    type: str
    position: Vec3 | None
    direction: Vec3 | None
    twist: float | None
    motion: tuple[Vec3, float] | None = None
    rotation: Vec3 | None = None
    slide: bool = False


@dataclass(frozen=True, slots=True)
class Load:
    """One load, scaled with the load factor over the load steps.

    Attributes:
        type: one of "force", "moment", "torque", "distributed_force",
            "distributed_torque", "gravity".
        end: "start" or "end" for point loads at an end, None for distributed loads, gravity
            and point loads at an interior vertex.
        value: 3-vector (force, moment, distributed_force, gravity acceleration) or a
            number (torque, distributed_torque).
        follower: for a moment: whether it turns with the section (value in the section
            frame (e1, e2, d) at the end) instead of keeping its direction in space.
        at: a point force or moment at the vertex at this reference arc length S (instead of
            at an end).
    """

    type: str
    end: str | None
    value: Vec3 | float
    follower: bool = False
    at: float | None = None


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
        stability: "final" (the default of static runs: the final state's stability is
            computed), "steps" (after every accepted load step) or "off" (the default of modal
            and dynamic runs).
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
    principle: str = "auto"
    stability: str = "final"


@dataclass(frozen=True, slots=True)
class Initial:
    """Initial conditions of a dynamic analysis.

    Attributes:
        state: "reference", or "static": the static equilibrium under ``loads`` (released at
            t = 0, when the scene's own loads act instead).
        loads: the loads of the static pre-solve.
        velocity: a uniform initial velocity of the centreline, or None (at rest).
        mode: release in the shape of this vibration mode (1 = first) about the initial
            state (the reference, or the pre-stressed static state), or None.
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
        resultants: whether to recover the contact force n, the moment m (and the section
            frame and the multipliers mu, eta) for output (static scenes).
    """

    dir: str | None
    xdmf: bool
    png: bool
    resultants: bool = False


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
    principle: str = "four-field"
    principle_reason: str = ""
    #: the [reference] table (a closed form for `fenics-rods study`; `run` ignores it)
    reference: ReferenceSpec | None = None

    @property
    def torsion_active(self) -> bool:
        """Whether the twist is a field of the problem (effects.torsion resolved; always
        with the mixed principle, whose section rotation carries it)."""
        if self.principle == "mixed":
            return True
        if isinstance(self.effects.torsion, bool):
            return self.effects.torsion
        from fenics_rods.scene.checks import _torsion_demand  # checks import this module

        return _torsion_demand(self.loads + self.initial.loads, self.bcs) is not None

    @property
    def plane_normal(self) -> Vec3 | None:
        """Unit normal of the plane the scene is solved in, or None for a 3D solve.

        With effects.planar = "auto" a scene is planar when its rod, forces, support targets
        and moments lie in (moments: normal to) one plane that they determine; a dead moment
        always makes it planar, since the four-field principle represents it only there.
        """
        if self.effects.planar is False or self.principle == "mixed":
            return None
        loads = self.loads + self.initial.loads
        has_moment = any(ld.type == "moment" for ld in loads)
        moving = self.analysis.type in ("modal", "dynamic")
        if moving and self.effects.planar == "auto" and not has_moment:
            return None  # vibration modes and motions are three-dimensional
        from fenics_rods.scene.checks import _scene_plane  # checks import this module

        return _scene_plane(self.rod, self.bcs, loads)

    @property
    def free_rotation(self) -> bool:
        """Whether the supports leave a rigid rotation free: one end pinned and the other free
        (the rod swings about the pin). Its loads hold it, but its stiffness is singular at
        the unloaded start: static solves are regularised (pseudo-transient continuation)."""
        return sorted(bc.type for bc in self.bcs) == ["free", "pinned"]

    @property
    def prestressed(self) -> bool:
        """Whether there is anything to solve statically: a load or a support that moves to a
        target (position, direction, twist or rotation). Without either, the reference state
        is the equilibrium and a modal run is about it, with no static solve."""
        return bool(self.loads) or any(
            bc.position is not None
            or bc.direction is not None
            or bool(bc.twist)
            or bc.rotation is not None
            for bc in self.bcs
        )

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
        mixed = self.principle == "mixed"  # which leaves out the spin about d (Section 6)
        if (
            not mixed
            and self.torsion_active
            and self.rod.i_par is not None
            and self.rod.i_perp is not None
        ):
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
                {"type": ld.type, "end": ld.end, "value": _listed(ld.value)}
                | ({"at": ld.at} if ld.at is not None else {})
                for ld in self.loads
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
            "output": {
                "dir": self.output.dir,
                "xdmf": self.output.xdmf,
                "png": self.output.png,
                "resultants": self.output.resultants,
            },
        }
