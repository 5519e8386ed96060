"""The DOLFINx interval mesh embedded in 3D, with its reference arc length and end tags."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Protocol

import basix.ufl
import numpy as np
import ufl
from dolfinx import fem, mesh
from mpi4py import MPI

from fenics_rods import elements

#: Facet (vertex) tags of the two ends.
START, END = 1, 2

Orientation = Literal["forward", "reversed", "alternate"]


class Curve(Protocol):
    """A reference centreline parametrised by its true arc length S."""

    length: float

    def position(self, s: np.ndarray) -> np.ndarray: ...

    def tangent(self, s: np.ndarray) -> np.ndarray: ...


@dataclass
class RodMesh:
    """An interval mesh on a reference centreline.

    Attributes:
        mesh: the DOLFINx mesh, gdim 3, vertices on the reference centreline.
        curve: the reference centreline.
        arclength: P1 field of the reference arc length S.
        ends: vertex (facet) tags, START and END (a closed rod: START only, at the seam).
        end_points: the reference positions of the two ends, shape (2, 3).
        cell_arclength: DG1 field of S per cell, continuous along open rods and jumping
            from L to 0 at a closed rod's seam, so that S_1 - S_0 is every cell's length.
        closed: whether the rod is a closed loop (its last vertex is its first).
    """

    mesh: mesh.Mesh
    curve: Curve
    arclength: fem.Function
    ends: mesh.MeshTags
    end_points: np.ndarray
    cell_arclength: fem.Function
    closed: bool = False

    @property
    def comm(self) -> MPI.Comm:
        return self.mesh.comm

    @property
    def cell_count(self) -> int:
        """The global number of cells."""
        return self.mesh.topology.index_map(self.mesh.topology.dim).size_global

    def end_vertices(self, tag: int) -> np.ndarray:
        """Local vertex indices carrying an end tag (empty on ranks without that end)."""
        return self.ends.find(tag)


def create_rod_mesh(
    comm: MPI.Comm,
    curve: Curve,
    s_vertices: np.ndarray,
    orientation: Orientation = "forward",
    closed: bool = False,
) -> RodMesh:
    """Build the mesh with vertices r0(S_i) and shared-facet ghosting.

    The cells are passed on rank 0 only (the full list on every rank would duplicate the mesh).
    Shared-facet ghosting is required: with DOLFINx 0.11's default ``GhostMode.none``,
    process-boundary vertices of a 1D mesh count as exterior facets (upstream bug).

    Args:
        comm: communicator.
        curve: reference centreline.
        s_vertices: increasing vertex arc lengths, S_0 = 0 and S_N = length.
        orientation: "forward" cells [i, i+1], "reversed" [i+1, i], "alternate" flips every
            other cell (tests of orientation independence).
        closed: the curve is a closed loop (r0(L) = r0(0)): the last cell ends at vertex 0,
            so position, slope and section axis are continuous across the seam (a periodic
            rod without constraint equations).
    """
    s_vertices = np.asarray(s_vertices, dtype=np.float64)
    n = s_vertices.size - 1
    if closed and n < 3:
        raise ValueError("a closed rod needs at least 3 elements")
    n_vertices = n if closed else n + 1
    if comm.rank == 0:
        x = curve.position(s_vertices[:n_vertices])
        cells = np.column_stack([np.arange(n), np.arange(1, n + 1) % n_vertices]).astype(np.int64)
        if orientation == "reversed":
            cells = cells[:, ::-1].copy()
        elif orientation == "alternate":
            cells[1::2] = cells[1::2, ::-1]
    else:
        x = np.zeros((0, 3))
        cells = np.zeros((0, 2), dtype=np.int64)
    coord = basix.ufl.element("Lagrange", "interval", 1, shape=(3,))
    partitioner = mesh.create_cell_partitioner(mesh.GhostMode.shared_facet, 2)
    domain = mesh.create_mesh(comm, cells, ufl.Mesh(coord), x, partitioner=partitioner)
    domain.topology.create_connectivity(0, 1)
    domain.topology.create_connectivity(1, 0)

    # S at the geometry nodes, through the original input index of each node.
    s_all = comm.bcast(s_vertices if comm.rank == 0 else None, root=0)
    s_node = s_all[domain.geometry.input_global_indices]
    arclength = fem.Function(elements.scalar_space(domain), name="S")
    v_dofs = arclength.function_space.dofmap.list
    g_dofs = domain.geometry.dofmaps[0]
    arclength.x.array[v_dofs.ravel()] = s_node[g_dofs.ravel()]
    arclength.x.scatter_forward()

    # S per cell (DG1, in each cell's local vertex order); at a closed rod's seam the vertex
    # at S = 0 is S = L for the cell that ends there.
    cell_arclength = fem.Function(
        fem.functionspace(domain, basix.ufl.element("DG", domain.basix_cell(), 1)), name="S_cell"
    )
    ends_s = s_node[g_dofs]  # (cells, 2)
    if closed:
        low = np.argmin(ends_s, axis=1)
        wraps = np.abs(ends_s[:, 1] - ends_s[:, 0]) > 0.5 * curve.length
        ends_s[wraps, low[wraps]] += curve.length
    cell_arclength.x.array[cell_arclength.function_space.dofmap.list.ravel()] = ends_s.ravel()

    end_points = curve.position(np.array([0.0, curve.length]))
    tol = 1e-10 * max(curve.length, 1.0)
    found = []
    tagged = ((START, end_points[0]),) if closed else ((START, end_points[0]), (END, end_points[1]))
    for tag, p in tagged:
        verts = mesh.locate_entities(
            domain, 0, lambda y, p=p: np.linalg.norm(y - p[:, None], axis=0) < tol
        )
        found.append((verts, np.full(verts.size, tag, dtype=np.int32)))
    verts = np.concatenate([f[0] for f in found])
    tags = np.concatenate([f[1] for f in found])
    order = np.argsort(verts)
    ends = mesh.meshtags(domain, 0, verts[order], tags[order])
    return RodMesh(domain, curve, arclength, ends, end_points, cell_arclength, closed)
