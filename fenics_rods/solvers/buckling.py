"""Linear buckling: the critical load factors of a stress-free reference state.

Along the fundamental path u(lambda) from the reference u0, the tangent stiffness is
K(lambda) = K0 + lambda K1 + O(lambda^2), and linear buckling asks where K0 + lambda K1
becomes singular: K0 x = lambda (-K1) x. K1 = dK/dlambda at the reference is the derivative of
the tangent along the path's tangent line u0 + lambda w, w = du/dlambda: it holds the
geometric stiffness of the pre-buckling stress and every other dependence of the tangent on
the load factor (moving supports, follower loads). w solves K0 w = -dR/dlambda, R the static
solver's residual (with its lifting, so that w takes the supports' rates g'(0) in their rows;
dR/dlambda by a central difference, exact for dead loads), and K1 is the five-point difference

    K1 = [8 (K(t) - K(-t)) - (K(2t) - K(-2t))] / (12 t),   K(t) = K(u0 + t w, lambda = t),

of fourth order in t: no Newton solve enters, so the difference is free of the solver's
tolerances (the pre-buckling strain lambda P/EA is far below them). The step t moves the state
by STATE_STEP: t max|w| = STATE_STEP, positions measured in units of the rod's length and
slopes, twist and carriers as they are. The truncation is then of relative order
STATE_STEP^4, and the round-off of the differences grows like 1/STATE_STEP: each load factor
carries a bound of what round-off can do to it (:meth:`LinearBuckling._pencil`), which grows
like N^4, as a modal run's does.

It is defined for a pre-buckling state whose sections do not turn (w has no rotation:
ROTATION_FREE). Where they turn, the tangent in these absolute nodal coordinates changes with
the rotation itself, and the pencil's eigenvalues are spurious (docs/NOTES.md): such a scene
is refused, not answered, and the critical points on the path (fenics_rods.solvers.critical)
are the answer for it.

The pencil (K0, -K1) is solved by shift-and-invert about 0 (only K0, positive definite at a
supported stress-free state, is factorised): the eigenvalues nearest 0 are the critical load
factors nearest the reference; a negative one is that of the loads reversed. -K1 is
indefinite in general (a twisting moment buckles at +-lambda), so the pencil is solved as a
general one. Supports enter as identity rows of K0 and zero rows of K1 (infinite eigenvalues,
never found about 0).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numpy as np
from dolfinx import fem
from mpi4py import MPI
from petsc4py import PETSc

from fenics_rods.errors import ConvergenceError
from fenics_rods.solvers.critical import residual_rate
from fenics_rods.solvers.modal import eigenpairs, round_off_bounds
from fenics_rods.solvers.statics import StaticSolver

log = logging.getLogger(__name__)

#: a pre-buckling rate that turns sections by more than this times max|w| is not rotation
#: free (a straight column under axial loads: round-off, ~1e-16)
ROTATION_FREE = 1e-9
#: how far the difference steps move the state along w (module docstring): the truncation
#: falls like its fourth power, the round-off of the differences grows like its inverse
#: (measured on the clamped-clamped column, the highest wavenumber of the tests: the
#: truncation 3.2e-6 of lambda_1 at 3e-2, 4e-8 at 1e-2; at 1e-3 the round-off put 1.4e-8 on
#: it at 256 elements, and 2e-9 at 3e-3)
STATE_STEP = 3e-3
#: the sum of the five-point difference's |weights| over 12 (the round-off it takes from K)
DIFFERENCE_GAIN = 18.0 / 12.0


@dataclass
class Buckling:
    """Critical load factors (nearest the reference first) and their buckling modes."""

    load_factors: np.ndarray
    modes: list[fem.Function]
    #: the step t of the difference of the tangent (in load factor)
    step: float
    #: each load factor's round-off bound relative to itself (:meth:`LinearBuckling._pencil`)
    round_off: np.ndarray
    #: the pencil is symmetric (a conservative problem)
    symmetric: bool
    #: wall time of the path states, assemblies and eigensolves [s]
    solve_time: float


class LinearBuckling:
    """Linear buckling of the state in ``static.model.u`` (the reference, load factor 0).

    Args:
        static: a static solver of the model (its residual, Jacobian and load factor).
        count: how many critical load factors.
        petsc_options: eigensolver options under the prefix rods_modal_.
    """

    def __init__(self, static: StaticSolver, count: int, petsc_options: dict | None = None):
        self.static = static
        self.count = count
        self.options = petsc_options or {}

    def _tangent(self, load_factor: float) -> PETSc.Mat:
        """K at the model's current state and ``load_factor`` (supports: identity rows)."""
        model, problem = self.static.model, self.static.problem
        model.set_load_factor(load_factor)
        matrix = problem.J.create_matrix()
        problem.J.matrix(matrix, model.bcs, diag=1.0)
        matrix.assemble()
        return matrix

    def _rate(self, K0: PETSc.Mat, u0: PETSc.Vec) -> PETSc.Vec:
        """w = du/dlambda at the reference: K0 w = -dR/dlambda (module docstring)."""
        rate = residual_rate(self.static)
        rate.scale(-1.0)
        w = u0.duplicate()
        ksp = PETSc.KSP().create(K0.comm)
        ksp.setOperators(K0)
        ksp.setType("preonly")
        ksp.getPC().setType("lu")
        ksp.getPC().setFactorSolverType("mumps" if K0.comm.size > 1 else "petsc")
        ksp.solve(rate, w)
        reason = ksp.getConvergedReason()
        ksp.destroy()
        rate.destroy()
        if reason < 0:
            w.destroy()
            raise ConvergenceError(
                "linear buckling: the stiffness of the reference state could not be factorised "
                f"(reason {reason}); the supports must hold the unloaded rod"
            )
        return w

    def _derivative(self, K0: PETSc.Mat, w: PETSc.Vec, u0: PETSc.Vec, t: float) -> PETSc.Mat:
        """K1 by the five-point difference along u0 + s w (module docstring)."""
        u = self.static.model.u
        weights = {t: 8.0, -t: -8.0, 2 * t: -1.0, -2 * t: 1.0}
        K1 = K0.duplicate(copy=False)
        K1.zeroEntries()
        try:
            for s, weight in weights.items():
                u.x.petsc_vec.waxpy(s, w, u0)
                u.x.scatter_forward()
                Ks = self._tangent(s)
                K1.axpy(weight / (12 * t), Ks, PETSc.Mat.Structure.SAME_NONZERO_PATTERN)
                Ks.destroy()
        finally:
            u0.copy(u.x.petsc_vec)
            u.x.scatter_forward()
            self.static.model.set_load_factor(0.0)
        return K1

    def _pencil(
        self, K0: PETSc.Mat, w: PETSc.Vec, u0: PETSc.Vec, t: float
    ) -> tuple[np.ndarray, list[fem.Function], bool, np.ndarray]:
        """The load factors nearest 0 of K0 x = lambda (-K1) x, their modes, whether the
        pencil is symmetric, and the factors' round-off bounds.

        The bound of lambda relative to itself: eps |x|^T |K0| |x| / |x^T K1 x| times
        (1/|lambda| + DIFFERENCE_GAIN/t), the change that the round-off of K0's entries makes
        (as a modal run's, solvers.modal.round_off_bounds) and the round-off of the tangents
        that the difference divides by t (taken as K0's). It grows like N^4: measured on the
        clamped-clamped column (EA L^2/EI = 1e4) 2.7e-7, 4.2e-6 and 6.8e-5 at 256, 512 and
        1024 elements, 80-130 times the error of lambda_1 that round-off made there (2.1e-9,
        3.3e-8 and 8.1e-7, against a discretisation error of 1e-9 at 256 elements)."""
        K1 = self._derivative(K0, w, u0, t)
        K1.scale(-1.0)  # B = -K1: K0 x = lambda B x
        space = self.static.model.space
        symmetric = bool(
            K1.isSymmetric(1e-9 * max(K1.norm(PETSc.NormType.INFINITY), 1e-300))
            and K0.isSymmetric(1e-9 * K0.norm(PETSc.NormType.INFINITY))
        )
        try:
            values, modes = eigenpairs(
                K0,
                K1,
                space,
                self.count,
                self.options,
                target=0.0,
                symmetric=False,
                what="buckling modes",
            )
            order = np.argsort(np.abs(values))[: self.count]
            values, modes = values[order], [modes[i] for i in order]
            bounds = round_off_bounds(K0, K1, values, modes)
        finally:
            K1.destroy()
        return values, modes, symmetric, bounds * (1.0 + DIFFERENCE_GAIN * np.abs(values) / t)

    def _largest(self, w: PETSc.Vec) -> float:
        """max|w|, positions relative to the length (the step t is STATE_STEP over it)."""
        model = self.static.model
        lay = model.layout
        blocks = w.array_r.reshape(-1, lay.block_size)
        length = model.rod.curve.length
        local = max(
            float(np.max(np.abs(blocks[:, : lay.dim]), initial=0.0)) / length,
            float(np.max(np.abs(blocks[:, lay.dim :]), initial=0.0)),
        )
        largest = model.rod.comm.allreduce(local, op=MPI.MAX)
        if largest == 0.0:
            raise ConvergenceError(
                "linear buckling: the loads and support targets do not load the reference "
                "state (its rate du/dlambda is zero)"
            )
        return largest

    def _rotation_rate(self, w: PETSc.Vec, u0: PETSc.Vec) -> float:
        """The largest rate at which the pre-buckling state turns a section, d(angle)/dlambda
        [rad]: of the tangent r'/|r'| and, with a twist field or a section frame, about it."""
        model = self.static.model
        lay = model.layout
        rate = w.array_r.reshape(-1, lay.block_size)
        start = u0.array_r.reshape(-1, lay.block_size)
        slope, slope_rate = model.slopes_of(start), model.slopes_of(rate)
        length = np.linalg.norm(slope, axis=1)
        d = slope / length[:, None]
        normal = slope_rate - np.einsum("ni,ni->n", slope_rate, d)[:, None] * d
        turns = [np.linalg.norm(normal, axis=1) / length]
        if lay.with_psi:
            turns.append(np.abs(rate[:, lay.psi]))
        if lay.with_frame:
            a, a_rate = start[:, lay.a], rate[:, lay.a]
            turns.append(
                np.linalg.norm(a_rate - np.einsum("ni,ni->n", a_rate, a)[:, None] * a, axis=1)
            )
        local = max(float(np.max(t, initial=0.0)) for t in turns)
        return model.rod.comm.allreduce(local, op=MPI.MAX)

    def __call__(self) -> Buckling:
        """The critical load factors (module docstring); raises ConvergenceError when the
        reference's stiffness cannot be factorised or the eigensolve fails."""
        t0 = time.perf_counter()
        model = self.static.model
        model.set_load_factor(0.0)
        u0 = model.u.x.petsc_vec.copy()
        K0 = self._tangent(0.0)
        w = None
        try:
            w = self._rate(K0, u0)
            turn, largest = self._rotation_rate(w, u0), self._largest(w)
            if turn > ROTATION_FREE * largest:
                raise ConvergenceError(
                    "linear buckling is defined here for a pre-buckling state whose sections "
                    f"do not turn, but this one turns them by {turn:.3g} rad per unit load "
                    "factor (the tangent's derivative then holds that rotation, not only the "
                    'stress, and its critical loads are spurious): use analysis.type = "static" '
                    'with stability = "steps", which locates the critical load on the path '
                    "(summary.json: critical_points)"
                )
            step = STATE_STEP / largest
            values, modes, symmetric, bounds = self._pencil(K0, w, u0, step)
        finally:
            K0.destroy()
            u0.destroy()
            if w is not None:
                w.destroy()
        log.info("linear buckling: lambda_1 = %.10g (step %.3g)", values[0], step)
        return Buckling(values, modes, step, bounds, symmetric, time.perf_counter() - t0)


__all__ = ["ROTATION_FREE", "STATE_STEP", "Buckling", "LinearBuckling"]
