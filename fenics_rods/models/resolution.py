"""State checks: converged states the mesh does not resolve are refused (spurious discrete
equilibria), so that the load stepping cuts the step or the run says why it stopped.

Each check compiles its cell-wise forms on first use (JIT time, counted as such) and returns
None for a resolved state or the reason it is not, in words a user can act on.
"""

from __future__ import annotations

import numpy as np
import ufl
from dolfinx import fem
from mpi4py import MPI

from fenics_rods import kinematics
from fenics_rods.forms.axial import REDUCED_AXIAL_DEGREE

#: a cell's section turning by more than this relative to its neighbour is unresolved [rad]
MAX_CELL_DRILL = np.pi / 2
#: a vertex frame turning by more than this in one load step is a jump [rad]
MAX_STEP_TURN = 0.75 * np.pi


class CellValues:
    """Cell averages of UFL expressions on a model's mesh (owned cells), compiled once.

    One form on a blocked DG0 space, a component per expression and one for the cell's length
    (each with its own quadrature degree): one kernel to compile and one assembly per check,
    not one of each per expression (measured: ~0.2 s of cold JIT each).
    """

    def __init__(self, model, exprs: dict[str, tuple[ufl.core.expr.Expr, int]]) -> None:
        domain = model.rod.mesh
        parts = [(1.0, 2), *exprs.values()]  # component 0: the cell's length
        cells = fem.functionspace(domain, ("DG", 0, (len(parts),)))
        w = ufl.TestFunction(cells)
        jac = model.line.jacobian
        form = sum(expr * w[k] * jac * model.dx(degree) for k, (expr, degree) in enumerate(parts))
        self.form = fem.form(form, jit_options=model.jit_options)
        self.names = list(exprs)
        self.owned = cells.dofmap.index_map.size_local
        self.size = self._assembled()[:, 0].copy()
        self.comm = model.rod.comm

    def _assembled(self) -> np.ndarray:
        values = fem.assemble_vector(self.form).array
        return values.reshape(-1, len(self.names) + 1)[: self.owned]

    def means(self) -> dict[str, np.ndarray]:
        """name -> the cell means of each expression (owned cells)."""
        size = np.maximum(self.size, 1e-300)
        values = self._assembled()
        return {name: values[:, k + 1] / size for k, name in enumerate(self.names)}

    def largest(self, values: np.ndarray) -> float:
        return float(self.comm.allreduce(float(np.max(values, initial=0.0)), op=MPI.MAX))


class ResolutionCheck:
    """The checks of the centreline, for every principle.

    - A cell whose tangent turns by more than half a turn (a loop inside the cubic).
    - The reduced axial rule's mode: a cell whose axial strain is large between its two Gauss
      points but small at them (mean eps^2 of a full rule > 1e-2 and > 10 x that of the
      reduced rule). Measured: the roll-up M L/EI = 2 pi on 4 elements "converged" with
      |r'| = 2.5 to 4.7 in every cell, the tip 0.11 L from the clamp.
    """

    def __init__(self, model) -> None:
        self.model = model
        self.cells: CellValues | None = None
        #: more cell quantities (name -> (expression, degree)) compiled into the same form,
        #: before the first check (a section frame's drill angle: :class:`FrameCheck`)
        self.extra: dict[str, tuple[ufl.core.expr.Expr, int]] = {}

    def _compile(self) -> CellValues:
        model, line = self.model, self.model.line
        k2 = kinematics.curvature_squared(line.r_s, line.r_ss)
        exprs = {"turning": (ufl.sqrt(ufl.max_value(k2, 0.0)), model.quadrature.degree)}
        if model.quadrature.axial == "reduced":
            eps2 = kinematics.axial_strain(line.r_s) ** 2
            exprs["eps2_full"] = (eps2, 8)
            exprs["eps2_reduced"] = (eps2, REDUCED_AXIAL_DEGREE)
        return CellValues(model, exprs | self.extra)

    def values(self) -> tuple[CellValues, dict[str, np.ndarray]]:
        """The compiled cell quantities (compiled on first use) and their current means."""
        if self.cells is None:
            self.cells = self._compile()
        return self.cells, self.cells.means()

    def __call__(self) -> str | None:
        cells, values = self.values()
        # the mean curvature times the cell length is the tangent's turn in the cell
        turning = cells.largest(values["turning"] * cells.size)
        if turning > np.pi:
            return (
                f"a cell's tangent turns by {turning:.2f} rad (more than half a turn) inside one "
                "element: the mesh does not resolve this state; use more elements"
            )
        if "eps2_full" in values:
            full, reduced = values["eps2_full"], values["eps2_reduced"]
            spurious = (full > 1e-2) & (full > 10 * reduced)
            worst = cells.largest(np.where(spurious, np.sqrt(full), 0.0))
            if worst > 0:
                return (
                    f"a cell is stretched by {worst:.2g} (RMS) between the two points of the "
                    "reduced axial rule while nearly unstretched at them: its spurious mode, "
                    'an unresolved state; use more elements (or discretisation.axial = "full")'
                )
        return None


class FrameCheck:
    """The checks of a section frame (models with nodal frames): the drill angle of a cell
    (an atan2, defined modulo 2 pi) must stay below a quarter turn, and no vertex frame may
    turn by more than 135 degrees in one load step (a lost or gained turn of twist, or a snap
    to another equilibrium).

    Args:
        model: the model; ``drill`` its cell drill angle (constant per cell), ``frames`` a
            callable giving the owned vertex frames [e1 | e2 | d], shape (n, 3, 3).
    """

    def __init__(self, model, drill: ufl.core.expr.Expr, frames) -> None:
        self.model, self.frames = model, frames
        # one form with the centreline's checks (one kernel to compile)
        model.resolution.extra["drill"] = (abs(drill), 0)
        self.accepted: np.ndarray | None = None

    def accept(self) -> None:
        """Remember the current frames: the next check compares with them."""
        self.accepted = self.frames()

    def turn_since_accepted(self) -> float:
        """The largest rotation angle of a vertex frame since the last accepted state."""
        now = self.frames()
        trace = np.einsum("nij,nij->n", now, self.accepted)  # tr(F_now F_accepted^T)
        angle = np.arccos(np.clip((trace - 1) / 2, -1.0, 1.0))
        comm = self.model.rod.comm
        return float(comm.allreduce(float(np.max(angle, initial=0.0)), op=MPI.MAX))

    def __call__(self) -> str | None:
        cells, values = self.model.resolution.values()
        worst = cells.largest(values["drill"])
        if worst > MAX_CELL_DRILL:
            return (
                f"a cell's section turns by {worst:.2f} rad relative to its neighbour (more than "
                "a quarter turn): the mesh does not resolve the twist; use more elements"
            )
        if self.accepted is not None:
            turned = self.turn_since_accepted()
            if turned > MAX_STEP_TURN:
                return (
                    f"a section frame turned by {turned:.2f} rad in one load step: the state "
                    "jumped (a lost or gained turn of twist, or a snap to another equilibrium)"
                )
        return None


__all__ = ["MAX_CELL_DRILL", "MAX_STEP_TURN", "CellValues", "FrameCheck", "ResolutionCheck"]
