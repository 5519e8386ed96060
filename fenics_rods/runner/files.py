"""The files a run leaves in its output folder, written into the staging folder and
committed at once (nothing of an earlier run is lost if this one fails)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from mpi4py import MPI

from fenics_rods import io
from fenics_rods.jitclock import JitClock
from fenics_rods.models.base import RodModel
from fenics_rods.runner.picture import render
from fenics_rods.runner.result import finish_times
from fenics_rods.scene import Scene


def commit_files(
    stage: io.StagedOutput,
    out_dir: str | Path,
    scene: Scene,
    model: RodModel,
    comm: MPI.Comm,
    summary: dict,
    history: list[dict],
    timing: tuple[float, JitClock],
    extra: Sequence[str] = (),
) -> dict[str, Path]:
    """Draw the picture (if asked for), write summary.json and history.csv, commit the
    stage; returns the files now in ``out_dir`` by name (``extra``: files the analysis
    wrote into the stage itself). ``timing``: the run's start time and JIT clock, read for
    the summary's wall times just before it is written."""
    rendered = scene.output.png and render(model, comm, stage.path("rod.png"), scene)
    finish_times(summary, *timing)
    if comm.rank == 0:
        io.write_history(stage.path("history.csv"), history)
        io.write_json(stage.path("summary.json"), summary)
    stage.commit()
    names = ["summary.json", "history.csv"]
    names += ["rod.xdmf", "rod.h5"] if scene.output.xdmf else []
    names += ["rod.png"] if rendered else []
    names += list(extra)
    return {n: Path(out_dir) / n for n in names}


__all__ = ["commit_files"]
