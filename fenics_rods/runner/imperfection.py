"""Geometric imperfections: a buckling mode of the perfect rod added to its stress-free
centreline ([imperfection] mode, amplitude), and the sign convention of a mode."""

from __future__ import annotations

import logging
from collections.abc import Callable

import numpy as np
from dolfinx import fem
from mpi4py import MPI

from fenics_rods.elements import hermite
from fenics_rods.meshes.curves import graded_parameters
from fenics_rods.meshes.interval import Orientation, create_rod_mesh
from fenics_rods.meshes.spline import SplineCurve
from fenics_rods.models.base import RodModel
from fenics_rods.runner.build import build_curve, build_model, split_options, static_solver
from fenics_rods.scene import Scene
from fenics_rods.solvers.buckling import LinearBuckling

log = logging.getLogger(__name__)

#: points per cell of the spline through the imperfect centreline
SAMPLES_PER_CELL = 8


def mode_orientation(model: RodModel) -> Callable[[np.ndarray], float]:
    """The sign convention of a mode (owned entries of a vector of the model's space): its
    first moment sum_i S_i dr_i over the vertices, whose largest component is made positive
    (the same on every mesh and rank count)."""
    nloc = model.space.dofmap.index_map.size_local
    arclength = model.rod.arclength.x.array[:nloc]

    def orient(mode: np.ndarray) -> float:
        moved, _ = _nodal_motion(model, mode)
        moment = model.rod.comm.allreduce(arclength @ moved, op=MPI.SUM)
        k = int(np.argmax(np.abs(moment)))
        return 1.0 if moment[k] >= 0 else -1.0

    return orient


def _nodal_motion(model: RodModel, mode: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(dr, dr') of a mode at the owned vertices, global components, shape (n, 3) each."""
    nloc = model.space.dofmap.index_map.size_local
    blocks = mode.reshape(-1, model.layout.block_size)[:nloc]
    return blocks[:, model.layout.rho] @ model.frame_matrix.T, model.slopes_of(blocks)


def imperfect_model(scene: Scene, comm: MPI.Comm, orientation: Orientation = "forward") -> RodModel:
    """The model of a scene whose stress-free centreline carries its imperfection: the
    buckling mode ``mode`` of the perfect rod (fenics_rods.solvers.buckling), scaled to the
    largest nodal displacement ``amplitude`` (sign: :func:`mode_orientation`), is added to the
    centreline, and the spline through the result (sampled from the mode's cubic Hermite
    interpolant, re-parametrised by its true arc length) is the new reference. The model
    records what was added in ``model.imperfection`` (summary.json)."""
    spec = scene.imperfection
    perfect = build_model(scene, comm, orientation)
    static_options, modal_options = split_options(scene.petsc_options)
    solver = static_solver(scene, perfect, static_options)
    try:
        buckling = LinearBuckling(solver, max(spec.mode, 1), modal_options)()
    finally:
        solver.destroy()
    mode: fem.Function = buckling.modes[spec.mode - 1]
    owned = mode.x.petsc_vec.array
    sign = mode_orientation(perfect)(owned)
    moved, slopes = _nodal_motion(perfect, owned)
    nloc = perfect.space.dofmap.index_map.size_local
    local = np.hstack([perfect.rod.arclength.x.array[:nloc, None], moved, slopes])
    table = np.vstack(comm.allgather(local))
    table = table[np.argsort(table[:, 0])]
    S, dr, ds = table[:, 0], table[:, 1:4], table[:, 4:7]
    scale = sign * spec.amplitude / np.max(np.linalg.norm(dr, axis=1))
    curve = build_curve(scene)
    points = [curve.position(S[:1])[0] + scale * dr[0]]
    t = np.linspace(0.0, 1.0, SAMPLES_PER_CELL + 1)[1:]
    (h00, h10, h01, h11), _, _ = hermite(t)
    for i in range(len(S) - 1):
        h = S[i + 1] - S[i]
        w = (
            np.outer(h00, dr[i])
            + h * np.outer(h10, ds[i])
            + np.outer(h01, dr[i + 1])
            + h * np.outer(h11, ds[i + 1])
        )
        points.extend(curve.position(S[i] + h * t) + scale * w)
    axis = curve.frame(np.array([0.0]))[0][:, 0]
    imperfect = SplineCurve.from_points(np.array(points), normal=axis)
    rod = scene.rod
    mesh = create_rod_mesh(
        comm, imperfect, graded_parameters(imperfect.length, rod.elements, rod.grading), orientation
    )
    model = build_model(scene, comm, orientation, mesh=mesh)
    model.imperfection = {
        "mode": spec.mode,
        "amplitude": spec.amplitude,
        "critical_load_factor": float(buckling.load_factors[spec.mode - 1]),
        "length_change": imperfect.length - curve.length,
    }
    log.info(
        "imperfection: buckling mode %d (load factor %.6g) scaled to %.3g added to the centreline",
        spec.mode,
        buckling.load_factors[spec.mode - 1],
        spec.amplitude,
    )
    return model


__all__ = ["SAMPLES_PER_CELL", "imperfect_model", "mode_orientation"]
