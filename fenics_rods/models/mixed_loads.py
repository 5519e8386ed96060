"""The loads of the joint (mixed) model: the virtual work of moments and torques through the
section's virtual rotation, and the work of every load over a time step for the energy balance
of dynamic runs. A mixin of :class:`fenics_rods.models.mixed.MixedModel` (it uses the model's
``u``, ``line``, ``nodes``, ``strain``, ``ref_strain``, ``load_specs`` and measures)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import ufl
from dolfinx import default_scalar_type, fem

from fenics_rods import elements
from fenics_rods.forms import loads, mixed, mixed_pointwise
from fenics_rods.forms.axial import measures
from fenics_rods.models.base import FORCES, RodModel


@dataclass(frozen=True)
class _Point:
    """A point of the rod for :meth:`RodModel.at_point` (an end, or an arc length)."""

    end: str | None
    at: float | None = None


#: the start vertex (the seam of a closed rod)
_START = _Point("start")


class MixedLoads(RodModel):
    """The mixed model's loads (module docstring). The base of MixedModel only: its forms use
    the model's nodal frames (``nodes``), ``seam`` and cell split (``split_lines``)."""

    # -- loads ------------------------------------------------------------------------------
    def external_work_form(self, v: ufl.Argument) -> ufl.Form:
        """Forces as in every model; moments through the section's virtual rotation.

        "moment": M . delta theta at the end (dead, or follower with ``follower``);
        "torque": the psi-conjugate moment T delta psi(end), psi(end) - psi(other end) =
        +-int tau dS (psi is eliminated, eq-mix-el-cons), exact when the other end fixes the
        twist; "distributed_torque" likewise, int t delta psi dS for any supports (psi's
        virtual change at the start, the section's turn about its tangent there, included).
        The torques' work q int delta tau dS (q = +-T, or t (L - S)) is written through tau's
        pointwise gradient in the frame's arguments z (forms.mixed_pointwise.twist_gradient),
        and its linearisation is in the stored energy's pointwise Hessian
        (:meth:`external_jacobian`): the plain ``ufl.derivative`` of tau through the frame's
        interpolation compiled to a kernel larger and slower than the whole stored energy's
        (measured at 256 elements: 2.9 MB of C, 44 ms per assembly, against 34 ms for the
        stored energy's Jacobian).
        """
        work = super().external_work_form(v)
        domain = self.rod.mesh
        frame = mixed.nodal_frame(self.line.r_s_nodal, self.nodes.a_nodal)

        def vary(e: ufl.core.expr.Expr) -> ufl.core.expr.Expr:
            return ufl.derivative(e, self.u, v)

        for spec in self.load_specs:
            if spec.type == "moment":
                value = fem.Constant(domain, np.asarray(spec.value, dtype=default_scalar_type))
                follower = bool(getattr(spec, "follower", False))
                moment = self.scale(spec) * value
                work += self.at_point(spec, mixed.moment_work(moment, frame, vary, follower))
            elif spec.type == "distributed_torque":
                # int t dpsi dS with dpsi(S) = dpsi(0) + int_0^S dtau is, after swapping the
                # integrals, int t (L - S) dtau dS + (int t dS) dpsi(0), dpsi(0) = delta theta.d
                # at the start vertex (the section's virtual turn about its tangent there): for
                # any supports (a clamp at the start makes it 0; one at the end, -int dtau)
                value = fem.Constant(domain, default_scalar_type(spec.value))
                total = ufl.as_vector([0.0, 0.0, self.scale(spec) * value * self.rod.curve.length])
                work += self.at_point(_START, mixed.moment_work(total, frame, vary, True))
            elif spec.type not in FORCES and spec.type != "torque":  # pragma: no cover
                raise ValueError(f"unknown load type {spec.type!r}")  # the scene validates
        #: the forces' and moments' work, linearised by ufl.derivative (external_jacobian)
        self._plain_work = work
        q = self.torque_coefficient()
        if q is None:
            return work
        # on the parts of the cell split, as the stored energy (MixedModel.split_lines)
        total = work
        for line, cells in self.split_lines(self.u):
            args = mixed.Arguments.of(line, self.nodes)
            tau_z = mixed_pointwise.twist_gradient(args, self.line.xi, self.line.h, self.seam)
            dx, _ = measures(domain, self.quadrature, cells)
            work_density = loads.torque_work(q, ufl.dot(tau_z, vary(args.vector())))
            total = total + work_density * line.jacobian * dx
        return total

    def torque_coefficient(self) -> ufl.core.expr.Expr | None:
        """q of the torques' work int q delta tau dS (None without torques): +-lambda T for a
        point torque (psi(end) - psi(other end) = +-int tau dS), lambda t (L - S) for a
        distributed one (:meth:`external_work_form`). Independent of the state; built once,
        so that the residual and the Hessian share its constants."""
        if hasattr(self, "_torque_q"):
            return self._torque_q
        domain, terms = self.rod.mesh, []
        for spec in self.load_specs:
            if spec.type not in ("torque", "distributed_torque"):
                continue
            value = self.scale(spec) * fem.Constant(domain, default_scalar_type(spec.value))
            if spec.type == "torque":
                terms.append((1.0 if spec.end == "end" else -1.0) * value)
            else:
                terms.append(value * (self.rod.curve.length - self.rod.arclength))
        self._torque_q = sum(terms[1:], terms[0]) if terms else None
        return self._torque_q

    def external_jacobian(self, du: ufl.Argument) -> ufl.Form:
        """The forces' and moments' work linearised by ``ufl.derivative``. The torques' part,
        q int z[v] . tau_zz z[du] dS, is in the stored energy's pointwise Hessian instead (the
        potential -q tau added to its density, forms.mixed_pointwise.
        bending_torsion_derivatives: one contraction with z[v], z[du] for both)."""
        return self.load_jacobian(self._plain_work, du)

    # -- work of the loads (the energy balance of dynamic runs) ---------------------------------
    def _twist_potentials(self, timed: bool) -> list[tuple[object, ufl.Form]]:
        """(spec, Phi) of the torques: +-T int (tau - tau_0) dS for a point torque (psi(end) -
        psi(other end), psi eliminated) and int t (L - S)(tau - tau_0) dS for a distributed one
        (its start's turn about the tangent is a moment, :meth:`moment_increments`), without
        lambda; ``timed``: those with a time factor, else the others."""
        tau = self.strain.tau - (self.ref_strain.tau if self.ref_strain is not None else 0)
        jac, dx, out = self.line.jacobian, self.dx(), []
        for spec in self.load_specs:
            if spec.type not in ("torque", "distributed_torque") or self.timed(spec) != timed:
                continue
            value = fem.Constant(self.rod.mesh, default_scalar_type(spec.value))
            if spec.type == "torque":
                sign = 1.0 if spec.end == "end" else -1.0
                out.append((spec, sign * value * tau * jac * dx))
            else:
                lever = self.rod.curve.length - self.rod.arclength
                out.append((spec, value * lever * tau * jac * dx))
        return out

    def work_of_dead_forces(self) -> ufl.Form:
        """The dead forces' work (RodModel) and the torques' potentials (at lambda)."""
        work = super().work_of_dead_forces()
        for _, phi in self._twist_potentials(timed=False):
            work += self.load_factor * phi
        return work

    def timed_potentials(self) -> list[tuple[object, ufl.Form]]:
        """As every model's (forces), and the time-dependent torques' potentials."""
        return super().timed_potentials() + self._twist_potentials(timed=True)

    def moment_increments(self, previous: fem.Function) -> list[tuple[object, ufl.Form]]:
        """(spec, M . phi) of each moment between the state ``previous`` and the current one,
        phi the rotation vector of the section's turn at its point (forms.loads.
        rotation_increment), M dead, or a follower moment M_i e_i with the frame averaged over
        the two states; a distributed torque's start moment (0, 0, t L) likewise. A dead
        moment has no potential on SO(3): this sums its work along the steps, exact for a turn
        about a fixed axis, second order in the step otherwise (at lambda = f = 1)."""
        nodes = elements.frame_nodes(previous, self.layout, self.xi)
        before = mixed.nodal_frame(self.line_of(previous).r_s_nodal, nodes.a_nodal)
        now = mixed.nodal_frame(self.line.r_s_nodal, self.nodes.a_nodal)
        phi = loads.rotation_increment(before, now)
        mean = [0.5 * (a + b) for a, b in zip(before, now, strict=True)]
        out = []
        for spec in self.load_specs:
            if spec.type == "moment":
                value = np.asarray(spec.value, dtype=default_scalar_type)
                moment = fem.Constant(self.rod.mesh, value)
                if getattr(spec, "follower", False):
                    moment = sum(moment[i] * mean[i] for i in range(3))
                out.append((spec, self.at_point(spec, ufl.dot(moment, phi))))
            elif spec.type == "distributed_torque":
                total = fem.Constant(self.rod.mesh, default_scalar_type(spec.value))
                total = total * self.rod.curve.length * mean[2]
                out.append((spec, self.at_point(_START, ufl.dot(total, phi))))
        return out


__all__ = ["MixedLoads"]
