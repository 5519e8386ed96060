"""The discretised four-field model of transversely isotropic rods (Section 5): the DOLFINx side
of :mod:`fenics_rods.forms.four_field`, with the shared machinery of
:class:`~fenics_rods.models.base.RodModel`."""

from __future__ import annotations

import numpy as np
import ufl
from dolfinx import default_scalar_type, fem

from fenics_rods import elements, kinematics, materials
from fenics_rods.forms import four_field, kinetic, loads
from fenics_rods.forms.axial import Quadrature
from fenics_rods.layout import Layout
from fenics_rods.meshes.interval import RodMesh
from fenics_rods.models import description
from fenics_rods.models.base import FORCES, LoadSpec, RodModel
from fenics_rods.supports import Support


class FourFieldModel(RodModel):
    """Transversely isotropic rods by the four-field principle (r, psi), statics and motion.

    Args:
        rod: mesh, reference centreline and arc length.
        EA, EI, GJ: stiffnesses (GJ only with ``psi_field``).
        supports: the two end conditions.
        load_specs: loads, scaled by the load factor.
        psi_field: whether psi is a field (torsion effects asked for).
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
        psi_field: bool,
        quadrature: Quadrature,
        mass_per_length: float | None = None,
        plane_normal: np.ndarray | None = None,
    ) -> None:
        layout = Layout(3 if plane_normal is None else 2, psi_field)
        super().__init__(
            rod, layout, supports, load_specs, quadrature, mass_per_length, plane_normal
        )
        domain = rod.mesh
        stiff = {
            k: fem.Constant(domain, default_scalar_type(v)) for k, v in (("EA", EA), ("EI", EI))
        }
        gj = fem.Constant(domain, default_scalar_type(GJ)) if psi_field else None
        self.section = materials.TransverselyIsotropic(stiff["EA"], stiff["EI"], gj)
        self.energy_parts = four_field.energy_parts(self.line, self.section, domain, quadrature)
        self.energy = four_field.stored_energy(self.line, self.section, domain, quadrature)
        v, du = ufl.TestFunction(self.space), ufl.TrialFunction(self.space)
        # the stored energy in the frame coordinates on the cells away from a turned clamp, and
        # through the nodal slope bases T at one (elements.frame_line, self.cells)
        parts = [
            four_field.internal_forms(
                line,
                lambda e: ufl.derivative(e, self.u, v),
                self.section,
                domain,
                quadrature,
                lambda e: ufl.derivative(e, self.u, du),
                cells,
            )
            for line, cells in self.split_lines(self.u)
        ]
        bending, axial, tangent = (sum(f[1:], f[0]) for f in zip(*parts, strict=True))
        self.finish([bending, axial], tangent)
        # the static Newton's polar tangent takes the gradient of the energies and loads that
        # turn the slopes, not of the axial energy (fenics_rods.solvers.polar)
        self.polar_aside = (1,)

    def split_lines(
        self, nodal: ufl.core.expr.Expr, linear: bool = False
    ) -> list[tuple[elements.FrameLine, tuple]]:
        """A nodal field's centreline on the two parts of the cell split: in the frame
        coordinates on the plain cells (its linear part r - o turned by Q^T, and the
        derivatives), through T on the support cells (``linear``: without o, as line_of)."""
        frame = elements.frame_line(nodal, self.layout, self.xi, self.rod.cell_arclength)
        return self.cells.parts(frame, self.line_of(nodal, linear=linear))

    def mass_parts(
        self, z: ufl.core.expr.Expr, v: ufl.core.expr.Expr
    ) -> list[tuple[object, object, ufl.Measure]]:
        """The mass on the two parts of the cell split (:meth:`split_lines`): its integrand
        is a function of dot products, invariant under Q^T."""
        return [
            (line_z, line_v, self.cells.dx(cells, self.mass_degree))
            for (line_z, cells), (line_v, _) in zip(
                self.split_lines(z, linear=True), self.split_lines(v, linear=True), strict=True
            )
        ]

    def external_work_form(
        self, v: ufl.Argument, step: tuple[ufl.core.expr.Expr, ufl.core.expr.Expr] | None = None
    ) -> ufl.Form:
        """Forces (RodModel), and the four-field moments: a dead end moment through
        M.(d x delta d) (planar scenes), the psi-conjugate torque T delta psi at a point and
        the distributed t delta psi (eq-ti-v).

        ``step`` = (u_0, u_1), the two ends of an energy step whose unknown is the midpoint:
        the dead moment's work is then the exact discrete gradient of its potential -M_n theta
        (:func:`fenics_rods.forms.loads.planar_moment_increment_work`); every other load's
        midpoint work is already an exact increment (linear in the unknowns)."""
        work = super().external_work_form(v)
        domain, dx, line, lam = self.rod.mesh, self.dx(), self.line, self.load_factor
        dpsi = v[self.layout.psi] if self.psi_field else None
        dr_s_nodal = ufl.derivative(line.r_s_nodal, self.u, v)
        for spec in self.load_specs:
            if spec.type in FORCES:
                continue
            lam = self.scale(spec)
            value = fem.Constant(domain, np.asarray(spec.value, dtype=default_scalar_type))
            if spec.type == "moment" and step is not None:
                ends = [self.line_of(state).r_s_nodal for state in step]
                w = loads.planar_moment_increment_work(
                    lam * value, self.normal, *ends, dr_s_nodal, line.r_s_nodal
                )
                work += self.at_point(spec, w)
            elif spec.type == "moment":
                w = loads.bending_moment_work(lam * value, line.r_s_nodal, dr_s_nodal)
                work += self.at_point(spec, w)
            elif spec.type == "torque":
                work += self.at_point(spec, loads.torque_work(lam * value, dpsi))
            elif spec.type == "distributed_torque":
                work += loads.torque_work(lam * value, dpsi) * line.jacobian * dx
            else:  # pragma: no cover - the scene validates load types
                raise ValueError(f"unknown load type {spec.type!r}")
        return work

    def work_of_dead_forces(self) -> ufl.Form:
        """The work of the dead forces (RodModel) and of the psi-conjugate torques, the
        potential of eq-ti-v's torque terms: T psi(point) and int t psi dS (at lambda)."""
        work = super().work_of_dead_forces()
        if not self.psi_field:
            return work
        domain, lam, psi = self.rod.mesh, self.load_factor, self.u[self.layout.psi]
        for spec in self.load_specs:
            if spec.type not in ("torque", "distributed_torque") or self.timed(spec):
                continue
            value = fem.Constant(domain, default_scalar_type(spec.value))
            if spec.type == "torque":
                work += self.at_point(spec, lam * value * psi)
            else:
                work += lam * value * psi * self.line.jacobian * self.dx()
        return work

    def timed_potentials(self) -> list[tuple[object, ufl.Form]]:
        """As every model's (forces), and the time-dependent psi-conjugate torques:
        Phi = T psi(point) and int t psi dS (their work over a step is f_step (Phi_1 - Phi_0))."""
        out = super().timed_potentials()
        if not self.psi_field:
            return out
        psi = self.u[self.layout.psi]
        for spec in self.load_specs:
            if spec.type not in ("torque", "distributed_torque") or not self.timed(spec):
                continue
            value = fem.Constant(self.rod.mesh, default_scalar_type(spec.value))
            if spec.type == "torque":
                out.append((spec, self.at_point(spec, value * psi)))
            else:
                out.append((spec, value * psi * self.line.jacobian * self.dx()))
        return out

    @property
    def normal(self) -> fem.Constant:
        """The plane's normal (a dead moment is a four-field load only in its plane)."""
        if self.plane_normal is None:
            raise ValueError("a dead moment needs a planar four-field scene")
        return fem.Constant(self.rod.mesh, np.asarray(self.plane_normal, dtype=float))

    def moment_increments(self, previous: fem.Function) -> list[tuple[object, ufl.Form]]:
        """(spec, M_n Delta theta) of each dead moment between the state ``previous`` and the
        current one, Delta theta = atan2(n.(x_0 x x_1), x_0.x_1) the turn of the slope at its
        point: the work the energy step's discrete gradient does (at lambda = f = 1; the
        runner scales and sums it)."""
        out = []
        for spec in self.load_specs:
            if spec.type != "moment":
                continue
            value = fem.Constant(self.rod.mesh, np.asarray(spec.value, dtype=default_scalar_type))
            x0, x1, n = self.line_of(previous).r_s_nodal, self.line.r_s_nodal, self.normal
            turn = ufl.atan2(ufl.dot(n, ufl.cross(x0, x1)), ufl.dot(x0, x1))
            out.append((spec, self.at_point(spec, ufl.dot(value, n) * turn)))
        return out

    def describe(self) -> dict:
        """Principle, fields, DOFs and notes of this model."""
        moment = any(s.type == "moment" for s in self.load_specs)
        out = description.four_field(
            self.rod.cell_count, self.psi_field, self.plane_normal, moment, self.rod.closed
        )
        return out | {"dofs": self.dofs}

    # -- motion ------------------------------------------------------------------------
    def kinetic_energy(self, velocity: fem.Function, inertia: kinetic.Inertia) -> ufl.Form:
        """T = int k(r_dot, d_dot, psi_dot) dS for the nodal velocity field ``velocity``.

        The rates are the linearisations of r, d = r'/|r'| and psi at the current state in the
        direction of ``velocity`` (r_dot = Dr[w], d_dot = Dd[w], psi_dot = w_psi).
        """
        total = ufl.Form([])
        for line, cells in self.split_lines(self.u):  # a density of dot products
            r_dot = ufl.derivative(line.r, self.u, velocity)
            d_dot = ufl.derivative(kinematics.director(line.r_s), self.u, velocity)
            psi_dot = ufl.derivative(line.psi, self.u, velocity) if self.psi_field else None
            r_s_dot = ufl.derivative(line.r_s, self.u, velocity)
            density = kinetic.kinetic_energy_density(inertia, r_dot, d_dot, psi_dot, r_s_dot)
            total += density * line.jacobian * self.cells.dx(cells, self.mass_degree)
        return total

    def energy_step_forms(
        self,
        start: fem.Function,
        velocity: fem.Function,
        dt: fem.Constant,
        inertia: kinetic.Inertia,
        damping: tuple[fem.Constant, fem.Constant] | None = None,
    ) -> tuple[list[ufl.Form], list[ufl.Form]]:
        """Residual and Jacobian sums of one energy-conserving step, in the midpoint unknowns.

        With u_m = self.u the midpoint state, u_1 = 2 u_m - u_0 and v_1 = 4 (u_m - u_0)/dt -
        v_0, the step is M (v_1 - v_0)/dt + DG(u_0, u_1) = F_ext(u_m): the discrete gradient
        DG (fenics_rods.forms.four_field.discrete_gradient) makes the stored energy change
        exact and the constant mass M makes the kinetic energy change exact, so their sum is
        conserved to the Newton tolerance without loads; dead loads do work F.(r_1 - r_0), a
        planar dead moment M_n (theta_1 - theta_0) (its discrete gradient, external_work_form).
        Needs a constant mass: inertia "translational" (psi, if a field, is massless), or the
        rotary inertia by the slope's rate (``inertia.slope_rate``, forms.kinetic) with the
        spin regularisation's 1/2 i_par psi_dot^2; the constant mass and the translation
        invariance keep the linear momentum of a free rod exactly, the angular momentum only
        to O(dt^2) (the increment of p = |r' x r''|^2 is exact but not rotation-equivariant:
        measured 2.5e-6 and 6.1e-7 at dt and dt/2 on a strongly bent free rod; README, "Time
        integration").
        """
        v, du = ufl.TestFunction(self.space), ufl.TrialFunction(self.space)
        end, z = self.midpoint_step(start, velocity, dt)
        parts = [
            four_field.discrete_gradient(
                start_line,
                mid_line,
                lambda e: ufl.derivative(e, self.u, v),
                lambda e: ufl.derivative(e, self.u, du),
                self.section,
                self.rod.mesh,
                self.quadrature,
                cells,
            )
            for (start_line, cells), (mid_line, _) in zip(
                self.split_lines(start), self.split_lines(self.u), strict=True
            )
        ]
        dgrad, dgrad_tangent = (sum(f[1:], f[0]) for f in zip(*parts, strict=True))
        motion = self.inertia_form(z, v, inertia)
        if damping is not None:
            # at the midpoint, with v_mid = (v_0 + v_1)/2 = 2 (u_m - u_0)/dt: the step then
            # dissipates exactly the damping work, D(v_mid, v_mid) dt >= 0
            rate = [(2 / dt, self.u), (-2 / dt, start)]
            motion = motion + self.damping_work(rate, v, inertia, damping)
        moments = any(spec.type == "moment" for spec in self.load_specs)
        external = self.external_work_form(v, (start, end)) if moments else self.external_work
        residuals = [dgrad + motion, -external]
        # the stored part's Jacobian by pointwise derivatives (four_field.discrete_gradient)
        tangent = dgrad_tangent + ufl.derivative(motion, self.u, du)
        return residuals, [tangent, self.load_jacobian(-external, du)]

    # -- results -----------------------------------------------------------------------
    def mode_expressions(self, mode: fem.Function) -> dict[str, ufl.core.expr.Expr]:
        """Vertex fields of a mode shape: the displacement Dr[mode] and the twist."""
        domain = self.rod.mesh
        twist = mode[self.layout.psi] if self.psi_field else fem.Constant(domain, 0.0)
        return {
            "mode_displacement": ufl.derivative(self.line.r_nodal, self.u, mode),
            "mode_twist": twist,
        }

    def output_expressions(self) -> dict[str, ufl.core.expr.Expr]:
        """Fields for ParaView, exact at the vertices: position, displacement, director, twist."""
        domain = self.rod.mesh
        x = ufl.SpatialCoordinate(domain)  # the mesh vertices lie on the reference centreline
        twist = self.u[self.layout.psi] if self.psi_field else fem.Constant(domain, 0.0)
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
        if self.psi_field:
            moment = moment + self.section.GJ * line.psi_s * kinematics.director(line.r_s)
        return moment

    def resultant_fields(self) -> dict[str, ufl.core.expr.Expr]:
        """The constitutive resultants at a point: m, and with a twist field mu = GJ psi'
        (the decoupled path of eq-mix-el-cons); eta and the frame are recovered after the
        solve (:attr:`recovers_frame`)."""
        out = {"moment": self.contact_moment()}
        if self.psi_field:
            out["mu"] = self.section.GJ * self.line.psi_s
        return out

    @property
    def recovers_frame(self) -> bool:
        """The section frame is not a field; with a twist field it is recovered from (r, psi)
        (fenics_rods.recovery)."""
        return self.psi_field

    def picture_fields(self, nodal: dict) -> tuple[np.ndarray | None, np.ndarray | None]:
        """(twist to colour by, section axis for the stripe) at the gathered vertices."""
        if not self.psi_field:
            return None, None
        from fenics_rods.recovery import recovered_axis

        return nodal["psi"], recovered_axis(self.rod.curve, nodal)


__all__ = ["FourFieldModel"]
