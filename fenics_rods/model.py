"""The discretised four-field model: spaces, unknowns, supports, loads and the residual.

This is the DOLFINx side of :mod:`fenics_rods.forms.four_field`: it owns the functions the
forms are written in and satisfies the solvers' :class:`~fenics_rods.forms.contract.StaticModel`
contract. It knows no scene: supports and loads are anything with the fields below.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
import ufl
from dolfinx import default_scalar_type, fem, la
from dolfinx import mesh as dmesh
from mpi4py import MPI

from fenics_rods import elements, kinematics, materials
from fenics_rods.forms import four_field, kinetic, loads
from fenics_rods.meshes.interval import END, START, RodMesh
from fenics_rods.rotations import orthonormal_basis
from fenics_rods.supports import EndSupport, Support, end_support

_TAGS = {"start": START, "end": END}


class LoadSpec(Protocol):
    """A load: type, end or arc length ``at`` (point loads) and value (vector or scalar)."""

    type: str
    end: str | None
    value: tuple[float, float, float] | float
    at: float | None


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
        plane_normal: if given, the rod is solved in the plane through its reference with this
            normal, with planar unknowns (4 or 5 per vertex instead of 6 or 7).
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
        self.with_twist = with_twist
        layout = elements.Layout(3 if plane_normal is None else 2, with_twist)
        self._set_up(rod, layout, supports, mass_per_length, plane_normal)
        domain = rod.mesh

        stiff = {
            k: fem.Constant(domain, default_scalar_type(v)) for k, v in (("EA", EA), ("EI", EI))
        }
        gj = fem.Constant(domain, default_scalar_type(GJ)) if with_twist else None
        section = materials.TransverselyIsotropic(stiff["EA"], stiff["EI"], gj)
        self.section = section
        self.load_specs = list(load_specs)
        self.line = elements.centreline(
            self.u, self.layout, self.xi, rod.cell_arclength, self.basis, self.frame, self.offset
        )
        self.quadrature = quadrature
        self.energy_parts = four_field.energy_parts(self.line, section, domain, quadrature)
        self.energy = four_field.stored_energy(self.line, section, domain, quadrature)
        v, du = ufl.TestFunction(self.space), ufl.TrialFunction(self.space)
        work = self._external_work(load_specs, v, quadrature.degree)
        self.external_work = work
        internal, tangent = four_field.internal_forms(
            self.line,
            lambda e: ufl.derivative(e, self.u, v),
            section,
            domain,
            quadrature,
            lambda e: ufl.derivative(e, self.u, du),
        )
        self.residual = internal - work
        self.jacobian = tangent - ufl.derivative(work, self.u, du)

    def _set_up(
        self,
        rod: RodMesh,
        layout: elements.Layout,
        supports: list[Support],
        mass_per_length: float | None,
        plane_normal: np.ndarray | None,
    ) -> None:
        """Spaces, the unknown, the nodal frames and the supports (shared by the principles)."""
        self.rod = rod
        domain = rod.mesh
        self.plane_normal = None if plane_normal is None else np.asarray(plane_normal, float)
        self.layout = layout
        self.space = elements.nodal_space(domain, self.layout)
        self.u = fem.Function(self.space, name="u")
        self.xi = elements.reference_coordinate(domain)
        self.mass_per_length = mass_per_length
        self.form_compiler_options: dict = {}
        self.jit_options: dict = {}
        self.solver_defaults: dict = {}

        # r = o + Q rho; T = the completed frame except at clamps (see fenics_rods.elements).
        # A sliding clamp fixes the position components normal to its axis: Q's first column
        # is that axis (the rod's straight direction), so the slide is rho[0], left free.
        d0 = rod.curve.tangent(np.array([0.0]))[0]
        sliding = any(getattr(s, "slide", False) for s in supports)
        if plane_normal is not None:
            completed = orthonormal_basis(d0, self.plane_normal)
        else:
            completed = orthonormal_basis(d0) if sliding else np.eye(3)
        self.frame_matrix = np.ascontiguousarray(completed[:, : self.layout.dim])
        self.offset_point = np.asarray(rod.end_points[0], dtype=float)
        self.frame = fem.Constant(domain, self.frame_matrix)
        self.offset = fem.Constant(domain, self.offset_point)
        self.basis = fem.Function(elements.rotation_space(domain), name="T")
        self.basis.x.array.reshape(-1, 9)[:] = completed.ravel()
        self.load_factor = fem.Constant(domain, default_scalar_type(0.0))
        self._point_weights: dict[float, fem.Function] = {}  # see at_point

        self.supports: dict[str, EndSupport] = {}
        for support in supports:
            s_end = 0.0 if support.end == "start" else rod.curve.length
            built = end_support(
                support,
                self.space,
                self.layout,
                rod.end_vertices(_TAGS[support.end]),
                rod.end_points[0 if support.end == "start" else 1],
                rod.curve.tangent(np.array([s_end]))[0],
                self._reference_axis(s_end) if layout.with_frame else None,
            )
            if built is not None:
                self.supports[support.end] = built
        self.bcs: list[fem.DirichletBC] = [bc for s in self.supports.values() for bc in s.bcs]
        self._set_reference()

    def _reference_axis(self, s: float) -> np.ndarray:
        raise NotImplementedError  # the four-field model has no section axis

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
        psi0 = np.zeros(s.size) if self.with_twist else None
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

    def at_point(self, spec: LoadSpec, integrand: ufl.core.expr.Expr) -> ufl.Form:
        """The integrand evaluated at the load's point: ds at an open rod's end; otherwise
        (``spec.at``, or a closed rod, which has no boundary) a vertex rule weighted by the
        P1 function 1/m_v at that vertex, m_v = int phi_v dx the vertex rule's weight, so that
        the form is the integrand at the vertex exactly (P1-continuous integrands)."""
        at = spec.at
        if at is None and not self.rod.closed:
            ds = ufl.Measure("ds", domain=self.rod.mesh, subdomain_data=self.rod.ends)
            return integrand * ds(_TAGS[spec.end])
        s = 0.0 if at is None else float(at)
        if self.rod.closed:
            s = s % self.rod.curve.length
        if s not in self._point_weights:
            self._point_weights[s] = self._point_weight(s)
        dxv = ufl.Measure(
            "dx",
            domain=self.rod.mesh,
            metadata={"quadrature_rule": "vertex", "quadrature_degree": 1},
        )
        return integrand * self._point_weights[s] * dxv

    def _point_weight(self, s: float) -> fem.Function:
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
        dxv = ufl.Measure(
            "dx", domain=domain, metadata={"quadrature_rule": "vertex", "quadrature_degree": 1}
        )
        mass = fem.assemble_vector(fem.form(ufl.TestFunction(space) * dxv))
        mass.scatter_reverse(la.InsertMode.add)
        mass.scatter_forward()
        weight = fem.Function(space, name="point")
        weight.x.array[nodes] = 1.0 / mass.array[nodes]
        weight.x.scatter_forward()
        return weight

    def _external_work(
        self,
        load_specs: list[LoadSpec],
        v: ufl.Argument,
        degree: int,
        line: elements.Centreline | None = None,
    ) -> ufl.Form:
        domain = self.rod.mesh
        dx = ufl.Measure("dx", domain=domain, metadata={"quadrature_degree": degree})
        line, lam = line or self.line, self.load_factor
        dr = ufl.derivative(line.r, self.u, v)
        dr_nodal = ufl.derivative(line.r_nodal, self.u, v)
        dr_s_nodal = ufl.derivative(line.r_s_nodal, self.u, v)
        dpsi = v[self.layout.psi] if self.with_twist else None
        work = fem.Constant(domain, default_scalar_type(0.0)) * v[0] * dx
        for spec in load_specs:
            shape = () if spec.type in ("torque", "distributed_torque") else (3,)
            value = fem.Constant(domain, np.asarray(spec.value, dtype=default_scalar_type))
            assert value.ufl_shape == shape, (spec.type, spec.value)
            if spec.type == "force":
                work += self.at_point(spec, loads.force_work(lam * value, dr_nodal))
            elif spec.type == "moment":
                w = loads.bending_moment_work(lam * value, line.r_s_nodal, dr_s_nodal)
                work += self.at_point(spec, w)
            elif spec.type == "torque":
                work += self.at_point(spec, loads.torque_work(lam * value, dpsi))
            elif spec.type == "distributed_force":
                work += loads.force_work(lam * value, dr) * line.jacobian * dx
            elif spec.type == "gravity":
                rho_a = fem.Constant(domain, default_scalar_type(self.mass_per_length))
                weight = rho_a * value
                work += loads.force_work(lam * weight, dr) * line.jacobian * dx
            elif spec.type == "distributed_torque":
                work += loads.torque_work(lam * value, dpsi) * line.jacobian * dx
            else:  # pragma: no cover - the scene validates load types
                raise ValueError(f"unknown load type {spec.type!r}")
        return work

    def kinetic_energy(self, velocity: fem.Function, inertia: kinetic.Inertia) -> ufl.Form:
        """T = int k(r_dot, d_dot, psi_dot) dS for the nodal velocity field ``velocity``.

        The rates are the linearisations of r, d = r'/|r'| and psi at the current state in the
        direction of ``velocity`` (r_dot = Dr[w], d_dot = Dd[w], psi_dot = w_psi). The mass
        integrand is a product of cubics: 4 Gauss points (degree 6) integrate it exactly.
        """
        degree = max(6, self.quadrature.degree)
        dx = ufl.Measure("dx", domain=self.rod.mesh, metadata={"quadrature_degree": degree})
        line = self.line
        r_dot = ufl.derivative(line.r, self.u, velocity)
        d_dot = ufl.derivative(kinematics.director(line.r_s), self.u, velocity)
        psi_dot = ufl.derivative(line.psi, self.u, velocity) if self.with_twist else None
        density = kinetic.kinetic_energy_density(inertia, r_dot, d_dot, psi_dot)
        return density * line.jacobian * dx

    def mass_form(self, inertia: kinetic.Inertia) -> ufl.Form:
        """The mass matrix: the second derivative of the kinetic energy in the velocity."""
        w = fem.Function(self.space)
        energy = self.kinetic_energy(w, inertia)
        v, dw = ufl.TestFunction(self.space), ufl.TrialFunction(self.space)
        return ufl.derivative(ufl.derivative(energy, w, v), w, dw)

    def metric_form(self) -> ufl.Form:
        """int Dr[w] . Dr[v] dS: the metric of centreline displacements (no density), for
        the lowest eigenvalues of the stability check and the regularisation of Newton."""
        degree = max(6, self.quadrature.degree)
        dx = ufl.Measure("dx", domain=self.rod.mesh, metadata={"quadrature_degree": degree})
        w, v = ufl.TrialFunction(self.space), ufl.TestFunction(self.space)
        line_w, line_v = self.line_of(w, linear=True), self.line_of(v, linear=True)
        return ufl.dot(line_w.r, line_v.r) * self.line.jacobian * dx

    def motion_measures(self, mode: fem.Function, inertia: kinetic.Inertia) -> dict[str, ufl.Form]:
        """Mass-weighted squares of a mode's motion: along the tangent, across it, and twist.

        axial = int A_rho (Dr.d)^2, bending = int A_rho |Dr - (Dr.d) d|^2 + i_perp |Dd|^2,
        torsional = int i_par (D psi)^2 (spin inertia only). They name a mode by its motion,
        which stays meaningful in a pre-stressed state (where the geometric stiffness makes
        strain-energy shares useless).
        """
        degree = max(6, self.quadrature.degree)
        dx = ufl.Measure("dx", domain=self.rod.mesh, metadata={"quadrature_degree": degree})
        jac = self.line.jacobian
        d = kinematics.director(self.line.r_s)
        dr = ufl.derivative(self.line.r, self.u, mode)
        along = ufl.dot(dr, d)
        bending = inertia.rho_a * (ufl.dot(dr, dr) - along**2)
        if inertia.kind != "translational":
            dd = ufl.derivative(d, self.u, mode)
            bending = bending + inertia.i_perp * ufl.dot(dd, dd)
        out = {"axial": inertia.rho_a * along**2 * jac * dx, "bending": bending * jac * dx}
        if inertia.kind == "rotary+spin" and self.with_twist:
            psi = ufl.derivative(self.line.psi, self.u, mode)
            out["torsional"] = inertia.i_par * psi**2 * jac * dx
        return out

    # -- dynamics ------------------------------------------------------------------------
    def _inertia_form(self, z: ufl.core.expr.Expr, v: ufl.Argument, inertia: kinetic.Inertia):
        """int A_rho Dr[z].Dr[v] (+ i_par Dpsi[z] Dpsi[v]): the constant mass of the scheme."""
        degree = max(6, self.quadrature.degree)
        dx = ufl.Measure("dx", domain=self.rod.mesh, metadata={"quadrature_degree": degree})
        # the interpolant is affine in the nodal values (r = o + Q rho): Dr[z] = Q rho(z)
        line_z, line_v = self.line_of(z, linear=True), self.line_of(v, linear=True)
        form = inertia.rho_a * ufl.dot(line_z.r, line_v.r)
        if inertia.kind == "rotary+spin" and self.with_twist:
            form = form + inertia.i_par * line_z.psi * line_v.psi
        return form * self.line.jacobian * dx

    def damping_work(
        self,
        rate: list[tuple[ufl.core.expr.Expr, fem.Function]],
        v: ufl.Argument,
        inertia: kinetic.Inertia,
        damping: tuple[fem.Constant | None, fem.Constant | None],
    ) -> ufl.Form:
        """Rayleigh damping a_M M[w](v) + b_K K(u)[w](v), K the stiffness at the state.

        The rate w = sum c_i f_i is given as (c_i, f_i) pairs: ufl.derivative takes functions,
        not expressions, as directions, and K(u)[w] is linear in w.
        """
        a_m, b_k = damping  # either may be None: only the terms asked for are assembled
        form = 0
        if a_m is not None:
            form = a_m * self._inertia_form(sum(c * f for c, f in rate), v, inertia)
        if b_k is not None:
            internal = ufl.derivative(self.energy, self.u, v)
            form = form + b_k * sum(c * ufl.derivative(internal, self.u, f) for c, f in rate)
        return form

    def energy_step_forms(
        self,
        start: fem.Function,
        velocity: fem.Function,
        dt: fem.Constant,
        inertia: kinetic.Inertia,
        damping: tuple[fem.Constant, fem.Constant] | None = None,
    ) -> tuple[ufl.Form, ufl.Form]:
        """Residual and Jacobian of one energy-conserving step, in the midpoint unknowns.

        With u_m = self.u the midpoint state, u_1 = 2 u_m - u_0 and v_1 = 4 (u_m - u_0)/dt -
        v_0, the step is M (v_1 - v_0)/dt + DG(u_0, u_1) = F_ext(u_m): the discrete gradient
        DG (fenics_rods.forms.four_field.discrete_gradient) makes the stored energy change
        exact and the constant mass M makes the kinetic energy change exact, so their sum is
        conserved to the Newton tolerance without loads; dead loads do work F.(r_1 - r_0).
        Needs a constant mass: inertia "translational" (psi, if a field, is massless).
        """
        v = ufl.TestFunction(self.space)
        end = 2 * self.u - start
        z = 4 * (self.u - start) / dt**2 - 2 * velocity / dt
        dgrad = four_field.discrete_gradient(
            self.line_of(start),
            self.line_of(end),
            self.line,
            lambda e: ufl.derivative(e, self.u, v),
            self.section,
            self.rod.mesh,
            self.quadrature,
        )
        residual = self._inertia_form(z, v, inertia) + dgrad - self.external_work
        if damping is not None:
            # at the midpoint, with v_mid = (v_0 + v_1)/2 = 2 (u_m - u_0)/dt: the step then
            # dissipates exactly the damping work, D(v_mid, v_mid) dt >= 0
            rate = [(2 / dt, self.u), (-2 / dt, start)]
            residual = residual + self.damping_work(rate, v, inertia, damping)
        return residual, ufl.derivative(residual, self.u, ufl.TrialFunction(self.space))

    def alpha_forms(
        self,
        velocity: fem.Function,
        acceleration: fem.Function,
        shifts: tuple[fem.Constant, fem.Constant],
        inertia: kinetic.Inertia,
        damping: tuple[fem.Constant, fem.Constant] | None = None,
    ) -> tuple[ufl.Form, ufl.Form]:
        """Euler-Lagrange residual of L = T(u, u_dot) - V(u) and its TS Jacobian.

        R = d/dt (dT/du_dot) - dT/du + dV/du - F_ext, with d/dt (dT/du_dot) = D_u p[u_dot] +
        D_u_dot p[u_ddot], p = dT/du_dot: the gyroscopic terms of the rotary inertia come out
        of ufl.derivative. Jacobian: dR/du + v_shift dR/du_dot + a_shift dR/du_ddot (PETSc TS).
        """
        v, du = ufl.TestFunction(self.space), ufl.TrialFunction(self.space)
        energy = self.kinetic_energy(velocity, inertia)
        momentum = ufl.derivative(energy, velocity, v)
        inertial = (
            ufl.derivative(momentum, self.u, velocity)
            + ufl.derivative(momentum, velocity, acceleration)
            - ufl.derivative(energy, self.u, v)
        )
        if damping is not None:
            inertial = inertial + self.damping_work([(1.0, velocity)], v, inertia, damping)
        v_shift, a_shift = shifts
        # the static part's own Jacobian (a model may write it through pointwise derivatives)
        jacobian = (
            ufl.derivative(inertial, self.u, du)
            + self.jacobian
            + v_shift * ufl.derivative(inertial, velocity, du)
            + a_shift * ufl.derivative(inertial, acceleration, du)
        )
        return inertial + self.residual, jacobian

    def work_of_dead_forces(self) -> ufl.Form:
        """int f.(r - r0) + sum F.(r(end) - r0(end)): the work of the dead forces (at lambda)."""
        domain = self.rod.mesh
        dx = ufl.Measure(
            "dx", domain=domain, metadata={"quadrature_degree": self.quadrature.degree}
        )
        x = ufl.SpatialCoordinate(domain)
        lam = self.load_factor
        work = fem.Constant(domain, default_scalar_type(0.0)) * dx
        for spec in self.load_specs:
            if spec.type not in ("force", "distributed_force", "gravity"):
                continue
            value = fem.Constant(domain, np.asarray(spec.value, dtype=default_scalar_type))
            if spec.type == "force":
                work += self.at_point(spec, lam * ufl.dot(value, self.line.r_nodal - x))
                continue
            if spec.type == "gravity":
                value = fem.Constant(domain, default_scalar_type(self.mass_per_length)) * value
            # the reference centreline is the straight mesh line: r0 = x at every point
            work += lam * ufl.dot(value, self.line.r - x) * self.line.jacobian * dx
        return work

    def mode_expressions(self, mode: fem.Function) -> dict[str, ufl.core.expr.Expr]:
        """Vertex fields of a mode shape: the displacement Dr[mode] and the twist."""
        domain = self.rod.mesh
        twist = mode[self.layout.psi] if self.with_twist else fem.Constant(domain, 0.0)
        return {
            "mode_displacement": ufl.derivative(self.line.r_nodal, self.u, mode),
            "mode_twist": twist,
        }

    # -- load stepping -----------------------------------------------------------------
    def _apply_targets(self, lam: float) -> None:
        basis = self.basis.x.array.reshape(-1, 3, 3)
        for support in self.supports.values():
            support.update(lam, self.frame_matrix, self.offset_point, self.plane_normal, basis)
        self.basis.x.scatter_forward()

    def prescribe(self, *times: float) -> None:
        """Move shaken supports to their position at ``times`` (averaged over two times)."""
        for support in self.supports.values():
            support.shake(list(times), self.frame_matrix, self.offset_point)

    @property
    def shaken(self) -> bool:
        """Whether any support has a prescribed motion."""
        return any(s.amplitude is not None for s in self.supports.values())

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
        """Refuse converged states the mesh does not resolve (spurious discrete equilibria).

        - The reduced axial rule's mode: a cell whose axial strain is large between its two
          Gauss points but small at them (mean eps^2 of a full rule > 1e-2 and > 10 x that of
          the reduced rule). Measured: the roll-up M L/EI = 2 pi on 4 elements "converged"
          with |r'| = 2.5 to 4.7 in every cell, the tip 0.11 L from the clamp.
        - A cell whose tangent turns by more than half a turn (a loop inside the cubic).
        """
        if not hasattr(self, "_checks"):
            domain = self.rod.mesh
            cells = fem.functionspace(domain, ("DG", 0))
            w = ufl.TestFunction(cells)
            line = self.line

            def per_cell(expr: ufl.core.expr.Expr, degree: int) -> fem.Form:
                dx = ufl.Measure("dx", domain=domain, metadata={"quadrature_degree": degree})
                return fem.form(expr * w * line.jacobian * dx, jit_options=self.jit_options)

            k2 = kinematics.curvature_squared(line.r_s, line.r_ss)
            eps2 = kinematics.axial_strain(line.r_s) ** 2
            self._checks = {
                "turning": per_cell(ufl.sqrt(ufl.max_value(k2, 0.0)), self.quadrature.degree),
                "length": per_cell(1.0, 2),
            }
            if self.quadrature.axial == "reduced":
                self._checks["eps2_full"] = per_cell(eps2, 8)
                self._checks["eps2_reduced"] = per_cell(eps2, four_field.REDUCED_AXIAL_DEGREE)
        values = {k: fem.assemble_vector(f).array for k, f in self._checks.items()}
        comm = self.rod.comm
        turning = comm.allreduce(float(np.max(values["turning"], initial=0.0)), op=MPI.MAX)
        if turning > np.pi:
            return (
                f"a cell's tangent turns by {turning:.2f} rad (more than half a turn) inside one "
                "element: the mesh does not resolve this state; use more elements"
            )
        if "eps2_full" in values:
            size = np.maximum(values["length"], 1e-300)
            full, reduced = values["eps2_full"] / size, values["eps2_reduced"] / size
            spurious = (full > 1e-2) & (full > 10 * reduced)
            worst = float(np.max(np.where(spurious, np.sqrt(full), 0.0), initial=0.0))
            worst = comm.allreduce(worst, op=MPI.MAX)
            if worst > 0:
                return (
                    f"a cell is stretched by {worst:.2g} (RMS) between the two points of the "
                    "reduced axial rule while nearly unstretched at them: its spurious mode, "
                    'an unresolved state; use more elements (or discretisation.axial = "full")'
                )
        return None

    # -- results -----------------------------------------------------------------------
    def end_vertices(self, end: str) -> np.ndarray:
        """Local vertices of an end; a closed rod's two ends are its seam (START)."""
        return self.rod.end_vertices(START if self.rod.closed else _TAGS[end])

    def end_state(self, end: str = "end") -> dict:
        """Position, director and twist at an end vertex (the same on every rank)."""
        blocks = elements.vertex_blocks(self.space, self.end_vertices(end))
        blocks = blocks[blocks < self.space.dofmap.index_map.size_local]
        bs, dim = self.layout.block_size, self.layout.dim
        vals = np.zeros(bs + 9 + 1)
        if blocks.size:
            b = blocks[0]
            vals[:bs] = self.u.x.array[b * bs : (b + 1) * bs]
            vals[bs : bs + 9] = self.basis.x.array[9 * b : 9 * b + 9]
            vals[-1] = 1.0
        vals = self.rod.comm.allreduce(vals, op=MPI.SUM)
        assert vals[-1] == 1.0, "exactly one rank owns each end vertex"
        r = self.offset_point + self.frame_matrix @ vals[self.layout.rho]
        slope = vals[bs : bs + 9].reshape(3, 3)[:, :dim] @ vals[self.layout.q]
        psi = float(vals[self.layout.psi]) if self.with_twist else 0.0
        return {
            "position": r.tolist(),
            "director": (slope / np.linalg.norm(slope)).tolist(),
            "stretch": float(np.linalg.norm(slope)),
            "twist": psi,
        }

    def output_expressions(self) -> dict[str, ufl.core.expr.Expr]:
        """Fields for ParaView, exact at the vertices: position, displacement, director, twist."""
        domain = self.rod.mesh
        x = ufl.SpatialCoordinate(domain)  # the mesh vertices lie on the reference centreline
        twist = self.u[self.layout.psi] if self.with_twist else fem.Constant(domain, 0.0)
        return {
            "position": self.line.r_nodal,
            "displacement": self.line.r_nodal - x,
            "director": kinematics.director(self.line.r_s_nodal),
            "twist": twist,
        }

    def contact_moment(self) -> ufl.core.expr.Expr:
        """m = EI d x d' + GJ psi' d: the bending moment EI kappa (kappa = d x d' = r' x r''/
        |r'|^2, eq-ti-strains) and the psi-conjugate twisting moment (eq-ti-theo-1)."""
        line = self.line
        kappa = ufl.cross(line.r_s, line.r_ss) / ufl.dot(line.r_s, line.r_s)
        moment = self.section.EI * kappa
        if self.with_twist:
            moment = moment + self.section.GJ * line.psi_s * kinematics.director(line.r_s)
        return moment

    def nodal_slopes(self) -> np.ndarray:
        """r' = T q at every local vertex (owned and ghost), shape (n, 3)."""
        values = self.u.x.array.reshape(-1, self.layout.block_size)
        basis = self.basis.x.array.reshape(-1, 3, 3)[:, :, : self.layout.dim]
        return np.einsum("nij,nj->ni", basis, values[:, self.layout.q])

    def nodal_arrays(self) -> dict[str, np.ndarray]:
        """Owned vertex values: arc length S, position r (n, 3), twist psi and director d."""
        nloc = self.space.dofmap.index_map.size_local
        vals = self.u.x.array.reshape(-1, self.layout.block_size)[:nloc]
        psi = vals[:, self.layout.psi] if self.with_twist else np.zeros(nloc)
        slope = self.nodal_slopes()[:nloc]
        return {
            "S": self.rod.arclength.x.array[:nloc].copy(),
            "r": self.offset_point + vals[:, self.layout.rho] @ self.frame_matrix.T,
            "psi": psi.copy(),
            "d": slope / np.linalg.norm(slope, axis=1)[:, None],
        }
