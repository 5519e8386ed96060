"""The one place that knows the centreline element: cubic Hermite in arc length, written in UFL.

DOLFINx 0.11's basix Hermite element maps its slope DOFs with the identity, so it is C1 in the
arc length only on uniform, consistently oriented meshes, and ``interpolate`` into it corrupts
the slope DOFs (docs/NOTES.md). fenics_rods therefore stores the nodal values of
the centreline in a blocked P1 Lagrange space and writes the cubic Hermite interpolant per cell
in UFL, with the slope DOFs in physical units (d r / d S, S the reference arc length). The
result is C1 in S on graded meshes with cells of either orientation, and interpolating the
reference configuration, clamping r'(0) or applying a point load are plain P1 operations.

Nodal layout of the unknown ``u`` (P1, per vertex), with dim = 3, or dim = 2 for a rod held in
a plane::

    u[0:dim]       rho    position coordinates: r = o + Q rho
    u[dim:2 dim]   q      slope coordinates: r' = T q at the vertex
    u[2 dim]       psi    twist relative to the parallel-transported frame (four-field only)
    u[2 dim + 1]   psi'   its arc-length derivative: psi is cubic Hermite too

The mixed principle has no psi; instead (always with dim = 3)::

    u[6:9]         a      carrier of the first section axis at the vertex: e1 = a projected
                          normal to d (a nodal frame; fenics_rods.forms.mixed)
    u[9]           k      the twist rate tau = e1'.e2 at the vertex

psi is C1 cubic Hermite like r rather than P1 Lagrange: P1 puts a 2.5e-5 relative error on
the first torsional frequency at 64 elements (measured), cubic Hermite below 1e-6; the torque
at a vertex and the clamp (psi fixed, psi' free) stay nodal operations.

``o`` is the reference start point and ``Q`` a constant 3 x dim matrix with orthonormal columns:
the identity in 3D, the two in-plane axes of the plane in 2D (a planar scene is solved with
planar unknowns, not with constraints). ``T`` is a P1 field of 3 x 3 rotations whose first dim
columns span the same space as Q; it equals Q's completion except at clamped vertices, where
its first column is the clamp direction (Q's completion turned along the great circle to it:
fenics_rods.supports.clamp_basis, so T = Q at a clamp along Q's first column). A clamp then
fixes q[1:] and leaves q[0] = |r'| free: a clamp fixes the direction of r', not its length.

Per cell, with xi in [0, 1] the reference coordinate from local vertex 0 to local vertex 1
(a DG1 field, because FFCx 0.11 cannot compile ``ufl.CellCoordinate`` here) and
h = S_1 - S_0 the signed arc length of the cell::

    r(xi) = H00 r_0 + h H10 r'_0 + H01 r_1 + h H11 r'_1,      d/dS = (1/h) d/dxi.

Nodal values inside a cell are recovered exactly from the P1 field f as
f_0 = f - xi Df and f_1 = f_0 + Df, with Df = grad(f) . J the jump over the cell.
"""

from __future__ import annotations

from dataclasses import dataclass

import basix.ufl
import numpy as np
import ufl
from dolfinx import fem, mesh

from fenics_rods.layout import Layout


def nodal_space(domain: mesh.Mesh, layout: Layout) -> fem.FunctionSpace:
    """Blocked P1 space of the nodal unknowns (rho, q[, psi])."""
    return fem.functionspace(domain, ("Lagrange", 1, (layout.block_size,)))


def scalar_space(domain: mesh.Mesh) -> fem.FunctionSpace:
    """Scalar P1 space (arc length, twist output)."""
    return fem.functionspace(domain, ("Lagrange", 1))


def vector_space(domain: mesh.Mesh) -> fem.FunctionSpace:
    """P1 space of 3-vectors (position, displacement, director output)."""
    return fem.functionspace(domain, ("Lagrange", 1, (3,)))


def rotation_space(domain: mesh.Mesh) -> fem.FunctionSpace:
    """P1 space of 3x3 tensors holding the nodal slope bases T."""
    return fem.functionspace(domain, ("Lagrange", 1, (3, 3)))


def reference_coordinate(domain: mesh.Mesh) -> fem.Function:
    """DG1 field equal to 0 at each cell's local vertex 0 and 1 at its local vertex 1."""
    element = basix.ufl.element("DG", domain.basix_cell(), 1)
    xi = fem.Function(fem.functionspace(domain, element), name="xi")
    dofs = xi.function_space.dofmap.list  # (cells, 2), in the reference vertex order
    xi.x.array[dofs[:, 0]] = 0.0
    xi.x.array[dofs[:, 1]] = 1.0
    return xi


def hermite(x: ufl.core.expr.Expr | float) -> tuple[tuple, tuple, tuple]:
    """Cubic Hermite shape functions (H00, H10, H01, H11) on [0, 1] and their first and second
    derivatives in x (values and slopes at x = 0 and x = 1)."""
    values = (1 - 3 * x**2 + 2 * x**3, x - 2 * x**2 + x**3, 3 * x**2 - 2 * x**3, x**3 - x**2)
    first = (6 * x**2 - 6 * x, 1 - 4 * x + 3 * x**2, 6 * x - 6 * x**2, 3 * x**2 - 2 * x)
    second = (12 * x - 6, 6 * x - 4, 6 - 12 * x, 6 * x - 2)
    return values, first, second


def _cell_jump(f: ufl.core.expr.Expr, domain: mesh.Mesh) -> ufl.core.expr.Expr:
    """f_1 - f_0 over a cell for a P1 or DG1 field f (exact: grad f is constant per cell)."""
    jac = ufl.Jacobian(domain)
    return ufl.dot(ufl.grad(f), ufl.as_vector([jac[i, 0] for i in range(3)]))


def _lengths(
    domain: mesh.Mesh, arclength: fem.Function
) -> tuple[ufl.core.expr.Expr, ufl.core.expr.Expr]:
    """(h, dS/dx): the cell's signed arc length S_1 - S_0 and the ratio of arc length to mesh
    length (1 for straight references)."""
    h = _cell_jump(arclength, domain)
    jac = ufl.Jacobian(domain)
    mesh_length = ufl.sqrt(sum(jac[i, 0] ** 2 for i in range(3)))
    return h, abs(h) / mesh_length


@dataclass(frozen=True)
class FrameLine:
    """What the four-field energies take of a centreline: r, r', r'', psi, psi' and the
    cell's lengths. :func:`frame_line` gives them in the frame coordinates, on the cells where
    those hold (r is then Q^T (r - o), r' and r'' are turned by Q^T; 3-vectors, a planar
    rod's third component zero); :class:`Centreline` adds what the rest of the model uses.

    Attributes:
        r, r_s, r_ss: position, r' = dr/dS and r'' = d^2 r/dS^2.
        psi, psi_s: the twist and psi' (or None without a twist field).
        jacobian: dS/dx, the ratio of arc length to mesh length (1 for straight references).
        cell_length: |h|, the arc length of the cell.
        r_s_ends: r' at the cell's local vertices 0 and 1 (constant in the cell).
        r_ss_end: the cell's r'' at its local vertex 1 (one-sided; constant in the cell).
    """

    r: ufl.core.expr.Expr
    r_s: ufl.core.expr.Expr
    r_ss: ufl.core.expr.Expr
    psi: ufl.core.expr.Expr | None
    psi_s: ufl.core.expr.Expr | None
    jacobian: ufl.core.expr.Expr
    cell_length: ufl.core.expr.Expr
    r_s_ends: tuple[ufl.core.expr.Expr, ufl.core.expr.Expr]
    r_ss_end: ufl.core.expr.Expr


@dataclass(frozen=True)
class Centreline(FrameLine):
    """UFL expressions of the Hermite centreline and the twist on one mesh: the quantities of
    :class:`FrameLine` in global coordinates, and the nodal and cell-end ones.

    Attributes:
        r_nodal: P1 nodal position (exact at vertices; for point loads and output).
        r_s_nodal: P1 interpolant of the nodal slopes T q (exact at vertices).
        h: the signed arc length S_1 - S_0 from the cell's local vertex 0 to vertex 1.
        xi: the reference coordinate in the cell (0 at local vertex 0, 1 at vertex 1).
    """

    r_nodal: ufl.core.expr.Expr
    r_s_nodal: ufl.core.expr.Expr
    h: ufl.core.expr.Expr
    xi: ufl.core.expr.Expr


def centreline(
    u: fem.Function | ufl.core.expr.Expr,
    layout: Layout,
    xi: fem.Function,
    arclength: fem.Function,
    basis: fem.Function,
    frame: fem.Constant,
    offset: fem.Constant,
) -> Centreline:
    """Hermite interpolant of the nodal unknowns ``u`` in the arc length (see module docs).

    Args:
        u: nodal unknowns (rho, q[, psi]) in :func:`nodal_space`, or any UFL expression of
            them (the interpolant is linear in u).
        layout: the nodal layout of ``u``.
        xi: reference coordinate from :func:`reference_coordinate`.
        arclength: the reference arc length S per cell (RodMesh.cell_arclength, DG1; a P1
            field does as well on an open rod).
        basis: P1 field T of nodal slope bases (3 x 3; its first dim columns are used).
        frame: the constant 3 x dim matrix Q of the position coordinates.
        offset: the constant point o, r = o + Q rho.
    """
    domain = xi.function_space.mesh
    dim = layout.dim
    du = _cell_jump(u, domain)
    u0 = u - xi * du
    u1 = u0 + du
    d_t = _cell_jump(basis, domain)
    t0 = basis - xi * d_t
    t1 = t0 + d_t
    h, jacobian = _lengths(domain, arclength)

    def vec(w: ufl.core.expr.Expr, rng: slice) -> ufl.core.expr.Expr:
        return ufl.as_vector([w[i] for i in range(rng.start, rng.stop)])

    def columns(t: ufl.core.expr.Expr) -> ufl.core.expr.Expr:
        return ufl.as_matrix([[t[i, j] for j in range(dim)] for i in range(3)])

    rho, q = layout.rho, layout.q
    r0, r1 = offset + frame * vec(u0, rho), offset + frame * vec(u1, rho)
    s0, s1 = columns(t0) * vec(u0, q), columns(t1) * vec(u1, q)
    (h00, h10, h01, h11), (d00, d10, d01, d11), (e00, e10, e01, e11) = hermite(xi)

    r = h00 * r0 + h * h10 * s0 + h01 * r1 + h * h11 * s1
    r_s = (d00 * r0 + d01 * r1) / h + d10 * s0 + d11 * s1
    r_ss = (e00 * r0 + e01 * r1) / h**2 + (e10 * s0 + e11 * s1) / h

    psi = psi_s = None
    if layout.with_psi:
        p0, p1 = u0[layout.psi], u1[layout.psi]
        t0_, t1_ = u0[layout.psi_s], u1[layout.psi_s]
        psi = h00 * p0 + h * h10 * t0_ + h01 * p1 + h * h11 * t1_
        psi_s = (d00 * p0 + d01 * p1) / h + d10 * t0_ + d11 * t1_
    # r'' at xi = 1 (second derivatives of the shape functions there: 6, 2, -6, 4)
    r_ss_end = (6 * r0 - 6 * r1) / h**2 + (2 * s0 + 4 * s1) / h
    return Centreline(
        r=r,
        r_s=r_s,
        r_ss=r_ss,
        psi=psi,
        psi_s=psi_s,
        r_nodal=offset + frame * vec(u, rho),
        r_s_nodal=columns(basis) * vec(u, q),
        jacobian=jacobian,
        cell_length=abs(h),
        h=h,
        xi=xi,
        r_s_ends=(s0, s1),
        r_ss_end=r_ss_end,
    )


def _regrouped(
    f: ufl.core.expr.Expr,
    df: ufl.core.expr.Expr,
    g: ufl.core.expr.Expr,
    dg: ufl.core.expr.Expr,
    x: ufl.core.expr.Expr,
    h: ufl.core.expr.Expr,
) -> tuple[ufl.core.expr.Expr, ufl.core.expr.Expr, ufl.core.expr.Expr]:
    """The Hermite interpolant of values f_0, f_1 and slopes g_0, g_1 and its first two
    derivatives in S, from the P1 value/jump pairs (f, Df) and (g, Dg) at the point
    (:func:`frame_line`)."""
    value = f + (-x + 3 * x**2 - 2 * x**3) * df
    value += h * ((x - 3 * x**2 + 2 * x**3) * g - 2 * x**2 * (1 - x) ** 2 * dg)
    first = 6 * x * (1 - x) * df / h + (1 - 6 * x + 6 * x**2) * g
    first += (-3 * x + 9 * x**2 - 6 * x**3) * dg
    second = (6 - 12 * x) * df / h**2 + ((12 * x - 6) * g + (-12 * x**2 + 12 * x - 2) * dg) / h
    return value, first, second


def frame_line(
    u: fem.Function | ufl.core.expr.Expr,
    layout: Layout,
    xi: fem.Function,
    arclength: fem.Function,
) -> FrameLine:
    """:func:`centreline` in the coordinates of the constant frame Q, valid on cells whose two
    vertices have the slope basis T = Q's completion (every cell but those at a support,
    where T turns with a clamp; fenics_rods.models.measures.CellSplit), for the linear part
    (r - o: increments, velocities, test functions) or an energy invariant under rigid
    rotations (the four-field stored and kinetic energies).

    There r = o + Q rho and r' = Q q at both vertices, so Q^T (r - o), Q^T r' and Q^T r'' are
    the Hermite interpolant of (rho, q) and its derivatives. Written in the cell's value/jump
    basis (f, Df) of a P1 field, f_0 = f - xi Df and f_1 = f + (1 - xi) Df, they read

        r - o = rho + (-xi + 3 xi^2 - 2 xi^3) Drho + h ((xi - 3 xi^2 + 2 xi^3) q
                - 2 xi^2 (1 - xi)^2 Dq),
        r'  = 6 xi (1 - xi) Drho/h + (1 - 6 xi + 6 xi^2) q + (-3 xi + 9 xi^2 - 6 xi^3) Dq,
        r'' = (6 - 12 xi) Drho/h^2 + ((12 xi - 6) q + (-12 xi^2 + 12 xi - 2) Dq)/h,

    the shape functions H(xi) regrouped (those of r_0 and r_1 sum to 1, so rho itself drops
    out of r' and r'': a rigid translation does not strain the rod). The form compiler then
    sees each component of r' and r'' depend on one component of three argument factors
    instead of every component of four through T and Q: measured at 1024 elements, the
    four-field Jacobian kernel 2.3 times faster in 3D (5.93 -> 2.53 ms), 1.8 times planar
    (2.32 -> 1.29 ms).
    """
    domain = xi.function_space.mesh
    jump = _cell_jump(u, domain)
    h, jacobian = _lengths(domain, arclength)

    def vec(w: ufl.core.expr.Expr, rng: slice) -> ufl.core.expr.Expr:
        comps = [w[i] for i in range(rng.start, rng.stop)]
        return ufl.as_vector(comps + [0.0] * (3 - len(comps)))

    rho, q = layout.rho, layout.q
    slope, d_slope = vec(u, q), vec(jump, q)
    r, r_s, r_ss = _regrouped(vec(u, rho), vec(jump, rho), slope, d_slope, xi, h)
    psi = psi_s = None
    if layout.with_psi:
        p, p_s = layout.psi, layout.psi_s
        psi, psi_s, _ = _regrouped(u[p], jump[p], u[p_s], jump[p_s], xi, h)
    # the cell's end slopes q_0 = q - xi Dq, q_1 = q + (1 - xi) Dq, and r'' at xi = 1,
    # (6 r_0 - 6 r_1)/h^2 + (2 q_0 + 4 q_1)/h (as centreline's)
    ends = (slope - xi * d_slope, slope + (1 - xi) * d_slope)
    r_ss_end = -6 * vec(jump, rho) / h**2 + (6 * slope + (4 - 6 * xi) * d_slope) / h
    return FrameLine(
        r=r,
        r_s=r_s,
        r_ss=r_ss,
        psi=psi,
        psi_s=psi_s,
        jacobian=jacobian,
        cell_length=abs(h),
        r_s_ends=ends,
        r_ss_end=r_ss_end,
    )


@dataclass(frozen=True)
class FrameNodes:
    """The nodal section-frame unknowns of the mixed principle, as UFL expressions.

    Attributes:
        a_ends: the axis carrier a at the cell's local vertices 0 and 1 (constant per cell).
        k_ends: the twist rate k at the cell's local vertices 0 and 1.
        a_nodal, k_nodal: the P1 nodal fields (exact at vertices).
    """

    a_ends: tuple[ufl.core.expr.Expr, ufl.core.expr.Expr]
    k_ends: tuple[ufl.core.expr.Expr, ufl.core.expr.Expr]
    a_nodal: ufl.core.expr.Expr
    k_nodal: ufl.core.expr.Expr


def frame_nodes(
    u: fem.Function | ufl.core.expr.Expr, layout: Layout, xi: fem.Function
) -> FrameNodes:
    """The nodal (a, k) of ``u`` at both ends of each cell (see :mod:`fenics_rods.forms.mixed`
    for the interpolation of the frame between them)."""
    domain = xi.function_space.mesh
    du = _cell_jump(u, domain)
    u0 = u - xi * du
    u1 = u0 + du

    def vec(w: ufl.core.expr.Expr) -> ufl.core.expr.Expr:
        return ufl.as_vector([w[i] for i in range(layout.a.start, layout.a.stop)])

    k = layout.twist_rate
    return FrameNodes(
        a_ends=(vec(u0), vec(u1)), k_ends=(u0[k], u1[k]), a_nodal=vec(u), k_nodal=u[k]
    )


def vertex_blocks(space: fem.FunctionSpace, vertices: np.ndarray) -> np.ndarray:
    """Block (node) indices of a P1 space at the given local vertex indices."""
    return fem.locate_dofs_topological(space, 0, vertices)


def set_nodal(
    u: fem.Function,
    layout: Layout,
    rho: np.ndarray,
    q: np.ndarray,
    psi: np.ndarray | None = None,
) -> None:
    """Write nodal values per P1 node: rho (n, dim), q (n, dim), psi (n,), node order of ``u``.

    psi' is set to 0 (the reference configuration is untwisted).
    """
    values = u.x.array.reshape(-1, layout.block_size)
    values[:, layout.rho] = rho
    values[:, layout.q] = q
    if psi is not None:
        values[:, layout.psi] = psi
        values[:, layout.psi_s] = 0.0
    u.x.scatter_forward()
