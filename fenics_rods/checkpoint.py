"""Checkpoints of a dynamic or continuation run: its full state every k (time or path) steps
in DIR/checkpoint/, written so that a run killed at any moment leaves the last complete one,
and read back by a restart on the same number of ranks (no DOLFINx: arrays and JSON).

Each rank writes its local arrays (owned and ghost entries, in its own ordering: the same
scene on the same rank count partitions the mesh the same way) to ``state-<step>.r<rank>.npz``
through a temporary file and an atomic rename; rank 0 then renames ``checkpoint.json`` (step,
time or load factor, rank count, the scene's fingerprint, history so far) over the previous
one, and only then are older state files removed. A crash before the rename leaves the
previous checkpoint whole.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import numpy as np
from mpi4py import MPI

from fenics_rods.errors import OutputError, SceneError

FOLDER = "checkpoint"
META = "checkpoint.json"


@dataclass
class Checkpoint:
    """A state to continue from: this rank's arrays and the run's record up to ``step``."""

    step: int
    t: float
    arrays: dict[str, np.ndarray]
    history: list[dict]
    meta: dict


#: the [analysis] keys a restart may change: how far the run goes (a dynamic run's end time,
#: a continuation's step count); every step before is the same
EXTENDABLE = ("t_end", "max_steps")


def scene_hash(described: dict) -> str:
    """A hash of a scene's description without what a restart may change (EXTENDABLE, the
    output)."""
    kept = {k: v for k, v in described.items() if k not in ("output", "source")}
    analysis = kept.get("analysis", {})
    kept["analysis"] = {k: v for k, v in analysis.items() if k not in EXTENDABLE}
    return hashlib.sha256(json.dumps(kept, sort_keys=True).encode()).hexdigest()


def _atomic(path: Path, write) -> None:
    tmp = path.with_name(path.name + f".tmp-{os.getpid()}")
    try:
        with open(tmp, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
    except BaseException:  # a full disk: no partial file left beside the last checkpoint
        tmp.unlink(missing_ok=True)
        raise
    os.replace(tmp, path)


def _agreed(comm: MPI.Comm, out_dir: Path, write=None) -> None:
    """Run this rank's ``write`` (if any), then agree: an OSError on any rank (a full disk)
    is raised as OutputError on every rank, in place of the barrier (raised on one rank
    alone, the others would wait in it)."""
    problem = None
    try:
        if write is not None:
            write()
    except OSError as err:
        problem = err.strerror or str(err)
    problems = [p for p in comm.allgather(problem) if p is not None]
    if problems:
        raise OutputError(str(out_dir), problems[0])


def write(
    out_dir: Path,
    comm: MPI.Comm,
    step: int,
    t: float,
    arrays: dict[str, np.ndarray],
    history: list[dict],
    meta: dict,
) -> None:
    """Write the checkpoint of ``step`` (collective); a write that fails on any rank raises
    OutputError on every rank, the last complete checkpoint left as it was."""
    folder = Path(out_dir) / FOLDER
    root = comm.rank == 0
    _agreed(comm, out_dir, partial(folder.mkdir, parents=True, exist_ok=True) if root else None)
    name = f"state-{step:09d}.r{comm.rank}.npz"
    _agreed(comm, out_dir, partial(_atomic, folder / name, lambda fh: np.savez(fh, **arrays)))
    record = meta | {"step": step, "t": t, "ranks": comm.size, "history": history}
    text = json.dumps(record).encode() if root else b""
    write_meta = partial(_atomic, folder / META, lambda fh: fh.write(text))
    _agreed(comm, out_dir, write_meta if root else None)
    for old in folder.glob(f"state-*.r{comm.rank}.npz"):
        if old.name != name:
            old.unlink(missing_ok=True)


def read(directory: Path, comm: MPI.Comm, scene_fingerprint: str) -> Checkpoint:
    """The last checkpoint in ``directory`` (a run's output folder), checked against this
    scene and rank count; raises SceneError (bad input: exit 2) when it does not fit."""
    folder = Path(directory) / FOLDER
    meta = None
    if comm.rank == 0 and (folder / META).is_file():
        meta = json.loads((folder / META).read_text())
    meta = comm.bcast(meta, root=0)
    if meta is None:
        raise SceneError("--restart", f"{directory} holds no checkpoint ({folder / META})")
    if meta["ranks"] != comm.size:
        raise SceneError(
            "--restart",
            f"the checkpoint was written on {meta['ranks']} rank(s); restart it on as many "
            f"(this run has {comm.size}): each rank's state is in its own mesh partition",
        )
    if meta["fingerprint"] != scene_fingerprint:
        raise SceneError(
            "--restart",
            "the checkpoint is of another scene: only analysis.t_end, analysis.max_steps and "
            "[output] may change for a restart",
        )
    state = folder / f"state-{meta['step']:09d}.r{comm.rank}.npz"
    try:
        with np.load(state) as data:
            arrays = {k: np.array(data[k]) for k in data.files}
        problem = None
    except (OSError, ValueError) as err:  # removed or damaged by hand: refused, not a traceback
        problem = f"{state} cannot be read ({err})"
    problem = comm.allreduce([problem] if problem else [], op=MPI.SUM)
    if problem:
        raise SceneError("--restart", f"the checkpoint is incomplete: {problem[0]}")
    return Checkpoint(meta["step"], meta["t"], arrays, meta["history"], meta)


__all__ = ["EXTENDABLE", "FOLDER", "Checkpoint", "read", "scene_hash", "write"]
