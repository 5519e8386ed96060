"""What a run costs: wall time split by PETSc's event log, and the peak memory of the process.

The solvers need no change for this: PETSc logs every SNES residual and Jacobian evaluation
(the DOLFINx assembly callbacks run inside them) and every factorisation and solve, also those
of SLEPc's spectral transformation and of PETSc TS. Measured on the elastica (serial LU):
``PCSetUp`` (symbolic + numeric factorisation) is not nested in ``KSPSolve`` (the triangular
solves), and neither is nested in the SNES evaluation events, so the sums below add up.
"""

from __future__ import annotations

import logging
import resource
from dataclasses import dataclass

from petsc4py import PETSc

#: the PETSc events of each part of the solve time
EVENTS: dict[str, tuple[str, ...]] = {
    "assembly": ("SNESFunctionEval", "SNESJacobianEval"),
    "linear": ("PCSetUp", "KSPSolve"),
}

log = logging.getLogger(__name__)

_STATUS = "/proc/self/status"
_CLEAR_REFS = "/proc/self/clear_refs"


class EventClock:
    """Cumulative times of the :data:`EVENTS` in this process (PETSc's default log)."""

    def __init__(self) -> None:
        PETSc.Log.begin()  # idempotent: the default log handler
        self._events = {
            part: [PETSc.Log.Event(name) for name in names] for part, names in EVENTS.items()
        }

    def read(self) -> dict[str, float]:
        """Seconds spent so far in each part (local to this rank)."""
        return {
            part: sum(float(ev.getPerfInfo()["time"]) for ev in events)
            for part, events in self._events.items()
        }


@dataclass
class PeakMemory:
    """The peak resident memory of this process since the last :meth:`reset`.

    Linux: VmHWM from /proc/self/status, reset by writing "5" to /proc/self/clear_refs.
    Elsewhere (or where clear_refs cannot be written) the process's ru_maxrss, which is
    never reset: then the peak is that of the process so far, and :attr:`note` says so.
    """

    resettable: bool = False
    note: str = ""

    def __post_init__(self) -> None:
        self.resettable = self._clear() and self._vm_hwm() is not None
        if not self.resettable:
            self.note = (
                "peak memory is ru_maxrss (the process's peak so far: /proc/self/clear_refs "
                "could not reset VmHWM here), so it never decreases from one run to the next"
            )

    @staticmethod
    def _clear() -> bool:
        try:
            with open(_CLEAR_REFS, "w") as stream:
                stream.write("5")
        except OSError:
            return False
        return True

    @staticmethod
    def _vm_hwm() -> float | None:
        try:
            with open(_STATUS) as stream:
                for line in stream:
                    if line.startswith("VmHWM:"):
                        return float(line.split()[1]) / 1024.0
        except OSError:
            return None
        return None

    def reset(self) -> None:
        """Start a new measurement (a no-op without clear_refs)."""
        if self.resettable:
            self._clear()

    def peak_mb(self) -> float:
        """Peak resident memory [MiB] since the last reset."""
        if self.resettable:
            value = self._vm_hwm()
            if value is not None:
                return value
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # KiB on Linux


def split_times(
    total: float, jit: float, before: dict[str, float], after: dict[str, float]
) -> dict[str, float]:
    """jit, assembly, linear, other and total [s] of one run.

    Args:
        total: the run's wall time.
        jit: building the model and compiling its forms (the rest is the solve).
        before, after: :meth:`EventClock.read` around the run.
    """
    parts = {part: max(0.0, after[part] - before[part]) for part in EVENTS}
    solve = max(0.0, total - jit)
    other = solve - sum(parts.values())
    if other < -1e-3 * solve - 1e-4:  # the events lie within the solve: timer granularity only
        log.warning("PETSc events (%s) exceed the solve time %.3g s", parts, solve)
    return {"jit": jit} | parts | {"other": max(0.0, other), "total": total}


__all__ = ["EVENTS", "EventClock", "PeakMemory", "split_times"]
