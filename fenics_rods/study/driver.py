"""``fenics-rods study``: run a scene over a grid, measure errors and cost, write the report.

Under mpirun the grid is split over the ranks: each run is solved whole on one rank with
MPI.COMM_SELF (the serial solvers, so the errors are those of a serial study), the records
are gathered on rank 0, which writes study.csv, study.md and study.png. The files are staged
in DIR/.fenics-rods-partial-PID and moved into DIR only when the study ends.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from mpi4py import MPI

from fenics_rods import io
from fenics_rods.errors import OutputError, SceneError
from fenics_rods.study import plot, report
from fenics_rods.study.grid import Grid, GridPoint, build_grid
from fenics_rods.study.measure import EventClock, PeakMemory
from fenics_rods.study.reference import Choice, choose, references
from fenics_rods.study.solution import RunRecord, run_point

log = logging.getLogger(__name__)

#: progress(done, total, what): called on rank 0 after each of its runs
Progress = Callable[[int, int, str], None]


@dataclass
class StudyResult:
    """What a study wrote (the same on every rank).

    Attributes:
        out_dir: the output folder.
        files: name -> path of the files written.
        rows: the rows of study.csv.
        accuracy: the markdown accuracy table (errors and observed orders).
        cost: the markdown table of times and memory.
        markdown: the whole study.md.
        primary: the headline error column.
        orders: refinement label -> error column -> order of each run (nan for the first).
        fitted: lines of fitted orders per series.
        reference: the reference's label.
        independent: False for the finest-run reference.
        converged: whether every run converged.
        wall_time: the study's wall time [s] (every run, errors, report).
    """

    out_dir: Path
    files: dict[str, Path]
    rows: list[dict]
    accuracy: str
    cost: str
    markdown: str
    primary: str | None
    orders: dict[str, dict[str, list[float]]]
    fitted: list[str] = field(default_factory=list)
    reference: str = ""
    independent: bool = True
    converged: bool = True
    wall_time: float = 0.0


def run_study(
    source: str | Path,
    varies: Sequence[str],
    reference: str | None = None,
    out_dir: str | Path | None = None,
    comm: MPI.Comm = MPI.COMM_WORLD,
    progress: Progress | None = None,
    command: str = "",
    repeat: int = 1,
) -> StudyResult:
    """Run a scene over the Cartesian product of ``varies`` and write DIR/study.{csv,md,png}.

    Args:
        source: the scene file.
        varies: ``KEY=V1,V2,...`` specs (fenics_rods.study.grid).
        reference: "analytic", "finest", a saved run's folder or summary.json, or None
            (analytic if the scene has a [reference] table, else finest).
        out_dir: the output folder (default out/study-<scene name>).
        comm: the ranks that share the grid.
        progress: called on rank 0 after each of its runs.
        command: how the study was called, for study.md.
        repeat: solves per grid point; the fastest is kept (the errors are the same).

    Raises:
        SceneError: bad --vary, --reference, --out or a grid point the scene parser refuses;
            raised on every rank before anything is written.
    """
    t0 = time.perf_counter()
    if not isinstance(repeat, int) or repeat < 1:
        raise SceneError("--repeat", f"must be an integer >= 1, got {repeat!r}")
    grid = build_grid(source, varies)
    choice = choose(reference, grid)
    out = Path(out_dir) if out_dir is not None else Path("out") / f"study-{Path(source).stem}"
    if out.exists() and not out.is_dir():
        raise SceneError("--out", f"must be a folder, but {str(out)!r} is a file")
    if choice.mode == "finest":
        log.warning(
            "the reference is the finest run of the study, not an independent solution: the "
            "errors measure self-convergence"
        )
    clock, memory = EventClock(), PeakMemory()
    stage = io.StagedOutput(out, comm)
    try:
        local = _run_share(grid, comm, clock, memory, progress, repeat)
        gathered = comm.gather(local, root=0)
        payload: StudyResult | BaseException | None = None
        if comm.rank == 0:
            records = sorted((r for part in gathered for r in part), key=lambda r: r.index)
            try:
                payload = _write(grid, choice, records, stage, out, comm.size, memory, command, t0)
            except Exception as err:  # every rank must learn of it, or they would wait
                payload = err
        payload = comm.bcast(payload, root=0)
        if isinstance(payload, OSError) and not isinstance(payload, OutputError):
            raise OutputError(str(out), payload.strerror or str(payload)) from payload
        if isinstance(payload, BaseException):
            raise payload
        assert isinstance(payload, StudyResult)
        stage.commit()
    except BaseException:
        stage.discard()
        raise
    return payload


def _cost(point: GridPoint) -> float:
    """A rough relative cost, to deal the grid out evenly: elements x time steps."""
    an = point.scene.analysis
    steps = an.t_end / an.dt if an.t_end is not None and an.dt is not None else an.load_steps
    return point.elements * steps


def _run_share(
    grid: Grid,
    comm: MPI.Comm,
    clock: EventClock,
    memory: PeakMemory,
    progress: Progress | None,
    repeat: int = 1,
) -> list[RunRecord]:
    """This rank's runs: serially the grid in order; under mpirun the grid sorted by cost and
    dealt out round-robin. Each point is solved ``repeat`` times; the fastest solve is kept."""
    if comm.size == 1:
        mine = list(grid.points)
    else:
        ordered = sorted(grid.points, key=lambda p: (-_cost(p), p.index))
        mine = [p for k, p in enumerate(ordered) if k % comm.size == comm.rank]
    records = []
    for done, point in enumerate(mine, start=1):
        tries = [run_point(point, clock, memory) for _ in range(repeat)]
        record = min(tries, key=lambda r: r.times["total"] - r.times["jit"])
        record.repeats = repeat
        records.append(record)
        log.info(
            "run %s: %s, %d DOFs, %.3g s",
            point.params,
            "converged" if record.converged else "NOT converged",
            record.dofs,
            record.times["total"],
        )
        if progress is not None:
            progress(done, len(mine), ", ".join(f"{k} = {v}" for k, v in point.params.items()))
    return records


def _write(
    grid: Grid,
    choice: Choice,
    records: list[RunRecord],
    stage: io.StagedOutput,
    out: Path,
    ranks: int,
    memory: PeakMemory,
    command: str,
    t0: float,
) -> StudyResult:
    """Errors, study.csv, study.md and study.png into the stage (rank 0)."""
    refs = references(choice, grid, records)
    analysis = report.analyse(grid, records, refs)
    report.write_csv(stage.path("study.csv"), analysis)
    names = ["study.csv", "study.md"]
    try:
        drawn = plot.plot(analysis, stage.path("study.png"), f"{Path(grid.base.source).name}")
    except ImportError as err:  # matplotlib is the render extra
        analysis.notes.append(f"study.png was not drawn: {err}")
        drawn = False
    if drawn:
        names.append("study.png")
    elif not analysis.refinements:
        analysis.notes.append("no study.png: it plots against elements or dt, neither is varied")
    if ranks == 1:
        parallel = "run serially, one after the other in one process."
    else:
        parallel = (
            f"split over {ranks} MPI ranks: each run is solved whole on one rank with "
            "MPI.COMM_SELF (the serial solvers: the same errors as a serial study) and the "
            "results are gathered on rank 0; the ranks run at the same time, so each run's "
            "times are those of one rank sharing the machine."
        )
    runs = time.perf_counter() - t0
    context = {
        "wall_time": runs,
        "scene": grid.base.source,
        "command": command or f"fenics-rods study {grid.base.source}",
        "parallel": parallel,
        "memory_note": memory.note,
        "plot": "study.png" if drawn else None,
    }
    text = report.markdown(analysis, context)
    (stage.path("study.md")).write_text(text + "\n")
    return StudyResult(
        out_dir=out,
        files={n: out / n for n in names},
        rows=report.rows(analysis),
        accuracy=report.accuracy_table(analysis),
        cost=report.cost_table(analysis),
        markdown=text,
        primary=analysis.primary,
        orders=analysis.orders,
        fitted=report.fitted_orders(analysis),
        reference=analysis.reference.label,
        independent=analysis.reference.independent,
        converged=all(r.converged for r in records),
        wall_time=time.perf_counter() - t0,
    )


__all__ = ["Progress", "StudyResult", "run_study"]
