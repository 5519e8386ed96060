"""The measures of a rod model: cells with the model's quadrature degree, the vertex rule,
and point loads at an end or at an interior vertex (no DOLFINx point sources needed)."""

from __future__ import annotations

from typing import Protocol

import numpy as np
import ufl
from dolfinx import fem, la
from dolfinx import mesh as dmesh
from mpi4py import MPI

from fenics_rods.meshes.interval import END, START, RodMesh

TAGS = {"start": START, "end": END}


class CellSplit:
    """The rod's cells in two parts: those with an end vertex whose clamp turns the nodal
    slope basis T away from the constant frame's completion (``support``), and the others
    (``plain``), as (cell tags, id) for a measure's subdomain.

    The stored energies are written in the frame coordinates on the plain cells
    (fenics_rods.elements.frame_line: smaller kernels) and through T on the others; with no
    such end (pins, free ends, clamps along Q's first column that do not turn:
    fenics_rods.supports.EndSupport.keeps_basis) every cell is plain and no kernel through T
    is compiled. Every local cell is tagged, owned and ghost, from the end points' positions
    (so that a rank holding an end vertex as a ghost tags its cells too).

    Args:
        rod: the mesh and its end points.
        ends: the turned ends ("start", "end").
    """

    PLAIN, SUPPORT = 0, 1

    def __init__(self, rod: RodMesh, ends: list[str]) -> None:
        self.domain = domain = rod.mesh
        tdim = domain.topology.dim
        domain.topology.create_connectivity(0, tdim)
        cells = domain.topology.index_map(tdim)
        count = cells.size_local + cells.num_ghosts
        values = np.full(count, self.PLAIN, dtype=np.int32)
        tol = 1e-8 * max(rod.curve.length, 1.0)
        to_cells = domain.topology.connectivity(0, tdim)
        self.ends = sorted(set(ends))
        for end in self.ends:
            point = rod.end_points[0 if end == "start" else 1]
            near = dmesh.locate_entities(
                domain, 0, lambda y, p=point: np.linalg.norm(y - p[:, None], axis=0) < tol
            )
            for vertex in near:
                values[to_cells.links(vertex)] = self.SUPPORT
        self.tags = dmesh.meshtags(domain, tdim, np.arange(count, dtype=np.int32), values)
        self.plain = (self.tags, self.PLAIN)
        self.support = (self.tags, self.SUPPORT)

    def parts(self, frame: object, through_t: object) -> list[tuple[object, tuple]]:
        """(frame, plain) and, if an end turns T, (through_t, support): what a form is
        written with on each part (lines, or the arguments made of them)."""
        if not self.ends:
            return [(frame, self.plain)]
        return [(frame, self.plain), (through_t, self.support)]

    def dx(self, part: tuple, degree: int) -> ufl.Measure:
        """The cell measure on one part (``plain`` or ``support``) with a quadrature degree."""
        tags, where = part
        return ufl.Measure(
            "dx",
            domain=self.domain,
            subdomain_data=tags,
            subdomain_id=where,
            metadata={"quadrature_degree": degree},
        )


class PointSpec(Protocol):
    """Where a point load acts: an end, or the arc length ``at``."""

    end: str | None
    at: float | None


class RodMeasures:
    """Integration over a rod: ``dx`` (cells), ``vertex`` (the vertex rule) and ``at_point``.

    Args:
        rod: mesh, reference centreline and arc length.
        degree: the quadrature degree of ``dx``.
    """

    def __init__(self, rod: RodMesh, degree: int) -> None:
        self.rod = rod
        self.degree = degree
        self.point_weights: dict[float, fem.Function] = {}  # see at_point

    def dx(self, degree: int | None = None) -> ufl.Measure:
        """The cell measure with the model's quadrature degree (or ``degree``)."""
        degree = self.degree if degree is None else degree
        return ufl.Measure("dx", domain=self.rod.mesh, metadata={"quadrature_degree": degree})

    def vertex(self) -> ufl.Measure:
        """The vertex rule: each cell's integrand at its two vertices, weight |cell|/2."""
        return ufl.Measure(
            "dx",
            domain=self.rod.mesh,
            metadata={"quadrature_rule": "vertex", "quadrature_degree": 1},
        )

    def at_point(self, spec: PointSpec, integrand: ufl.core.expr.Expr) -> ufl.Form:
        """The integrand evaluated at the load's point: ds at an open rod's end; otherwise
        (``spec.at``, or a closed rod, which has no boundary) a vertex rule weighted by the
        P1 function 1/m_v at that vertex, m_v = int phi_v dx the vertex rule's weight, so that
        the form is the integrand at the vertex exactly (P1-continuous integrands)."""
        at = spec.at
        if at is None and not self.rod.closed:
            ds = ufl.Measure("ds", domain=self.rod.mesh, subdomain_data=self.rod.ends)
            return integrand * ds(TAGS[spec.end])
        s = 0.0 if at is None else float(at)
        if self.rod.closed:
            s = s % self.rod.curve.length
        if s not in self.point_weights:
            self.point_weights[s] = self.point_weight(s)
        return integrand * self.point_weights[s] * self.vertex()

    def point_weight(self, s: float) -> fem.Function:
        domain = self.rod.mesh
        point = self.rod.curve.position(np.array([s]))[0]
        tol = 1e-8 * max(self.rod.curve.length, 1.0)
        verts = dmesh.locate_entities(
            domain, 0, lambda y: np.linalg.norm(y - point[:, None], axis=0) < tol
        )
        space = self.rod.arclength.function_space
        nodes = fem.locate_dofs_topological(space, 0, verts)
        owned = int(np.sum(nodes < space.dofmap.index_map.size_local))
        if self.rod.comm.allreduce(owned, op=MPI.SUM) != 1:
            raise ValueError(f"no single mesh vertex at S = {s}")
        mass = fem.assemble_vector(fem.form(ufl.TestFunction(space) * self.vertex()))
        mass.scatter_reverse(la.InsertMode.add)
        mass.scatter_forward()
        weight = fem.Function(space, name="point")
        weight.x.array[nodes] = 1.0 / mass.array[nodes]
        weight.x.scatter_forward()
        return weight
