"""Pseudo-arclength continuation: equilibrium paths (u, lambda) through limit points and onto
bifurcated branches, on the static solver's SNES.

The path is R(u, lambda) = 0, R the static solver's residual (lambda scales every load and
moves every prescribed support; prescribed rows hold u - g(lambda)). Its arclength is
measured in the metric of the centreline,

    ||(v, mu)||^2 = v.M v / L^3 + mu^2,   M = int Dr[v].Dr[w] dS   (the stability metric),

so that a step ds moves the centreline by about ds L (root mean square) or the load factor by
ds. Step k -> k+1 predicts along the unit secant t = (t_u, t_lambda) of the last step (the
tangent K w = -R_lambda, t ~ (w, 1), at the start) and corrects by Newton on

    R(u, lambda) = 0,   N = t_u.M(u - u_k)/L^3 + t_lambda (lambda - lambda_k) - ds = 0

(Riks and Wempner's pseudo-arclength, Keller's form), the bordered Newton system solved by
block elimination inside the static solver's own SNES (fenics_rods.solvers.arclength, which
also says why not a bordered matrix). A neutral direction of the branch (a continuous
symmetry, K singular along it) is held by a phase condition there.

Since N is linear, each Newton step keeps N = 0, and the secant keeps the direction of
travel: a limit point is passed without special action (lambda then decreases). Step sizes
adapt to the corrector's iteration count, ds <- ds clip(TARGET_ITERATIONS/its, 1/2, 2) in
[ds_min, ds_max]; a corrector that fails halves ds, and below ds_min the path ends (not
converged). A step that would pass lambda_max (or lambda_min) lands on it by Newton at that
load factor instead.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable

import numpy as np
import ufl
from dolfinx import fem

from fenics_rods.errors import ConvergenceError
from fenics_rods.solvers.arclength import ArclengthCorrector, Step
from fenics_rods.solvers.critical import Bracket, CriticalPoint, locate
from fenics_rods.solvers.path import PathPoint, PathProgress, PathResult, PathSettings
from fenics_rods.solvers.stability import Stability, StabilityCheck
from fenics_rods.solvers.statics import MAX_FRAME_TURN, StaticSolver

log = logging.getLogger(__name__)

#: the corrector's iteration count the step size aims at
TARGET_ITERATIONS = 6
#: an eigenvalue below this fraction of the start's largest computed one is a neutral
#: direction (a symmetry of the branch, whose sign, and so the count of negative eigenvalues,
#: is round-off): reported, not counted (fenics_rods.solvers.stability). Measured: up to 5e-11
#: of the scale on the buckled Greenhill rod (the solver's tolerance), 1e-13 on the closed
#: ring; and a critical point located to 1e-10 in the load factor leaves its crossing
#: eigenvalue near 1e-10 of the scale or below, so a bracket end taken for neutral costs the
#: location at most ~1e-9 of the load factor
NEUTRAL = 1e-10


class Continuation:
    """Pseudo-arclength continuation of a static solver's path (module docstring).

    Args:
        static: the static solver (its SNES, residual and load factor).
        check: the stability check of every state (None: no critical points are sought).
        metric: the centreline metric M (a bilinear form in the model's space).
        length: the rod's length L (the metric's scale L^3).
        settings: the path's keys.
        orient: the sign convention of a critical mode (a function of its owned entries
            returning +1 or -1), so that ``settings.direction`` means the same on every mesh.
    """

    def __init__(
        self,
        static: StaticSolver,
        check: StabilityCheck | None,
        metric: ufl.Form,
        length: float,
        settings: PathSettings,
        orient: Callable[[np.ndarray], float] | None = None,
    ) -> None:
        self.static, self.check, self.settings = static, check, settings
        self.model = static.model
        self.orient = orient
        self.corrector = ArclengthCorrector(static, metric, length)
        self._switch_mode: np.ndarray | None = None
        #: the path so far (:meth:`snapshot`)
        self.progress: PathProgress | None = None

    # -- the path -----------------------------------------------------------------------
    def _stability(self) -> Stability | None:
        return None if self.check is None else self.check()

    def _hold_phase(self) -> None:
        """The last checked state's neutral directions: the corrector holds their phase."""
        self.corrector.set_null([] if self.check is None else self.check.neutral_modes)

    def _point(self, base: PathPoint, sigma: float, its: int, kind: str, observe) -> PathPoint:
        return PathPoint(
            float(self.model.load_factor.value),
            base.arclength + abs(sigma),
            its,
            self.model.u.x.array.copy(),
            self._stability(),
            observe() if observe is not None else {},
            kind,
        )

    def _place(self, point: Bracket | PathPoint) -> None:
        u = self.model.u
        u.x.array[:] = point.state
        u.x.scatter_forward()
        self.model.set_load_factor(point.load_factor)

    def _locate(self, step: Step, sigma: float, end: PathPoint, observe) -> CriticalPoint | None:
        """The critical point between step.base and ``end`` (the arclength sigma from it)."""
        base = step.base

        def move(s: float, start: Bracket) -> tuple[bool, str]:
            # a trial inside an accepted step: no predictor-distance test (a short trial
            # from the step's start may be corrected by as much as its own length)
            # (from the bracket's nearer end: near a critical point K is nearly singular and
            # Newton converges only from close by)
            ok, _, reason = self.corrector.correct(step, s, stay=False, start=start)
            return ok, reason

        below = Bracket(
            base.load_factor,
            base.state,
            base.stability.nearest,
            base.stability.negative_eigenvalues,
            0.0,
        )
        above = Bracket(
            end.load_factor,
            end.state,
            end.stability.nearest,
            end.stability.negative_eigenvalues,
            sigma,
        )
        # neutral directions are set apart only where the branch has them (at both ends);
        # elsewhere the crossing eigenvalue itself becomes tiny at the trials next to the root
        saved = self.check.neutral
        if not (base.stability.zero_eigenvalues and end.stability.zero_eigenvalues):
            self.check.neutral = 0.0
        try:
            return locate(
                self.static, self.check, below, above, observe, move=move, place=self._place
            )
        finally:
            self.check.neutral = saved

    def run(
        self,
        observe: Callable[[], dict] | None = None,
        on_point: Callable[[PathPoint], None] | None = None,
        on_step: Callable[[int], bool] | None = None,
        resume: PathProgress | None = None,
    ) -> PathResult:
        """Follow the path from the model's current state (an equilibrium at its load factor),
        or from ``resume`` (a :meth:`snapshot` of an earlier run: the steps that follow are
        the uninterrupted run's). ``on_point`` sees every accepted state; ``on_step(steps)``
        is called after each accepted step, where :meth:`snapshot` is whole, and True from it
        ends the path there ("stopped")."""
        st, model = self.settings, self.model
        t0 = time.perf_counter()
        accept = getattr(model, "accept_state", None)
        p = self._start(observe, on_point) if resume is None else self._resume(resume)
        self.progress = p
        end = p.end or "max_steps"
        pending_switch = False
        rate = float(getattr(model, "frame_turn_rate", 0.0))
        step: Step | None = None
        while p.end is None and p.steps < st.max_steps:
            base = p.points[-1]
            sigma = p.ds
            if rate > 0 and abs(p.t_lam) > 0:  # a prescribed frame turns <= MAX_FRAME_TURN
                sigma = min(sigma, MAX_FRAME_TURN / (rate * abs(p.t_lam)))
            lam_pred = base.load_factor + sigma * p.t_lam
            landing = None
            if p.t_lam > 0 and lam_pred >= st.lambda_max:
                landing = st.lambda_max
            elif p.t_lam < 0 and lam_pred <= st.lambda_min:
                landing = st.lambda_min
            if step is not None and step.c is not None:  # the last step's covector
                step.c.destroy()
            if pending_switch:  # along the critical mode, at the critical load factor
                step, sigma, landing = self._switch_step(base), min(p.ds, st.ds), None
            elif landing is not None:  # Newton at the end's load factor
                step = Step(base, p.t_u / p.t_lam, 1.0, None, 1.0)
                sigma = landing - base.load_factor
            else:
                step = Step(base, p.t_u, p.t_lam, self.corrector.covector(p.t_u), p.t_lam)
            ok, its, reason = self.corrector.correct(step, sigma)
            if not ok:
                p.rejected += 1
                p.ds *= 0.5
                log.info("continuation: step of %.3g did not converge (%s): halving", sigma, reason)
                if p.ds < st.ds_min:
                    end = "ds_min"
                    p.message = (
                        f"the corrector did not converge ({reason}) with ds below ds_min = "
                        f"{st.ds_min:.3g} at load factor {base.load_factor:.6g}: use a smaller "
                        "analysis.ds_min or more rod.elements"
                    )
                    log.warning(p.message)
                    break
                continue
            p.steps += 1
            kind = "switch" if pending_switch else "regular"
            point = self._point(base, sigma, its, kind, observe)
            self._hold_phase()
            new_critical = None
            counts = (base.stability, point.stability)
            if (
                not pending_switch
                and None not in counts
                and counts[0].negative_eigenvalues != counts[1].negative_eigenvalues
                and counts[0].lowest_eigenvalues
                and counts[1].lowest_eigenvalues
            ):
                new_critical = self._locate(step, sigma, point, observe)
                if new_critical is not None:
                    p.critical.append(new_critical)
            pending_switch = False
            if (
                new_critical is not None
                and p.switched is False
                and new_critical.kind == "bifurcation"
            ):
                # the path goes on from the critical point along its mode
                cp = self._critical_point(base, new_critical, step, observe)
                p.points.append(cp)
                if on_point is not None:
                    on_point(cp)
                if self._mode_direction(new_critical) is not None:
                    p.switched, pending_switch = True, True
                    self._switch_mode = self._mode_direction(new_critical)
                    continue
                p.message = "the critical mode does not move the centreline: no switching"
            elif new_critical is not None:
                cp = self._critical_point(base, new_critical, step, observe)
                p.points.append(cp)
                if on_point is not None:
                    on_point(cp)
            self._place(point)
            if accept is not None:
                accept()
            last = p.points[-1]
            # the tangent predictor (its sign along the secant, the direction of travel):
            # it anticipates the path's turn where the secant cuts the corner
            secant = self.corrector.unit(
                point.state - last.state, point.load_factor - last.load_factor
            )
            # (a neutral direction's phase held: measured, the buckled Greenhill rod's
            # tangent ran along the symmetry's orbit otherwise, and the path turned back)
            tangent = self.corrector.tangent(point, along=secant)
            p.t_u, p.t_lam = secant if tangent is None else tangent
            p.points.append(point)
            log.info(
                "continuation step %d: load factor %.8g, %d Newton iterations",
                p.steps,
                point.load_factor,
                its,
            )
            if on_point is not None:
                on_point(point)
            if landing is not None:
                p.end = end = "lambda_max" if landing == st.lambda_max else "lambda_min"
            else:
                p.ds = min(
                    st.ds_max,
                    max(st.ds_min, p.ds * np.clip(TARGET_ITERATIONS / max(its, 1), 0.5, 2.0)),
                )
            if on_step is not None and on_step(p.steps):
                end = "stopped"
                break
        if step is not None and step.c is not None:
            step.c.destroy()
        converged = end in ("lambda_max", "lambda_min", "max_steps")
        message = p.message
        if end == "max_steps":  # every state converged, but the path is not at its end
            message = message or (
                f"the path ended after analysis.max_steps = {st.max_steps} steps at load "
                f"factor {p.points[-1].load_factor:.6g}, before lambda_max = {st.lambda_max:g}"
            )
        if p.switched is False and converged:
            message = (
                message or "no bifurcation was met on the path: it stayed on the primary branch"
            )
        return PathResult(
            converged,
            p.points,
            p.critical,
            self.corrector.newton_iterations,
            p.rejected,
            time.perf_counter() - t0,
            end,
            message,
            p.switched,
        )

    def _start(self, observe, on_point) -> PathProgress:
        """The start (solved at its load factor), its stability and the first tangent."""
        st, model = self.settings, self.model
        accept = getattr(model, "accept_state", None)
        if accept is not None:
            accept()
        # the start is solved at its load factor (a straight rod closed into a ring is an
        # equilibrium only to the discretisation's accuracy until solved)
        lam0 = float(model.load_factor.value)
        ok, _, reason = self.static.move_to(lam0, model.u.x.array.copy())
        if not ok:
            raise ConvergenceError(
                f"the path's start is not an equilibrium at load factor {lam0:.6g} ({reason})"
            )
        if accept is not None:
            accept()
        if self.check is not None:  # the scale of the path's eigenvalues: neutral ones
            first = self.check()
            if first.lowest_eigenvalues:
                self.check.neutral = NEUTRAL * max(abs(v) for v in first.lowest_eigenvalues)
        start = PathPoint(
            float(model.load_factor.value),
            0.0,
            0,
            model.u.x.array.copy(),
            self._stability(),
            observe() if observe is not None else {},
            "start",
        )
        if on_point is not None:
            on_point(start)
        self._hold_phase()
        t_u, t_lam = self.corrector.first_tangent(start)
        switched = None if st.branch == "primary" else False
        return PathProgress([start], [], t_u, t_lam, st.ds, switched=switched)

    def _resume(self, progress: PathProgress) -> PathProgress:
        """The state of a :meth:`snapshot`: the model at its last point, the corrector and
        the check as they were there."""
        self._place(progress.points[-1])
        accept = getattr(self.model, "accept_state", None)
        if accept is not None:
            accept()
        if self.check is not None:
            self.check.neutral = progress.neutral
        self.corrector.hold_null(progress.null)
        self.corrector.newton_iterations = progress.newton_iterations
        return progress

    def snapshot(self) -> PathProgress:
        """The path's progress at an ``on_step`` call: what :meth:`run` resumes from."""
        p = self.progress
        p.newton_iterations = self.corrector.newton_iterations
        p.null = self.corrector.null_modes()
        p.neutral = 0.0 if self.check is None else self.check.neutral
        return p

    def _critical_point(self, base: PathPoint, cp: CriticalPoint, step: Step, observe) -> PathPoint:
        """The located critical point as a point of the path (the model is at it)."""
        u = self.model.u
        sigma = (
            self.corrector.norm2(u.x.array - base.state) + (cp.load_factor - base.load_factor) ** 2
        )
        return PathPoint(
            cp.load_factor,
            base.arclength + float(np.sqrt(sigma)),
            cp.iterations,
            u.x.array.copy(),
            None,
            observe() if observe is not None else {},
            "critical",
        )

    def _mode_direction(self, cp: CriticalPoint) -> np.ndarray | None:
        """The critical mode as a unit step of the path (full local array), or None."""
        if cp.mode is None:
            return None
        mode = fem.Function(self.model.u.function_space)
        mode.x.petsc_vec.array[:] = cp.mode
        mode.x.scatter_forward()
        arr = mode.x.array.copy()
        norm2 = self.corrector.norm2(arr)
        if norm2 <= 0:
            return None
        sign = 1.0 if self.orient is None else self.orient(cp.mode)
        return sign * self.settings.direction * arr / np.sqrt(norm2)

    def _switch_step(self, base: PathPoint) -> Step:
        """From the critical point along its mode, the load factor free."""
        phi = self._switch_mode
        return Step(base, phi, 0.0, self.corrector.covector(phi), 0.0)

    def destroy(self) -> None:
        self.corrector.destroy()


__all__ = ["NEUTRAL", "TARGET_ITERATIONS", "Continuation"]
