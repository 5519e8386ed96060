"""Generalised-alpha for second-order systems (Chung and Hulbert 1993), stepped here on SNES
inside a TS of type python, with every quantity that carries from one step to the next in
this class: so that a run restarted from :meth:`AlphaIntegrator.state` repeats the steps of
the uninterrupted run bit for bit.

PETSc's TSALPHA2 (used before) keeps the acceleration of the last step inside its private
data, where no call reads or sets it; a restart there recomputes it (TSALPHA2's start-up) and
the run leaves the uninterrupted one at the first step after the restart. The step here is
the same method with the same start-up and the same vector operations, so it repeats
TSALPHA2's runs: measured bit for bit on the swinging rod of tests/test_checkpoint.py and the
stiff 3D release at rho_inf = 0.8 of tests/test_dynamics.py, and to round-off on its
mass-damped cantilever (3e-16), end torque (9e-16), shaken clamp (1e-15 relative) and a
mixed-principle rod (1e-14, from its first step on). The first step's Newton iterations
now count the start-up's two solves too (TSALPHA2 reported those of its last solve only).

One step of size h from (X0, V0, A0) at t solves for X1

    R(t + alpha_f h, X_a, V_a, A_a) / alpha_f = 0,
    A1 = (X1 - X0 - h V0) / (beta h^2) - (1 - 2 beta) / (2 beta) A0,
    V1 = V0 + h ((1 - gamma) A0 + gamma A1),
    X_a = X0 + alpha_f (X1 - X0), V_a = V0 + alpha_f (V1 - V0), A_a = A0 + alpha_m (A1 - A0),

with alpha_m = (2 - rho)/(1 + rho), alpha_f = 1/(1 + rho), gamma = 1/2 + alpha_m - alpha_f,
beta = (1 + alpha_m - alpha_f)^2/4 for the spectral radius rho = rho_inf at h -> infinity
(second order, unconditionally stable for rho in [0, 1]). Its Jacobian in X1 is
dR/du + (gamma / (beta h)) dR/du_dot + (alpha_m / (alpha_f beta h^2)) dR/du_ddot.

The first step needs A0, which the equations of motion give only through M(u)^{-1}; as
TSALPHA2 does, it is the one-sided difference (-3 V0 + 4 V1 - V2)/h after two half steps of
the same equations with alpha_m = alpha_f = gamma = 1, beta = 1/2 (a backward-Euler-like
scheme). A step whose Newton iteration fails is redone as two halves (at most ``max_cuts``
deep, as the energy step): so every call of :meth:`AlphaIntegrator.step` advances by exactly
its h, and a cut leaves no state behind but the state it reaches. (TSALPHA2 without
adaptivity retried a failed step at h/4, h/16, ... and ended it there, short of t + h:
measured with petsc4py 3.25, a step of 0.5 returned at t = 0.03125 as a success, which the
runner recorded as a full step.)
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import ufl
from dolfinx import fem
from dolfinx.fem.petsc import create_vector, set_bc
from mpi4py import MPI
from petsc4py import PETSc

from fenics_rods.solvers.assembly import FormSum
from fenics_rods.solvers.convergence import FloorAwareTest
from fenics_rods.solvers.dynamics import HalvingStepper
from fenics_rods.solvers.statics import default_options

log = logging.getLogger(__name__)

PREFIX_ALPHA = "rods_dyn_alpha_"


@dataclass(frozen=True)
class AlphaParameters:
    """alpha_m, alpha_f, gamma, beta of one scheme (module docstring)."""

    alpha_m: float
    alpha_f: float
    gamma: float
    beta: float

    @classmethod
    def from_radius(cls, rho: float) -> AlphaParameters:
        """Chung and Hulbert's optimal parameters for the spectral radius rho at h -> inf
        (evaluated in TSALPHA2's order of operations, so that the two agree to the bit)."""
        alpha_m = (2 - rho) / (1 + rho)
        alpha_f = 1 / (1 + rho)
        root = 0.5 * (1 + alpha_m - alpha_f)
        return cls(alpha_m, alpha_f, 0.5 + alpha_m - alpha_f, root * root)


#: a full-step Newton attempt ends once its residual is this many times its start's
#: (the energy step's bound: 1e15 and more where Newton diverged, 5e2 at most where it
#: converged); the backtracking attempt follows
FULL_STEP_GROWTH = 1e6

#: the start-up's half steps (module docstring)
START_UP = AlphaParameters(1.0, 1.0, 1.0, 0.5)


class AlphaIntegrator(HalvingStepper):
    """Generalised-alpha for M(u) u_tt + ... = F (module docstring).

    Args:
        u, velocity, acceleration: the functions the forms are written in; between steps u
            and velocity hold the state, during a solve all three the stage values.
        shifts: the Jacobian's constants (v_shift, a_shift), set here.
        residual, jacobian: R and dR/du + v_shift dR/du_dot + a_shift dR/du_ddot (sums).
        bcs: supports (moved by ``prescribe(t)`` at each stage time, if given).
        rho_inf: the spectral radius at h -> infinity (numerical dissipation: 1 none).
        dt: the first step size (each :meth:`step` gives its own).
        petsc_options: SNES/KSP options under rods_dyn_alpha_.
        max_cuts: how often a step that does not converge may be halved.
    """

    def __init__(
        self,
        u: fem.Function,
        velocity: fem.Function,
        acceleration: fem.Function,
        shifts: tuple[fem.Constant, fem.Constant],
        residual: list[ufl.Form],
        jacobian: list[ufl.Form],
        bcs: list[fem.DirichletBC],
        rho_inf: float,
        dt: float,
        petsc_options: dict | None = None,
        prescribe: Callable[..., None] | None = None,
        jit_options: dict | None = None,
        max_cuts: int = 5,
    ) -> None:
        self.u, self.velocity, self.acceleration = u, velocity, acceleration
        self.shifts, self.bcs, self.prescribe = shifts, bcs, prescribe
        self.params = AlphaParameters.from_radius(rho_inf)
        self.max_cuts = max_cuts
        self.F = FormSum(residual, jit_options)
        self.J = FormSum(jacobian, jit_options)
        comm = u.function_space.mesh.comm
        self.A = self.J.create_matrix()
        self.b = create_vector(u.function_space)
        # the state (X, V, A: owned entries are the state, ghosts are refreshed for assembly)
        # and the work vectors of one step
        names = ("X0", "V0", "A0", "X1", "V1", "A1", "Xa", "Va", "Aa")
        self._vec = {name: u.x.petsc_vec.duplicate() for name in names}
        u.x.petsc_vec.copy(self._vec["X0"])
        velocity.x.petsc_vec.copy(self._vec["V0"])
        self._vec["A0"].set(0.0)
        #: whether A0 is the last step's acceleration (False: the start-up computes it)
        self.started = False
        # the step being solved: its parameters, size and stage time
        self._scheme, self._h, self._t_stage = self.params, dt, 0.0
        self.snes = PETSc.SNES().create(comm)
        self.snes.setFunction(self._residual, self.b)
        self.snes.setJacobian(self._jacobian, self.A, self.A)
        self.snes.setOptionsPrefix(PREFIX_ALPHA)
        # Globalisation: full Newton steps first, backtracking only as a second attempt, as
        # in the energy step (fenics_rods.solvers.dynamics). Backtracking alone shortened good
        # steps too: the release of bench_dynamics' cantilever at 256 and 1024 elements took
        # 259 and 310 Newton iterations over 20 steps of T1/20 (its first steps crawled, the
        # residual falling 8 % per damped iteration for 10-20 iterations), 136 and 136 with
        # full steps, to the same answer (tip to 1e-11). A full-step attempt whose residual
        # grows 1e6 times its start's ends (the energy step's bound) and costs a few.
        options = default_options(comm.size) | {"snes_stol": 1e-9}
        options |= petsc_options or {}
        user = (petsc_options or {}).get("snes_linesearch_type")
        self.line_searches = [str(user)] if user is not None else ["basic", "bt"]
        options["snes_linesearch_type"] = self.line_searches[0]
        opts = PETSc.Options()
        for key, value in options.items():
            opts[PREFIX_ALPHA + key] = value
        self.snes.setFromOptions()
        self.test = FloorAwareTest()
        self.snes.setConvergenceTest(self.test)
        for key in options:
            del opts[PREFIX_ALPHA + key]
        self._create_ts(comm, PREFIX_ALPHA, u.x.petsc_vec)  # its step: this class's

    # -- one stage ------------------------------------------------------------------------
    def _stage(self, x: PETSc.Vec) -> None:
        """A1, V1 and the stage vectors Xa, Va, Aa of the trial X1 = x (owned entries)."""
        p, h, v = self._scheme, self._h, self._vec
        X0, V0, A0 = v["X0"], v["V0"], v["A0"]
        A1, V1 = v["A1"], v["V1"]
        A1.waxpy(-1.0, X0, x)
        A1.axpy(-h, V0)
        A1.axpby(-(1 - 2 * p.beta) / (2 * p.beta), 1 / (h * h * p.beta), A0)
        V1.waxpy((1.0 - p.gamma) / p.gamma, A0, A1)
        V1.aypx(h * p.gamma, V0)
        for stage, start, end, weight in (
            (v["Xa"], X0, x, p.alpha_f),
            (v["Va"], V0, V1, p.alpha_f),
            (v["Aa"], A0, A1, p.alpha_m),
        ):
            stage.waxpy(-1.0, start, end)
            stage.aypx(weight, start)

    def _set_stage(self, x: PETSc.Vec) -> None:
        """The forms' functions at the stage of the trial x, and the Jacobian's shifts of the
        step being solved (set here too: the residual's lifting uses the Jacobian's forms, so
        it depends on the step alone, not on the constants a previous step left)."""
        self._stage(x)
        p, h, v = self._scheme, self._h, self._vec
        self.shifts[0].value = p.gamma / (h * p.beta)
        self.shifts[1].value = p.alpha_m / (p.alpha_f * h * h * p.beta)
        for vec, f in ((v["Xa"], self.u), (v["Va"], self.velocity), (v["Aa"], self.acceleration)):
            vec.copy(f.x.petsc_vec)
            f.x.scatter_forward()

    def _residual(self, snes: PETSc.SNES, x: PETSc.Vec, F: PETSc.Vec) -> None:
        if self.prescribe is not None:  # supports and timed loads at the stage time
            self.prescribe(self._t_stage)
        self._set_stage(x)
        xa = self._vec["Xa"]
        with F.localForm() as f:
            f.set(0.0)
        self.F.vector(F)
        self.J.lift(F, self.bcs, xa, -1.0)
        F.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        set_bc(F, self.bcs, xa, -1.0)  # prescribed rows: X_a - g(t_a)
        F.scale(1.0 / self._scheme.alpha_f)

    def _jacobian(self, snes: PETSc.SNES, x: PETSc.Vec, J: PETSc.Mat, P: PETSc.Mat) -> None:
        self._set_stage(x)
        J.zeroEntries()
        self.J.matrix(J, self.bcs, diag=1.0)
        J.assemble()

    def _solve(self, t: float, h: float, scheme: AlphaParameters) -> tuple[bool, int]:
        """X1 (in X1), V1 and A1 of one step of ``scheme`` from (X0, V0, A0) at t."""
        self._scheme, self._h, self._t_stage = scheme, h, t + scheme.alpha_f * h
        X1, its, ok = self._vec["X1"], 0, False
        for k, line_search in enumerate(self.line_searches):
            self._vec["X0"].copy(X1)  # Newton starts from the last state
            self.snes.getLineSearch().setType(line_search)
            last = k == len(self.line_searches) - 1
            self.test.growth = math.inf if last else FULL_STEP_GROWTH
            self.test.ceiling = math.inf  # (the growth sets it at the attempt's start)
            self.snes.solve(None, X1)
            its += self.snes.getIterationNumber()
            ok = self.snes.getConvergedReason() > 0 and bool(np.all(np.isfinite(X1.array_r)))
            ok = bool(self.u.function_space.mesh.comm.allreduce(ok, op=MPI.LAND))
            if ok:
                break
        if ok:
            self._stage(X1)  # V1, A1 of the solution itself
        return ok, its

    def _start_up(self, t: float, h: float) -> tuple[bool, int]:
        """A0 from two half steps of START_UP (module docstring); X0, V0 are kept."""
        v = self._vec
        X0, V0 = v["X0"].copy(), v["V0"].copy()
        half = 0.5 * h
        v["A0"].set(0.0)
        its, velocities = 0, []
        try:
            for k in range(2):
                ok, n = self._solve(t + k * half, half, START_UP)
                its += n
                if not ok:
                    return False, its
                velocities.append(v["V1"].copy())
                v["X1"].copy(v["X0"])
                v["V1"].copy(v["V0"])
            A0 = v["A0"]
            A0.set(0.0)
            # the one-sided second-order difference of V at t, t + h/2, t + h
            for coef, vec in ((-3.0, V0), (4.0, velocities[0]), (-1.0, velocities[1])):
                A0.axpy(coef / h, vec)
            return True, its
        finally:
            X0.copy(v["X0"])
            V0.copy(v["V0"])
            for vec in (X0, V0, *velocities):
                vec.destroy()

    def _substep(self, h: float) -> tuple[bool, int]:
        """One step of size h from the state at self.t; on failure the state is unchanged."""
        t, v, its = self.t, self._vec, 0
        saved = v["A0"].copy()
        try:
            ok = True
            if not self.started:
                ok, its = self._start_up(t, h)
            if ok:
                ok, n = self._solve(t, h, self.params)
                its += n
            if not ok:
                saved.copy(v["A0"])
                self._publish()  # the state the step started from (the solve left its trials)
                return False, its
        finally:
            saved.destroy()
        for new, old in (("X1", "X0"), ("V1", "V0"), ("A1", "A0")):
            v[new].copy(v[old])
        self.started = True
        self.ts.setTime(t + h)
        self._publish()
        return True, its

    def _publish(self) -> None:
        """u and velocity hold the state between steps."""
        for name, f in (("X0", self.u), ("V0", self.velocity)):
            self._vec[name].copy(f.x.petsc_vec)
            f.x.scatter_forward()

    def _refusal(self, dt: float, depth: int) -> str:
        reason = self.snes.getConvergedReason()
        return (
            f"generalised-alpha step {dt:.3g} did not converge after {depth} cuts "
            f"(SNES reason {reason})"
        )

    # -- the state ------------------------------------------------------------------------
    def state(self) -> dict[str, np.ndarray]:
        """Everything the next step depends on (local arrays): u, the velocity, the last
        step's acceleration, the time and whether the start-up is done."""
        v = self._vec
        return {
            "u": self.u.x.array.copy(),
            "velocity": self.velocity.x.array.copy(),
            "acceleration": v["A0"].array_r.copy(),
            "t": np.array([self.t]),
            "started": np.array([int(self.started)]),
        }

    def restore(self, state: dict[str, np.ndarray]) -> None:
        """Continue from :meth:`state`'s arrays."""
        self.u.x.array[:] = state["u"]
        self.velocity.x.array[:] = state["velocity"]
        self.u.x.scatter_forward()
        self.velocity.x.scatter_forward()
        self.u.x.petsc_vec.copy(self._vec["X0"])
        self.velocity.x.petsc_vec.copy(self._vec["V0"])
        self._vec["A0"].array[:] = state["acceleration"]
        self.started = bool(state["started"][0])
        self.ts.setTime(float(state["t"][0]))

    def destroy(self) -> None:
        for obj in (self.ts, self.snes, self.A, self.b, *self._vec.values()):
            obj.destroy()


__all__ = ["PREFIX_ALPHA", "START_UP", "AlphaIntegrator", "AlphaParameters"]
