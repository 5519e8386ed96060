"""Round-off in Newton's stopping tests: the one place that knows the residual's floor.

Three uses of one fact (the residual of a converged fourth-order problem cannot go below a
floor that grows with the mesh): :class:`RoundOffFloor` is what the static solver accepts a
load step at, bounded by 10 eps ||J|| max(1, ||u||) from the step's first Jacobian;
:class:`RoundOffTest` is the energy-conserving time step's test, which estimates the floor a
priori from the sizes of the terms summed in F (:func:`residual_round_off`) and asks for a
small Newton correction besides; :class:`FloorAwareTest`, generalised-alpha's, finds the floor
by stagnation.

The a-priori estimate, in detail: every entry F_i is a sum of terms (element contributions,
quadrature points) of sizes up to |J_ij| ||u||_inf, since the residual of these nearly
quadratic energies, and of the inertia M (u - u_0)/dt^2, is J u in size, each with a rounding
error of eps times its size; so ||F||_2 cannot be resolved below eps ||u||_inf ||(sum_j
|J_ij|)_i||_2. Not eps || |J| |u| ||_2: the entries of J cancel where the terms of F do not (a
straight rod's bending stiffness has no axial entries, while its axial residual sums bending
terms of size EI/h^3 |r|), and that estimate fell 45-fold as the released cantilever swung
through the straight state while the floor stayed. Measured on the released cantilever of
bench_dynamics (EA L^2/EI = 1e4, dt = T1/20), the floor Newton reaches is 0.012 to 0.044 of
the estimate at 16, 64, 256, 1024 and 4096 elements (3e-11 of 8.5e-10 at 16, 2e-3 of 9e-2 at
4096): the estimate follows the floor's growth, 128-fold per 4-fold refinement (EI/h^3 and the
sqrt(n) of the 2-norm), within a constant factor. The stagnation test's "a drop by 1e-4 from
the start" did not: at 4096 elements the floor, 3.9e-3, was 2e-3 of the first residual, and
Newton sat at it for 25 iterations per attempt (the energy step gave up at step 0).

The stagnation test, in detail:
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
1e-9).
"""

from __future__ import annotations

import logging
import math

import numpy as np
from mpi4py import MPI
from petsc4py import PETSc

log = logging.getLogger(__name__)

Reason = PETSc.SNES.ConvergedReason

#: Residual norm below which a converged state is accepted whatever the step's scale: the
#: round-off floor of this fourth-order problem reaches 1e-5 at 1024 elements.
FLOOR = 1e-5


def round_off_bound(comm: MPI.Comm, jacobian_norm: float, state: np.ndarray) -> float:
    """10 eps ||J||_inf max(1, ||u||_inf): a pessimistic bound on the round-off in F(u)
    (collective: ``state`` is this rank's part of u)."""
    scale = comm.allreduce(float(np.max(np.abs(state), initial=0.0)), op=MPI.MAX)
    return 10 * np.finfo(float).eps * jacobian_norm * max(1.0, scale)


class RoundOffFloor:
    """What the static solver knows of round-off: the floor a converged step cannot go below
    and whether a start state already solves the unloaded problem.

    A fourth-order problem's floor grows with the mesh (||J|| ~ EI/h^3; README,
    "Statics"), so a fixed absolute floor rejected converged fine-mesh states. The floor
    takes ||J|| of the step's first Jacobian (``jacobian_norm``, recorded by the solver's
    monitor) and u of the last accepted state, not of the final iterate, so that a blown-up
    iterate cannot raise its own floor; never below :data:`FLOOR`.
    """

    def __init__(self, comm: MPI.Comm) -> None:
        self.comm = comm
        #: ||J||_inf of the current step's first Jacobian (None: no Jacobian was needed)
        self.jacobian_norm: float | None = None
        #: the round-off residual of the start state (None: the start is not at round-off)
        self.noise: float | None = None

    def floor(self, start: np.ndarray) -> float:
        """The residual a state converged from ``start`` cannot be asked to go below."""
        if self.jacobian_norm is None:  # converged at the start: no Jacobian was needed
            return FLOOR
        return max(FLOOR, round_off_bound(self.comm, self.jacobian_norm, start))

    def measure_noise(self, fnorm: float, jacobian_norm: float, state: np.ndarray) -> None:
        """Record ``fnorm``, the residual of the start state at load factor 0, as pure
        round-off if it is within :func:`round_off_bound` (the start is the stress-free
        reference, an exact equilibrium without loads; J is assembled, never factorised)."""
        bound = round_off_bound(self.comm, jacobian_norm, state)
        self.noise = fnorm if math.isfinite(fnorm) and fnorm <= bound else None
        log.debug("round-off residual of the start: %.3e (bound %.3e)", fnorm, bound)

    def at_round_off(self, fnorm: float, loaded: bool) -> bool:
        """Whether u already solves F(u) = 0 to round-off: the load factor does nothing
        (``loaded`` false: no loads, no moving supports) and ||F(u)|| is within 10 times the
        round-off residual of the reference.

        Nothing is factorised: the unloaded reference of a rod whose stiffness is singular
        there (an unsupported rod, a pinned one) is accepted without a linear solve, whatever
        round-off its residual carries on this machine (SNES's absolute test compares it with
        a fixed 1e-12 instead, which one CPU passed and another did not). A load, however
        small, is never taken for round-off: residual norms mix stiff and soft directions (the
        round-off residual of a straight rod with EA = 1e8 exceeds a fifth of that of a
        transverse load of 1e-5 per length, whose deflection Newton finds to 1e-9).
        """
        if loaded:
            return False
        return self.noise is not None and math.isfinite(fnorm) and fnorm <= 10 * self.noise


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
        #: Newton steps to take before any test may stop (1: the start is known not to
        #: satisfy a constraint the first step enforces, e.g. a continuation's)
        self.min_it = 0
        #: an iterate's residual above this ends the solve as diverged (DIVERGED_DTOL): set
        #: where another start is there to fall back on (the static solver's secant)
        self.ceiling = math.inf
        #: the same relative to the start's residual (set at iteration 0): a ceiling of
        #: ``growth`` ||F_0|| (inf: none)
        self.growth = math.inf

    def start(self, fnorm: float) -> None:
        """Called at iteration 0 with the initial residual."""
        self.f0 = min(fnorm, self.reference)
        if math.isfinite(self.growth):
            self.ceiling = self.growth * fnorm

    def __call__(self, snes: PETSc.SNES, its: int, norms: tuple[float, float, float]) -> int:
        xnorm, gnorm, fnorm = norms
        rtol, atol, stol, max_it = snes.getTolerances()
        if not math.isfinite(fnorm):
            return Reason.DIVERGED_FUNCTION_NANORINF
        if its == 0:
            self.start(fnorm)
            stop = fnorm <= atol and self.min_it == 0
            return Reason.CONVERGED_FNORM_ABS if stop else Reason.ITERATING
        if fnorm > self.ceiling:
            return Reason.DIVERGED_DTOL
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


def residual_round_off(jacobian: PETSc.Mat, state: PETSc.Vec) -> float:
    """eps ||u||_inf || (sum_j |J_ij|)_i ||_2: the rounding error that assembling F(u) leaves
    in ||F||_2, each entry F_i being a sum of terms of sizes up to |J_ij| ||u||_inf (module
    docstring; collective)."""
    starts, _, values = jacobian.getValuesCSR()  # the local rows, whole
    counts = np.diff(starts)
    sums = np.bincount(np.repeat(np.arange(counts.size), counts), np.abs(values), counts.size)
    squares = jacobian.comm.tompi4py().allreduce(float(sums @ sums), op=MPI.SUM)
    scale = state.norm(PETSc.NormType.INFINITY)
    return np.finfo(float).eps * scale * math.sqrt(squares)


class RoundOffTest:
    """Callable for ``SNES.setConvergenceTest``: converged at an iterate whose residual is
    within the round-off of its own evaluation (``floor``, :func:`residual_round_off` of the
    solve's first Jacobian and start, recorded by :meth:`measure` from the Jacobian callback)
    and that a Newton correction of relative size at most ``stol`` led to (its norm recorded
    by :meth:`correction` from the line search's pre-check, before any damping); or by PETSc's
    absolute and relative residual tests. Diverged once ||F|| exceeds ``dtol`` times the first
    residual (``dtol``, ``stol`` and the rest are the SNES tolerances, read at each solve).

    Why both: the residual test alone cannot tell the smooth part of F, which does work on the
    motion and is Newton's error, from the round-off in the stiff directions, and the estimate
    is 20 to 80 times the floor (module docstring): measured at 4096 elements, an iterate at
    ||F|| = 7e-2, below a floor of 9e-2, still had a Newton correction of 4e-2, and accepted it
    changed the energy by 1e-6 (3e-6 of E0) in one step. The correction y_k estimates the
    error of x_k, and with Newton's quadratic convergence that of x_k - y_k is of order
    |y_k|^2: stol = 1e-9 puts it near 1e-16 relative (the statics' step test, for the same
    reason), while the corrections at the floor itself, J^-1 of round-off, are 1e-13 to 1e-12
    of ||u|| (1024, 4096 elements). The residual test, for its part, keeps a short step (a
    damped line search's, or one at a nearly singular Jacobian) with a large residual from
    passing for convergence.

    The floor is taken once per solve, at its start: an iterate that strays cannot raise its
    own floor. Without a pre-check (a SNES type without line search) the step taken stands for
    the correction. No residual that is not finite is accepted.
    """

    def __init__(self) -> None:
        self.floor: float | None = None
        self.f0 = math.inf
        #: norm of the Newton correction of the current iteration (the line search's
        #: direction; None: not recorded)
        self.last_correction: float | None = None

    def measure(self, jacobian: PETSc.Mat, state: PETSc.Vec) -> None:
        """Take the floor from the solve's first Jacobian (later calls do nothing)."""
        if self.floor is None:
            self.floor = residual_round_off(jacobian, state)
            log.debug("round-off floor of the residual: %.3e", self.floor)

    def correction(self, state: PETSc.Vec, direction: PETSc.Vec) -> None:
        """Record the Newton correction's norm (a line-search pre-check; changes nothing)."""
        self.last_correction = direction.norm()

    def __call__(self, snes: PETSc.SNES, its: int, norms: tuple[float, float, float]) -> int:
        xnorm, gnorm, fnorm = norms
        rtol, atol, stol, max_it = snes.getTolerances()
        correction, self.last_correction = self.last_correction, None
        if not math.isfinite(fnorm):
            return Reason.DIVERGED_FUNCTION_NANORINF
        if its == 0:
            self.floor, self.f0 = None, fnorm
            return Reason.CONVERGED_FNORM_ABS if fnorm <= atol else Reason.ITERATING
        if fnorm <= atol:
            return Reason.CONVERGED_FNORM_ABS
        at_floor = self.floor is not None and fnorm <= self.floor
        if at_floor and (gnorm if correction is None else correction) <= stol * xnorm:
            return Reason.CONVERGED_SNORM_RELATIVE
        if fnorm <= rtol * self.f0:
            return Reason.CONVERGED_FNORM_RELATIVE
        dtol = snes.getDivergenceTolerance()
        if dtol > 0 and fnorm > dtol * self.f0:
            return Reason.DIVERGED_DTOL
        if its >= max_it:
            return Reason.DIVERGED_MAX_IT
        return Reason.ITERATING
