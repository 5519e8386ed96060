"""Residuals and Jacobians given as sums of forms, each compiled on its own, and the SNES
wiring of such a sum (DOLFINx's NonlinearProblem takes one form).

Why sums: a model's internal energy depends on its principle and discretisation only, its
loads on the scene. Compiled as one form, every new combination of loads recompiled the whole
(and largest) kernel; compiled apart, the internal kernel is one per principle and options,
shared by every scene through the JIT cache, and each load kernel is small.

All forms of a sum act on the same space; the first (the internal energy, cell integrals on
every cell) sets the matrix sparsity, which contains that of the others (cell, vertex-rule or
end integrals couple unknowns of one cell only). Supports: each form is assembled with the
Dirichlet rows and columns removed and the diagonal inserted (not added), so the sum has the
diagonal once.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
import ufl
from dolfinx import fem
from dolfinx.fem.petsc import (
    apply_lifting,
    assemble_matrix,
    assemble_vector,
    assign,
    create_matrix,
    create_vector,
    set_bc,
)
from petsc4py import PETSc


class FormSum:
    """A sum of forms of one rank, compiled term by term (empty terms dropped).

    Args:
        forms: the terms; the first sets the sparsity of a bilinear sum.
        jit_options: compile options of every term.
    """

    def __init__(self, forms: Sequence[ufl.Form], jit_options: dict | None = None) -> None:
        kept = [(i, f) for i, f in enumerate(forms) if not f.empty()]
        if not kept:
            raise ValueError("a sum of forms needs a non-empty term")
        #: the position of each compiled term in ``forms``
        self.indices = [i for i, _ in kept]
        self.forms = [fem.form(f, jit_options=jit_options) for _, f in kept]

    def vector(self, b: PETSc.Vec, terms: Sequence[int] | None = None) -> None:
        """Add the sum's vector into b (owned and ghost entries; scatter afterwards); only
        the ``terms`` given (positions in the forms the sum was made of), if given."""
        for i, form in zip(self.indices, self.forms, strict=True):
            if terms is None or i in terms:
                assemble_vector(b, form)

    def matrix(self, A: PETSc.Mat, bcs: Sequence[fem.DirichletBC] = (), diag: float = 1.0) -> None:
        """Add the sum's matrix into A (the caller zeroes and assembles A).

        DOLFINx adds a form's entries and then inserts the Dirichlet diagonal; PETSc cannot
        mix the two modes without an assembly in between (measured: the next form's added
        entries were lost), so each term is flushed before the next one is added.
        """
        flush = PETSc.Mat.AssemblyType.FLUSH
        for form in self.forms:
            assemble_matrix(A, form, bcs=list(bcs), diag=diag)
            A.assemblyBegin(flush)
            A.assemblyEnd(flush)

    def lift(
        self, b: PETSc.Vec, bcs: Sequence[fem.DirichletBC], x0: PETSc.Vec, alpha: float
    ) -> None:
        """b -= alpha A (g - x0) for every term A of the (bilinear) sum; nothing where x0
        holds every prescribed value on this rank (ghosts included): A (g - x0) is then
        exactly zero here (after Newton's first step it always is; on a 2-element rod the
        lifting made a quarter of each residual's assembly calls). Local: each rank's
        lifting touches its own cells only."""
        with x0.localForm() as local:
            values = local.array_r
            gap = np.zeros_like(values)
            for bc in bcs:
                bc.set(gap, x0=values, alpha=1.0)
        if not gap.any():
            return
        for form in self.forms:
            apply_lifting(b, [form], bcs=[list(bcs)], x0=[x0], alpha=alpha)

    def create_matrix(self) -> PETSc.Mat:
        return create_matrix(self.forms[0])

    def scalar(self, comm) -> float:
        """The global value of a scalar sum (all ranks)."""
        from mpi4py import MPI

        local = sum(fem.assemble_scalar(form) for form in self.forms)
        return float(comm.allreduce(local, op=MPI.SUM))


class SummedProblem:
    """F(u) = 0 for SNES, F and its Jacobian sums of forms (the same residual, lifting and
    Dirichlet handling as DOLFINx's NonlinearProblem: the Newton step moves prescribed values
    to their targets in one step, the lifting carries that into the other rows).

    Args:
        residual, jacobian: the two sums.
        u: the unknown the forms are written in.
        bcs: the Dirichlet conditions.
        prefix: the SNES options prefix.
        options: SNES/KSP/PC options under the prefix (applied, then removed from the
            global options database).
    """

    def __init__(
        self,
        residual: FormSum,
        jacobian: FormSum,
        u: fem.Function,
        bcs: Sequence[fem.DirichletBC],
        prefix: str,
        options: dict,
    ) -> None:
        self.F, self.J, self.u, self.bcs = residual, jacobian, u, list(bcs)
        #: called with (J, x) after each Jacobian assembly (a stopping test's measurements)
        self.on_jacobian: Callable[[PETSc.Mat, PETSc.Vec], None] | None = None
        #: called with (J, x, G(x)) (owned entries) on the assembled Jacobian, to change it by
        #: O(||F||) (fenics_rods.solvers.polar); it assembles J again. G is F without the
        #: residual terms in ``aside`` (their positions in the residual's forms)
        self.tangent_correction: Callable[[PETSc.Mat, np.ndarray, np.ndarray], None] | None = None
        self.aside: tuple[int, ...] = ()
        self._evaluated: tuple[np.ndarray, np.ndarray] | None = None  # the last (x, G(x))
        self.A = jacobian.create_matrix()
        self._f_work: PETSc.Vec | None = None
        self.b = create_vector(u.function_space)
        self.x = create_vector(u.function_space)
        self.solver = PETSc.SNES().create(self.A.comm)
        self.solver.setFunction(self._residual, self.b)
        self.solver.setJacobian(self._jacobian, self.A, self.A)
        self.solver.setOptionsPrefix(prefix)
        opts = PETSc.Options()
        opts.prefixPush(prefix)
        for key, value in options.items():
            opts[key] = value
        self.solver.setFromOptions()
        for key in options:
            del opts[key]
        opts.prefixPop()

    def _residual(self, snes: PETSc.SNES, x: PETSc.Vec, b: PETSc.Vec) -> None:
        x.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        assign(x, self.u)
        with b.localForm() as local:
            local.set(0.0)
        aside = self.aside if self.tangent_correction is not None else ()
        if aside:  # assembled apart and added: G = F - (those terms) at no extra assembly
            part = self._work_vector()
            with part.localForm() as local:
                local.set(0.0)
            self.F.vector(part, aside)
            part.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
            rest = [i for i in self.F.indices if i not in aside]
            self.F.vector(b, rest)
        else:
            self.F.vector(b)
        self.J.lift(b, self.bcs, x, -1.0)
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        if self.tangent_correction is not None:
            kept = b.array_r.copy()  # G: the prescribed rows are not read
            self._evaluated = (x.array_r.copy(), kept)
        if aside:
            b.axpy(1.0, part)
        set_bc(b, self.bcs, x0=x, alpha=-1.0)
        b.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)

    def _jacobian(self, snes: PETSc.SNES, x: PETSc.Vec, J: PETSc.Mat, P: PETSc.Mat) -> None:
        x.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        assign(x, self.u)
        J.zeroEntries()
        self.J.matrix(J, self.bcs, diag=1.0)
        J.assemble()
        if self.tangent_correction is not None:
            self.tangent_correction(J, x.array_r, self._residual_at(snes, x))
        if self.on_jacobian is not None:
            self.on_jacobian(J, x)

    def _residual_at(self, snes: PETSc.SNES, x: PETSc.Vec) -> np.ndarray:
        """G(x), owned entries: SNES evaluates F at each iterate before its Jacobian, so the
        last residual computed is usually at x (compared by value: SNES moves iterates between
        vectors); else it is computed (collective: every rank agrees on which)."""
        evaluated = self._evaluated
        same = evaluated is not None and np.array_equal(evaluated[0], x.array_r)
        if self.A.comm.tompi4py().allreduce(int(not same)) == 0:
            return evaluated[1]
        work = self.b.duplicate()
        try:
            self._residual(snes, x, work)
        finally:
            work.destroy()
        return self._evaluated[1]

    def _work_vector(self) -> PETSc.Vec:
        if self._f_work is None:
            self._f_work = self.b.duplicate()
        return self._f_work

    def solve(self) -> None:
        """Newton from the current u; u holds the last iterate afterwards."""
        assign(self.u, self.x)
        self.solver.solve(None, self.x)
        self.x.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        assign(self.x, self.u)

    def destroy(self) -> None:
        """Release the PETSc objects (collective)."""
        for obj in (self.solver, self.A, self.b, self.x, self._f_work):
            if obj is not None:
                obj.destroy()


__all__ = ["FormSum", "SummedProblem"]
