"""Newton's tangent for unknowns that are vectors of a length and a direction (a rod's nodal
slopes r' = |r'| d): the Jacobian's vertex blocks taken in polar coordinates.

Why. A slope's direction turns with the section; its length is the stretch. The energy's
Hessian in the Cartesian components q of a slope carries, besides the stiffness, the gradient
g = dE/dq times the curvature of polar coordinates: with E = E~(|q|, d) and an additive
update q + dq, turning d by an angle phi also lengthens q by |q| phi^2/2, and the Hessian
answers that with a coupling of size |g| between the turn and the length. Where g is large
-- a load step's start, where the applied end moment is not yet balanced -- that coupling
drives the slope's length, which only the axial stiffness of the neighbouring cells holds
(EA h, vanishing with the mesh). Measured on the roll-up (EA L^2/EI = 1e4, end moment 2 pi /
16 from the straight state): Newton's first iterate shortened the end slope by 4 % at 1024
elements, a kink whose bending Hessian had eigenvalues of -1e4; the next iterate was 1e9 off,
and the load step was halved, more often the finer the mesh (83, 135, 707 iterations for the
whole roll-up at 64, 1024, 4096 elements).

What. Newton on E(rho_q(dq)) with rho_q the polar update (length |q| + d.dq, direction d
turned by P dq/|q|, P = I - d d^T) has the Hessian H + C, with C from the second-order part of
rho: 1/2 dq.C dq = g.[(d.dq) P dq - |P dq|^2 d/2]/|q|, i.e.

    C = [g_perp d^T + d g_perp^T - (g.d) P] / |q|,   g_perp = P g,

per vertex. For the end moment at a straight end, C cancels the moment's coupling exactly
(g = -M (0, 1), C = [[0, -M], [-M, 0]] against its load stiffness [[0, M], [M, 0]]). The
update stays additive (q + dq): turning the slopes while the positions move along straight
lines put the chords out of step with the slopes (measured: worse than either alone).

Which gradient. g is the residual without the axial energy's part (the model names that term,
``polar_aside``): the axial energy is a function of the stretch of r' inside the cells, for
which the Cartesian components are the natural coordinates, and its residual is what an
iterate's stretch error puts into the slope rows -- at EA L^2/EI = 1e12 an alternating
imbalance of 1e10, which, taken into C, turned the stiffness of every vertex's turn (measured:
the elastica took 142 Newton iterations instead of 26; with the axial part aside, 25-27). So C
= C(G), G = F - F_axial: at equilibrium G = -F_axial, the axial force's share in the slope
rows, which vanishes with the axial force (the roll-up's end moment leaves none) and is small
against the vertex stiffness otherwise (the elastica: 8 iterations per load step at 64 and
1024 elements, as without it). The converged state is judged by the residual F alone: C can
slow a solve down, never change its answer.

Measured (four-field, EA L^2/EI = 1e4): the roll-up (one circle, 16 load steps) in 94, 81, 93
Newton iterations at 64, 1024, 4096 elements without a step cut (before: 83, 135, 707 with 0,
1, 10 cuts); the two-circle roll-up in 20 steps in 146, 121, 121 (before: 142, 410, 383).
"""

from __future__ import annotations

import numpy as np
from petsc4py import PETSc


def polar_blocks(q: np.ndarray, g: np.ndarray) -> np.ndarray:
    """C = [g_perp d^T + d g_perp^T - (g.d) P]/|q| for each row of q and g, shape (n, k, k)
    (module docstring)."""
    length = np.linalg.norm(q, axis=1)
    d = q / length[:, None]
    along = np.einsum("ni,ni->n", g, d)
    g_perp = g - along[:, None] * d
    projector = np.eye(q.shape[1])[None] - d[:, :, None] * d[:, None, :]
    outer = g_perp[:, :, None] * d[:, None, :]
    return (outer + outer.transpose(0, 2, 1) - along[:, None, None] * projector) / length[
        :, None, None
    ]


class PolarTangent:
    """Adds C (:func:`polar_blocks`) to an assembled Jacobian at the given vertex blocks.

    Args:
        blocks: local (process) indices of the owned slope unknowns that no support
            prescribes, shape (n, k): a prescribed row holds u - g, not a gradient.
    """

    def __init__(self, blocks: np.ndarray) -> None:
        self.blocks = np.ascontiguousarray(blocks, dtype=PETSc.IntType)

    def __call__(self, jacobian: PETSc.Mat, state: np.ndarray, residual: np.ndarray) -> None:
        """Add C at ``state`` from ``residual`` = F(state) (owned entries) into the assembled
        ``jacobian`` and assemble it again (collective)."""
        if self.blocks.size:
            q, g = state[self.blocks], residual[self.blocks]
            ok = np.isfinite(g).all(axis=1) & (np.linalg.norm(q, axis=1) > 0)
            rows = self.blocks[ok]
            values = polar_blocks(q[ok], g[ok])
            jacobian.setValuesLocalRCV(rows, rows, values, addv=PETSc.InsertMode.ADD_VALUES)
        jacobian.assemble()


__all__ = ["PolarTangent", "polar_blocks"]
