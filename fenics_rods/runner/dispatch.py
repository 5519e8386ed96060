"""run(): one scene, one dispatch on the analysis type, one result object."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

from mpi4py import MPI

from fenics_rods import outdir
from fenics_rods.errors import OutputError
from fenics_rods.jitclock import JitClock
from fenics_rods.meshes.interval import Orientation
from fenics_rods.runner import budget
from fenics_rods.runner.buckling import run_buckling
from fenics_rods.runner.build import build_model
from fenics_rods.runner.continuation import run_continuation
from fenics_rods.runner.dynamic import run_dynamic
from fenics_rods.runner.imperfection import imperfect_model
from fenics_rods.runner.result import RunResult
from fenics_rods.runner.static import run_static
from fenics_rods.scene import Scene


def run(
    scene: Scene,
    out_dir: str | Path | None = None,
    comm: MPI.Comm = MPI.COMM_WORLD,
    orientation: Orientation = "forward",
    progress: Callable[[int, int, float], None] | None = None,
    restart: str | Path | None = None,
) -> RunResult:
    """Solve a scene; write summary.json, history.csv, rod.xdmf and rod.png to out_dir.

    Files are staged and moved into ``out_dir`` only when the run ends (converged or not), so
    a run that fails on the way leaves ``out_dir`` untouched. ``summary.json["wall_time_s"]``
    splits the wall time: ``jit`` is every form compilation (or cache load) wherever it
    happens (:class:`fenics_rods.jitclock.JitClock`); ``solve``, ``modes`` and ``stability``
    exclude it. ``restart``: a dynamic or continuation run continues from the last
    checkpoint in that folder (output.checkpoint_every; the same scene up to analysis.t_end
    or analysis.max_steps, the same rank count).

    Raises:
        SceneError: bad input, or ``out_dir`` in use, unwritable or without room for the
            estimated results (fenics_rods.runner.budget): before the solve, nothing written.
        OutputError: a write failed on the way (a full disk): on every rank, with the
            staging folder removed, the lock released and ``out_dir`` as it was.
    """
    with JitClock() as clock:
        t_start = time.perf_counter()
        if scene.imperfection is not None:
            model = imperfect_model(scene, comm, orientation)
        else:
            model = build_model(scene, comm, orientation)
        build_time = time.perf_counter() - t_start
        if out_dir is not None:  # refused before the solve if the results cannot fit
            outdir.check_space(Path(out_dir), *budget.estimate(scene, model, comm), comm)
        try:
            result = _dispatch(scene, model, out_dir, comm, t_start, clock, progress, restart)
        except OutputError:  # a full disk on the way: DIR as it was, the lock given back
            if out_dir is not None:
                outdir.abandon(Path(out_dir), comm)
            raise
    result.build_time = build_time
    return result


def _dispatch(
    scene: Scene,
    model,
    out_dir: str | Path | None,
    comm: MPI.Comm,
    t_start: float,
    clock: JitClock,
    progress: Callable[[int, int, float], None] | None,
    restart: str | Path | None,
) -> RunResult:
    """The analysis type's runner."""
    resume = None if restart is None else Path(restart)
    if scene.analysis.type == "dynamic":
        return run_dynamic(scene, model, out_dir, comm, t_start, clock, progress, resume)
    if scene.analysis.type == "continuation":
        return run_continuation(scene, model, out_dir, comm, t_start, clock, resume)
    if scene.analysis.type == "buckling":
        return run_buckling(scene, model, out_dir, comm, t_start, clock)
    return run_static(scene, model, out_dir, comm, t_start, clock)


__all__ = ["run"]
