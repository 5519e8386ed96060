"""The discretised four-field model: spaces, unknowns, supports, loads and the residual.

This is the DOLFINx side of :mod:`fenics_rods.forms.four_field`: it owns the functions the
forms are written in and satisfies the solvers' :class:`~fenics_rods.forms.contract.StaticModel`
contract. It knows no scene: supports and loads are anything with the fields below.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
import ufl
from dolfinx import default_scalar_type, fem
from mpi4py import MPI

from fenics_rods import elements, kinematics, materials
from fenics_rods.forms import four_field, loads
from fenics_rods.meshes.interval import END, START, RodMesh

_TAGS = {"start": START, "end": END}


class Support(Protocol):
    """An end condition: type "clamped" | "pinned" | "free", optional targets."""

    end: str
    type: str
    position: tuple[float, float, float] | None
    direction: tuple[float, float, float] | None
    twist: float | None


class LoadSpec(Protocol):
    """A load: type, end (point loads) and value (vector or scalar)."""

    type: str
    end: str | None
    value: tuple[float, float, float] | float


def orthonormal_basis(a: np.ndarray, normal: np.ndarray | None = None) -> np.ndarray:
    """A rotation matrix whose first column is the unit vector a (and third ``normal``)."""
    a = a / np.linalg.norm(a)
    if normal is not None:
        return np.column_stack([a, np.cross(normal, a), normal])
    helper = np.eye(3)[np.argmin(np.abs(a))]
    b = np.cross(a, helper)
    b /= np.linalg.norm(b)
    return np.column_stack([a, b, np.cross(a, b)])


def rotate_towards(a: np.ndarray, b: np.ndarray, t: float) -> np.ndarray:
    """The unit vector at fraction t of the great-circle arc from a to b."""
    axis = np.cross(a, b)
    sin, cos = np.linalg.norm(axis), float(np.dot(a, b))
    angle = np.arctan2(sin, cos)
    if sin < 1e-14:
        if cos > 0:
            return a.copy()
        axis = orthonormal_basis(a)[:, 1]  # antiparallel: turn about any normal
    else:
        axis = axis / sin
    phi = t * angle
    return (
        a * np.cos(phi)
        + np.cross(axis, a) * np.sin(phi)
        + axis * np.dot(axis, a) * (1 - np.cos(phi))
    )


@dataclass
class _EndTarget:
    """Prescribed motion of one end, interpolated linearly in the load factor."""

    blocks: np.ndarray
    position_constants: list[fem.Constant]
    start_position: np.ndarray
    goal_position: np.ndarray | None
    start_direction: np.ndarray
    goal_direction: np.ndarray | None
    twist_constant: fem.Constant | None
    goal_twist: float


class FourFieldStatics:
    """Static equilibrium of a transversely isotropic rod by the four-field principle.

    Args:
        rod: mesh, reference centreline and arc length.
        EA, EI, GJ: stiffnesses (GJ only with ``with_twist``).
        supports: the two end conditions.
        load_specs: loads, scaled by the load factor.
        with_twist: whether psi is a field (torsion effects asked for).
        quadrature: integration rules and the axial treatment.
        mass_per_length: rho A, for gravity loads.
        plane_normal: if given, the centreline is held in the plane through the reference
            with this normal (the motion normal to it is constrained).
    """

    principle = "four-field"

    def __init__(
        self,
        rod: RodMesh,
        EA: float,
        EI: float,
        GJ: float | None,
        supports: list[Support],
        load_specs: list[LoadSpec],
        with_twist: bool,
        quadrature: four_field.Quadrature,
        mass_per_length: float | None = None,
        plane_normal: np.ndarray | None = None,
    ) -> None:
        self.rod = rod
        domain = rod.mesh
        self.with_twist = with_twist
        self.space = elements.nodal_space(domain, with_twist)
        self.u = fem.Function(self.space, name="u")
        self.xi = elements.reference_coordinate(domain)
        self.plane_normal = None if plane_normal is None else np.asarray(plane_normal, float)
        d0 = rod.curve.tangent(np.array([0.0]))[0]
        self.frame_matrix = (
            np.eye(3) if plane_normal is None else orthonormal_basis(d0, self.plane_normal)
        )
        self.frame = fem.Constant(domain, self.frame_matrix)
        self.basis = fem.Function(elements.rotation_space(domain), name="T")
        self.basis.x.array.reshape(-1, 9)[:] = self.frame_matrix.ravel()
        self.basis.x.scatter_forward()
        self.load_factor = fem.Constant(domain, default_scalar_type(0.0))
        consts = {
            k: fem.Constant(domain, default_scalar_type(v)) for k, v in (("EA", EA), ("EI", EI))
        }
        if with_twist:
            consts["GJ"] = fem.Constant(domain, default_scalar_type(GJ))
        section = materials.TransverselyIsotropic(consts["EA"], consts["EI"], consts.get("GJ"))
        self.section_values = {"EA": EA, "EI": EI, "GJ": GJ}
        self.mass_per_length = mass_per_length
        self.form_compiler_options: dict = {}
        self.jit_options: dict = {}

        self._targets: dict[str, _EndTarget] = {}
        self.bcs: list[fem.DirichletBC] = []
        for support in supports:
            self._add_support(support)
        if self.plane_normal is not None:
            self._hold_in_plane()
        self._set_reference()

        self.line = elements.centreline(self.u, self.xi, rod.arclength, self.basis, self.frame)
        energy = four_field.stored_energy(self.line, section, domain, quadrature)
        v = ufl.TestFunction(self.space)
        self.energy = energy
        self.residual = ufl.derivative(energy, self.u, v) - self._external_work(
            load_specs, v, quadrature.degree
        )
        self.jacobian = ufl.derivative(self.residual, self.u, ufl.TrialFunction(self.space))

    # -- description -------------------------------------------------------------------
    @property
    def fields(self) -> list[str]:
        """The unknown fields and their discretisation."""
        names = ["r (cubic Hermite in arc length: nodal r and r' in P1)"]
        if self.with_twist:
            names.append("psi (P1 Lagrange)")
        return names

    @property
    def dofs(self) -> int:
        """Global number of unknowns."""
        imap = self.space.dofmap.index_map
        return imap.size_global * self.space.dofmap.index_map_bs

    # -- set-up ------------------------------------------------------------------------
    def _end_blocks(self, end: str) -> np.ndarray:
        verts = self.rod.end_vertices(_TAGS[end])
        return elements.vertex_blocks(self.space, verts)

    def _add_support(self, support: Support) -> None:
        if support.type == "free":
            return
        end = support.end
        blocks = self._end_blocks(end)
        p0 = self.rod.end_points[0 if end == "start" else 1]
        s_end = 0.0 if end == "start" else self.rod.curve.length
        d0 = self.rod.curve.tangent(np.array([s_end]))[0]
        domain = self.rod.mesh
        sub = self.space.sub
        consts = []
        rho0 = self.frame_matrix.T @ p0
        for i in range(3 if self.plane_normal is None else 2):  # rho[2] is held by the plane
            c = fem.Constant(domain, default_scalar_type(rho0[i]))
            dofs = fem.locate_dofs_topological(sub(i), 0, self.rod.end_vertices(_TAGS[end]))
            self.bcs.append(fem.dirichletbc(c, dofs, sub(i)))
            consts.append(c)
        twist_const = None
        if support.type == "clamped":
            verts = self.rod.end_vertices(_TAGS[end])
            for i in (4, 5):  # q[1], q[2]: the slope stays along the first basis vector
                dofs = fem.locate_dofs_topological(sub(i), 0, verts)
                self.bcs.append(fem.dirichletbc(default_scalar_type(0.0), dofs, sub(i)))
            if self.with_twist:
                twist_const = fem.Constant(domain, default_scalar_type(0.0))
                dofs = fem.locate_dofs_topological(sub(elements.PSI), 0, verts)
                self.bcs.append(fem.dirichletbc(twist_const, dofs, sub(elements.PSI)))
        goal_p = None if support.position is None else np.asarray(support.position, float)
        goal_d = None if support.direction is None else np.asarray(support.direction, float)
        self._targets[end] = _EndTarget(
            blocks=blocks if support.type == "clamped" else np.zeros(0, dtype=np.int32),
            position_constants=consts,
            start_position=p0,
            goal_position=goal_p,
            start_direction=d0,
            goal_direction=goal_d,
            twist_constant=twist_const,
            goal_twist=float(support.twist or 0.0),
        )

    def _hold_in_plane(self) -> None:
        """rho[2] = n.r0 and q[2] = n.r' = 0 at every vertex."""
        domain, sub = self.rod.mesh, self.space.sub
        verts = np.arange(
            domain.topology.index_map(0).size_local + domain.topology.index_map(0).num_ghosts,
            dtype=np.int32,
        )
        offset = float(self.plane_normal @ self.rod.end_points[0])
        for i, value in ((2, offset), (5, 0.0)):
            dofs = fem.locate_dofs_topological(sub(i), 0, verts)
            self.bcs.append(fem.dirichletbc(default_scalar_type(value), dofs, sub(i)))

    def _set_reference(self) -> None:
        """u = reference configuration: r = r0(S), r' = r0'(S), psi = 0, exactly at vertices."""
        s = self.rod.arclength.x.array
        # The P1 spaces of u and S share the vertex layout (same mesh, same element degree).
        x_u = self.space.tabulate_dof_coordinates()
        x_s = self.rod.arclength.function_space.tabulate_dof_coordinates()
        assert np.allclose(x_u, x_s), "P1 spaces of u and S must share the vertex layout"
        r0 = self.rod.curve.position(s)
        t0 = self.rod.curve.tangent(s)
        self.r0_nodal = r0
        self._apply_targets(0.0)
        basis = self.basis.x.array.reshape(-1, 3, 3)
        q0 = np.einsum("nji,nj->ni", basis, t0)  # q = T^T r0'
        rho0 = r0 @ self.frame_matrix  # rho = Q^T r0
        elements.set_nodal(self.u, rho0, q0, np.zeros(s.size) if self.with_twist else None)

    def _external_work(self, load_specs: list[LoadSpec], v: ufl.Argument, degree: int) -> ufl.Form:
        domain = self.rod.mesh
        dx = ufl.Measure("dx", domain=domain, metadata={"quadrature_degree": degree})
        ds = ufl.Measure("ds", domain=domain, subdomain_data=self.rod.ends)
        line, lam = self.line, self.load_factor
        dr = ufl.derivative(line.r, self.u, v)
        dr_nodal = ufl.derivative(line.r_nodal, self.u, v)
        dr_s_nodal = ufl.derivative(line.r_s_nodal, self.u, v)
        dpsi = v[elements.PSI] if self.with_twist else None
        work = 0
        for spec in load_specs:
            value = spec.value
            if spec.type in ("torque", "distributed_torque"):
                val = fem.Constant(domain, default_scalar_type(value))
            else:
                val = fem.Constant(domain, np.asarray(value, dtype=default_scalar_type))
            if spec.type == "force":
                work += loads.force_work(lam * val, dr_nodal) * ds(_TAGS[spec.end])
            elif spec.type == "moment":
                w = loads.bending_moment_work(lam * val, line.r_s_nodal, dr_s_nodal)
                work += w * ds(_TAGS[spec.end])
            elif spec.type == "torque":
                work += loads.torque_work(lam * val, dpsi) * ds(_TAGS[spec.end])
            elif spec.type == "distributed_force":
                work += loads.force_work(lam * val, dr) * line.jacobian * dx
            elif spec.type == "gravity":
                rho_a = fem.Constant(domain, default_scalar_type(self.mass_per_length))
                work += loads.force_work(lam * rho_a * val, dr) * line.jacobian * dx
            elif spec.type == "distributed_torque":
                work += loads.torque_work(lam * val, dpsi) * line.jacobian * dx
            else:  # pragma: no cover - the scene validates load types
                raise ValueError(f"unknown load type {spec.type!r}")
        if isinstance(work, int):
            return ufl.inner(fem.Constant(domain, default_scalar_type(0.0)), v[0]) * dx
        return work

    # -- load stepping -----------------------------------------------------------------
    def _apply_targets(self, lam: float) -> None:
        basis = self.basis.x.array.reshape(-1, 3, 3)
        for tgt in self._targets.values():
            goal = tgt.start_position if tgt.goal_position is None else tgt.goal_position
            p = self.frame_matrix.T @ (tgt.start_position + lam * (goal - tgt.start_position))
            for c, val in zip(tgt.position_constants, p, strict=False):
                c.value = val
            if tgt.blocks.size:
                d = tgt.start_direction
                if tgt.goal_direction is not None:
                    d = rotate_towards(tgt.start_direction, tgt.goal_direction, lam)
                basis[tgt.blocks] = orthonormal_basis(d, self.plane_normal)
            if tgt.twist_constant is not None:
                tgt.twist_constant.value = lam * tgt.goal_twist
        self.basis.x.scatter_forward()

    def set_load_factor(self, load_factor: float) -> None:
        """Scale loads by ``load_factor`` and move prescribed ends to that fraction of the way."""
        self.load_factor.value = load_factor
        self._apply_targets(load_factor)

    # -- results -----------------------------------------------------------------------
    def end_state(self, end: str = "end") -> dict:
        """Position, director and twist at an end vertex (the same on every rank)."""
        blocks = self._end_blocks(end)
        nloc = self.space.dofmap.index_map.size_local
        blocks = blocks[blocks < nloc]
        bs = self.space.dofmap.index_map_bs
        vals = np.zeros(bs + 9 + 1)
        if blocks.size:
            b = blocks[0]
            vals[:bs] = self.u.x.array[b * bs : (b + 1) * bs]
            vals[bs : bs + 9] = self.basis.x.array[9 * b : 9 * b + 9]
            vals[-1] = 1.0
        vals = self.rod.comm.allreduce(vals, op=MPI.SUM)
        assert vals[-1] == 1.0, "exactly one rank owns each end vertex"
        r = self.frame_matrix @ vals[0:3]
        slope = vals[bs : bs + 9].reshape(3, 3) @ vals[3:6]
        psi = float(vals[elements.PSI]) if self.with_twist else 0.0
        return {
            "position": r.tolist(),
            "director": (slope / np.linalg.norm(slope)).tolist(),
            "stretch": float(np.linalg.norm(slope)),
            "twist": psi,
        }

    def director_expression(self) -> ufl.core.expr.Expr:
        """d = r'/|r'| at the vertices (P1 interpolant of the nodal directors)."""
        return kinematics.director(self.line.r_s_nodal)

    def output_expressions(self) -> dict[str, ufl.core.expr.Expr]:
        """Fields for ParaView, exact at the vertices: position, displacement, director, twist."""
        domain = self.rod.mesh
        r0 = ufl.SpatialCoordinate(domain)  # the mesh vertices lie on the reference centreline
        twist = self.u[elements.PSI] if self.with_twist else fem.Constant(domain, 0.0)
        return {
            "position": self.line.r_nodal,
            "displacement": self.line.r_nodal - r0,
            "director": self.director_expression(),
            "twist": twist,
        }

    def nodal_arrays(self) -> dict[str, np.ndarray]:
        """Owned vertex values: arc length S, position r (n, 3) and twist psi."""
        nloc = self.space.dofmap.index_map.size_local
        bs = self.space.dofmap.index_map_bs
        vals = self.u.x.array.reshape(-1, bs)[:nloc]
        psi = vals[:, elements.PSI] if self.with_twist else np.zeros(nloc)
        return {
            "S": self.rod.arclength.x.array[:nloc].copy(),
            "r": vals[:, 0:3] @ self.frame_matrix.T,
            "psi": psi.copy(),
        }
