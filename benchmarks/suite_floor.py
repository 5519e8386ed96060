"""What the hardware allows: this machine's peak rates and the least work of a Newton step.

The floor of one Newton iteration of a banded n x n system with half-bandwidth b, assembled
from n_cells element matrices of size n_e (n_q quadrature points), counts only work that no
implementation can skip:

- flops: the banded LU factorisation 2 n b^2, its two triangular solves 4 n b, and one
  multiply-add per quadrature point for every entry of the element matrix and vector,
  n_cells n_q (2 n_e^2 + 2 n_e);
- bytes: the element matrices and vectors written once, n_cells (n_e^2 + n_e) 8; the global
  matrix (8-byte value + 4-byte column index per non-zero) written by the assembly and read by
  the factorisation, 2 x 12 nnz; the band of the factors written and read by the solves,
  2 x 8 n (2b + 1); four vectors of n doubles (state, residual, update, work).

The time floor is max(flops / DGEMM rate, bytes / copy bandwidth): compute and memory traffic
could at best overlap. n, nnz and b are read from the model's assembled Jacobian (a PETSc
Mat), b under the reverse Cuthill-McKee ordering the serial LU uses (and the natural one).
Small systems fit in cache, where the bandwidth is higher than the measured DRAM copy rate:
there the floor overestimates the least time, so the ratio understates the gap.
"""

from __future__ import annotations

import time

import numpy as np

import fenics_rods  # noqa: F401  (loads MPI before dolfinx, imported in the functions)


def _best(fn, repeats: int) -> float:
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def measure_peak(quick: bool = False) -> dict:
    """DGEMM rate (one thread, as the serial solves run) and the DRAM copy bandwidth."""
    rng = np.random.default_rng(0)
    n = 1000 if quick else 2000
    a, b = rng.random((n, n)), rng.random((n, n))
    dgemm = 2.0 * n**3 / _best(lambda: a @ b, 3)
    size = 2**23 if quick else 2**25  # 64 MB / 256 MB: far beyond the caches
    src = rng.random(size)
    dst = np.empty_like(src)
    copy = 2.0 * src.nbytes / _best(lambda: np.copyto(dst, src), 5)  # read + write
    return {
        "dgemm_flops_per_s": dgemm,
        "copy_bytes_per_s": copy,
        "dgemm_size": n,
        "copy_megabytes": src.nbytes / 2**20,
    }


def matrix_structure(A) -> dict:
    """n, nnz and the half-bandwidth max |i - j| of a sequential PETSc AIJ matrix.

    ``b_rcm`` is the bandwidth under PETSc's reverse Cuthill-McKee ordering (what the serial
    LU factorises), ``b_natural`` under the DOF numbering DOLFINx chose.
    """
    indptr, indices, _ = A.getValuesCSR()
    rows = np.repeat(np.arange(len(indptr) - 1), np.diff(indptr))
    b_natural = int(np.max(np.abs(rows - indices))) if len(indices) else 0
    rperm, cperm = A.getOrdering("rcm")
    position = np.empty(len(indptr) - 1, dtype=np.int64)
    position[rperm.getIndices()] = np.arange(len(position))
    b_rcm = int(np.max(np.abs(position[rows] - position[indices]))) if len(indices) else 0
    rperm.destroy()
    cperm.destroy()
    return {
        "n": int(A.getSize()[0]),
        "nnz": int(len(indices)),
        "b_natural": b_natural,
        "b_rcm": b_rcm,
        "b": min(b_natural, b_rcm),
    }


def jacobian_structure(model, quadrature_points: int) -> dict:
    """Assemble a serial model's Jacobian at its current state and read its structure."""
    from fenics_rods.solvers.assembly import FormSum

    jacobian = FormSum(model.jacobian_forms, model.jit_options)  # the solver's own kernels
    A = jacobian.create_matrix()
    jacobian.matrix(A, model.bcs, diag=1.0)
    A.assemble()
    structure = matrix_structure(A)
    A.destroy()
    space = model.space
    structure["cells"] = int(space.mesh.topology.index_map(1).size_local)
    structure["cell_dofs"] = int(space.dofmap.dof_layout.num_dofs * space.dofmap.bs)
    structure["quadrature_points"] = int(quadrature_points)
    return structure


def gauss_points(degree: int) -> int:
    """Points of the Gauss rule exact to ``degree`` (degree 4: 3 points)."""
    return degree // 2 + 1


def newton_floor(structure: dict, peak: dict) -> dict:
    """Least flops, bytes and time of one Newton iteration (module docstring)."""
    n, nnz, b = structure["n"], structure["nnz"], structure["b"]
    cells, ne, nq = structure["cells"], structure["cell_dofs"], structure["quadrature_points"]
    lu_flops = 2.0 * n * b * b + 4.0 * n * b
    assembly_flops = cells * nq * (2.0 * ne * ne + 2.0 * ne)
    flops = lu_flops + assembly_flops
    nbytes = 8.0 * cells * (ne * ne + ne) + 2 * 12.0 * nnz + 2 * 8.0 * n * (2 * b + 1) + 4 * 8.0 * n
    floor = {"flops": flops, "lu_flops": lu_flops, "bytes": nbytes}
    _floor_time(floor, peak)
    return floor


def _floor_time(floor: dict, peak: dict) -> None:
    floor["time_flops_s"] = floor["flops"] / peak["dgemm_flops_per_s"]
    floor["time_bytes_s"] = floor["bytes"] / peak["copy_bytes_per_s"]
    floor["floor_s"] = max(floor["time_flops_s"], floor["time_bytes_s"])
    floor["bound"] = "memory" if floor["time_bytes_s"] >= floor["time_flops_s"] else "compute"


def apply_peak(sections: dict, peak: dict) -> None:
    """(Re)compute every row's floor and ratio at ``peak`` from its stored flops and bytes, so
    that all sections share one peak (the best seen) whatever the load when each was run."""
    for r in sections.get("statics", {}).get("rows", []):
        _floor_time(r["floor"], peak)
        r["floor_ms_per_iteration"] = 1e3 * r["floor"]["floor_s"]
        r["floor_ratio"] = r["ms_per_iteration"] / r["floor_ms_per_iteration"]
    for r in sections.get("dynamics", {}).get("rows", []):
        _floor_time(r["floor"], peak)
        r["floor_ms_per_step"] = 1e3 * r["floor"]["floor_s"] * max(r["its_per_step"], 1.0)
        r["floor_ratio"] = r["ms_per_step"] / r["floor_ms_per_step"] if r["converged"] else None
    for r in sections.get("profile", {}).get("rows", []):
        _floor_time(r["floor"], peak)


__all__ = [
    "apply_peak",
    "gauss_points",
    "jacobian_structure",
    "matrix_structure",
    "measure_peak",
    "newton_floor",
]
