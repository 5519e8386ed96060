"""The static solver's settings: its PETSc prefix and default options, and the limits its load
stepping keeps (each constant with the measurement behind it)."""

from __future__ import annotations

import numpy as np

PREFIX = "rods_statics_"


#: The largest turn of a prescribed section frame in one load step [rad]: the rotation of a
#: clamp's frame is a target modulo 2 pi, so Newton from the last state finds the nearest one;
#: at 45 degrees a step is far from that ambiguity (measured: 1 rad steps, 3-5 iterations).
MAX_FRAME_TURN = np.pi / 4

#: Pseudo-transient continuation (the ``regularisation`` of StaticSolver): its iteration cap.
PTC_MAX_IT = 200

#: ||J y - F||/||F|| of a load step's first Newton step above which its LU is taken to have
#: failed: the solve does not even reduce the linearised residual. The condition number of
#: this fourth-order problem grows like N^4; measured on a roll-up's first step from the
#: straight state: 1e-9 at 64 elements, 2e-3 at 4096, 0.68 at 16384 (which converges), 33 at
#: 1e5 (no load step converges, however small: halving it cannot help, and the advice to take
#: more load steps would be wrong).
LU_FAILED = 1.0


#: A load step's secant predictor is abandoned (for standing still) once a Newton iterate's
#: residual exceeds this multiple of the larger of the predictor's and standing still's.
#: Measured over the statics tests (12 files): 727 secant starts that converged never rose
#: above 3.65 times that; 80 that failed all ran to the 30-iteration cap (2400 iterations,
#: e.g. the mixed model's first secant from the straight state under a torque), 76 of them
#: having passed 10 times by their 3rd-9th iteration and 100 times by their 4th-10th.
SECANT_CEILING = 100.0


def default_options(comm_size: int) -> dict[str, str | int | float]:
    """SNES/KSP options of the static solver (overridable from a scene's [solver] table)."""
    return {
        "snes_type": "newtonls",
        "snes_linesearch_type": "basic",
        "snes_rtol": 1e-10,
        # no absolute test: a residual has the scene's units (docs/NOTES.md: a fixed atol
        # accepted an unsolved start); RoundOffFloor accepts a start at round-off
        "snes_atol": 0.0,
        # Newton's error after a step of relative size 1e-9 is ~1e-18 (quadratic convergence):
        # this step test ends the iteration at the round-off floor of the residual.
        "snes_stol": 1e-9,
        "snes_max_it": 30,
        "snes_divergence_tolerance": 1e30,
        "ksp_type": "preonly",
        "pc_type": "lu",
        # PETSc's own LU is the fastest on one rank (with RCM ordering: half the time of the
        # default nested dissection on this banded matrix); it is sequential, so MUMPS in
        # parallel.
        "pc_factor_mat_solver_type": "petsc" if comm_size == 1 else "mumps",
    } | (
        # PETSc's LU's zero-pivot test is absolute, the entries' size the scene's units': only
        # exact zeros are singular (MUMPS's threshold is relative already)
        {"pc_factor_mat_ordering_type": "rcm", "pc_factor_zeropivot": 0.0} if comm_size == 1 else {}
    )


__all__ = [
    "LU_FAILED",
    "MAX_FRAME_TURN",
    "PREFIX",
    "PTC_MAX_IT",
    "SECANT_CEILING",
    "default_options",
]
