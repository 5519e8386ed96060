"""The data of a continuation: its settings, the states on the path, what carries from one
step to the next (and into a checkpoint) and the outcome (the solver is
fenics_rods.solvers.continuation)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from fenics_rods.solvers.critical import CriticalPoint
from fenics_rods.solvers.stability import Stability


@dataclass(frozen=True)
class PathSettings:
    """The [analysis] keys of a continuation (fenics_rods.scene.schema.Continuation)."""

    lambda_max: float
    lambda_min: float
    max_steps: int
    ds: float
    ds_min: float
    ds_max: float
    #: "primary", or "bifurcated": switch at the first bifurcation onto its branch
    branch: str = "primary"
    #: +1 or -1: which side of the bifurcated branch (the critical mode's sign convention)
    direction: int = 1


@dataclass
class PathPoint:
    """One state on the path."""

    load_factor: float
    arclength: float
    iterations: int
    state: np.ndarray
    stability: Stability | None
    observed: dict = field(default_factory=dict)
    #: "start", "regular", "critical" (a located critical point), "switch" (the first state
    #: on a bifurcated branch)
    kind: str = "regular"


@dataclass
class PathResult:
    """The outcome of a continuation."""

    converged: bool
    points: list[PathPoint]
    critical: list[CriticalPoint]
    newton_iterations: int
    rejected_steps: int
    solve_time: float
    #: why the path ended: "lambda_max", "lambda_min", "max_steps", "ds_min", "stopped"
    end: str
    message: str = ""
    #: branch switching: None (not asked for), True (switched), False (no bifurcation met)
    switched: bool | None = None


@dataclass
class PathProgress:
    """Everything a continuation carries from one accepted step to the next: a path resumed
    from it takes the same steps as the uninterrupted one (the predictor's tangent, the
    adaptive step size and the corrector's neutral directions are the inputs of the next
    step; the rest is the record so far).

    Only the last point keeps its state (the base of the next step); the points before it
    are the record (path.csv).
    """

    points: list[PathPoint]
    critical: list[CriticalPoint]
    #: the unit predictor (t_u full local array, t_lambda) of the next step
    t_u: np.ndarray
    t_lam: float
    #: the next step's arclength
    ds: float
    #: accepted and rejected steps so far
    steps: int = 0
    rejected: int = 0
    #: branch switching: None (not asked for), True (switched), False (not yet)
    switched: bool | None = None
    #: set where the path has reached its end (lambda_max, lambda_min) at its last point
    end: str | None = None
    message: str = ""
    #: the corrector's Newton iterations so far
    newton_iterations: int = 0
    #: the neutral directions whose phase the corrector holds (owned entries)
    null: list[np.ndarray] = field(default_factory=list)
    #: the stability check's neutral threshold (from the eigenvalues at the start)
    neutral: float = 0.0

    def save(self) -> tuple[dict[str, np.ndarray], list[dict], dict]:
        """(this rank's arrays, the points' records, the rest): arrays and JSON data that
        :meth:`load` turns back into this progress exactly (floats keep every bit in JSON)."""
        arrays = {"u": self.points[-1].state, "t_u": self.t_u}
        arrays |= {f"null{k}": n for k, n in enumerate(self.null)}
        arrays |= {f"mode{k}": cp.mode for k, cp in enumerate(self.critical) if cp.mode is not None}
        points = [_point_record(p) for p in self.points]
        critical = [dataclasses.asdict(cp) | {"mode": cp.mode is not None} for cp in self.critical]
        scalars = {k: getattr(self, k) for k in _SCALARS}
        return arrays, points, scalars | {"critical": critical, "null": len(self.null)}

    @classmethod
    def load(cls, arrays: dict[str, np.ndarray], points: list[dict], rest: dict) -> PathProgress:
        """The progress :meth:`save` wrote (``arrays`` this rank's)."""
        path = [_point_from(p) for p in points]
        path[-1].state = np.array(arrays["u"])
        critical = []
        for k, record in enumerate(rest["critical"]):
            mode = np.array(arrays[f"mode{k}"]) if record["mode"] else None
            critical.append(CriticalPoint(**(record | {"mode": mode})))
        null = [np.array(arrays[f"null{k}"]) for k in range(rest["null"])]
        scalars = {k: rest[k] for k in _SCALARS}
        return cls(path, critical, np.array(arrays["t_u"]), null=null, **scalars)


_SCALARS = (
    "t_lam",
    "ds",
    "steps",
    "rejected",
    "switched",
    "end",
    "message",
    "newton_iterations",
    "neutral",
)


def _point_record(point: PathPoint) -> dict:
    out = {k: getattr(point, k) for k in ("load_factor", "arclength", "iterations", "kind")}
    stab = None if point.stability is None else dataclasses.asdict(point.stability)
    return out | {"stability": stab, "observed": point.observed}


def _point_from(record: dict) -> PathPoint:
    stab = None if record["stability"] is None else Stability(**record["stability"])
    return PathPoint(
        record["load_factor"],
        record["arclength"],
        record["iterations"],
        np.empty(0),  # not kept: only the last point's state is the next step's input
        stab,
        record["observed"],
        record["kind"],
    )


__all__ = ["PathPoint", "PathProgress", "PathResult", "PathSettings"]
