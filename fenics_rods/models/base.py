"""What every principle's discrete model shares: the nodal space and unknown, the nodal bases,
the supports and their motion with the load factor, point-load measures, the work of dead
forces, the end state and the vertex fields.

A principle's model (:mod:`fenics_rods.models.four_field`, :mod:`fenics_rods.models.mixed`)
adds its energy and its rotational loads and calls :meth:`RodModel.finish` with its internal
residual and Jacobian. The residual and the Jacobian are then sums of forms
(``residual_forms``, ``jacobian_forms``: the internal part first, the loads after), compiled
term by term (fenics_rods.solvers.assembly). It knows no scene: supports and loads are
anything with the fields of :class:`~fenics_rods.supports.Support` and :class:`LoadSpec`.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
import ufl
from dolfinx import default_scalar_type, fem
from mpi4py import MPI
from ufl.algorithms import expand_derivatives

from fenics_rods import (
    compat,  # noqa: F401  (DOLFINx 0.11, checked before it is used)
    elements,
)
from fenics_rods.forms import loads
from fenics_rods.forms.axial import Quadrature
from fenics_rods.layout import Layout
from fenics_rods.meshes.interval import START, RodMesh
from fenics_rods.models.inertia import InertiaForms
from fenics_rods.models.measures import TAGS, CellSplit, RodMeasures
from fenics_rods.models.resolution import ResolutionCheck
from fenics_rods.rotations import orthonormal_basis
from fenics_rods.supports import EndSupport, Support, end_support

#: the loads every principle applies alike (through the centreline)
FORCES = ("force", "distributed_force", "gravity", "centrifugal")


class LoadSpec(Protocol):
    """A load: type, end or arc length ``at`` (point loads), value (vector or scalar), and
    its factor over time (dynamic runs; ``time_factor`` None: f = 1)."""

    type: str
    end: str | None
    value: tuple[float, float, float] | float
    at: float | None
    time_factor: tuple[tuple[float, float], ...] | None

    def factor(self, t: float) -> float: ...


class RodModel(InertiaForms):
    """The shared part of a discrete rod model (see the module docstring).

    Args:
        rod: mesh, reference centreline and arc length.
        layout: the nodal layout of the principle.
        supports: the two end conditions.
        load_specs: loads, scaled by the load factor.
        quadrature: integration rules and the axial treatment.
        mass_per_length: rho A, for gravity loads.
        plane_normal: if given, the rod is solved in the plane through its reference with this
            normal, with planar unknowns.
    """

    #: the principle's name (summaries, reports)
    principle = ""
    #: start a load step without a predictor from the lifted (not applied) supports
    lift_supports = False

    def __init__(
        self,
        rod: RodMesh,
        layout: Layout,
        supports: list[Support],
        load_specs: list[LoadSpec],
        quadrature: Quadrature,
        mass_per_length: float | None = None,
        plane_normal: np.ndarray | None = None,
    ) -> None:
        self.rod = rod
        domain = rod.mesh
        self.plane_normal = None if plane_normal is None else np.asarray(plane_normal, float)
        self.layout = layout
        self.psi_field = layout.with_psi
        self.space = elements.nodal_space(domain, layout)
        self.u = fem.Function(self.space, name="u")
        self.xi = elements.reference_coordinate(domain)
        self.mass_per_length = mass_per_length
        self.load_specs = list(load_specs)
        self.quadrature = quadrature
        self.jit_options: dict = {}
        self.solver_defaults: dict = {}
        #: residual terms (positions in residual_forms) whose gradient the static Newton's
        #: polar tangent leaves aside (fenics_rods.solvers.polar)
        self.polar_aside: tuple[int, ...] = ()

        # r = o + Q rho; T = the completed frame except at clamps (see fenics_rods.elements).
        # A sliding clamp fixes the position components normal to its axis: Q's first column
        # is that axis (the rod's straight direction), so the slide is rho[0], left free.
        d0 = rod.curve.tangent(np.array([0.0]))[0]
        sliding = any(getattr(s, "slide", False) for s in supports)
        if plane_normal is not None:
            completed = orthonormal_basis(d0, self.plane_normal)
        else:
            completed = orthonormal_basis(d0) if sliding else np.eye(3)
        self.frame_matrix = np.ascontiguousarray(completed[:, : layout.dim])
        self.offset_point = np.asarray(rod.end_points[0], dtype=float)
        self.frame = fem.Constant(domain, self.frame_matrix)
        self.offset = fem.Constant(domain, self.offset_point)
        self.basis = fem.Function(elements.rotation_space(domain), name="T")
        self.basis.x.array.reshape(-1, 9)[:] = completed.ravel()
        self.load_factor = fem.Constant(domain, default_scalar_type(0.0))
        #: time-dependent loads (dynamic runs): id(spec) -> (spec, its factor f(t))
        self.time_factors = {
            id(spec): (spec, fem.Constant(domain, default_scalar_type(spec.factor(0.0))))
            for spec in self.load_specs
            if getattr(spec, "time_factor", None) is not None
        }
        measures = RodMeasures(rod, quadrature.degree)
        self.dx, self.dx_vertex, self.at_point = measures.dx, measures.vertex, measures.at_point

        self.supports: dict[str, EndSupport] = {}
        for support in supports:
            s_end = 0.0 if support.end == "start" else rod.curve.length
            built = end_support(
                support,
                self.space,
                layout,
                rod.end_vertices(TAGS[support.end]),
                rod.end_points[0 if support.end == "start" else 1],
                rod.curve.tangent(np.array([s_end]))[0],
                self.reference_axis(s_end) if layout.with_frame else None,
            )
            if built is not None:
                self.supports[support.end] = built
        self.bcs: list[fem.DirichletBC] = [bc for s in self.supports.values() for bc in s.bcs]
        #: the cells whose clamp may turn T away from Q's completion (their stored energy is
        #: written through T) and the others (in the frame coordinates: elements.frame_line)
        turned = [
            e for e, s in self.supports.items() if not s.keeps_basis(completed, self.plane_normal)
        ]
        self.cells = CellSplit(rod, turned)
        self._set_reference()
        self.line = self.line_of(self.u)
        self.resolution = ResolutionCheck(self)

    # -- the principle's part --------------------------------------------------------------
    def reference_axis(self, s: float) -> np.ndarray:
        """The section axis of the stress-free shape at arc length s (models with frames)."""
        raise TypeError(f"the {self.principle} model has no section frame")

    def finish(
        self, internal_residual: ufl.Form | list[ufl.Form], internal_jacobian: ufl.Form
    ) -> None:
        """The residual and Jacobian sums: the internal forms (one, or a list of parts),
        then the loads' virtual work (:meth:`external_work`, a principle adds its rotational
        loads) and its linearisation."""
        v, du = ufl.TestFunction(self.space), ufl.TrialFunction(self.space)
        self.external_work = self.external_work_form(v)
        internal = internal_residual if isinstance(internal_residual, list) else [internal_residual]
        #: the internal residual (the stored energy's first variation) as one form
        self.internal_residual = sum(internal[1:], internal[0])
        self.residual_forms = [*internal, -self.external_work]
        self.jacobian_forms = [internal_jacobian, -self.external_jacobian(du)]

    def external_work_form(self, v: ufl.Argument) -> ufl.Form:
        """The virtual work of the loads (the forces here; principles add moments)."""
        return self.force_work([s for s in self.load_specs if s.type in FORCES], v)

    def external_jacobian(self, du: ufl.Argument) -> ufl.Form:
        """The linearisation of ``external_work`` along du (a principle whose loads' work is
        written through pointwise derivatives gives their second derivatives instead)."""
        return self.load_jacobian(self.external_work, du)

    def load_jacobian(self, work: ufl.Form, du: ufl.Argument) -> ufl.Form:
        """d(work)/du along du with its derivatives taken: dead forces' is then the empty
        form, which the solvers drop (compiled, it was assembled, all zeros, at every Newton
        iteration; the load forms are small, so taking the derivatives costs about 2 ms)."""
        return expand_derivatives(ufl.derivative(work, self.u, du))

    @property
    def residual(self) -> ufl.Form:
        """The residual as one form (the sum of ``residual_forms``)."""
        return sum(self.residual_forms[1:], self.residual_forms[0])

    @property
    def jacobian(self) -> ufl.Form:
        """The Jacobian as one form (the sum of ``jacobian_forms``)."""
        return sum(self.jacobian_forms[1:], self.jacobian_forms[0])

    # -- description -------------------------------------------------------------------
    @property
    def dofs(self) -> int:
        """Global number of unknowns."""
        return self.space.dofmap.index_map.size_global * self.layout.block_size

    # -- set-up ------------------------------------------------------------------------
    def _set_reference(self) -> None:
        """u = reference configuration: r = r0(S), r' = r0'(S), psi = 0, exactly at vertices."""
        s = self.rod.arclength.x.array
        # The P1 spaces of u and S share the vertex layout (same mesh, same element degree).
        x_u = self.space.tabulate_dof_coordinates()
        x_s = self.rod.arclength.function_space.tabulate_dof_coordinates()
        assert np.allclose(x_u, x_s), "P1 spaces of u and S must share the vertex layout"
        self._apply_targets(0.0)
        r0 = self.rod.curve.position(s)
        t0 = self.rod.curve.tangent(s)
        basis = self.basis.x.array.reshape(-1, 3, 3)[:, :, : self.layout.dim]
        q0 = np.einsum("nji,nj->ni", basis, t0)  # q = T^T r0'
        rho0 = (r0 - self.offset_point) @ self.frame_matrix  # rho = Q^T (r0 - o)
        psi0 = np.zeros(s.size) if self.psi_field else None
        elements.set_nodal(self.u, self.layout, rho0, q0, psi0)

    def line_of(self, nodal: ufl.core.expr.Expr, linear: bool = False) -> elements.Centreline:
        """The Hermite centreline of another nodal field (or expression) of this model.

        With ``linear`` the offset o is left out: r = Q rho, the linear part of the map, for
        increments, velocities and test functions.
        """
        offset = ufl.as_vector([0.0, 0.0, 0.0]) if linear else self.offset
        return elements.centreline(
            nodal, self.layout, self.xi, self.rod.cell_arclength, self.basis, self.frame, offset
        )

    def force_work(self, specs: list[LoadSpec], v: ufl.Argument) -> ufl.Form:
        """The virtual work of dead forces: point forces F.dr at their vertex, distributed
        ones f.dr and the weight rho A g.dr per reference length, all scaled by lambda."""
        domain = self.rod.mesh
        dx, line, lam = self.dx(), self.line, self.load_factor
        dr = ufl.derivative(line.r, self.u, v)
        dr_nodal = ufl.derivative(line.r_nodal, self.u, v)
        # no placeholder term: a zero cell integral would be assembled over every cell at
        # every residual (point forces need their end only); an empty sum is dropped
        work = ufl.Form([])
        for spec in specs:
            lam = self.scale(spec)
            value = fem.Constant(domain, np.asarray(spec.value, dtype=default_scalar_type))
            if spec.type == "force":
                work += self.at_point(spec, loads.force_work(lam * value, dr_nodal))
            elif spec.type == "distributed_force":
                work += loads.force_work(lam * value, dr) * line.jacobian * dx
            elif spec.type == "gravity":
                rho_a = fem.Constant(domain, default_scalar_type(self.mass_per_length))
                work += loads.force_work(lam * rho_a * value, dr) * line.jacobian * dx
            elif spec.type == "centrifugal":  # value = omega; it follows r (its Jacobian too)
                rho_a = fem.Constant(domain, default_scalar_type(self.mass_per_length))
                centre = fem.Constant(domain, np.asarray(spec.center, dtype=default_scalar_type))
                force = loads.centrifugal_force(rho_a, value, line.r - centre)
                work += loads.force_work(lam * force, dr) * line.jacobian * dx
            else:  # pragma: no cover - the principles pass forces only
                raise ValueError(f"not a force: {spec.type!r}")
        return work

    # -- load stepping -----------------------------------------------------------------
    def _apply_targets(self, lam: float) -> None:
        basis = self.basis.x.array.reshape(-1, 3, 3)
        for support in self.supports.values():
            support.update(lam, self.frame_matrix, self.offset_point, self.plane_normal, basis)
        self.basis.x.scatter_forward()

    def prescribe(self, *times: float) -> None:
        """Move shaken supports to their position at ``times`` and set time-dependent loads to
        their factor there (both averaged over two times: the energy step's midpoint)."""
        for support in self.supports.values():
            support.shake(list(times), self.frame_matrix, self.offset_point)
        for spec, factor in self.time_factors.values():
            factor.value = sum(spec.factor(t) for t in times) / len(times)

    def scale(self, spec: LoadSpec) -> ufl.core.expr.Expr:
        """The factor a load is applied with: lambda, times f(t) for a time-dependent load."""
        timed = self.time_factors.get(id(spec))
        return self.load_factor if timed is None else self.load_factor * timed[1]

    def timed(self, spec: LoadSpec) -> bool:
        """Whether a load varies in time (its work is then summed over the steps, it has no
        potential)."""
        return id(spec) in self.time_factors

    @property
    def shaken(self) -> bool:
        """Whether anything is prescribed in time: a support's motion or a load's factor."""
        return bool(self.time_factors) or any(
            s.amplitude is not None for s in self.supports.values()
        )

    @property
    def loaded(self) -> bool:
        """Whether the load factor acts: a load, or a support that moves to a target."""
        return bool(self.load_specs) or any(s.moves for s in self.supports.values())

    @property
    def frame_turn_rate(self) -> float:
        """How fast the prescribed section frames turn with the load factor [rad per unit]:
        the bound the load stepping divides by to keep each step's turn small (a frame turned
        by Phi and by Phi - 2 pi is the same target, so a model with section frames must not
        be asked to turn one by more than a fraction of a turn at once). 0 without frames: the
        twist psi of the four-field model is a scalar field, and r' at a clamp is set exactly
        along its great circle."""
        if not self.layout.with_frame:
            return 0.0
        return max((s.turn_rate for s in self.supports.values()), default=0.0)

    def set_load_factor(self, load_factor: float) -> None:
        """Scale loads by ``load_factor`` and move prescribed ends to that fraction of the way."""
        self.load_factor.value = load_factor
        self._apply_targets(load_factor)

    def state_check(self) -> str | None:
        """Why the current state is not a resolved solution (fenics_rods.models.resolution),
        or None."""
        return self.resolution()

    # -- results -----------------------------------------------------------------------
    def end_vertices(self, end: str) -> np.ndarray:
        """Local vertices of an end; a closed rod's two ends are its seam (START)."""
        return self.rod.end_vertices(START if self.rod.closed else TAGS[end])

    def end_block(self, end: str, values: np.ndarray) -> np.ndarray:
        """The values (n, k) of the owned vertex block at an end, on every rank."""
        blocks = elements.vertex_blocks(self.space, self.end_vertices(end))
        blocks = blocks[blocks < self.space.dofmap.index_map.size_local]
        out = np.zeros(values.shape[1] + 1)
        if blocks.size:
            out[:-1] = values[blocks[0]]
            out[-1] = 1.0
        out = self.rod.comm.allreduce(out, op=MPI.SUM)
        assert out[-1] == 1.0, "exactly one rank owns each end vertex"
        return out[:-1]

    def end_state(self, end: str = "end") -> dict:
        """Position, director and twist at an end vertex (the same on every rank)."""
        bs, dim = self.layout.block_size, self.layout.dim
        values = np.hstack([self.u.x.array.reshape(-1, bs), self.basis.x.array.reshape(-1, 9)])
        vals = self.end_block(end, values)
        r = self.offset_point + self.frame_matrix @ vals[self.layout.rho]
        slope = vals[bs : bs + 9].reshape(3, 3)[:, :dim] @ vals[self.layout.q]
        psi = float(vals[self.layout.psi]) if self.psi_field else 0.0
        return {
            "position": r.tolist(),
            "director": (slope / np.linalg.norm(slope)).tolist(),
            "stretch": float(np.linalg.norm(slope)),
            "twist": psi,
        }

    def polar_blocks(self) -> np.ndarray | None:
        """Where the owned vertices' slopes r' = T q sit in u (local indices, shape (n, dim)),
        for those no support prescribes: the unknowns the static solver's Newton takes in
        polar coordinates (fenics_rods.solvers.polar; T is orthogonal, so |q| = |r'|)."""
        bs, lay = self.layout.block_size, self.layout
        owned = self.space.dofmap.index_map.size_local
        prescribed = np.zeros(self.u.x.array.size, dtype=bool)
        for bc in self.bcs:
            prescribed[bc.dof_indices()[0]] = True
        blocks = np.arange(owned)[:, None] * bs + np.arange(lay.q.start, lay.q.stop)[None, :]
        return blocks[~prescribed[blocks].any(axis=1)]

    def nodal_slopes(self) -> np.ndarray:
        """r' = T q at every local vertex (owned and ghost), shape (n, 3)."""
        return self.slopes_of(self.u.x.array.reshape(-1, self.layout.block_size))

    def slopes_of(self, blocks: np.ndarray) -> np.ndarray:
        """T q of the first len(blocks) local vertices' blocks of any nodal array (a state, a
        rate, a momentum): the slope part in global coordinates, shape (n, 3)."""
        basis = self.basis.x.array.reshape(-1, 3, 3)[: blocks.shape[0], :, : self.layout.dim]
        return np.einsum("nij,nj->ni", basis, blocks[:, self.layout.q])

    def nodal_arrays(self) -> dict[str, np.ndarray]:
        """Owned vertex values: arc length S, position r (n, 3), twist psi and director d."""
        nloc = self.space.dofmap.index_map.size_local
        vals = self.u.x.array.reshape(-1, self.layout.block_size)[:nloc]
        psi = vals[:, self.layout.psi] if self.psi_field else np.zeros(nloc)
        slope = self.nodal_slopes()[:nloc]
        return {
            "S": self.rod.arclength.x.array[:nloc].copy(),
            "r": self.offset_point + vals[:, self.layout.rho] @ self.frame_matrix.T,
            "psi": psi.copy(),
            "d": slope / np.linalg.norm(slope, axis=1)[:, None],
        }


__all__ = ["FORCES", "TAGS", "LoadSpec", "RodModel"]
