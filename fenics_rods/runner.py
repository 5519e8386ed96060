"""The composition root: scene -> mesh -> model -> solver -> result files."""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from mpi4py import MPI

from fenics_rods import DOLFINX_VERSION, __version__, elements, io
from fenics_rods.forms.four_field import Quadrature
from fenics_rods.meshes import StraightCentreline, create_rod_mesh, graded_parameters
from fenics_rods.meshes.interval import Orientation
from fenics_rods.model import FourFieldStatics
from fenics_rods.scene import Scene
from fenics_rods.solvers.statics import StaticResult, StaticSolver, StepRecord

log = logging.getLogger(__name__)


def model_report(scene: Scene) -> dict:
    """The model a scene asks for: principle, fields and DOF count (no DOLFINx objects)."""
    with_twist = scene.torsion_active
    fields = ["r (cubic Hermite in arc length: nodal r and r' in P1)"]
    notes = []
    if with_twist:
        fields.append("psi (P1 Lagrange)")
    else:
        notes.append("no torque, twist or torsion effect: psi is not a field (twist = 0)")
    normal = scene.plane_normal
    if normal is not None:
        why = (
            "a dead moment is represented by the four-field principle only in its plane"
            if any(ld.type == "moment" for ld in scene.loads)
            else "out-of-plane motion is not called for (effects.planar = false solves in 3D)"
        )
        notes.append(
            f"planar scene: solved in the plane normal to {np.round(normal, 12).tolist()} "
            f"with planar unknowns; {why}"
        )
    bs = elements.Layout(3 if normal is None else 2, with_twist).block_size
    n_vertices = scene.rod.elements + 1
    return {
        "principle": "four-field",
        "fields": fields,
        "dofs": n_vertices * bs,
        "planar": normal is not None,
        "elements": scene.rod.elements,
        "axial_strain": scene.discretisation.axial,
        "quadrature_degree": scene.discretisation.quadrature_degree,
        "notes": notes,
    }


def build_model(
    scene: Scene, comm: MPI.Comm = MPI.COMM_WORLD, orientation: Orientation = "forward"
) -> FourFieldStatics:
    """Mesh and discretised model of a scene."""
    rod = scene.rod
    curve = StraightCentreline(np.array(rod.origin), np.array(rod.direction), rod.length)
    s = graded_parameters(rod.length, rod.elements, rod.grading)
    mesh = create_rod_mesh(comm, curve, s, orientation)
    stiff = rod.stiffness
    quad = Quadrature(scene.discretisation.quadrature_degree, scene.discretisation.axial)
    return FourFieldStatics(
        mesh,
        stiff.EA,
        stiff.EI,
        stiff.GJ,
        list(scene.bcs),
        list(scene.loads),
        scene.torsion_active,
        quad,
        mass_per_length=rod.rhoA,
        plane_normal=None if scene.plane_normal is None else np.array(scene.plane_normal),
    )


@dataclass
class RunResult:
    """Everything a run produced, also for in-process use (tests, demos)."""

    converged: bool
    model: FourFieldStatics
    static: StaticResult
    summary: dict
    history: list[dict] = field(default_factory=list)
    files: dict[str, Path] = field(default_factory=dict)


def _tip_row(rec: StepRecord) -> dict:
    tip = rec.observed["tip"]
    return {
        "step": 0,
        "load_factor": rec.load_factor,
        "newton_iterations": rec.iterations,
        "residual_norm": rec.residual_norm,
        "tip_x": tip["position"][0],
        "tip_y": tip["position"][1],
        "tip_z": tip["position"][2],
        "tip_twist": tip["twist"],
    }


def run(
    scene: Scene,
    out_dir: str | Path | None = None,
    comm: MPI.Comm = MPI.COMM_WORLD,
    orientation: Orientation = "forward",
) -> RunResult:
    """Solve a static scene; write summary.json, history.csv, rod.xdmf and rod.png to out_dir.

    Files are staged and moved into ``out_dir`` only when the run ends (converged or not), so
    a run that fails on the way leaves ``out_dir`` untouched.
    """
    t_start = time.perf_counter()
    model = build_model(scene, comm, orientation)
    solver = StaticSolver(model, scene.petsc_options)
    stage = io.StagedOutput(Path(out_dir), comm) if out_dir is not None else None
    writer = None
    if stage is not None and scene.output.xdmf:
        writer = io.SeriesWriter(model, model.rod.mesh, stage.path("rod.xdmf"))
        writer.write(0.0)

    def observe() -> dict:
        return {"tip": model.end_state("end")}

    def on_step(rec: StepRecord) -> None:
        if writer is not None:
            writer.write(rec.load_factor)

    try:
        result = solver.solve(
            scene.analysis.load_steps, scene.analysis.max_step_cuts, observe, on_step
        )
    except BaseException:
        if writer is not None:
            writer.close()
        if stage is not None:
            stage.discard()
        raise
    finally:
        solver.destroy()
    if writer is not None:
        writer.close()

    history = []
    for i, rec in enumerate(result.steps, start=1):
        row = _tip_row(rec)
        row["step"] = i
        history.append(row)
    tip = model.end_state("end")
    summary = {
        "converged": result.converged,
        "message": result.message,
        "model": model_report(scene) | {"dofs": model.dofs},
        "tip": {"position": tip["position"], "director": tip["director"], "twist": tip["twist"]},
        "newton_iterations": result.newton_iterations,
        "rejected_steps": result.rejected_steps,
        "load_steps": [
            {
                "load_factor": r.load_factor,
                "iterations": r.iterations,
                "tip_position": r.observed["tip"]["position"],
            }
            for r in result.steps
        ],
        "wall_time_s": {
            "total": time.perf_counter() - t_start,
            "jit": result.jit_time,
            "solve": result.solve_time,
        },
        "mpi_size": comm.size,
        "versions": {"fenics_rods": __version__, "dolfinx": DOLFINX_VERSION},
        "scene": scene.describe(),
    }
    files: dict[str, Path] = {}
    if stage is not None:
        rendered = scene.output.png and _render(model, comm, stage.path("rod.png"), scene)
        if comm.rank == 0:
            io.write_history(stage.path("history.csv"), history)
            io.write_json(stage.path("summary.json"), summary)
        stage.commit()
        out = Path(out_dir)
        names = ["summary.json", "history.csv"]
        names += ["rod.xdmf", "rod.h5"] if scene.output.xdmf else []
        names += ["rod.png"] if rendered else []
        files = {n: out / n for n in names}
    return RunResult(result.converged, model, result, summary, history, files)


def _render(model: FourFieldStatics, comm: MPI.Comm, path: Path, scene: Scene) -> bool:
    """PNG of the deformed rod (rank 0); a failed picture is a warning, not a failed run."""
    nodal = io.gather_centreline(model, comm)
    ok = False
    if comm.rank == 0:
        rod = scene.rod
        reference = np.array(rod.origin)[None, :] + nodal["S"][:, None] * np.array(rod.direction)
        twist = nodal["psi"] if scene.torsion_active else None
        try:
            from fenics_rods.render import render_rod

            render_rod(
                nodal["r"],
                path,
                reference=reference,
                radius=rod.radius,
                twist=twist,
                title=f"{Path(scene.source).stem}: four-field statics",
                view_normal=scene.plane_normal,
            )
            ok = True
        except Exception as err:  # the results stand without the picture
            log.warning("rod.png was not written: %s", err)
    return bool(comm.bcast(ok, root=0))
