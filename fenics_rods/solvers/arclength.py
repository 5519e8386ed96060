"""The bordered Newton corrector of pseudo-arclength continuation, on the static solver's
SNES (fenics_rods.solvers.continuation follows the path; this module takes one step of it).

Newton on R(u, lambda) = 0 and the linear constraint N = c.(u - u_k) + c_lam (lambda -
lambda_k) - sigma = 0, the arclength's metric v.M v / L^3 with M = int Dr[v].Dr[w] dS. The
bordered system [K, R_lambda; c^T, c_lam] is solved by block elimination in the line search's
pre-check: SNES's step y = K^{-1} R, z = K^{-1} R_lambda with the same factorisation (one
more triangular solve), dlambda = (c.y - N)/(c_lam - c.z), y <- y + dlambda z. Why not a
bordered matrix: the static solver's banded LU (PETSc's with RCM serially, MUMPS in
parallel), its stopping tests and its round-off floor stay unchanged, while a dense row and
column would fill the factor and belong to one rank. The elimination is singular only
exactly at a critical point, where a step never lands; a trial state of a location next to
one starts from the nearer converged end of its bracket and is accepted at the residual's
round-off floor. R_lambda is the central difference of fenics_rods.solvers.critical (exact
for dead loads): an inexact bordering column costs Newton at most a linear rate, never the
solution, which R and N fix exactly. A neutral direction n of the branch (a continuous
symmetry, K n ~ 0) adds a column n and the phase condition q.(u - u_k) = 0, q ~ M n
(:meth:`ArclengthCorrector._bordered`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import ufl
from dolfinx import fem
from dolfinx.fem.petsc import assemble_matrix
from petsc4py import PETSc

from fenics_rods.solvers.convergence import round_off_bound
from fenics_rods.solvers.critical import residual_rate
from fenics_rods.solvers.statics import StaticSolver

#: a corrector that moves the state by more than this fraction of the step from its predictor
#: is taken to have left the path
MAX_CORRECTION = 0.5
#: a trial state of a critical point's location may take this many times the Newton
#: iterations of a step (measured: 30 did not suffice next to Michell's doubly critical ring)
TRIAL_MAX_IT = 4


@dataclass
class Step:
    """A step's geometry: the predictor u_k + sigma p and the constraint c.(u - u_k) = sigma."""

    #: the start of the step: a state on the path (``state``, ``load_factor``)
    base: Any
    p: np.ndarray  # predictor direction (full local array, with ghosts)
    p_lam: float
    c: PETSc.Vec | None  # M c_u / L^3 (owned entries), None: the constraint is on lambda only
    c_lam: float


class ArclengthCorrector:
    """One step of the path from a converged state (module docstring).

    Args:
        static: the static solver (its SNES, residual, factorisation and stopping tests).
        metric: the centreline metric M (a bilinear form in the model's space).
        length: the rod's length L (the metric's scale L^3).
    """

    def __init__(self, static: StaticSolver, metric: ufl.Form, length: float) -> None:
        self.static = static
        self.model = model = static.model
        self.M = assemble_matrix(
            fem.form(metric, jit_options=model.jit_options), bcs=model.bcs, diag=0.0
        )
        self.M.assemble()
        self.scale = float(length) ** 3
        self.n_owned = model.u.x.petsc_vec.getLocalSize()
        self._z = self.M.createVecRight()
        self._work = self.M.createVecRight()
        self._step: Step | None = None
        self._sigma = 0.0
        self._c_base = 0.0
        self._lam = 0.0
        #: Newton iterations of every correction so far
        self.newton_iterations = 0
        #: the branch's neutral directions (n, q = M n / (n.M n), w = K^{-1} n): set_null
        self._null: list[tuple[PETSc.Vec, PETSc.Vec, PETSc.Vec]] = []
        self._phase_base: list[float] = []

    def owned(self, arr: np.ndarray) -> PETSc.Vec:
        vec = self.M.createVecRight()
        vec.array[:] = arr[: self.n_owned]
        return vec

    def norm2(self, arr: np.ndarray) -> float:
        """v.M v / L^3 of a full local array."""
        v = self.owned(arr)
        self.M.mult(v, self._work)
        value = self._work.dot(v) / self.scale
        v.destroy()
        return float(value)

    def unit(self, du: np.ndarray, dlam: float) -> tuple[np.ndarray, float]:
        norm = np.sqrt(self.norm2(du) + dlam**2)
        return du / norm, dlam / norm

    def covector(self, arr: np.ndarray) -> PETSc.Vec:
        """M v / L^3 (owned entries)."""
        v = self.owned(arr)
        out = self.M.createVecRight()
        self.M.mult(v, out)
        out.scale(1.0 / self.scale)
        v.destroy()
        return out

    def set_null(self, modes: list[PETSc.Vec]) -> None:
        """The neutral directions n_j of the branch (a continuous symmetry: K n_j ~ 0), held
        fixed by a phase condition (copied; [] for none)."""
        for n, q, w in self._null:
            for v in (n, q, w):
                v.destroy()
        self._null = []
        for mode in modes:
            n = mode.copy()
            q = self.M.createVecRight()
            self.M.mult(n, q)
            norm2 = q.dot(n) / self.scale
            if not norm2 > 0:  # moves no centreline: no phase in this metric
                n.destroy()
                q.destroy()
                continue
            q.scale(1.0 / (norm2 * self.scale))  # q.n = 1
            self._null.append((n, q, self.M.createVecRight()))

    def null_modes(self) -> list[np.ndarray]:
        """The neutral directions held (owned entries, copies): what :meth:`set_null` took."""
        return [n.array.copy() for n, _, _ in self._null]

    def hold_null(self, modes: list[np.ndarray]) -> None:
        """:meth:`set_null` of owned arrays (those of :meth:`null_modes`: a resumed path)."""
        vecs = [self.owned(mode) for mode in modes]
        self.set_null(vecs)
        for vec in vecs:
            vec.destroy()

    def _bordered(self, x: PETSc.Vec, y: PETSc.Vec) -> float | None:
        """The bordered Newton step in place of y (SNES's K^{-1} R); returns dlambda, or None
        where the bordering is singular.

        Unknowns (du, dlambda, beta_j): K du + R_lambda dlambda + sum_j n_j beta_j = -R,
        c.du + c_lam dlambda = -N, q_j.du = -q_j.(u - u_k) (the phase condition: no motion
        along a symmetry's orbit n_j, whose K is singular; the column n_j is not in the range
        of the symmetric K, and R.n_j = 0 by the symmetry, so beta_j -> 0). With
        z = K^{-1} R_lambda and w_j = K^{-1} n_j, du = -y - dlambda z - sum beta_j w_j and a
        small dense system gives (dlambda, beta).
        """
        step, ksp = self._step, self.static.snes.getKSP()
        rate = residual_rate(self.static)  # at model.u = x (the last evaluation) and lambda
        ksp.solve(rate, self._z)
        rate.destroy()
        columns = [self._z]
        for n, _, w in self._null:
            ksp.solve(n, w)
            columns.append(w)
        rows = [(step.c, step.c_lam)] + [(q, 0.0) for _, q, _ in self._null]
        m = len(columns)
        A, b = np.zeros((m, m)), np.zeros(m)
        for i, (row, lam_coef) in enumerate(rows):
            dot = (lambda v, r=row: r.dot(v)) if row is not None else (lambda v: 0.0)
            if i == 0:
                residual = dot(x) - self._c_base + lam_coef * (self._lam - step.base.load_factor)
                residual -= self._sigma
            else:
                residual = dot(x) - self._phase_base[i - 1]
            b[i] = dot(y) - residual
            for j, col in enumerate(columns):
                A[i, j] = (lam_coef if j == 0 else 0.0) - dot(col)
        try:
            coef = np.linalg.solve(A, b)
        except np.linalg.LinAlgError:
            return None
        if not np.all(np.isfinite(coef)) or A[0, 0] == 0.0 and m == 1:
            return None
        for c, col in zip(coef, columns, strict=True):
            y.axpy(c, col)
        return float(coef[0])

    def _precheck(self, x: PETSc.Vec, y: PETSc.Vec) -> bool:
        """Complete SNES's Newton step y = K^{-1} R by the bordering (module docstring)."""
        model = self.model
        dlam = self._bordered(x, y)
        if dlam is None:  # the bordering is singular
            y.set(np.nan)  # SNES stops on the non-finite update: the step is cut
            return True
        self._lam += dlam
        model.set_load_factor(self._lam)
        correct = getattr(model, "correct_step", None)
        if correct is not None:  # the mixed model's gauge (positions untouched)
            correct(x, y)
        return True

    def correct(
        self, step: Step, sigma: float, stay: bool = True, start: Any = None
    ) -> tuple[bool, int, str]:
        """Newton on R = 0, c.(u - u_k) + c_lam (lambda - lambda_k) = sigma from the
        predictor (or from ``start``, a converged state near the solution: ``state``,
        ``load_factor``); the model is left at the last iterate. ``stay``: refuse a
        solution far from the predictor (:data:`MAX_CORRECTION`)."""
        static, model = self.static, self.model
        u = model.u
        base = step.base
        self._step, self._sigma = step, sigma
        owned = self.owned(base.state)
        self._c_base = step.c.dot(owned) if step.c is not None else 0.0
        self._phase_base = [q.dot(owned) for _, q, _ in self._null]
        owned.destroy()
        # the force scale of the step: the residual a load step of size sigma makes
        model.set_load_factor(base.load_factor)
        u.x.array[:] = base.state
        u.x.scatter_forward()
        rate = residual_rate(static)
        reference = abs(sigma) * float(rate.norm())
        rate.destroy()
        self._lam = lam_predicted = base.load_factor + sigma * step.p_lam
        predicted = base.state + sigma * step.p
        u.x.array[:] = predicted
        if start is not None:  # Newton from a nearby converged state (N != 0 there)
            u.x.array[:] = start.state
            self._lam = start.load_factor
        u.x.scatter_forward()
        model.set_load_factor(self._lam)
        static.test.reference = reference if reference > 0 else np.inf
        snes = static.snes
        snes.setLineSearchPreCheck(self._precheck)
        rtol, atol, stol, max_it = snes.getTolerances()
        if start is not None:
            # from a converged state next to a critical point: K is nearly singular, so the
            # state is determined only to round-off over the crossing eigenvalue along its
            # mode, and Newton's steps stay large at the residual's round-off floor; a trial
            # is accepted there, after the first step has met the constraint
            norm = static.floor.jacobian_norm or static.problem.A.norm(PETSc.NormType.INFINITY)
            floor = round_off_bound(u.function_space.mesh.comm, norm, start.state)
            snes.setTolerances(atol=floor, max_it=TRIAL_MAX_IT * max_it)
            static.test.min_it = 1
        try:
            static.problem.solve()
        finally:
            snes.setTolerances(atol=atol, max_it=max_it)
            static.test.min_it = 0
            snes.setLineSearchPreCheck(static.precheck)
        model.set_load_factor(self._lam)
        reason = snes.getConvergedReason()
        its = snes.getIterationNumber()
        self.newton_iterations += its
        fnorm = float(snes.getFunctionNorm())
        finite = np.isfinite(fnorm) and bool(np.all(np.isfinite(u.x.array)))
        small = fnorm <= max(1e-2 * reference, static.floor.floor(base.state))
        label = f"SNES reason {reason}"
        ok = reason > 0 and finite and small and np.isfinite(self._lam)
        if reason > 0 and not small:
            label += f", but ||F|| = {fnorm:.2e} is not small"
        if ok:
            refused = model.state_check()
            if refused is not None:
                ok, label = False, f"{label}, but {refused}"
        if ok and stay and step.c is not None:
            # a corrector that lands far from its predictor has left the path (jumped to
            # another branch across a sharp turn): the step is cut, not accepted
            moved = self.norm2(u.x.array - predicted) + (self._lam - lam_predicted) ** 2
            if np.sqrt(moved) > MAX_CORRECTION * abs(sigma):
                ok = False
                label += (
                    f", but the corrector moved {np.sqrt(moved):.3g} from its predictor (more "
                    f"than {MAX_CORRECTION:g} of the step {abs(sigma):.3g}: another branch)"
                )
        return bool(ok), its, label

    def dot(self, a: tuple[np.ndarray, float], b: tuple[np.ndarray, float]) -> float:
        """<(a_u, a_lam), (b_u, b_lam)> = a_u.M b_u / L^3 + a_lam b_lam."""
        va, vb = self.owned(a[0]), self.owned(b[0])
        self.M.mult(va, self._work)
        value = self._work.dot(vb) / self.scale + a[1] * b[1]
        va.destroy()
        vb.destroy()
        return float(value)

    def tangent(
        self, point: Any, along: tuple[np.ndarray, float] | None = None
    ) -> tuple[np.ndarray, float] | None:
        """The unit tangent (w, 1)/|(w, 1)| of the path at a converged state, K w = -R_lambda
        (K assembled and factorised there), turned to point along ``along`` (the direction of
        travel; None: the load factor increases). None if K could not be factorised."""
        try:
            t = self.first_tangent(point)
        except RuntimeError:
            return None
        if along is not None and self.dot(t, along) < 0:
            t = (-t[0], -t[1])
        return t

    def first_tangent(self, start: Any) -> tuple[np.ndarray, float]:
        """(w, 1) normalised, K w = -R_lambda at the start: the load factor increases."""
        static, model = self.static, self.model
        u = model.u
        u.x.array[:] = start.state
        u.x.scatter_forward()
        model.set_load_factor(start.load_factor)
        A = static.problem.A
        static.snes.computeJacobian(u.x.petsc_vec, A)
        ksp = static.snes.getKSP()
        ksp.setOperators(A, A)
        rate = residual_rate(static)
        w = fem.Function(model.u.function_space)
        ksp.solve(rate, w.x.petsc_vec)
        rate.destroy()
        if ksp.getConvergedReason() < 0:
            raise RuntimeError("the tangent stiffness of the start state could not be factorised")
        if self._null:  # the phase condition q_i.w = 0 (K w + sum n_j beta_j = -R_lambda)
            for n, _, wn in self._null:
                ksp.solve(n, wn)
            G = np.array([[q.dot(wn) for _, _, wn in self._null] for _, q, _ in self._null])
            rhs = np.array([-q.dot(w.x.petsc_vec) for _, q, _ in self._null])
            try:
                beta = np.linalg.solve(G, rhs)
            except np.linalg.LinAlgError as err:
                raise RuntimeError("the phase condition of the tangent is singular") from err
            for coef, (_, _, wn) in zip(beta, self._null, strict=True):
                w.x.petsc_vec.axpy(coef, wn)
        w.x.scatter_forward()
        return self.unit(-w.x.array.copy(), 1.0)

    def destroy(self) -> None:
        self.set_null([])
        for obj in (self.M, self._z, self._work):
            obj.destroy()


__all__ = ["ArclengthCorrector", "Step"]
