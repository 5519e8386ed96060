"""A Newton stopping test that knows the residual's round-off floor.

The residual of this fourth-order problem cannot fall below a floor that grows with the
element count and the axial stiffness (measured: 1e-9 at 64 cells, 1e-5 at 1024 on the
elastica), so PETSc's relative residual test may never be met. Besides PETSc's tests (absolute
and relative residual, relative step), this test accepts an iterate whose residual has fallen
by ``floor_rtol`` from the start of the solve and then stopped decreasing (by less than half in
one Newton step) either with a step already small (``floor_stol`` relative to the solution)
or for ``patience`` iterations in a row: Newton converges quadratically until round-off, so
such stagnation after such a drop is the floor, not a slow phase of the iteration. It never
accepts a residual that is not finite. Defaults: a drop of 1e-4 (measured floor: 1.6e-5 of a
unit initial residual at 1024 elements, EA L^2/EI = 1e4), steps below 1e-9 of the solution
norm, 3 stagnating iterations (at 1024 elements the backtracking steps at the floor stay above
1e-9, and the energy step gave up there).
"""

from __future__ import annotations

import math

from petsc4py import PETSc

Reason = PETSc.SNES.ConvergedReason


class ReferenceResidualTest:
    """PETSc's default tests (absolute and relative residual, relative step, iteration cap),
    with the relative residual test taken against min(||F_0||, ``reference``).

    A predictor far from the solution has a huge ||F_0||, and a drop by rtol from it is no
    accuracy at all (measured: a ring turned about its tangent by pi/4 per step, secant
    predictor ||F_0|| = 5e5 against 9 for standing still, accepted at ||F|| = 1.5e-8 with a
    displacement error of 2e-8). The static solver sets ``reference`` to the residual of
    standing still, the scale of the step's own loads.
    """

    def __init__(self) -> None:
        self.reference = math.inf
        self.f0 = math.inf

    def start(self, fnorm: float) -> None:
        """Called at iteration 0 with the initial residual."""
        self.f0 = min(fnorm, self.reference)

    def __call__(self, snes: PETSc.SNES, its: int, norms: tuple[float, float, float]) -> int:
        xnorm, gnorm, fnorm = norms
        rtol, atol, stol, max_it = snes.getTolerances()
        if not math.isfinite(fnorm):
            return Reason.DIVERGED_FUNCTION_NANORINF
        if its == 0:
            self.start(fnorm)
            return Reason.CONVERGED_FNORM_ABS if fnorm <= atol else Reason.ITERATING
        reason = self.extra(its, xnorm, gnorm, fnorm)
        if fnorm <= atol:
            return Reason.CONVERGED_FNORM_ABS
        if fnorm <= rtol * self.f0:
            return Reason.CONVERGED_FNORM_RELATIVE
        if gnorm <= stol * xnorm:
            return Reason.CONVERGED_SNORM_RELATIVE
        if reason != Reason.ITERATING:
            return reason
        if its >= max_it:
            return Reason.DIVERGED_MAX_IT
        return Reason.ITERATING

    def extra(self, its: int, xnorm: float, gnorm: float, fnorm: float) -> int:
        """A further test of a subclass (ITERATING: none)."""
        return Reason.ITERATING


class FloorAwareTest(ReferenceResidualTest):
    """Callable for ``SNES.setConvergenceTest``: the tests of :class:`ReferenceResidualTest`
    and the round-off floor's stagnation (module docstring); reads the SNES tolerances at
    each solve."""

    def __init__(
        self, floor_rtol: float = 1e-4, floor_stol: float = 1e-9, patience: int = 3
    ) -> None:
        super().__init__()
        self.floor_rtol = floor_rtol
        self.floor_stol = floor_stol
        self.patience = patience
        self.stagnant = 0
        self.previous = math.inf

    def start(self, fnorm: float) -> None:
        super().start(fnorm)
        self.f0 = fnorm  # the floor is measured from the start of the solve
        self.previous, self.stagnant = fnorm, 0

    def extra(self, its: int, xnorm: float, gnorm: float, fnorm: float) -> int:
        floor = fnorm <= self.floor_rtol * self.f0 and fnorm > 0.5 * self.previous
        self.stagnant = self.stagnant + 1 if floor else 0
        self.previous = fnorm
        if floor and (gnorm <= self.floor_stol * xnorm or self.stagnant >= self.patience):
            return Reason.CONVERGED_SNORM_RELATIVE
        return Reason.ITERATING
