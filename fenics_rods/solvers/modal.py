"""Vibration modes: the generalised eigenproblem K x = omega^2 M x with SLEPc (shift-and-invert).

K is the model's Jacobian at its current state (the reference, or a solved static state: then
the modes are pre-stressed) and M the second derivative of its kinetic energy. Supports enter
as rows of the identity in K and of zero in M, so their eigenvalues are infinite and never
found by shift-and-invert about a finite target. Measured on a clamped-free beam (notes):
fourth-order convergence of the Euler-Bernoulli frequencies.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import ufl
from dolfinx import fem
from dolfinx.fem.petsc import assemble_matrix
from mpi4py import MPI
from petsc4py import PETSc
from slepc4py import SLEPc

from fenics_rods.errors import ConvergenceError
from fenics_rods.solvers.assembly import FormSum

log = logging.getLogger(__name__)

PREFIX = "rods_modal_"


def default_options(comm_size: int) -> dict[str, str | int | float]:
    """EPS/ST options of the modal solver (overridable with the prefix rods_modal_)."""
    return {
        "eps_type": "krylovschur",
        "eps_tol": 1e-12,
        "eps_max_it": 500,
        "st_type": "sinvert",
        "st_ksp_type": "preonly",
        "st_pc_type": "lu",
        "st_pc_factor_mat_solver_type": "mumps",
    }


@dataclass
class ModalResult:
    """Eigenpairs, sorted by omega^2."""

    omega_squared: np.ndarray
    modes: list[fem.Function]
    symmetric: bool
    #: wall time of assembly and the eigensolve [s] (without compiling the forms)
    solve_time: float
    #: wall time of compiling the stiffness and mass forms [s] (near 0 with a warm JIT cache)
    jit_time: float = 0.0
    #: each omega^2's round-off bound relative to |omega^2| (:func:`round_off_bounds`)
    round_off: np.ndarray | None = None

    @property
    def omega(self) -> np.ndarray:
        """Angular frequencies sqrt(omega^2) (negative omega^2, an unstable state, gives nan)."""
        with np.errstate(invalid="ignore"):
            return np.where(self.omega_squared >= 0, np.sqrt(self.omega_squared), np.nan)


def solve_modes(
    stiffness: Sequence[ufl.Form],
    mass: ufl.Form,
    bcs: list[fem.DirichletBC],
    space: fem.FunctionSpace,
    count: int,
    petsc_options: dict | None = None,
    target: float = 0.0,
    jit_options: dict | None = None,
) -> ModalResult:
    """The ``count`` eigenpairs with omega^2 nearest ``target`` (M-normalised modes);
    ``stiffness`` is the tangent as a sum of forms (the model's ``jacobian_forms``).

    Raises:
        ConvergenceError: SLEPc found fewer than ``count`` converged pairs.
    """
    t_jit = time.perf_counter()
    stiffness_sum = FormSum(stiffness, jit_options)
    mass_form = fem.form(mass, jit_options=jit_options)
    t0 = time.perf_counter()
    jit_time = t0 - t_jit
    K = stiffness_sum.create_matrix()
    stiffness_sum.matrix(K, bcs, diag=1.0)
    K.assemble()
    M = assemble_matrix(mass_form, bcs=bcs, diag=0.0)
    M.assemble()
    symmetric = bool(K.isSymmetric(1e-9 * K.norm(PETSc.NormType.INFINITY)))

    try:  # the lowest ``count`` of the converged pairs
        values, modes = eigenpairs(
            K, M, space, count, options=petsc_options, target=target, symmetric=symmetric
        )
        values, modes = values[:count], modes[:count]
        bounds = round_off_bounds(K, M, values, modes)
    finally:
        K.destroy()
        M.destroy()
    log.info("%d modes in %.3f s", count, time.perf_counter() - t0)
    return ModalResult(values, modes, symmetric, time.perf_counter() - t0, jit_time, bounds)


def round_off_bounds(
    K: PETSc.Mat, M: PETSc.Mat, values: np.ndarray, modes: list[fem.Function]
) -> np.ndarray:
    """eps |x|^T |K| |x| / |x^T M x| / |omega^2| of each pair: the change of omega^2 that a
    perturbation of every entry of K by its own round-off (|dK_ij| <= eps |K_ij|, what
    assembling it in double precision leaves) can make, to first order (the Rayleigh quotient
    of a symmetric definite pencil; for an indefinite M, linear buckling's, an estimate). For
    this fourth-order problem it grows like N^4."""
    absolute = K.duplicate(copy=True)
    indptr, indices, data = K.getValuesCSR()
    absolute.setValuesCSR(indptr, indices, np.abs(data))
    absolute.assemble()
    work, magnitude = M.createVecLeft(), M.createVecRight()
    out = []
    for value, mode in zip(values, modes, strict=True):
        x = mode.x.petsc_vec
        M.mult(x, work)
        mass = abs(x.dot(work))
        magnitude.array[:] = np.abs(x.array_r)
        absolute.mult(magnitude, work)
        bound = np.finfo(float).eps * magnitude.dot(work) / mass if mass > 0 else np.inf
        out.append(bound / abs(value) if value != 0 else np.inf)
    for obj in (absolute, work, magnitude):
        obj.destroy()
    return np.array(out)


def eigenpairs(
    A: PETSc.Mat,
    B: PETSc.Mat,
    space: fem.FunctionSpace,
    count: int,
    options: dict | None = None,
    target: float = 0.0,
    symmetric: bool = True,
    what: str = "modes",
) -> tuple[np.ndarray, list[fem.Function]]:
    """The eigenpairs of A x = mu B x that SLEPc converged, at least ``count`` with mu nearest
    ``target`` (shift-and-invert: A - target B is factorised), sorted by mu. ``symmetric``:
    A symmetric and B positive semi-definite (GHEP), else a general pencil (GNHEP; the real
    parts are returned). Options take the prefix rods_modal_ over :func:`default_options`.

    Raises:
        ConvergenceError: SLEPc converged fewer than ``count`` pairs.
    """
    comm = space.mesh.comm
    options = default_options(comm.size) | (options or {})
    opts = PETSc.Options()
    for key, value in options.items():
        opts[PREFIX + key] = value
    eps = SLEPc.EPS().create(comm)
    eps.setOptionsPrefix(PREFIX)
    eps.setOperators(A, B)
    eps.setProblemType(SLEPc.EPS.ProblemType.GHEP if symmetric else SLEPc.EPS.ProblemType.GNHEP)
    eps.setDimensions(count)
    eps.setTarget(target)
    eps.setWhichEigenpairs(SLEPc.EPS.Which.TARGET_MAGNITUDE)
    eps.getST().setShift(target)
    eps.setFromOptions()
    for key in options:
        del opts[PREFIX + key]
    eps.solve()
    nconv = eps.getConverged()
    if nconv < count:
        reason = eps.getConvergedReason()
        eps.destroy()
        raise ConvergenceError(
            f"SLEPc converged {nconv} of {count} {what} (reason {reason}): "
            "raise rods_modal_eps_max_it or ask for fewer"
        )
    values, vectors = [], []
    vr = A.createVecRight()
    for i in range(nconv):
        value = eps.getEigenpair(i, vr)
        vector = fem.Function(space, name=f"mode_{i + 1}")
        vector.x.petsc_vec.array[:] = vr.array_r
        vector.x.scatter_forward()
        values.append(value.real)
        vectors.append(vector)
    eps.destroy()
    vr.destroy()
    order = np.argsort(values)
    return np.array(values)[order], [vectors[i] for i in order]


def mode_fractions(
    modes: list[fem.Function], placeholder: fem.Function, forms: dict[str, fem.Form]
) -> list[dict[str, float]]:
    """Normalised values of compiled scalar forms of a mode, e.g. the model's motion measures.

    ``forms`` are written in ``placeholder``; each mode is copied into it in turn.
    """
    comm = placeholder.function_space.mesh.comm
    shares = []
    for mode in modes:
        placeholder.x.array[:] = mode.x.array
        values = {n: comm.allreduce(fem.assemble_scalar(f), op=MPI.SUM) for n, f in forms.items()}
        total = sum(abs(v) for v in values.values()) or 1.0
        shares.append({name: abs(v) / total for name, v in values.items()})
    return shares


def classify(share: dict[str, float]) -> str:
    """The name holding more than 90 % of a mode's share, else "mixed"."""
    name, value = max(share.items(), key=lambda kv: kv[1])
    return name if value > 0.9 else "mixed"
