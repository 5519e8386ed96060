"""Stability of an equilibrium: the number of negative eigenvalues of the tangent stiffness.

An equilibrium is stable when the second variation of the energy is positive on the admissible
variations, i.e. when the tangent K (the model's Jacobian at the state) restricted to the free
unknowns is positive definite. The count of its negative eigenvalues is the inertia of an
LDL^T factorisation (Sylvester's law): MUMPS's symmetric-indefinite Cholesky reports its
negative pivots (ICNTL(13) = 1 keeps the root node off ScaLAPACK so that the count is exact;
PETSc's ksp/tests/ex33.c). Supports enter as identity rows, which add positive pivots only, so
Dirichlet rows never enter the count. The mixed model's gauge block is positive definite at an
equilibrium (fenics_rods.forms.mixed), so it adds none either.

The lowest eigenvalues are those of K x = lambda M x with M the metric int |dr|^2 dS of the
centreline (shift-and-invert about 0 with SLEPc): a scale-aware measure of how close to
critical the state is. A non-symmetric K (a dead moment in 3D is not conservative) has no
inertia; its count is then that of the computed eigenvalues with negative real part.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import ufl
from dolfinx import fem
from dolfinx.fem.petsc import assemble_matrix
from petsc4py import PETSc
from slepc4py import SLEPc

from fenics_rods.solvers.assembly import FormSum

log = logging.getLogger(__name__)

PREFIX = "rods_stability_"


@dataclass
class Stability:
    """The stability of one state."""

    stable: bool
    negative_eigenvalues: int
    lowest_eigenvalues: list[float]
    method: str
    #: zero (null) pivots met: a neutral direction (e.g. an unloaded rigid rotation)
    zero_eigenvalues: int = 0
    solve_time: float = 0.0
    notes: list[str] = field(default_factory=list)
    #: eigenvalues below this in magnitude were taken for neutral directions (0: none)
    neutral: float = 0.0

    @property
    def nearest(self) -> float:
        """The computed eigenvalue nearest 0 that is not neutral (the one that crosses at a
        critical point)."""
        regular = [v for v in self.lowest_eigenvalues if abs(v) >= self.neutral]
        return min(regular or self.lowest_eigenvalues, key=abs)

    def as_dict(self) -> dict:
        return {
            "stable": self.stable,
            "negative_eigenvalues": self.negative_eigenvalues,
            "zero_eigenvalues": self.zero_eigenvalues,
            "lowest_eigenvalues": self.lowest_eigenvalues,
            "method": self.method,
        } | ({"notes": self.notes} if self.notes else {})


class StabilityCheck:
    """Counts the negative eigenvalues of a model's tangent at its current state.

    Args:
        jacobian: the tangent stiffness as a sum of forms (the model's ``jacobian_forms``).
        metric: a symmetric positive semi-definite form for the lowest eigenvalues.
        bcs: the supports (their rows are identity rows of K and zero rows of M).
        count: how many of the lowest eigenvalues to report (0: none, the inertia only).
        jit_options: compile options of the forms.
    """

    def __init__(
        self,
        jacobian: Sequence[ufl.Form],
        metric: ufl.Form,
        bcs: list[fem.DirichletBC],
        count: int = 3,
        jit_options: dict | None = None,
    ) -> None:
        self.K_sum = FormSum(jacobian, jit_options)
        self.M_form = fem.form(metric, jit_options=jit_options)
        self.bcs = bcs
        self.count = count
        self.K = self.K_sum.create_matrix()
        self.M = assemble_matrix(self.M_form, bcs=bcs, diag=0.0)
        self.M.assemble()
        #: the eigenvector of the eigenvalue nearest 0 of the last call (None: none computed)
        self.nearest_mode: PETSc.Vec | None = None
        #: eigenvalues below this in magnitude are neutral directions, a symmetry of the state
        #: (their sign is round-off): neither counted as unstable nor taken as the nearest
        self.neutral = 0.0
        #: the eigenvectors of the neutral eigenvalues of the last call
        self.neutral_modes: list[PETSc.Vec] = []

    def __call__(self) -> Stability:
        t0 = time.perf_counter()
        K = self.K
        K.zeroEntries()
        self.K_sum.matrix(K, self.bcs, diag=1.0)
        K.assemble()
        # M, the metric of the reference centreline, is assembled once (it does not change)
        scale = K.norm(PETSc.NormType.INFINITY)
        symmetric = bool(K.isSymmetric(1e-9 * scale))
        inertia: tuple[int, int] | None = None
        lowest = []
        if self.count:
            lowest, inertia = self._lowest(symmetric)
        if symmetric:
            # the shift-and-invert's own LDL^T factorisation of K (shift 0) gives the inertia;
            # a second factorisation only if it did not (measured: half the check's time)
            negative, zero = inertia if inertia is not None else self._inertia()
            method = "inertia (LDL^T, MUMPS)"
        else:
            negative = sum(1 for v in lowest if v < 0)
            zero = 0
            method = f"eigenvalues (the {len(lowest)} nearest 0; the tangent is not symmetric)"
        notes = []
        if zero:
            notes.append(
                f"{zero} zero pivot(s): a neutral direction (an unrestrained rigid motion)"
            )
        neutral = [v for v in lowest if abs(v) < self.neutral]
        if neutral:
            # the inertia may count a neutral pivot either way: the count is that of the
            # clearly negative computed eigenvalues (all of them, if the inertia has no more)
            if negative <= len(lowest):
                negative = sum(1 for v in lowest if v <= -self.neutral)
            zero += len(neutral)
            notes.append(
                f"{len(neutral)} neutral direction(s) (|eigenvalue| below {self.neutral:.3g}): "
                "a symmetry of the state, not counted as unstable"
            )
        return Stability(
            stable=negative == 0 and zero == 0,
            negative_eigenvalues=int(negative),
            lowest_eigenvalues=[float(v) for v in lowest],
            method=method,
            zero_eigenvalues=int(zero),
            solve_time=time.perf_counter() - t0,
            notes=notes,
            neutral=self.neutral,
        )

    def _inertia(self) -> tuple[int, int]:
        """(negative, zero) pivots of the LDL^T factorisation of K."""
        K = self.K
        K.setOption(PETSc.Mat.Option.SYMMETRIC, True)
        opts = PETSc.Options()
        options = {
            "ksp_type": "preonly",
            "pc_type": "cholesky",
            "pc_factor_mat_solver_type": "mumps",
            "mat_mumps_icntl_13": 1,  # exact inertia: no ScaLAPACK on the root node
            "mat_mumps_icntl_24": 1,  # detect null pivots
            "mat_mumps_cntl_3": 1e-12,  # the null-pivot threshold, relative to ||K||
        }
        for key, value in options.items():
            opts[PREFIX + key] = value
        ksp = PETSc.KSP().create(K.comm)
        ksp.setOptionsPrefix(PREFIX)
        ksp.setOperators(K)
        ksp.setFromOptions()
        try:
            ksp.setUp()  # the factor reads its MUMPS options here
        finally:
            for key in options:
                del opts[PREFIX + key]
        negative, zero, _ = ksp.getPC().getFactorMatrix().getInertia()
        ksp.destroy()
        return int(negative), int(zero)

    def _lowest(self, symmetric: bool) -> tuple[list[float], tuple[int, int] | None]:
        """The ``count`` eigenvalues of K x = lambda M x nearest 0 (M-normalised), and for a
        symmetric K the (negative, zero) pivots of the LDL^T factorisation the
        shift-and-invert about 0 used (None where it could not be read)."""
        eps = SLEPc.EPS().create(self.K.comm)
        eps.setOperators(self.K, self.M)
        eps.setProblemType(SLEPc.EPS.ProblemType.GHEP if symmetric else SLEPc.EPS.ProblemType.GNHEP)
        eps.setDimensions(self.count)
        eps.setTarget(0.0)
        eps.setWhichEigenpairs(SLEPc.EPS.Which.TARGET_MAGNITUDE)
        st = eps.getST()
        st.setType(SLEPc.ST.Type.SINVERT)
        st.setShift(0.0)
        ksp = st.getKSP()
        ksp.setType("preonly")
        pc = ksp.getPC()
        inertia = None
        options: dict[str, object] = {}
        if symmetric:  # MUMPS's LDL^T, with the exact-inertia settings of _inertia
            self.K.setOption(PETSc.Mat.Option.SYMMETRIC, True)
            pc.setType("cholesky")
            options = {
                "st_mat_mumps_icntl_13": 1,
                "st_mat_mumps_icntl_24": 1,
                "st_mat_mumps_cntl_3": 1e-12,
            }
        else:
            pc.setType("lu")
        pc.setFactorSolverType("mumps")
        opts = PETSc.Options()
        for key, value in options.items():
            opts[PREFIX + key] = value
        eps.setOptionsPrefix(PREFIX)
        eps.setTolerances(1e-10, 500)
        if self.nearest_mode is not None:  # one vector per check, not one per call
            self.nearest_mode.destroy()
            self.nearest_mode = None
        for mode in self.neutral_modes:
            mode.destroy()
        self.neutral_modes = []

        try:
            try:
                eps.setFromOptions()
                eps.setUp()  # the factor reads its MUMPS options here
            finally:
                for key in options:
                    del opts[PREFIX + key]
            eps.solve()
            if symmetric:
                negative, zero, _ = pc.getFactorMatrix().getInertia()
                inertia = (int(negative), int(zero))
            pairs = sorted((eps.getEigenvalue(i).real, i) for i in range(eps.getConverged()))
            values = [v for v, _ in pairs]
            if pairs:  # the mode of the eigenvalue nearest 0 (critical points: its kind)
                self.nearest_mode = self.K.createVecRight()
                regular = [p for p in pairs if abs(p[0]) >= self.neutral] or pairs
                eps.getEigenvector(min(regular, key=lambda p: abs(p[0]))[1], self.nearest_mode)
                for value, i in pairs:
                    if abs(value) < self.neutral:
                        self.neutral_modes.append(self.K.createVecRight())
                        eps.getEigenvector(i, self.neutral_modes[-1])

        except PETSc.Error as err:  # a singular K at the shift: reported, not raised
            log.warning("stability: the lowest eigenvalues were not computed (%s)", err)
            values = []
        eps.destroy()
        return values[: self.count], inertia

    def destroy(self) -> None:
        """Release the PETSc matrices (collective)."""
        self.K.destroy()
        self.M.destroy()
        if self.nearest_mode is not None:
            self.nearest_mode.destroy()
        for mode in self.neutral_modes:
            mode.destroy()


__all__ = ["Stability", "StabilityCheck"]
