"""Time integration on PETSc TS: an energy-conserving discrete-gradient step (a TS of type
python whose step solves the step equations with SNES: petsc4py 3.25 does not expose the
formulation setter of TSDISCGRAD); generalised-alpha for second-order systems, the same way,
is fenics_rods.solvers.alpha. Both see forms and functions, never a principle.

Measured on a stiff rod released from a 3D static deflection (docs/NOTES.md): at
dt = T1/20 the implicit midpoint rule, the trapezoidal rule and generalised-alpha with
rho_inf = 1 blew up; rho_inf = 0.8 survived with 58 % energy loss; a discrete-gradient step
kept |dE|/E0 at 1e-10. So the discrete gradient is the default for conservative scenes and
generalised-alpha (rho_inf < 1) the choice for controlled numerical dissipation.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import ufl
from dolfinx import fem
from petsc4py import PETSc

from fenics_rods.solvers.assembly import FormSum, SummedProblem
from fenics_rods.solvers.convergence import RoundOffTest
from fenics_rods.solvers.statics import default_options

log = logging.getLogger(__name__)

PREFIX_ENERGY = "rods_dyn_energy_"


@dataclass
class StepOutcome:
    """One accepted time step (possibly made of cut sub-steps)."""

    dt: float
    iterations: int
    rejected: int


class HalvingStepper:
    """What both integrators share: a TS of type python (PETSc keeps the time and the step
    count) whose one step is ``_substep(h)`` -> (converged, Newton iterations), the state left
    unchanged where it fails; a failed step is redone as two halves, at most ``max_cuts``
    deep, so that every :meth:`step` advances by exactly its dt or raises RuntimeError."""

    max_cuts: int = 5

    def _create_ts(self, comm, prefix: str, solution: PETSc.Vec) -> None:
        self.ts = PETSc.TS().create(comm)
        self.ts.setOptionsPrefix(prefix)
        self.ts.setType(PETSc.TS.Type.PYTHON)
        self._stepper = PythonStep(self._cut_step)
        self.ts.setPythonContext(self._stepper)
        self.ts.setSolution(solution)
        self.ts.setTime(0.0)
        self.ts.setMaxTime(1e300)
        self.ts.setMaxSteps(2**31 - 1)
        self.ts.setUp()

    @property
    def t(self) -> float:
        return self.ts.getTime()

    def _substep(self, dt: float) -> tuple[bool, int]:
        raise NotImplementedError

    def _refusal(self, dt: float, depth: int) -> str:
        """Why a step of dt failed after ``depth`` cuts (the RuntimeError's message)."""
        raise NotImplementedError

    def step(self, dt: float) -> StepOutcome:
        """Advance by one TS step of size dt (made of halved sub-steps where Newton fails)."""
        self.ts.setTimeStep(dt)
        self.ts.step()
        return self._stepper.result()

    def _cut_step(self, dt: float, depth: int = 0) -> StepOutcome:
        """Advance by dt; a failed step is redone as two halves (at most max_cuts deep)."""
        ok, its = self._substep(dt)
        if ok:
            return StepOutcome(dt, its, 0)
        if depth >= self.max_cuts:
            raise RuntimeError(self._refusal(dt, depth))
        first = self._cut_step(0.5 * dt, depth + 1)
        second = self._cut_step(0.5 * dt, depth + 1)
        return StepOutcome(
            dt, its + first.iterations + second.iterations, 1 + first.rejected + second.rejected
        )


class EnergyIntegrator(HalvingStepper):
    """The discrete-gradient step in midpoint unknowns (see FourFieldModel.energy_step_forms).

    Args:
        u: the unknown: the midpoint state during a solve, the state between steps.
        start, velocity: the state u_n and velocity v_n at the start of a step.
        dt: the step size constant the forms are written with.
        residual, jacobian: the step's forms (sums).
        bcs: supports (fixed in time).
        petsc_options: SNES options under rods_dyn_energy_.
        max_cuts: how often a step that does not converge may be halved.
    """

    def __init__(
        self,
        u: fem.Function,
        start: fem.Function,
        velocity: fem.Function,
        dt: fem.Constant,
        residual: list[ufl.Form],
        jacobian: list[ufl.Form],
        bcs: list[fem.DirichletBC],
        petsc_options: dict | None = None,
        max_cuts: int = 5,
        prescribe: Callable[..., None] | None = None,
        jit_options: dict | None = None,
    ) -> None:
        self.u, self.start, self.velocity, self.dt = u, start, velocity, dt
        self.prescribe = prescribe
        self.bcs = bcs
        # Stopping (RoundOffTest): converged where the residual is within the a-priori round-off
        # of its evaluation and the Newton correction that led there was below snes_stol =
        # 1e-9 of the state (the statics' step test): its error is then ~1e-16 relative and
        # the energy error per step at round-off (measured over 20 steps: a drift of 2.3e-14
        # at 64 elements, 1.1e-12 at 1024, as with snes_stol = 1e-13). No relative residual
        # test: the initial residual is the predictor's (large axial) error, and 1e-10 of it
        # left 1e-8 absolute, a measured energy drift of 1e-8 per 1000 steps. A residual 1e6
        # times the first ends the attempt (it was 1e15 and more where Newton diverged; 5e2 at
        # most where it converged), so that a failed attempt costs a few iterations.
        # Globalisation: full Newton steps first (from a good predictor they converge in a few
        # iterations, like the statics), backtracking only as a second attempt (alone it took
        # 20-60 damped iterations per step at 1024 elements: it shortens good steps too).
        options = default_options(u.function_space.mesh.comm.size) | {
            "snes_rtol": 1e-15,
            "snes_stol": 1e-9,
            "snes_divergence_tolerance": 1e6,
            "snes_max_it": 25,
        }
        options |= petsc_options or {}
        self.line_searches = (
            [options.pop("snes_linesearch_type")]
            if "snes_linesearch_type" in (petsc_options or {})
            else ["basic", "bt"]
        )
        options["snes_linesearch_type"] = self.line_searches[0]
        self.problem = SummedProblem(
            FormSum(residual, jit_options),
            FormSum(jacobian, jit_options),
            u,
            bcs,
            PREFIX_ENERGY,
            options,
        )
        self.snes = self.problem.solver
        self.test = RoundOffTest()
        self.problem.on_jacobian = self.test.measure
        self.snes.setConvergenceTest(self.test)
        self.snes.setLineSearchPreCheck(self.test.correction)
        self.max_cuts = max_cuts
        # midpoint states (time, values) of the last two steps, for the predictor
        self._mids: list[tuple[float, np.ndarray]] = []
        # PETSc TS keeps the time, the step size and the step count; its step is this
        # class's discrete-gradient step
        self._create_ts(u.function_space.mesh.comm, PREFIX_ENERGY, u.x.petsc_vec)

    def _predictor(self, dt: float) -> np.ndarray:
        """The second start: the midpoint state extrapolated from the last two midpoints.

        The first start is u_0 itself. Measured on a released cantilever at dt = T1/20: from
        u_0 Newton took 6.1 ms per step at 64 elements and 43 ms at 512; from the extrapolated
        midpoints 8.9 and 91 ms; from u_0 + dt/2 v_0 it failed at 1024 elements (initial
        residuals ~1e2: the velocity 4 (u_m - u_0)/dt - v_0 carries the undamped (-1)^n
        oscillation of the modes far stiffer than 1/dt^2). The first step has no history:
        u_0 + dt/2 v_0.
        """
        t_mid = self.t + 0.5 * dt
        if len(self._mids) < 2:
            return self.u.x.array + 0.5 * dt * self.velocity.x.array
        (t_a, a), (t_b, b) = self._mids
        return b + (t_mid - t_b) / (t_b - t_a) * (b - a)

    def _substep(self, dt: float) -> tuple[bool, int]:
        """One step: Newton from u_0, then from the predictor; full steps, then backtracking."""
        u0 = self.u.x.array.copy()
        w0 = self.velocity.x.array.copy()
        self.start.x.array[:] = u0
        self.dt.value = dt
        if self.prescribe is not None:  # the midpoint unknowns take the mean of g(t0), g(t1)
            self.prescribe(self.t, self.t + dt)
        its = 0
        predicted = self._predictor(dt)
        ok = False
        for line_search in self.line_searches:
            self.snes.getLineSearch().setType(line_search)
            for guess in (u0, predicted):
                self.u.x.array[:] = guess
                self.u.x.scatter_forward()
                self.problem.solve()
                its += self.snes.getIterationNumber()
                ok = self.snes.getConvergedReason() > 0 and np.all(np.isfinite(self.u.x.array))
                if ok:
                    break
            if ok:
                break
        if not ok:
            self.u.x.array[:] = u0
            self.u.x.scatter_forward()
            return False, its
        mid = self.u.x.array.copy()
        self._mids = [*self._mids[-1:], (self.t + 0.5 * dt, mid)]
        self.u.x.array[:] = 2 * mid - u0
        self.velocity.x.array[:] = 4 * (mid - u0) / dt - w0
        self.ts.setTime(self.t + dt)
        self.u.x.scatter_forward()
        self.velocity.x.scatter_forward()
        return True, its

    def state(self) -> dict[str, np.ndarray]:
        """Everything the next step depends on (local arrays): u, the velocity, the time and
        the last two midpoint states the predictor extrapolates (a restart from them repeats
        the same Newton iterations)."""
        out = {
            "u": self.u.x.array.copy(),
            "velocity": self.velocity.x.array.copy(),
            "t": np.array([self.t]),
        }
        for k, (t_mid, mid) in enumerate(self._mids):
            out[f"mid{k}"], out[f"t_mid{k}"] = mid, np.array([t_mid])
        return out

    def restore(self, state: dict[str, np.ndarray]) -> None:
        """Continue from :meth:`state`'s arrays."""
        self.u.x.array[:] = state["u"]
        self.velocity.x.array[:] = state["velocity"]
        self.u.x.scatter_forward()
        self.velocity.x.scatter_forward()
        self._mids = [
            (float(state[f"t_mid{k}"][0]), np.array(state[f"mid{k}"]))
            for k in range(2)
            if f"mid{k}" in state
        ]
        self.ts.setTime(float(state["t"][0]))

    def _refusal(self, dt: float, depth: int) -> str:
        return (
            f"time step {dt:.3g} did not converge after {depth} cuts; the "
            "energy-conserving step keeps the modes far stiffer than 1/dt^2 undamped: "
            'integrator = "alpha" with rho_inf < 1 damps them'
        )

    def destroy(self) -> None:
        self.ts.destroy()
        self.problem.destroy()


class PythonStep:
    """The python context of a TS whose step is an integrator's own (``advance(dt)``, a
    :class:`StepOutcome`): one call of step() is one time step. Errors are handed back by
    :meth:`result` (an exception raised inside step() would reach the caller as a bare PETSc
    error code)."""

    def __init__(self, advance: Callable[[float], StepOutcome]) -> None:
        self.advance = advance
        self._outcome: StepOutcome | Exception | None = None

    def step(self, ts: PETSc.TS) -> None:
        try:
            self._outcome = self.advance(ts.getTimeStep())
        except RuntimeError as err:
            self._outcome = err

    def result(self) -> StepOutcome:
        """The outcome of the last step (raises its error)."""
        outcome, self._outcome = self._outcome, None
        if isinstance(outcome, Exception):
            raise outcome
        assert outcome is not None
        return outcome


__all__ = ["PREFIX_ENERGY", "EnergyIntegrator", "HalvingStepper", "PythonStep", "StepOutcome"]
