"""One grid point: a fresh solve, its cost, and the solution data its errors are measured on.

The run is ``fenics_rods.runner.run`` without output files; afterwards the solved model's own
cubic Hermite centreline (``model.line.r``, UFL) is evaluated at Gauss points of every cell
(and at the vertices, with its slope ``r'``), so the errors see the interpolant between the
nodes, not only the nodal values. Everything kept is plain NumPy: records travel between MPI
ranks and the models are freed after each run.
"""

from __future__ import annotations

import gc
import logging
import time
from dataclasses import dataclass, field

import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI

from fenics_rods.runner import run
from fenics_rods.study.grid import GridPoint
from fenics_rods.study.measure import EventClock, PeakMemory, split_times

log = logging.getLogger(__name__)

#: Gauss points per cell of the centreline errors (the vertices are added for the max norm)
GAUSS_POINTS = 6


@dataclass
class Samples:
    """The discrete centreline at points of every cell.

    Attributes:
        S: reference arc length at the points, shape (n,).
        r: the Hermite interpolant r_h(S) there, shape (n, 3).
        weights: quadrature weights of the integral over S (0 at the vertices), shape (n,).
        nodes: arc length, position and slope r' at the vertices, shapes (m,), (m, 3), (m, 3),
            sorted by S (they define the interpolant exactly: a cubic Hermite spline in S).
    """

    S: np.ndarray
    r: np.ndarray
    weights: np.ndarray
    nodes: tuple[np.ndarray, np.ndarray, np.ndarray]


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
    jit = result.build_time + float(summary["wall_time_s"]["jit"])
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


def sample_centreline(model, gauss_points: int = GAUSS_POINTS) -> Samples:
    """r_h, r_h' and S at the vertices and Gauss points of every owned cell (all ranks' cells
    on every rank)."""
    mesh = model.rod.mesh
    xg, wg = np.polynomial.legendre.leggauss(gauss_points)
    points = np.concatenate([[0.0, 1.0], 0.5 * (xg + 1.0)])[:, None]
    weights = np.concatenate([[0.0, 0.0], 0.5 * wg])
    line = model.line
    # S per cell as the interpolant sees it (a DG1 field where the rod mesh has one)
    arclength = getattr(model.rod, "cell_arclength", model.rod.arclength)
    values = ufl.as_vector(
        [line.r[i] for i in range(3)] + [line.r_s[i] for i in range(3)] + [arclength]
    )
    expression = fem.Expression(values, points, jit_options=getattr(model, "jit_options", None))
    cells = np.arange(mesh.topology.index_map(mesh.topology.dim).size_local, dtype=np.int32)
    local = np.asarray(expression.eval(mesh, cells)).reshape(cells.size, points.shape[0], 7)
    data = np.concatenate(mesh.comm.allgather(local), axis=0)
    S = data[:, :, 6]
    h = np.abs(S[:, 1] - S[:, 0])
    nodes_S = np.concatenate([S[:, 0], S[:, 1]])
    nodes_r = np.concatenate([data[:, 0, :3], data[:, 1, :3]])
    nodes_rs = np.concatenate([data[:, 0, 3:6], data[:, 1, 3:6]])
    unique, first = np.unique(nodes_S, return_index=True)
    return Samples(
        S=S.ravel(),
        r=data[:, :, :3].reshape(-1, 3),
        weights=(h[:, None] * weights[None, :]).ravel(),
        nodes=(unique, nodes_r[first], nodes_rs[first]),
    )


def stored_energy(model) -> float:
    """The model's stored energy at its state (its own quadrature rules)."""
    form = fem.form(model.energy, jit_options=getattr(model, "jit_options", None))
    return float(model.rod.comm.allreduce(fem.assemble_scalar(form), op=MPI.SUM))


__all__ = ["GAUSS_POINTS", "RunRecord", "Samples", "run_point", "sample_centreline"]
