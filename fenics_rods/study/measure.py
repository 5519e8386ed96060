"""What a run costs: wall time split by the solvers' PETSc event log
(fenics_rods.solvers.events), and the peak memory of the process."""

from __future__ import annotations

import logging
import resource
from dataclasses import dataclass

from fenics_rods.solvers.events import EVENTS, EventClock

log = logging.getLogger(__name__)

_STATUS = "/proc/self/status"
_CLEAR_REFS = "/proc/self/clear_refs"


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


__all__ = [
    "EVENTS",
    "EventClock",
    "PeakMemory",
    "split_times",
]  # EventClock: re-exported for the study
