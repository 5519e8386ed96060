"""The data of a continuation: its settings, the states on the path and the outcome (the
solver is fenics_rods.solvers.continuation)."""

from __future__ import annotations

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


__all__ = ["PathPoint", "PathResult", "PathSettings"]
