"""The output folder of a run: claimed by one run at a time, with what dead runs left behind
cleaned up (no DOLFINx).

A run claims DIR by creating ``DIR/.fenics-rods.lock`` exclusively (rank 0), holding its host
and process id, and removes it when its results are committed or discarded. A second run into
a folder in use is refused before it writes anything; a lock whose process is gone on this
host (a run killed by SIGKILL or a crash) is stale and is taken over, and the staging folders
such runs left (``.fenics-rods-partial-*``) are removed: with the lock held, no live run can
be writing them. A lock from another host cannot be checked and is refused with advice.

Space: :func:`check_space` refuses a run whose estimated output does not fit the free space
of DIR's file system before anything is written, and :func:`abandon` cleans up after a write
that failed (a full disk): the staging folder emptied and removed, the lock released.
"""

from __future__ import annotations

import contextlib
import errno
import os
import shutil
import socket
from pathlib import Path

from mpi4py import MPI

from fenics_rods.errors import SceneError

LOCK = ".fenics-rods.lock"
PARTIAL = ".fenics-rods-partial-"
#: what a write that fails for want of room (or of a working disk) sets errno to
WRITE_FAILURES = frozenset({errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EIO, errno.EROFS})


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
        try:
            with os.fdopen(fd, "w") as fh:
                fh.write(mine)
        except OSError as err:  # a full disk: the lock's one line does not fit
            lock.unlink(missing_ok=True)
            return f"cannot write into {str(out_dir)!r}: {err.strerror}"
        for stale in out_dir.glob(f"{PARTIAL}*"):  # left by dead runs
            remove_stage(stale)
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


def remove_stage(stage: Path) -> None:
    """Remove a staging folder, its files emptied first: an open file's space comes back
    only when it is closed, an emptied one's at once (a full disk has room again for what
    is still to be closed, such as HDF5's last metadata)."""
    for item in stage.glob("*") if stage.is_dir() else ():
        with contextlib.suppress(OSError):
            os.truncate(item, 0)
    shutil.rmtree(stage, ignore_errors=True)


def abandon(out_dir: Path, comm: MPI.Comm) -> None:
    """After a write failed: remove this run's staging folder and release its lock
    (collective; nothing else in DIR is touched; a lock that is not this run's is left)."""
    comm.barrier()
    if comm.rank == 0:
        out_dir = Path(out_dir)
        remove_stage(out_dir / f"{PARTIAL}{os.getpid()}")
        lock = out_dir / LOCK
        with contextlib.suppress(OSError):
            if lock.read_text() == f"{socket.gethostname()} {os.getpid()}\n":
                lock.unlink()
    comm.barrier()


def folder_of(path: Path) -> Path:
    """The output folder a file is written for (the staging folder's parent)."""
    parent = Path(path).parent
    return parent.parent if parent.name.startswith(PARTIAL) else parent


def free_space(path: Path) -> int | None:
    """Bytes free to this user on the file system that holds ``path``, or would hold it
    (its nearest existing parent); None where it reports no size at all (some FUSE file
    systems: its 0 free would refuse every run) or cannot be asked."""
    path = Path(path).absolute()
    while not path.exists() and path != path.parent:
        path = path.parent
    try:
        st = os.statvfs(path)
    except OSError:
        return None
    return st.f_bavail * st.f_frsize if st.f_blocks else None


def size_text(n: float) -> str:
    """Bytes in binary units: 96 KiB, 1.5 MiB."""
    units = ["bytes", "KiB", "MiB", "GiB"]
    while n >= 1024 and len(units) > 1:
        n, units = n / 1024, units[1:]
    return f"{n:.0f} {units[0]}" if units[0] in ("bytes", "KiB") else f"{n:.1f} {units[0]}"


def check_space(out_dir: Path, need: int, what: str, comm: MPI.Comm) -> None:
    """Refuse a run whose output (``need`` bytes, ``what`` says of what) does not fit the
    free space of ``out_dir``'s file system (collective, rank 0 measures); raises SceneError
    naming output.dir (exit 2) before anything is written."""
    message = None
    if comm.rank == 0:
        free = free_space(out_dir)  # None: unknown, the writes themselves will tell
        if free is not None and need > free:
            message = (
                f"{str(out_dir)!r} has {size_text(free)} free, but this run writes about "
                f"{size_text(need)} ({what}): free space, write elsewhere (--out) or write "
                "less (output.xdmf = false, analysis.output_every)"
            )
    message = comm.bcast(message, root=0)
    if message is not None:
        raise SceneError("output.dir", message)


__all__ = [
    "LOCK",
    "PARTIAL",
    "WRITE_FAILURES",
    "abandon",
    "check_space",
    "claim",
    "folder_of",
    "free_space",
    "release",
    "remove_stage",
    "size_text",
]
