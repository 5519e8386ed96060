"""A stop asked for from outside a run: SIGTERM (what a scheduler sends at a job's time limit)
or Ctrl-C. The CLI's handler records the signal; the runners look between steps, all ranks
together, and end the run there, writing what is done (summary.json says so).

Only the CLI installs the handler (a library does not take over signals): a library user
who wants the same calls :func:`install` or :func:`request` itself.
"""

from __future__ import annotations

import signal

from mpi4py import MPI

_requested: list[int] = []


def request(signum: int, frame: object = None) -> None:
    """Record a stop; a second Ctrl-C (or SIGTERM) while one is pending stops at once."""
    if _requested:
        raise KeyboardInterrupt
    _requested.append(int(signum))


def install() -> None:
    """Handle SIGTERM and SIGINT by :func:`request` (PETSc's own handler must be off:
    ``-no_signal_handler``, which the CLI sets before PETSc starts)."""
    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, request)


def requested(comm: MPI.Comm) -> int:
    """The signal a stop was asked for with on any rank, 0 for none (collective: every rank
    must call it at the same point, so that all stop at the same step)."""
    return int(comm.allreduce(_requested[-1] if _requested else 0, op=MPI.MAX))


def name(signum: int) -> str:
    """SIGTERM, SIGINT, ..."""
    try:
        return signal.Signals(signum).name
    except ValueError:
        return f"signal {signum}"


__all__ = ["install", "name", "request", "requested"]
