"""Continuation runs: the equilibrium path through limit points and onto bifurcated branches
(fenics_rods.solvers.continuation), path.csv, the XDMF series over the path, path.png,
critical_modes.xdmf and summary.json; checkpoints every output.checkpoint_every path steps and
the restart from them."""

from __future__ import annotations

import logging
from pathlib import Path

from dolfinx import fem
from mpi4py import MPI

from fenics_rods import checkpoint, io, stop
from fenics_rods.jitclock import JitClock, Stopwatch
from fenics_rods.models.base import RodModel
from fenics_rods.runner.build import split_options, static_solver
from fenics_rods.runner.files import commit_files
from fenics_rods.runner.imperfection import mode_orientation
from fenics_rods.runner.modal import write_shapes
from fenics_rods.runner.result import RunResult, finish_times, summary_head, summary_tail
from fenics_rods.scene import Scene
from fenics_rods.solvers.continuation import Continuation
from fenics_rods.solvers.path import PathPoint, PathProgress, PathResult, PathSettings
from fenics_rods.solvers.records import StaticResult, StepRecord
from fenics_rods.solvers.stability import StabilityCheck

log = logging.getLogger(__name__)

PATH_COLUMNS = (
    "step",
    "kind",
    "load_factor",
    "arclength",
    "tip_x",
    "tip_y",
    "tip_z",
    "twist",
    "energy",
    "stable",
    "negative_eigenvalues",
    "lowest_eigenvalue",
    "newton_iterations",
)


def run_continuation(
    scene: Scene,
    model: RodModel,
    out_dir: str | Path | None,
    comm: MPI.Comm,
    t_start: float,
    clock: JitClock,
    restart: Path | None = None,
) -> RunResult:
    """Follow a scene's equilibrium path in its load factor (analysis.type = "continuation"),
    from its start or from the last checkpoint in ``restart`` (a run's output folder); with
    output.checkpoint_every the path's progress is written into out_dir/checkpoint/."""
    scene_id = checkpoint.scene_hash(scene.describe())
    resumed = checkpoint.read(restart, comm, scene_id) if restart is not None else None
    progress = None
    if resumed is not None:  # the points' records are the checkpoint's history
        progress = PathProgress.load(resumed.arrays, resumed.history, resumed.meta["path"])
    static_options, _ = split_options(scene.petsc_options)
    solver = static_solver(scene, model, static_options)
    check = None
    if scene.analysis.stability != "off":
        check = StabilityCheck(
            model.jacobian_forms, model.metric_form(), model.bcs, 3, model.jit_options
        )
    keys = scene.analysis.path
    settings = PathSettings(
        keys.lambda_max,
        keys.lambda_min,
        keys.max_steps,
        keys.ds,
        keys.ds_min,
        keys.ds_max,
        keys.branch,
        keys.branch_direction,
    )
    path = Continuation(
        solver,
        check,
        model.metric_form(),
        model.rod.curve.length,
        settings,
        mode_orientation(model),
    )
    energy = fem.form(model.energy, jit_options=model.jit_options)
    stage = io.StagedOutput(Path(out_dir), comm) if out_dir is not None else None
    writer = None
    if stage is not None and scene.output.xdmf:
        writer = io.SeriesWriter(model, model.rod.mesh, stage.path("rod.xdmf"))
        if progress is not None:  # a restarted run's series starts at its restart
            last = progress.points[-1]
            model.u.x.array[:] = last.state
            model.u.x.scatter_forward()
            model.set_load_factor(last.load_factor)
            writer.write(last.arclength)

    def observe() -> dict:
        stored = comm.allreduce(fem.assemble_scalar(energy), op=MPI.SUM)
        return {"tip": model.end_state("end"), "energy": float(stored)}

    stopped: dict = {}
    every = scene.output.checkpoint_every

    def on_point(point: PathPoint) -> None:
        if writer is not None:  # the series over the path: its arclength is the "time"
            writer.write(point.arclength)

    def on_step(steps: int) -> bool:
        """Between path steps, on every rank at once: a stop asked for, a checkpoint."""
        signum = stop.requested(comm)
        if every is not None and out_dir is not None and (steps % every == 0 or signum):
            arrays, points, rest = path.snapshot().save()
            last = points[-1]["load_factor"]
            meta = {"fingerprint": scene_id, "path": rest}
            checkpoint.write(Path(out_dir), comm, steps, last, arrays, points, meta)
        if signum:
            lam = float(model.load_factor.value)
            stopped.update({"signal": stop.name(signum), "load_factor": lam, "steps": steps})
        return bool(signum)

    solve_clock = Stopwatch(clock)
    try:
        result = path.run(observe, on_point, on_step, progress)
    except BaseException:
        if writer is not None:
            writer.close()
        if stage is not None:
            stage.discard()
        raise
    finally:
        path.destroy()
        solver.destroy()
        if check is not None:
            check.destroy()
    if writer is not None:
        writer.close()
    solve_time = solve_clock.read()
    # the model is left at the path's last state
    last = result.points[-1]
    model.u.x.array[:] = last.state
    model.u.x.scatter_forward()
    model.set_load_factor(last.load_factor)
    rows = [_row(i, p) for i, p in enumerate(result.points)]
    converged = result.converged and not stopped
    summary = summary_head(scene, model, converged, result.message) | {
        "continuation": _summary(result),
        "critical_points": [cp.as_dict() for cp in result.critical],
        "newton_iterations": result.newton_iterations,
        "rejected_steps": result.rejected_steps,
        "wall_time_s": {"total": 0.0, "jit": 0.0, "solve": solve_time},
    }
    if last.stability is not None:
        summary["stability"] = last.stability.as_dict()
    summary |= summary_tail(scene, comm)
    if stopped:
        summary["reason"] = "interrupted"
        summary["stopped"] = stopped
    if resumed is not None:
        summary["restarted"] = {"from": str(restart), "step": resumed.step}
        summary["restarted"]["load_factor"] = resumed.t
    files: dict[str, Path] = {}
    if stage is not None:
        extra = ["path.csv"]
        if comm.rank == 0:
            io.write_history(
                stage.path("path.csv"), [{k: r[k] for k in PATH_COLUMNS} for r in rows]
            )
        modes = [cp.mode for cp in result.critical if cp.mode is not None]
        if modes and scene.output.xdmf:
            shapes = []
            for mode in modes:
                shape = fem.Function(model.space)
                shape.x.petsc_vec.array[:] = mode
                shape.x.scatter_forward()
                shapes.append(shape)
            write_shapes(model, shapes, stage.path("critical_modes.xdmf"))
            extra += ["critical_modes.xdmf", "critical_modes.h5"]
        if scene.output.png and _plot(rows, scene, stage.path("path.png"), comm):
            extra.append("path.png")
        history = [_history_row(r) for r in rows]
        timing = (t_start, clock)
        files = commit_files(stage, out_dir, scene, model, comm, summary, history, timing, extra)
    finish_times(summary, t_start, clock)
    static = StaticResult(
        converged,
        [StepRecord(p.load_factor, p.iterations, 0.0, p.kind, p.observed) for p in result.points],
        result.newton_iterations,
        result.rejected_steps,
        solver.jit_time,
        solve_time,
        result.message,
    )
    return RunResult(converged, model, static, summary, rows, files)


def _row(step: int, point: PathPoint) -> dict:
    tip = point.observed["tip"]
    stab = point.stability
    return {
        "step": step,
        "kind": point.kind,
        "load_factor": point.load_factor,
        "arclength": point.arclength,
        "tip_x": tip["position"][0],
        "tip_y": tip["position"][1],
        "tip_z": tip["position"][2],
        "twist": tip["twist"],
        "energy": point.observed["energy"],
        "stable": None if stab is None else stab.stable,
        "negative_eigenvalues": None if stab is None else stab.negative_eigenvalues,
        "lowest_eigenvalue": (
            stab.lowest_eigenvalues[0] if stab is not None and stab.lowest_eigenvalues else None
        ),
        "newton_iterations": point.iterations,
    }


def _history_row(row: dict) -> dict:
    """history.csv of a continuation: the path's load factors and tips (as path.csv)."""
    return {
        k: row[k] for k in ("step", "load_factor", "newton_iterations", "tip_x", "tip_y", "tip_z")
    } | {"tip_twist": row["twist"]}


def _summary(result: PathResult) -> dict:
    lams = [p.load_factor for p in result.points]
    out = {
        "end": result.end,
        "steps": sum(1 for p in result.points if p.kind in ("regular", "switch")),
        "arclength": result.points[-1].arclength,
        "load_factor_range": [min(lams), max(lams)],
        "final_load_factor": lams[-1],
        "solve_time_s": result.solve_time,
    }
    if result.switched is not None:
        out["switched_branch"] = result.switched
    return out


def _plot(rows: list[dict], scene: Scene, file: Path, comm: MPI.Comm) -> bool:
    """path.png on rank 0; False (with a warning) where it cannot be drawn."""
    ok = False
    if comm.rank == 0:
        try:
            from fenics_rods.render_path import plot_path

            plot_path(rows, scene.output.path_plot, file, title=Path(scene.source).stem)
            ok = True
        except Exception as err:  # the results stand without the picture
            log.warning("path.png was not written: %s", err)
    return bool(comm.bcast(ok, root=0))


__all__ = ["PATH_COLUMNS", "run_continuation"]
