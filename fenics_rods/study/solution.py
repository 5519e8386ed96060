"""One grid point: a fresh solve, its cost, and the solution data its errors are measured on.

The run is ``fenics_rods.runner.run`` without output files; afterwards the solved model's own
cubic Hermite centreline is sampled (:mod:`fenics_rods.sampling`). Everything kept is plain
NumPy: records travel between MPI ranks and the models are freed after each run.
"""

from __future__ import annotations

import gc
import logging
import time
from dataclasses import dataclass, field

import numpy as np
from mpi4py import MPI

from fenics_rods.runner import run
from fenics_rods.sampling import GAUSS_POINTS, Samples, sample_centreline, stored_energy
from fenics_rods.study.grid import GridPoint
from fenics_rods.study.measure import EventClock, PeakMemory, split_times

log = logging.getLogger(__name__)


@dataclass
class RunRecord:
    """What one run of a study produced (picklable, no DOLFINx objects)."""

    index: int
    params: dict
    dofs: int
    converged: bool
    message: str
    newton_iterations: int
    times: dict[str, float]
    peak_memory_mb: float
    length: float
    analysis: str = "static"
    rank: int = 0
    tip: np.ndarray | None = None
    samples: Samples | None = None
    energy: float | None = None
    omega: list[float] | None = None
    kinds: list[str] | None = None
    trajectory: tuple[np.ndarray, np.ndarray] | None = None
    energy_drift: float | None = None
    notes: list[str] = field(default_factory=list)
    repeats: int = 1  # solves of this point; the fastest one's times are kept


def run_point(
    point: GridPoint,
    clock: EventClock,
    memory: PeakMemory,
    comm: MPI.Comm = MPI.COMM_SELF,
) -> RunRecord:
    """Solve one grid point afresh (new mesh, model and forms) and measure it.

    A run that raises is recorded as not converged with the error as its message, so one
    failed point neither stops the study nor leaves other MPI ranks waiting.
    """
    scene = point.scene
    gc.collect()  # free the previous run's PETSc objects before the memory baseline
    memory.reset()
    before = clock.read()
    t0 = time.perf_counter()
    try:
        result = run(scene, None, comm)
    except Exception as err:  # recorded, not raised: see the docstring
        log.warning("grid point %s failed: %s", point.params, err)
        total = time.perf_counter() - t0
        return RunRecord(
            point.index,
            point.params,
            0,
            False,
            f"{type(err).__name__}: {err}",
            0,
            {"jit": 0.0, "assembly": 0.0, "linear": 0.0, "other": total, "total": total},
            memory.peak_mb(),
            scene.rod.length,
            scene.analysis.type,
        )
    total = time.perf_counter() - t0
    after = clock.read()
    peak = memory.peak_mb()
    summary = result.summary
    jit = float(summary["wall_time_s"]["jit"])  # every compilation, the build's included
    model = result.model
    record = RunRecord(
        index=point.index,
        params=point.params,
        dofs=int(model.dofs),
        converged=bool(result.converged),
        message=str(summary.get("message", "")),
        newton_iterations=int(summary.get("newton_iterations", 0)),
        times=split_times(total, jit, before, after),
        peak_memory_mb=peak,
        length=float(model.rod.curve.length),
        analysis=scene.analysis.type,
        rank=MPI.COMM_WORLD.rank,
        tip=np.array(summary["tip"]["position"], dtype=float),
    )
    kind = scene.analysis.type
    if kind == "static":
        record.samples = sample_centreline(model)
        record.energy = stored_energy(model)
    elif kind == "modal" and "modes" in summary:
        record.omega = [np.nan if w is None else float(w) for w in summary["modes"]["omega"]]
        record.kinds = list(summary["modes"]["kind"])
    elif kind == "dynamic":
        rows = result.history
        record.trajectory = (
            np.array([row["t"] for row in rows]),
            np.array([[row["tip_x"], row["tip_y"], row["tip_z"]] for row in rows]),
        )
        record.energy_drift = float(summary["energy"]["max_relative_drift"])
    del result, model
    gc.collect()
    return record


__all__ = ["GAUSS_POINTS", "RunRecord", "Samples", "run_point", "sample_centreline"]
