"""``fenics-rods batch``: many scene files, one summary table, the scenes dealt over MPI.

Every scene is read and checked on every rank before anything is solved or written (a bad one
fails the batch with its file named, exit 2). Under mpirun the scenes are dealt out
round-robin (largest first, by elements x steps) and each is solved whole on one rank with
MPI.COMM_SELF: the serial solvers, so each result is that scene's serial run. Each writes its
own folder DIR/<scene name>/ (staged: nothing of an earlier run is lost if it fails); rank 0
gathers the records and writes DIR/batch.csv and DIR/batch.md (staged too). This is how a
cluster job runs a sweep: one MPI job, one communicator per scene, no scheduler of our own.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from mpi4py import MPI

from fenics_rods import io
from fenics_rods.errors import ConvergenceError, OutputError, SceneError
from fenics_rods.scene import Scene, load_scene

log = logging.getLogger(__name__)

#: the columns of batch.csv
COLUMNS = (
    "scene",
    "converged",
    "principle",
    "analysis",
    "dofs",
    "newton_iterations",
    "tip_x",
    "tip_y",
    "tip_z",
    "wall_time_s",
    "rank",
    "message",
)


@dataclass
class BatchResult:
    """What a batch wrote (the same on every rank): its rows and files."""

    out_dir: Path
    rows: list[dict]
    files: dict[str, Path]
    converged: bool
    wall_time: float


def _cost(scene: Scene) -> float:
    an = scene.analysis
    steps = an.t_end / an.dt if an.t_end is not None and an.dt is not None else an.load_steps
    return scene.rod.elements * steps


def _names(sources: Sequence[str | Path]) -> list[str]:
    """A folder name per scene: its file's stem, numbered where two stems coincide."""
    stems = [Path(s).stem for s in sources]
    return [s if stems.count(s) == 1 else f"{s}-{k}" for k, s in enumerate(stems)]


def run_batch(
    sources: Sequence[str | Path], out_dir: str | Path, comm: MPI.Comm = MPI.COMM_WORLD
) -> BatchResult:
    """Solve each scene file into ``out_dir``/<name>/ and tabulate them (module docstring).

    Raises:
        SceneError: a scene file is bad (its key named, the file in the message), or
            ``out_dir`` is a file; raised on every rank before anything is written. Also a
            scene's folder in use or without room for its results (after the scenes before
            it are written).
        OutputError: a scene's results or the tables could not be written (a full disk).
    """
    from fenics_rods.runner import run

    t0 = time.perf_counter()
    if not sources:
        raise SceneError("scenes", "give at least one scene file")
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise SceneError("--out", f"must be a folder, but {str(out)!r} is a file")
    scenes = []
    for source in sources:
        try:
            scenes.append(load_scene(source))
        except SceneError as err:
            raise SceneError(err.key, f"{err.message} (in {source})") from err
    names = _names(sources)
    order = sorted(range(len(scenes)), key=lambda k: (-_cost(scenes[k]), k))
    mine = [k for i, k in enumerate(order) if i % comm.size == comm.rank]
    records = []
    # a scene whose folder cannot take its results (in use, no room: SceneError before its
    # solve; a full disk on the way: OutputError) ends this rank's share; the ranks agree on
    # it after their shares (raised on one rank alone, the others would wait in the gather)
    refused: tuple[str, str, str] | None = None
    for k in mine:
        start = time.perf_counter()
        try:
            result = run(scenes[k], out / names[k], MPI.COMM_SELF)
            summary, converged = result.summary, result.converged
            message = summary.get("message", "")
        except ConvergenceError as err:  # a failure the runner could not report in files
            summary, converged, message = {}, False, str(err)
        except SceneError as err:
            refused = ("scene", err.key, f"{err.message} (scene {names[k]})")
            break
        except OutputError as err:
            refused = ("output", err.folder, err.reason)
            break
        records.append(_row(k, names[k], scenes[k], summary, converged, message, comm.rank))
        records[-1]["wall_time_s"] = time.perf_counter() - start
        log.info("batch: %s %s", names[k], "converged" if converged else "NOT converged")
    refusals = [r for r in comm.allgather(refused) if r is not None]
    if refusals:
        kind, where, why = refusals[0]
        raise SceneError(where, why) if kind == "scene" else OutputError(where, why)
    gathered = comm.gather(records, root=0)
    stage = io.StagedOutput(out, comm)
    try:
        rows = None
        if comm.rank == 0:
            ordered = sorted((r for part in gathered for r in part), key=lambda r: r["_index"])
            rows = [{k: r[k] for k in COLUMNS} for r in ordered]
            io.write_history(stage.path("batch.csv"), rows)
            stage.path("batch.md").write_text(_markdown(rows, comm.size) + "\n")
        rows = comm.bcast(rows, root=0)
        stage.commit()
    except BaseException:
        stage.discard()
        raise
    files = {n: out / n for n in ("batch.csv", "batch.md")}
    converged = all(r["converged"] for r in rows)
    return BatchResult(out, rows, files, converged, time.perf_counter() - t0)


def _row(
    index: int, name: str, scene: Scene, summary: dict, converged: bool, message: str, rank: int
) -> dict:
    tip = summary.get("tip", {}).get("position", [None] * 3)
    model = summary.get("model", {})
    return {
        "_index": index,
        "scene": name,
        "converged": converged,
        "principle": model.get("principle", scene.principle),
        "analysis": scene.analysis.type,
        "dofs": model.get("dofs"),
        "newton_iterations": summary.get("newton_iterations"),
        "tip_x": tip[0],
        "tip_y": tip[1],
        "tip_z": tip[2],
        "wall_time_s": 0.0,
        "rank": rank,
        "message": message,
    }


def _markdown(rows: list[dict], ranks: int) -> str:
    how = (
        "serially, one after the other"
        if ranks == 1
        else f"over {ranks} MPI ranks, each scene whole on one rank (MPI.COMM_SELF)"
    )
    lines = [
        "# fenics-rods batch",
        "",
        f"{len(rows)} scenes, solved {how}; each scene's files are in its own folder.",
        "",
        "| scene | converged | principle | analysis | DOFs | Newton its | tip | time [s] |",
        "|---|---|---|---|---:|---:|---|---:|",
    ]
    for r in rows:
        tip = (
            "—" if r["tip_x"] is None else f"({r['tip_x']:.6g}, {r['tip_y']:.6g}, {r['tip_z']:.6g})"
        )
        lines.append(
            f"| {r['scene']} | {'yes' if r['converged'] else 'NO'} | {r['principle']} | "
            f"{r['analysis']} | {r['dofs']} | {r['newton_iterations']} | {tip} | "
            f"{r['wall_time_s']:.2f} |"
        )
    failed = [r for r in rows if not r["converged"]]
    for r in failed:
        lines.append(f"\n{r['scene']}: NOT converged: {r['message']}")
    return "\n".join(lines)


__all__ = ["COLUMNS", "BatchResult", "run_batch"]
