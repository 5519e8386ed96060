"""The solvers' PETSc event log: cumulative time in assembly and in linear algebra.

The solvers need no change for this: PETSc logs every SNES residual and Jacobian evaluation
(the DOLFINx assembly callbacks run inside them) and every factorisation and solve, also those
of SLEPc's spectral transformation and of PETSc TS. Measured on the elastica (serial LU):
``PCSetUp`` (symbolic + numeric factorisation) is not nested in ``KSPSolve`` (the triangular
solves), and neither is nested in the SNES evaluation events, so the sums below add up.
"""

from __future__ import annotations

from petsc4py import PETSc

#: the PETSc events of each part of the solve time
EVENTS: dict[str, tuple[str, ...]] = {
    "assembly": ("SNESFunctionEval", "SNESJacobianEval"),
    "linear": ("PCSetUp", "KSPSolve"),
}


class EventClock:
    """Cumulative times of groups of PETSc events in this process (PETSc's default log).

    Args:
        events: part -> the PETSc events whose times it sums (default :data:`EVENTS`).
    """

    def __init__(self, events: dict[str, tuple[str, ...]] | None = None) -> None:
        PETSc.Log.begin()  # idempotent: the default log handler
        self._events = {
            part: [PETSc.Log.Event(name) for name in names]
            for part, names in (EVENTS if events is None else events).items()
        }

    def read(self) -> dict[str, float]:
        """Seconds spent so far in each part (local to this rank)."""
        return {
            part: sum(float(ev.getPerfInfo()["time"]) for ev in events)
            for part, events in self._events.items()
        }

    def counters(self) -> dict[str, dict[str, float]]:
        """PETSc's counters of each part's events, summed: count, time [s] and flops."""
        keys = ("count", "time", "flops")
        return {
            part: {k: sum(float(ev.getPerfInfo()[k]) for ev in events) for k in keys}
            for part, events in self._events.items()
        }


__all__ = ["EVENTS", "EventClock"]
