"""The forms of motion every principle's model shares, given its kinetic energy: the mass
matrix, the metric of centreline displacements, the motion measures that name a mode, Rayleigh
damping, the generalised-alpha residual and Jacobian, and the work of the dead forces.

A mixin of :class:`fenics_rods.models.base.RodModel`: it uses the model's ``u``, ``space``,
``line``, ``kinetic_energy``, ``internal_residual``, ``residual_forms``, ``jacobian_forms`` and
``load_specs``.
"""

from __future__ import annotations

import numpy as np
import ufl
from dolfinx import default_scalar_type, fem

from fenics_rods import kinematics
from fenics_rods.forms import kinetic

Expr = ufl.core.expr.Expr


class InertiaForms:
    """Forms of motion from the model's kinetic energy (module docstring)."""

    #: generalised-alpha's inertial tangent: "exact", or "mass" (:meth:`alpha_forms`)
    inertial_tangent = "exact"

    def kinetic_energy(self, velocity: fem.Function, inertia: kinetic.Inertia) -> ufl.Form:
        """T = int k dS for the nodal velocity field (a principle's model defines it)."""
        raise NotImplementedError

    @property
    def mass_degree(self) -> int:
        """The mass integrand is a product of cubics: 4 Gauss points (degree 6) integrate it
        exactly."""
        return max(6, self.quadrature.degree)

    def mass_dx(self) -> ufl.Measure:
        """The cell measure of the mass (:attr:`mass_degree`)."""
        return self.dx(self.mass_degree)

    def mass_form(self, inertia: kinetic.Inertia) -> ufl.Form:
        """The mass matrix: the second derivative of the kinetic energy in the velocity."""
        w = fem.Function(self.space)
        energy = self.kinetic_energy(w, inertia)
        v, dw = ufl.TestFunction(self.space), ufl.TrialFunction(self.space)
        return ufl.derivative(ufl.derivative(energy, w, v), w, dw)

    def metric_form(self) -> ufl.Form:
        """int Dr[w] . Dr[v] dS: the metric of centreline displacements (no density), for
        the lowest eigenvalues of the stability check and the regularisation of Newton."""
        w, v = ufl.TrialFunction(self.space), ufl.TestFunction(self.space)
        line_w, line_v = self.line_of(w, linear=True), self.line_of(v, linear=True)
        return ufl.dot(line_w.r, line_v.r) * self.line.jacobian * self.mass_dx()

    def motion_measures(self, mode: fem.Function, inertia: kinetic.Inertia) -> dict[str, ufl.Form]:
        """Mass-weighted squares of a mode's motion: along the tangent, across it, and twist.

        axial = int A_rho (Dr.d)^2, bending = int A_rho |Dr - (Dr.d) d|^2 + i_perp |Dd|^2,
        torsional = int i_par (D psi)^2 (spin inertia of a twist field only), or int rho I3
        W_3^2 with the section's spin W_3 (the canonical kinetic energy). They name a mode
        by its motion, which stays meaningful in a pre-stressed state (where the geometric
        stiffness makes strain-energy shares useless).
        """
        dx = self.mass_dx()
        jac = self.line.jacobian
        d = kinematics.director(self.line.r_s)
        dr = ufl.derivative(self.line.r, self.u, mode)
        along = ufl.dot(dr, d)
        bending = inertia.rho_a * (ufl.dot(dr, dr) - along**2)
        if inertia.kind != "translational":
            dd = ufl.derivative(d, self.u, mode)
            bending = bending + inertia.i_perp * ufl.dot(dd, dd)
        out = {"axial": inertia.rho_a * along**2 * jac * dx, "bending": bending * jac * dx}
        if inertia.kind == "rotary+spin" and self.psi_field:
            psi = ufl.derivative(self.line.psi, self.u, mode)
            out["torsional"] = inertia.i_par * psi**2 * jac * dx
        if inertia.kind == "full":  # the section's spin (the mixed model's frame)
            out["torsional"] = inertia.i_spin * self.spin_rate(mode) ** 2 * jac * dx
        return out

    def inertia_form(self, z: Expr, v: ufl.Argument, inertia: kinetic.Inertia) -> ufl.Form:
        """int A_rho Dr[z].Dr[v] (+ i_perp Dr'[z].Dr'[v] with the slope-rate rotary inertia,
        + i_par Dpsi[z] Dpsi[v]): the constant mass of the energy scheme and of
        mass-proportional damping."""
        total = ufl.Form([])
        for line_z, line_v, dx in self.mass_parts(z, v):
            form = inertia.rho_a * ufl.dot(line_z.r, line_v.r)
            if inertia.kind in ("rotary", "rotary+spin") and inertia.slope_rate:
                form = form + inertia.i_perp * ufl.dot(line_z.r_s, line_v.r_s)
            if inertia.kind == "rotary+spin" and self.psi_field:
                form = form + inertia.i_par * line_z.psi * line_v.psi
            total += form * line_z.jacobian * dx
        return total

    def mass_parts(self, z: Expr, v: Expr) -> list[tuple[object, object, ufl.Measure]]:
        """(line of z, line of v, measure) of each part of the rod the mass is integrated on,
        the lines of the linear part (the interpolant is affine in the nodal values, r = o +
        Q rho: Dr[z] = Q rho(z)); one part here, all cells."""
        return [(self.line_of(z, linear=True), self.line_of(v, linear=True), self.mass_dx())]

    def midpoint_step(
        self, start: fem.Function, velocity: fem.Function, dt: fem.Constant
    ) -> tuple[Expr, Expr]:
        """(u_1, z) of an energy step whose unknown self.u is the midpoint state u_m:
        u_1 = 2 u_m - u_0 and z = 4 (u_m - u_0)/dt^2 - 2 v_0/dt = (v_1 - v_0)/dt with
        v_1 = 4 (u_m - u_0)/dt - v_0 (the midpoint rule), so that M z is the step's inertia."""
        return 2 * self.u - start, 4 * (self.u - start) / dt**2 - 2 * velocity / dt

    def damping_work(
        self,
        rate: list[tuple[Expr, fem.Function]],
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
            form = a_m * self.inertia_form(sum(c * f for c, f in rate), v, inertia)
        if b_k is not None:  # K(u)[w]: the internal residual (in v) linearised along w
            internal = self.internal_residual
            form = form + b_k * sum(c * ufl.derivative(internal, self.u, f) for c, f in rate)
        return form

    def alpha_forms(
        self,
        velocity: fem.Function,
        acceleration: fem.Function,
        shifts: tuple[fem.Constant, fem.Constant],
        inertia: kinetic.Inertia,
        damping: tuple[fem.Constant, fem.Constant] | None = None,
    ) -> tuple[list[ufl.Form], list[ufl.Form]]:
        """Euler-Lagrange residual of L = T(u, u_dot) - V(u) and its TS Jacobian, as sums.

        R = d/dt (dT/du_dot) - dT/du + dV/du - F_ext, with d/dt (dT/du_dot) = D_u p[u_dot] +
        D_u_dot p[u_ddot], p = dT/du_dot: the gyroscopic terms of the rotary inertia come out
        of ufl.derivative. Jacobian: dR/du + v_shift dR/du_dot + a_shift dR/du_ddot (PETSc TS),
        the static part's own Jacobian reused (the model's internal forms first).

        With ``inertial_tangent = "mass"`` (a model attribute) the inertial part of the
        Jacobian is a_shift M(u) only: the gyroscopic and configuration terms, v_shift
        dR/du_dot and dR/du of the inertial residual, are of relative size omega dt and
        (omega dt)^2 against a_shift M ~ M/dt^2 (omega the rate of the rotation), so Newton
        still converges, linearly with that factor, and the residual is exact. The mixed
        model's section frame makes those terms third derivatives of the frame (measured: 21
        ms for the Jacobian of 4 cells, 1 ms without them).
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
        if self.inertial_tangent == "mass":
            inertial_jacobian = a_shift * ufl.derivative(momentum, velocity, du)
            if damping is not None:
                damped = self.damping_work([(1.0, velocity)], v, inertia, damping)
                inertial_jacobian = inertial_jacobian + v_shift * ufl.derivative(
                    damped, velocity, du
                )
        else:
            inertial_jacobian = (
                ufl.derivative(inertial, self.u, du)
                + v_shift * ufl.derivative(inertial, velocity, du)
                + a_shift * ufl.derivative(inertial, acceleration, du)
            )
        return (
            [*self.residual_forms, inertial],
            [*self.jacobian_forms, inertial_jacobian],
        )

    def timed_potentials(self) -> list[tuple[object, ufl.Form]]:
        """(spec, Phi) of each time-dependent force: Phi = F.(r - r0) with the load's value
        as given (no lambda, no f(t)), so that its work over a step is f_step (Phi_1 - Phi_0)
        (the runner sums it; such a load has no potential of its own)."""
        domain, dx = self.rod.mesh, self.dx()
        x = ufl.SpatialCoordinate(domain)
        out = []
        for spec in self.load_specs:
            if not self.timed(spec) or spec.type not in ("force", "distributed_force", "gravity"):
                continue
            value = fem.Constant(domain, np.asarray(spec.value, dtype=default_scalar_type))
            if spec.type == "force":
                out.append((spec, self.at_point(spec, ufl.dot(value, self.line.r_nodal - x))))
                continue
            if spec.type == "gravity":
                value = fem.Constant(domain, default_scalar_type(self.mass_per_length)) * value
            out.append((spec, ufl.dot(value, self.line.r - x) * self.line.jacobian * dx))
        return out

    def moment_increments(self, previous: fem.Function) -> list[tuple[object, ufl.Form]]:
        """(spec, work form) of each moment load between the state ``previous`` and the
        current one (at lambda = f = 1): moments have no potential of their own; a principle
        with moment loads defines how their work over a step is measured."""
        return []

    def work_of_dead_forces(self) -> ufl.Form:
        """int f.(r - r0) + sum F.(r(end) - r0(end)): the work of the dead forces (at lambda)."""
        domain = self.rod.mesh
        dx = self.dx()
        x = ufl.SpatialCoordinate(domain)
        lam = self.load_factor
        work = fem.Constant(domain, default_scalar_type(0.0)) * dx
        for spec in self.load_specs:
            if spec.type not in ("force", "distributed_force", "gravity") or self.timed(spec):
                continue  # a time-dependent load has no potential: its work is summed
            value = fem.Constant(domain, np.asarray(spec.value, dtype=default_scalar_type))
            if spec.type == "force":
                work += self.at_point(spec, lam * ufl.dot(value, self.line.r_nodal - x))
                continue
            if spec.type == "gravity":
                value = fem.Constant(domain, default_scalar_type(self.mass_per_length)) * value
            # the reference centreline is the straight mesh line: r0 = x at every point
            work += lam * ufl.dot(value, self.line.r - x) * self.line.jacobian * dx
        return work


__all__ = ["InertiaForms"]
