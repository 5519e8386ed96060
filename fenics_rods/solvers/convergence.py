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


class FloorAwareTest:
    """Callable for ``SNES.setConvergenceTest``; reads the SNES tolerances at each solve."""

    def __init__(
        self, floor_rtol: float = 1e-4, floor_stol: float = 1e-9, patience: int = 3
    ) -> None:
        self.floor_rtol = floor_rtol
        self.floor_stol = floor_stol
        self.patience = patience
        self.stagnant = 0
        self.f0 = math.inf
        self.previous = math.inf

    def __call__(self, snes: PETSc.SNES, its: int, norms: tuple[float, float, float]) -> int:
        xnorm, gnorm, fnorm = norms
        rtol, atol, stol, max_it = snes.getTolerances()
        if not math.isfinite(fnorm):
            return Reason.DIVERGED_FUNCTION_NANORINF
        if its == 0:
            self.f0, self.previous, self.stagnant = fnorm, fnorm, 0
            return Reason.CONVERGED_FNORM_ABS if fnorm <= atol else Reason.ITERATING
        reason = Reason.ITERATING
        floor = fnorm <= self.floor_rtol * self.f0 and fnorm > 0.5 * self.previous
        self.stagnant = self.stagnant + 1 if floor else 0
        if fnorm <= atol:
            reason = Reason.CONVERGED_FNORM_ABS
        elif fnorm <= rtol * self.f0:
            reason = Reason.CONVERGED_FNORM_RELATIVE
        elif gnorm <= stol * xnorm:
            reason = Reason.CONVERGED_SNORM_RELATIVE
        elif floor and (gnorm <= self.floor_stol * xnorm or self.stagnant >= self.patience):
            reason = Reason.CONVERGED_SNORM_RELATIVE
        elif its >= max_it:
            reason = Reason.DIVERGED_MAX_IT
        self.previous = fnorm
        return reason
