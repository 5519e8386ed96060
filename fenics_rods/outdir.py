"""The output folder of a run: claimed by one run at a time, with what dead runs left behind
cleaned up (no DOLFINx).

A run claims DIR by creating ``DIR/.fenics-rods.lock`` exclusively (rank 0), holding its host
and process id, and removes it when its results are committed or discarded. A second run into
a folder in use is refused before it writes anything; a lock whose process is gone on this
host (a run killed by SIGKILL or a crash) is stale and is taken over, and the staging folders
such runs left (``.fenics-rods-partial-*``) are removed: with the lock held, no live run can
be writing them. A lock from another host cannot be checked and is refused with advice.
"""

from __future__ import annotations

import os
import shutil
import socket
from pathlib import Path

from mpi4py import MPI

from fenics_rods.errors import SceneError

LOCK = ".fenics-rods.lock"
PARTIAL = ".fenics-rods-partial-"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's live process
        return True
    return True


def _take(out_dir: Path) -> str | None:
    """Create the lock (rank 0); a message if the folder cannot be claimed."""
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        return f"cannot create {str(out_dir)!r}: {err.strerror}"
    lock = out_dir / LOCK
    mine = f"{socket.gethostname()} {os.getpid()}\n"
    for _ in range(2):
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            try:
                host, pid = lock.read_text().split()
            except (OSError, ValueError):
                host, pid = "", "0"
            if host != socket.gethostname():
                return (
                    f"{str(out_dir)!r} is in use by a run on {host or 'another host'} "
                    f"(lock {LOCK}); remove the lock if no run uses the folder any more"
                )
            if int(pid) != os.getpid() and _alive(int(pid)):
                return (
                    f"{str(out_dir)!r} is in use by another run (process {pid}): wait for it, "
                    "or write elsewhere (--out)"
                )
            # stale: its process is gone (or it is this process's own, left by a run that
            # raised before it committed)
            lock.unlink(missing_ok=True)
            continue
        except OSError as err:
            return f"cannot write into {str(out_dir)!r}: {err.strerror}"
        with os.fdopen(fd, "w") as fh:
            fh.write(mine)
        for stale in out_dir.glob(f"{PARTIAL}*"):  # left by dead runs
            shutil.rmtree(stale, ignore_errors=True)
        return None
    return f"{str(out_dir)!r}: the lock {LOCK} could not be taken"


def claim(out_dir: Path, comm: MPI.Comm) -> None:
    """Claim the folder for this run (collective); raises SceneError (exit 2) if it is in use
    or cannot be written."""
    message = _take(Path(out_dir)) if comm.rank == 0 else None
    message = comm.bcast(message, root=0)
    if message is not None:
        raise SceneError("output.dir", message)


def release(out_dir: Path, comm: MPI.Comm) -> None:
    """Give the folder back (rank 0 removes the lock; call after the results are in place)."""
    if comm.rank == 0:
        (Path(out_dir) / LOCK).unlink(missing_ok=True)


__all__ = ["LOCK", "PARTIAL", "claim", "release"]
