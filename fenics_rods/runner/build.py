"""Scene -> curve -> mesh -> model: the only place that maps a scene onto DOLFINx objects and
picks the principle's model class."""

from __future__ import annotations

import numpy as np
from dolfinx import default_scalar_type, fem
from mpi4py import MPI

from fenics_rods.forms import kinetic
from fenics_rods.forms.axial import Quadrature
from fenics_rods.meshes.curves import Arc, Curve, Helix, Ring, StraightCentreline, graded_parameters
from fenics_rods.meshes.files import read_curve
from fenics_rods.meshes.interval import Orientation, RodMesh, create_rod_mesh
from fenics_rods.models.base import RodModel
from fenics_rods.models.directors import DirectorModel
from fenics_rods.models.four_field import FourFieldModel
from fenics_rods.models.mixed import MixedModel
from fenics_rods.scene import Scene
from fenics_rods.scene.principle import uses_directors
from fenics_rods.solvers.statics import StaticSolver

#: pseudo-transient continuation of a rod that may rotate about a pin: the regularisation
#: c = PTC_FACTOR ||F|| / L^2 per unit of the metric int |dr|^2 dS (a first pseudo time step
#: that turns the free rotation by ~0.1 rad; fenics_rods.solvers.statics)
PTC_FACTOR = 10.0


def build_curve(scene: Scene) -> Curve:
    """The stress-free centreline of a scene (with its section frame and natural curvature)."""
    rod, shape = scene.rod, scene.rod.shape
    origin = np.array(rod.origin)
    if shape.kind == "arc":
        return Arc(shape.radius, shape.angle, origin, np.array(rod.direction), shape.normal)
    if shape.kind == "ring":  # the closed arc from rod.origin along rod.direction
        normal = np.array(shape.normal)
        inward = np.cross(normal, np.array(rod.direction))
        inward /= np.linalg.norm(inward)
        return Ring(shape.radius, origin + shape.radius * inward, normal, -inward)
    if shape.kind == "curve":
        return read_curve(shape.file)
    if shape.kind == "helix":
        # rod.origin is the start point; curves.Helix takes the point on its axis
        probe = Helix(shape.radius, shape.pitch, shape.turns, shape.handedness, shape.axis)
        start = probe.basis[:, 0]
        return Helix(
            shape.radius,
            shape.pitch,
            shape.turns,
            shape.handedness,
            shape.axis,
            origin - shape.radius * start,
            start,
        )
    orientation = rod.stiffness.orientation
    return StraightCentreline(
        origin,
        np.array(rod.direction),
        rod.length,
        None if orientation is None else np.array(orientation),
        rod.pretwist,
    )


def build_mesh(scene: Scene, comm: MPI.Comm, orientation: Orientation = "forward") -> RodMesh:
    """The interval mesh of a scene's reference rod (cells of equal arc length, or graded)."""
    rod = scene.rod
    curve = build_curve(scene)
    s = graded_parameters(curve.length, rod.elements, rod.grading)
    return create_rod_mesh(comm, curve, s, orientation, closed=rod.shape.kind == "ring")


def build_model(
    scene: Scene,
    comm: MPI.Comm = MPI.COMM_WORLD,
    orientation: Orientation = "forward",
    loads: tuple | None = None,
    mesh: RodMesh | None = None,
) -> RodModel:
    """Mesh and discretised model of a scene (with other loads, on a given mesh, if asked)."""
    rod = scene.rod
    mesh = mesh if mesh is not None else build_mesh(scene, comm, orientation)
    stiff = rod.stiffness
    quad = Quadrature(scene.discretisation.quadrature_degree, scene.discretisation.axial)
    load_list = list(scene.loads if loads is None else loads)
    if scene.principle == "mixed":
        assert stiff.GJ is not None  # the scene checks
        EI2 = stiff.EI if stiff.EI2 is None else stiff.EI2
        section = (mesh, stiff.EA, stiff.EI, EI2, stiff.GJ, list(scene.bcs), load_list, quad)
        if uses_directors(scene.principle, scene.analysis):
            # straight rods only (the scene checks): the curve carries the orientation
            return DirectorModel(*section, mass_per_length=rod.rhoA)
        return MixedModel(
            *section,
            mass_per_length=rod.rhoA,
            # a straight curve carries the orientation itself; a shaped one is turned to it
            axis=None
            if stiff.orientation is None or rod.shape.kind == "straight"
            else np.array(stiff.orientation),
            seam_twist=rod.shape.seam_twist,
            natural=rod.shape.stress_free == "shape",
        )
    return FourFieldModel(
        mesh,
        stiff.EA,
        stiff.EI,
        stiff.GJ,
        list(scene.bcs),
        load_list,
        scene.torsion_active,
        quad,
        mass_per_length=rod.rhoA,
        plane_normal=None if scene.plane_normal is None else np.array(scene.plane_normal),
    )


def static_solver(scene: Scene, model: RodModel, options: dict) -> StaticSolver:
    """The static solver of a scene: regularised by pseudo-transient continuation when its
    supports leave a rigid rotation free (Scene.free_rotation)."""
    regularisation = None
    if scene.free_rotation:
        regularisation = (model.metric_form(), PTC_FACTOR / model.rod.curve.length**2)
    return StaticSolver(model, options, regularisation)


def section_inertia(scene: Scene, domain) -> kinetic.Inertia:
    """The kinetic-energy data of a scene (effects.inertia resolved) as mesh constants."""
    rod = scene.rod

    def const(value: float | None) -> fem.Constant | None:
        return None if value is None else fem.Constant(domain, default_scalar_type(value))

    axes = None if rod.i1 is None else (const(rod.i1), const(rod.i2))
    spin = const(rod.spin_inertia) if scene.inertia == "full" else None
    return kinetic.Inertia(
        scene.inertia, const(rod.rhoA), const(rod.i_perp), const(rod.i_par), axes, spin
    )


def split_options(options: dict) -> tuple[dict, dict]:
    """[solver] options: eps_* and st_* go to the modal solver, the rest to the static one."""
    modal = {k: v for k, v in options.items() if k.startswith(("eps_", "st_"))}
    return {k: v for k, v in options.items() if k not in modal}, modal


__all__ = [
    "PTC_FACTOR",
    "build_curve",
    "build_mesh",
    "build_model",
    "section_inertia",
    "split_options",
    "static_solver",
]
