"""Nonlinear statics: PETSc SNES Newton over load steps, with automatic step cutting.

The solver sees only the :class:`~fenics_rods.models.contract.StaticModel` contract.

Defaults chosen by measurement (docs/NOTES.md): full Newton steps (``basic`` line search:
the others stalled on the first step's axial residual), convergence also on a small Newton
step (the residual's round-off floor grows with the mesh), and PETSc's divergence test lifted.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable

import numpy as np
import ufl
from dolfinx import default_scalar_type, fem
from mpi4py.MPI import MAX
from petsc4py import PETSc

from fenics_rods.models.contract import StaticModel
from fenics_rods.solvers.assembly import FormSum, SummedProblem
from fenics_rods.solvers.convergence import ReferenceResidualTest, RoundOffFloor
from fenics_rods.solvers.polar import PolarTangent
from fenics_rods.solvers.records import StaticResult, StepRecord
from fenics_rods.solvers.static_options import (
    LU_FAILED,
    MAX_FRAME_TURN,
    PREFIX,
    PTC_MAX_IT,
    SECANT_CEILING,
    default_options,
)

log = logging.getLogger(__name__)

_REASONS = {v: k for k, v in vars(PETSc.SNES.ConvergedReason).items() if isinstance(v, int)}


class StaticSolver:
    """Load-stepping Newton solver for a :class:`StaticModel`.

    Args:
        model: the discretised model.
        petsc_options: options under the prefix ``rods_statics_``; they override the defaults.
        regularisation: (M, c1): a metric form M (symmetric, positive on the rigid motions the
            supports leave free) and a factor c1: Newton then solves (K + c M) du = -F,
            pseudo-transient continuation (Kelley & Keyes 1998; 4C's PTC), with c = c1 ||F_k||
            (switched evolution relaxation): large while the residual is large, so that a
            stiffness that is singular at the start (a pinned rod before its weight holds it)
            is regular, and vanishing with the residual, so that the last iterations are
            Newton's and the state accepted is the true equilibrium (F is never changed).
    """

    def __init__(
        self,
        model: StaticModel,
        petsc_options: dict | None = None,
        regularisation: tuple[ufl.Form, float] | None = None,
    ) -> None:
        self.model = model
        comm = model.u.function_space.mesh.comm
        options = default_options(comm.size)
        if regularisation is not None:
            options["snes_max_it"] = PTC_MAX_IT
        options.update(getattr(model, "solver_defaults", {}))
        options.update(petsc_options or {})
        self.options = options
        self._ptc = None
        jacobians = list(model.jacobian_forms)
        if regularisation is not None:
            domain = model.u.function_space.mesh
            self._ptc = fem.Constant(domain, default_scalar_type(0.0))
            metric, self._ptc_factor = regularisation
            jacobians.append(self._ptc * metric)
        t0 = time.perf_counter()
        jit = model.jit_options
        self.problem = SummedProblem(
            FormSum(model.residual_forms, jit),
            FormSum(jacobians, jit),
            model.u,
            model.bcs,
            PREFIX,
            options,
        )
        check = getattr(model, "state_check", None)
        if check is not None:  # compiles its forms now: JIT time, not solve time
            check()
        self.jit_time = time.perf_counter() - t0
        self.snes = self.problem.solver
        blocks = getattr(model, "polar_blocks", lambda: None)()
        if blocks is not None:  # slopes in polar coordinates (fenics_rods.solvers.polar)
            self.problem.tangent_correction = PolarTangent(blocks)
            self.problem.aside = tuple(getattr(model, "polar_aside", ()))
        self._correct = getattr(model, "correct_step", None)  # e.g. the mixed model's gauge
        #: ||J y - F|| / ||F|| of the first Newton step of the last solve (the LU's accuracy)
        self.linear_residual = 0.0
        self.snes.setLineSearchPreCheck(self.precheck)
        self.test = ReferenceResidualTest()
        self.snes.setConvergenceTest(self.test)
        self.snes.setConvergenceHistory(length=1000, reset=True)
        self._updates: list[float] = []
        self._history: list[float] = []
        self.floor = RoundOffFloor(comm)
        self.snes.setMonitor(self._monitor)
        self._work = None

    def precheck(self, x: PETSc.Vec, y: PETSc.Vec) -> bool:
        """Before each Newton update x - y: measure, at the first, how well the LU solved
        J y = F (one product: ||J y - F||/||F||, :data:`LU_FAILED`), then let the model change
        the step (``correct_step``: an equivalent iterate)."""
        if self.snes.getIterationNumber() == 0:
            f = self.snes.getFunction()[0]
            r = f.duplicate()
            self.problem.A.mult(y, r)
            r.axpy(-1.0, f)
            fnorm = f.norm()
            self.linear_residual = r.norm() / fnorm if fnorm > 0 else 0.0
            r.destroy()
        changed = False
        if self._correct is not None:
            changed = bool(self._correct(x, y))
        return changed

    def _monitor(self, snes, its: int, fnorm: float) -> None:
        """Record ||du|| of each Newton update and, after the first, ||J||_inf of the step's
        first Jacobian (collective: called on every rank)."""
        if self._ptc is not None:  # switched evolution relaxation
            self._ptc.value = self._ptc_factor * fnorm
        if its == 0:
            self._updates = []
            self.floor.jacobian_norm = None
            return
        self._updates.append(float(snes.getSolutionUpdate().norm()))
        if its == 1:
            jac = snes.getJacobian()[0]
            self.floor.jacobian_norm = float(jac.norm(PETSc.NormType.INFINITY))

    def _residual_norm(self) -> float:
        """||F(u)|| at the current state and load factor (prescribed rows: u - g)."""
        vec = self.model.u.x.petsc_vec
        if self._work is None:
            self._work = vec.duplicate()
        self.snes.computeFunction(vec, self._work)
        return float(self._work.norm())

    def _measure_noise(self) -> None:
        """The residual of the start state at load factor 0, kept if it is round-off
        (:meth:`RoundOffFloor.measure_noise`); only where the load factor does nothing, the
        one use of it (RoundOffFloor.at_round_off): a loaded solve skips this Jacobian."""
        self.floor.noise = None
        if getattr(self.model, "loaded", True):
            return
        self.model.set_load_factor(0.0)
        fnorm = self._residual_norm()
        self.snes.computeJacobian(self.model.u.x.petsc_vec, self.problem.A)
        norm = self.problem.A.norm(PETSc.NormType.INFINITY)
        self.floor.measure_noise(fnorm, norm, self.model.u.x.array)

    def _solve_at(
        self, load_factor: float, start: np.ndarray, lift: bool = False, guard: bool = False
    ) -> tuple[bool, int, float, str]:
        """Newton at ``load_factor`` from the predicted iterate in u; ``start`` is the last
        converged state. ``guard``: the start is an extrapolation with another start to fall
        back on; Newton stops as diverged once its residual exceeds SECANT_CEILING times the
        larger of the start's and standing still's.

        PETSc's relative tests alone accepted garbage: a step test ||du|| < stol ||u|| once u
        itself had blown up, and a residual drop by 1e-10 from a predictor residual of 1e34
        (measured: clamp turned by 1.5 rad in one load step, "converged" with ||F|| = 1e9 and
        1e24). So a state is accepted only if its residual is also below 1e-2 of the residual
        of standing still, ||F(u_start)|| at the new load factor, or below the absolute
        round-off floor (:class:`RoundOffFloor`; a tiny load step ends there: 5e-7 measured
        at EA L^2/EI = 1e8); and Newton starts from u_start when the predictor is not finite.
        """
        model = self.model
        u = model.u
        model.set_load_factor(load_factor)
        predicted = u.x.array.copy()
        u.x.array[:] = start
        for bc in model.bcs:  # the residual of standing still, at the prescribed values
            bc.set(u.x.array)
        u.x.scatter_forward()
        still = self._residual_norm()
        if lift:
            # Newton starts from the last state with the prescribed values not yet applied, so
            # that its first step (the lifting of the moved supports) is the tangent
            # predictor, computed at the last equilibrium; applying them first puts a
            # support's whole increment into its neighbouring cell (measured: a mixed-model
            # clamp turned by 0.5 rad about the axis in one step from rest diverged that way,
            # while a four-field clamp moved and turned in 3D converged only that way)
            u.x.array[:] = start
            u.x.scatter_forward()
            predicted_norm = self._residual_norm()
        else:
            u.x.array[:] = predicted
            for bc in model.bcs:
                bc.set(u.x.array)
            u.x.scatter_forward()
            predicted_norm = self._residual_norm()
        if not np.isfinite(predicted_norm):
            u.x.array[:] = start
            u.x.scatter_forward()
            predicted_norm = self._residual_norm()
        if self.floor.at_round_off(predicted_norm, bool(getattr(model, "loaded", True))):
            return self._accept_without_newton(predicted_norm)
        self.test.reference = still
        self.test.ceiling = SECANT_CEILING * max(predicted_norm, still) if guard else math.inf
        self.problem.solve()
        reason = self.snes.getConvergedReason()
        its = self.snes.getIterationNumber()
        self._history = [float(r) for r in self.snes.getConvergenceHistory()[0][: its + 1]]
        fnorm = float(self.snes.getFunctionNorm())
        finite = np.isfinite(fnorm) and bool(np.all(np.isfinite(u.x.array)))
        small = fnorm <= max(1e-2 * still, self.floor.floor(start))
        ok = reason > 0 and finite and small
        label = _REASONS.get(reason, str(reason))
        if reason > 0 and finite and not small:
            label = f"{label}, but ||F|| = {fnorm:.2e} is not small (standing still: {still:.2e})"
        check = getattr(model, "state_check", None)
        if ok and check is not None:
            refused = check()
            if refused is not None:
                ok, label = False, f"{label}, but {refused}"
        return bool(ok), its, fnorm, label

    def _supports_move(self, load_factor: float, start: np.ndarray) -> bool:
        """Whether the supports' values at ``load_factor`` differ from ``start`` (else lifted
        and applied starts are one: a roll-up's first step at 1024 elements diverged twice
        through the same 30 iterations). Collective; leaves the model at ``load_factor``."""
        self.model.set_load_factor(load_factor)
        moved = start.copy()
        for bc in self.model.bcs:
            bc.set(moved)
        return bool(self.model.rod.comm.allreduce(int(not np.array_equal(moved, start)), op=MAX))

    def _accept_without_newton(self, fnorm: float) -> tuple[bool, int, float, str]:
        """The state is an equilibrium to round-off: accepted with 0 Newton iterations (if it
        passes the model's state check)."""
        self._updates = []
        self._history = [fnorm]
        label = "CONVERGED_ROUND_OFF (the start is an equilibrium to round-off)"
        check = getattr(self.model, "state_check", None)
        refused = check() if check is not None else None
        if refused is not None:
            return False, 0, fnorm, f"{label}, but {refused}"
        return True, 0, fnorm, label

    def move_to(self, load_factor: float, start: np.ndarray) -> tuple[bool, int, str]:
        """Newton at ``load_factor`` from the converged state ``start`` in one step, without
        cutting (a short move along a solved path: locating a critical point); the start is
        the model's accepted state. Returns (converged, iterations, reason)."""
        u = self.model.u
        u.x.array[:] = start
        u.x.scatter_forward()
        accept = getattr(self.model, "accept_state", None)
        if accept is not None:
            accept()
        ok, its, _, reason = self._solve_at(load_factor, start)
        return ok, its, reason

    def solve(
        self,
        load_steps: int,
        max_step_cuts: int = 10,
        observe: Callable[[], dict] | None = None,
        on_step: Callable[[StepRecord], bool | None] | None = None,
    ) -> StaticResult:
        """Follow the load factor from 0 to 1 in ``load_steps`` equal steps.

        Each step starts from the secant predictor u_k + (dlam_new/dlam_old)(u_k - u_{k-1}).
        A step that does not converge is halved (at most ``max_step_cuts`` times in a row, and
        never below 2^-max_step_cuts of the nominal step) from the last converged state, and
        the step grows back (doubling, up to the nominal 1/load_steps) after steps that
        converge easily. Only converged states are recorded.
        ``on_step`` sees each accepted step; when it returns True the path ends there (not
        converged: a stop asked for from outside, fenics_rods.stop).
        """
        u = self.model.u
        steps: list[StepRecord] = []
        total_its, rejected, cuts = 0, 0, 0
        nominal = 1.0 / load_steps
        rate = float(getattr(self.model, "frame_turn_rate", 0.0))
        note = ""
        if rate * nominal > MAX_FRAME_TURN:
            needed = int(np.ceil(rate / MAX_FRAME_TURN))
            nominal = 1.0 / needed
            note = (
                f"the prescribed end rotations turn a section frame by up to {rate:.4g} rad: "
                f"taken in {needed} load steps of at most {np.degrees(MAX_FRAME_TURN):.0f} "
                f"degrees instead of {load_steps}"
            )
            log.info(note)
        lam, dlam = 0.0, nominal
        previous: tuple[float, np.ndarray] | None = None
        accept = getattr(self.model, "accept_state", None)
        if accept is not None:  # the start is the first accepted state
            accept()
        t0 = time.perf_counter()  # the start's round-off is part of the solve
        self._measure_noise()
        message = ""
        while lam < 1.0 - 1e-14:
            target = min(1.0, lam + dlam)
            saved = u.x.array.copy()
            if previous is not None and previous[0] != lam:
                lam_prev, u_prev = previous
                u.x.array[:] += (target - lam) / (lam - lam_prev) * (saved - u_prev)
            # the secant predictor is usually the better start even where its residual is
            # larger (measured on the roll-up: ||F|| 3600x that of standing still, yet 5 Newton
            # iterations instead of 9); standing still follows, with the moved supports first
            # applied or lifted (the model's preference first, the other as the last attempt)
            lift_first = bool(getattr(self.model, "lift_supports", False))
            attempts = [lift_first, not lift_first]
            if not self._supports_move(target, saved):  # one start, not two identical ones
                attempts = [False]
            if previous is not None:
                attempts.insert(0, None)
            for attempt in attempts:
                u.x.array[:] = saved if attempt is not None else u.x.array
                guard = attempt is None  # the secant, with standing still to fall back on
                ok, its, fnorm, reason = self._solve_at(target, saved, bool(attempt), guard)
                total_its += its
                if ok:
                    break
            if ok:
                previous = (lam, saved)
                lam, cuts = target, 0
                if its <= 6:
                    dlam = min(nominal, 2.0 * dlam)
                history, updates = list(self._history), list(self._updates)
                extra = observe() if observe else {}
                rec = StepRecord(target, its, fnorm, reason, extra, history, updates)
                steps.append(rec)
                if accept is not None:
                    accept()
                log.info("load factor %.6g: %d Newton iterations (%s)", target, its, reason)
                if on_step is not None and on_step(rec):  # True: stop here, asked from outside
                    message = f"stopped on request after load factor {target:.6g}"
                    break
                continue
            rejected += 1
            u.x.array[:] = saved
            u.x.scatter_forward()
            self.model.set_load_factor(lam)
            if self.linear_residual > LU_FAILED:
                message = (
                    f"Newton did not converge at load factor {target:.6g} ({reason}): the LU "
                    "solve of the tangent is not accurate in double precision (it left "
                    f"||J du + F|| = {self.linear_residual:.2g} ||F||): the stiffness of this "
                    "fourth-order problem has a condition number growing like the fourth "
                    "power of the element count. Use fewer rod.elements (the elastica "
                    "converges at 16384)."
                )
                log.warning(message)
                break
            # a path whose steps only converge once cut many times in all (not in a row: each
            # success resets the count, and hard steps do not grow back) crawls: measured, the
            # elastica P L^2/EI = 10 on one element went on for over ten minutes in steps of
            # 2^-15, so the step is not cut below 2^-max_step_cuts of the nominal one either
            smallest = dlam <= nominal * 0.5**max_step_cuts
            if cuts >= max_step_cuts or smallest:
                advice = (
                    "Use more rod.elements."
                    if "does not resolve" in reason
                    else "Use more analysis.load_steps, or check the scene for an instability: "
                    "past a limit point the load cannot rise (analysis.type = "
                    '"continuation" follows the path through it).'
                )
                shrunk = (
                    f" (the step down to 2^-{max_step_cuts} of the nominal)" if smallest else ""
                )
                message = (
                    f"Newton did not converge at load factor {target:.6g} ({reason}) after "
                    f"{cuts} step cuts{shrunk}; last converged load factor {lam:.6g}. {advice}"
                )
                log.warning(message)
                break
            cuts += 1
            dlam *= 0.5
            log.info("load factor %.6g did not converge (%s): halving the step", target, reason)
        solve_time = time.perf_counter() - t0
        converged = lam >= 1.0 - 1e-14
        return StaticResult(
            converged, steps, total_its, rejected, self.jit_time, solve_time, message, note
        )

    def destroy(self) -> None:
        """Release the PETSc objects (collective: call on every rank)."""
        if self._work is not None:
            self._work.destroy()
        self.problem.destroy()


__all__ = ["StaticResult", "StaticSolver", "StepRecord", "default_options"]
