"""The allowed values of the scene's keys and the frozen dataclasses of its tables (no DOLFINx).

The scene itself, which holds them, is :class:`fenics_rods.scene.problem.Scene`.
"""

from __future__ import annotations

from dataclasses import dataclass

from fenics_rods.scene.values import Vec3

ENDS = ("start", "end")
BC_TYPES = ("clamped", "pinned", "free")
POINT_LOADS = ("force", "moment", "torque")
LOAD_TYPES = (*POINT_LOADS, "distributed_force", "distributed_torque", "gravity", "centrifugal")
VECTOR_LOADS = ("force", "moment", "distributed_force", "gravity")
TORSION_LOADS = ("torque", "distributed_torque")
SHAPES = ("circle", "annulus", "rectangle", "ellipse", "square")
AXIAL = ("reduced", "full")
ANALYSES = ("static", "modal", "dynamic", "buckling", "continuation")
#: analyses that solve for equilibria (load-controlled or along a path)
STATIC_ANALYSES = ("static", "continuation")
BRANCHES = ("primary", "bifurcated")
PATH_PLOTS = ("auto", "tip_x", "tip_y", "tip_z", "twist", "arclength")
STABILITY = ("final", "steps", "off")
INTEGRATORS = ("energy", "alpha")
INITIAL_STATES = ("reference", "static")
INERTIA = ("auto", "translational", "rotary", "rotary+spin", "full")
PRINCIPLES = ("auto", "four-field", "mixed")
ROD_SHAPES = ("straight", "arc", "ring", "helix", "curve")
HANDEDNESS = ("right", "left")
QUADRATURE_DEGREES = (2, 30)
#: 3 Gauss points per cell: as accurate as 5 on the elastica and the roll-up (measured), and
#: exact for the quadratic energy of a straight cell; UFL's own estimate (~134) costs 6x.
DEFAULT_QUADRATURE_DEGREE = 4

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
        seam_twist: a "ring" twisted through its seam (Michell's ring) [rad].
        stress_free: a "ring"'s stress-free state: "shape" or "straight".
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
    #: "ring": the total twist imposed through its seam [rad] (the section frame at S = L is
    #: the frame at S = 0 turned by it about the tangent; scaled with the load factor)
    seam_twist: float = 0.0
    #: "ring": "shape" (the ring is stress free) or "straight" (a straight rod closed into
    #: the ring: bent by EI/R, in equilibrium, with no natural curvature)
    stress_free: str = "shape"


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
        i3: spin inertia per length rho I3 about the director in the canonical kinetic
            energy (inertia "full"), or None (then i_par, else i1 + i2, else 2 i_perp).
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
    i3: float | None = None

    @property
    def spin_inertia(self) -> float | None:
        """rho I3 of the canonical kinetic energy: i3, else i_par (rho (I1 + I2), the polar
        inertia of a thin section), else i1 + i2, else 2 i_perp; None without rotary data."""
        if self.i3 is not None:
            return self.i3
        if self.i_par is not None:
            return self.i_par
        if self.i1 is not None:
            return self.i1 + self.i2
        return None if self.i_perp is None else 2.0 * self.i_perp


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
            "distributed_torque", "gravity", "centrifugal" (the co-rotating frame's force of
            a rod spinning at ``value`` = omega about ``center``).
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
    #: dynamic runs: the load's factor f(t), piecewise linear through (t_k, f_k), holding the
    #: first value before the first time and the last after the last; None: f = 1
    time_factor: tuple[tuple[float, float], ...] | None = None
    #: a centrifugal load: the centre c of rho A omega x (omega x (r - c)) (value: omega)
    center: Vec3 | None = None

    def factor(self, t: float) -> float:
        """f(t) of :attr:`time_factor` (1 without one)."""
        if self.time_factor is None:
            return 1.0
        times = [p[0] for p in self.time_factor]
        values = [p[1] for p in self.time_factor]
        if t <= times[0]:
            return values[0]
        for (t0, f0), (t1, f1) in zip(self.time_factor, self.time_factor[1:], strict=False):
            if t <= t1:
                return f0 + (f1 - f0) * (t - t0) / (t1 - t0)
        return values[-1]


@dataclass(frozen=True, slots=True)
class Effects:
    """Which physical effects are modelled.

    Attributes:
        torsion: "auto", True or False, as given.
        inertia: "auto", "translational", "rotary", "rotary+spin" (paper Section 5.3) or
            "full" (the canonical kinetic energy with the spin, Section 4): the kinetic energy
            of a modal or dynamic analysis.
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
        type: "static", "modal" (vibration modes about the reference state, or about the
            static state the loads and moving supports lead to), "dynamic", "buckling" or
            "continuation" (the equilibrium path through limit points: ``path``).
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
    #: analysis.type = "continuation": the path's keys
    path: Continuation | None = None


@dataclass(frozen=True, slots=True)
class Continuation:
    """The keys of a continuation (pseudo-arclength path following).

    Attributes:
        lambda_max, lambda_min: the path ends where the load factor reaches one of them.
        max_steps: the path ends after this many steps.
        ds, ds_min, ds_max: the first arclength step and the bounds of its adaptation.
        branch: "primary", or "bifurcated" (switch at the first bifurcation).
        branch_direction: +1 or -1, which side of the bifurcated branch.
    """

    lambda_max: float
    lambda_min: float
    max_steps: int
    ds: float
    ds_min: float
    ds_max: float
    branch: str = "primary"
    branch_direction: int = 1


@dataclass(frozen=True, slots=True)
class Imperfection:
    """A geometric imperfection: buckling mode ``mode`` (1: the lowest) of the perfect rod's
    reference state under the scene's loads, scaled to the largest nodal displacement
    ``amplitude`` (its sign flips the mode), added to the stress-free centreline."""

    mode: int
    amplitude: float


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
        angular_velocity: a rigid rotation's rate omega added to the velocity: v = omega x
            (r - center), the sections turning with it, or None.
        center: the point the rigid rotation is about (default the origin).
    """

    state: str = "reference"
    loads: tuple[Load, ...] = ()
    velocity: Vec3 | None = None
    mode: int | None = None
    amplitude: float | None = None
    angular_velocity: Vec3 | None = None
    center: Vec3 = (0.0, 0.0, 0.0)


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
        checkpoint_every: a dynamic or continuation run writes its full state every this
            many (time or path) steps into DIR/checkpoint/ (``fenics-rods run --restart DIR``
            continues from it), or None.
        path_plot: a continuation's path.png plots the load factor against this tip
            quantity (:data:`PATH_PLOTS`; "auto": the tip coordinate that moves most).
    """

    dir: str | None
    xdmf: bool
    png: bool
    resultants: bool = False
    checkpoint_every: int | None = None
    path_plot: str = "auto"
    #: a dynamic run writes rod.gif, its motion over the output steps
    animation: bool = False


@dataclass(frozen=True, slots=True)
class ReferenceSpec:
    """A scene's [reference] table (checked against the scene by fenics_rods.scene.reference).

    Attributes:
        kind: one of :data:`fenics_rods.scene.reference.KINDS`.
        frequencies: modal kinds: how many bending frequencies are compared.
        position: kind "tip": the reference tip position.
    """

    kind: str
    frequencies: int = 4
    position: Vec3 | None = None
