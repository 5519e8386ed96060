"""Buckling runs: the critical load factors and buckling modes of the reference state
(fenics_rods.solvers.buckling), buckling.csv, buckling.xdmf, summary.json and a picture of
the first mode."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
from mpi4py import MPI

from fenics_rods import io
from fenics_rods.errors import ConvergenceError
from fenics_rods.jitclock import JitClock, Stopwatch
from fenics_rods.models.base import RodModel
from fenics_rods.runner.build import split_options, static_solver
from fenics_rods.runner.files import commit_files
from fenics_rods.runner.modal import ROUND_OFF_NOTE, UNRESOLVED, write_shapes
from fenics_rods.runner.result import RunResult, finish_times, summary_head, summary_tail
from fenics_rods.scene import Scene
from fenics_rods.solvers.buckling import Buckling, LinearBuckling
from fenics_rods.solvers.records import StaticResult

log = logging.getLogger(__name__)

#: the first mode is drawn with its largest displacement this fraction of the rod's length
PICTURE_AMPLITUDE = 0.1


def run_buckling(
    scene: Scene,
    model: RodModel,
    out_dir: str | Path | None,
    comm: MPI.Comm,
    t_start: float,
    clock: JitClock,
) -> RunResult:
    """Linear buckling of a scene's reference state under its loads and support targets."""
    static_options, modal_options = split_options(scene.petsc_options)
    solver = static_solver(scene, model, static_options)
    solve_clock = Stopwatch(clock)
    buckling, message = None, ""
    try:
        buckling = resolved(LinearBuckling(solver, scene.analysis.modes, modal_options)(), scene)
    except ConvergenceError as err:  # reported as not converged, the summary still written
        message = str(err)
        log.warning("%s", message)
    finally:
        solver.destroy()
    solve_time = solve_clock.read()
    converged = buckling is not None
    summary = summary_head(scene, model, converged, message) | {
        "wall_time_s": {"total": 0.0, "jit": 0.0, "solve": solve_time},
    }
    if buckling is not None:
        summary["buckling"] = _table(buckling)
    summary |= summary_tail(scene, comm)
    files: dict[str, Path] = {}
    if out_dir is not None:
        stage = io.StagedOutput(Path(out_dir), comm)
        extra = []
        if buckling is not None:
            if comm.rank == 0:
                rows = [
                    {"mode": k, "load_factor": float(v)}
                    for k, v in enumerate(buckling.load_factors, start=1)
                ]
                io.write_history(stage.path("buckling.csv"), rows)
            extra.append("buckling.csv")
            if scene.output.xdmf:
                write_shapes(model, buckling.modes, stage.path("buckling.xdmf"))
                extra += ["buckling.xdmf", "buckling.h5"]
        with _ShowingFirstMode(model, buckling):
            files = commit_files(
                stage, out_dir, scene, model, comm, summary, [], (t_start, clock), extra
            )
    finish_times(summary, t_start, clock)
    empty = StaticResult(converged, [], 0, 0, solver.jit_time, solve_time, message)
    return RunResult(converged, model, empty, summary, [], files)


def resolved(buckling: Buckling, scene: Scene) -> Buckling:
    """The buckling itself if double precision resolves its first load factor; refused as not
    converged (ConvergenceError) once round-off can change it by as much as itself."""
    worst = float(buckling.round_off[0])
    if not worst < UNRESOLVED:
        raise ConvergenceError(
            "the critical loads are not resolved in double precision: round-off can change "
            f"the first load factor by {worst:.2g} times itself (solvers.buckling; it grows "
            "like the fourth power of the element count). Use fewer rod.elements "
            f"({scene.rod.elements} now; cubic Hermite elements reach 1e-8 at 64 to 256)"
        )
    return buckling


def _table(buckling: Buckling) -> dict:
    """summary.json's ``buckling``: the critical load factors, nearest the reference first,
    and their round-off bounds (a note above ROUND_OFF_NOTE)."""
    note = "a negative load factor is that of the loads and support targets reversed"
    worst = float(buckling.round_off[0])
    if worst > ROUND_OFF_NOTE:
        note += (
            f"; round-off, which grows like N^4, bounds the first load factor's error by "
            f"{worst:.1e} of itself (buckling.round_off; measured on a clamped-clamped column "
            "the error was 80-130 times below the bound), so fewer elements may be more accurate"
        )
        log.warning("buckling: %s", note)
    return {
        "kind": "linear (about the reference state)",
        "load_factors": [float(v) for v in buckling.load_factors],
        "critical_load_factor": float(buckling.load_factors[0]),
        "symmetric": buckling.symmetric,
        "difference_step": buckling.step,
        "round_off": [float(b) if np.isfinite(b) else None for b in buckling.round_off],
        "note": note,
    }


class _ShowingFirstMode:
    """Within it, model.u is the reference plus the first buckling mode, its largest
    position change PICTURE_AMPLITUDE of the length (for rod.png); restored on exit."""

    def __init__(self, model: RodModel, buckling: Buckling | None) -> None:
        self.model, self.buckling = model, buckling

    def __enter__(self) -> None:
        u = self.model.u
        self.saved = u.x.array.copy()
        if self.buckling is None:
            return
        mode = self.buckling.modes[0].x.array
        lay = self.model.layout
        positions = mode.reshape(-1, lay.block_size)[:, : lay.dim]
        comm = self.model.rod.comm
        largest = comm.allreduce(float(np.max(np.abs(positions), initial=0.0)), op=MPI.MAX)
        if largest > 0:
            scale = PICTURE_AMPLITUDE * self.model.rod.curve.length / largest
            u.x.array[:] = self.saved + scale * mode
            u.x.scatter_forward()

    def __exit__(self, *exc: object) -> None:
        self.model.u.x.array[:] = self.saved
        self.model.u.x.scatter_forward()


__all__ = ["PICTURE_AMPLITUDE", "run_buckling"]
