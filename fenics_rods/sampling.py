"""The solved model's own centreline and energy, evaluated for comparison with references.

The cubic Hermite centreline (``model.line.r``, UFL) is evaluated at Gauss points of every
cell and at the vertices (with its slope r'), so errors see the interpolant between the nodes,
not only the nodal values. It knows models and DOLFINx, no scene; the results are NumPy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI

#: Gauss points per cell of the centreline errors (the vertices are added for the max norm)
GAUSS_POINTS = 6


@dataclass
class Samples:
    """The discrete centreline at points of every cell.

    Attributes:
        S: reference arc length at the points, shape (n,).
        r: the Hermite interpolant r_h(S) there, shape (n, 3).
        weights: quadrature weights of the integral over S (0 at the vertices), shape (n,).
        nodes: arc length, position and slope r' at the vertices, shapes (m,), (m, 3), (m, 3),
            sorted by S (they define the interpolant exactly: a cubic Hermite spline in S).
    """

    S: np.ndarray
    r: np.ndarray
    weights: np.ndarray
    nodes: tuple[np.ndarray, np.ndarray, np.ndarray]


def sample_centreline(model, gauss_points: int = GAUSS_POINTS) -> Samples:
    """r_h, r_h' and S at the vertices and Gauss points of every owned cell (all ranks' cells
    on every rank)."""
    mesh = model.rod.mesh
    xg, wg = np.polynomial.legendre.leggauss(gauss_points)
    points = np.concatenate([[0.0, 1.0], 0.5 * (xg + 1.0)])[:, None]
    weights = np.concatenate([[0.0, 0.0], 0.5 * wg])
    line = model.line
    arclength = model.rod.cell_arclength  # S per cell, as the interpolant sees it
    values = ufl.as_vector(
        [line.r[i] for i in range(3)] + [line.r_s[i] for i in range(3)] + [arclength]
    )
    expression = fem.Expression(values, points, jit_options=model.jit_options)
    cells = np.arange(mesh.topology.index_map(mesh.topology.dim).size_local, dtype=np.int32)
    local = np.asarray(expression.eval(mesh, cells)).reshape(cells.size, points.shape[0], 7)
    data = np.concatenate(mesh.comm.allgather(local), axis=0)
    S = data[:, :, 6]
    h = np.abs(S[:, 1] - S[:, 0])
    nodes_S = np.concatenate([S[:, 0], S[:, 1]])
    nodes_r = np.concatenate([data[:, 0, :3], data[:, 1, :3]])
    nodes_rs = np.concatenate([data[:, 0, 3:6], data[:, 1, 3:6]])
    unique, first = np.unique(nodes_S, return_index=True)
    return Samples(
        S=S.ravel(),
        r=data[:, :, :3].reshape(-1, 3),
        weights=(h[:, None] * weights[None, :]).ravel(),
        nodes=(unique, nodes_r[first], nodes_rs[first]),
    )


def stored_energy(model) -> float:
    """The model's stored energy at its state (its own quadrature rules)."""
    form = fem.form(model.energy, jit_options=model.jit_options)
    return float(model.rod.comm.allreduce(fem.assemble_scalar(form), op=MPI.SUM))


__all__ = ["GAUSS_POINTS", "Samples", "sample_centreline", "stored_energy"]
