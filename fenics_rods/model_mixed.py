"""The discretised joint (mixed) model of general rods: nodal section frames, gauge, loads.

The DOLFINx side of :mod:`fenics_rods.forms.mixed`. It shares the centreline, the supports,
load stepping and the results of :class:`~fenics_rods.model.FourFieldStatics` (and its modal
and generalised-alpha forms, which see only the residual and the kinetic energy) and replaces
the twist field psi by the nodal section axis carrier a and the nodal twist rate k.
"""

from __future__ import annotations

import numpy as np
import ufl
from dolfinx import default_scalar_type, fem
from mpi4py import MPI

from fenics_rods import elements, kinematics
from fenics_rods.forms import four_field, kinetic, loads, mixed
from fenics_rods.meshes.interval import RodMesh
from fenics_rods.model import FourFieldStatics, LoadSpec
from fenics_rods.supports import Support

#: Point loads the mixed model applies through the section rotation instead of psi.
_ROTATIONAL = ("moment", "torque", "distributed_torque")


class MixedStatics(FourFieldStatics):
    """Static equilibrium of a general rod by the joint principle (eq-mix-v, eq-mixed-action).

    Args:
        rod: mesh, reference centreline and arc length.
        EA, EI1, EI2, GJ: stiffnesses (EI1 about the first section axis e1).
        supports: the two end conditions (a clamp fixes the section rotation).
        load_specs: loads, scaled by the load factor; a "moment" may carry ``follower``.
        quadrature: integration rules and the axial treatment.
        mass_per_length: rho A, for gravity loads.
        axis: the first section axis at S = 0 (made normal to the tangent): the reference
            curve's frame is turned about the tangent to it; None keeps the curve's frame.

    The stress-free shape is the reference curve (``rod.curve``: position, tangent, and its
    section frame and natural curvature, see :mod:`fenics_rods.meshes.curves`).
    """

    principle = "mixed"
    #: a clamp's section turned by a step, applied before Newton, puts the whole turn into
    #: its neighbouring cell; lifted, Newton's first step spreads it along the rod
    lift_supports = True

    def __init__(
        self,
        rod: RodMesh,
        EA: float,
        EI1: float,
        EI2: float,
        GJ: float,
        supports: list[Support],
        load_specs: list[LoadSpec],
        quadrature: four_field.Quadrature,
        mass_per_length: float | None = None,
        axis: np.ndarray | None = None,
    ) -> None:
        self.with_twist = False
        self.turn = 0.0  # angle about the tangent from the curve's e1 to the section's e1
        if axis is not None:
            frame0 = rod.curve.frame(np.array([0.0]))[0]
            e1, e2 = frame0[:, 0], frame0[:, 1]
            if np.hypot(np.dot(axis, e1), np.dot(axis, e2)) < 1e-12 * np.linalg.norm(axis):
                raise ValueError("the section axis must not be parallel to the tangent")
            self.turn = float(np.arctan2(np.dot(axis, e2), np.dot(axis, e1)))
        curvature = rod.curve.curvature(np.asarray(rod.arclength.x.array))
        self.shaped = bool(np.abs(curvature).max() > 0.0)  # curved or pre-twisted
        layout = elements.Layout(3, with_twist=False, with_frame=True)
        self._set_up(rod, layout, supports, mass_per_length, None)
        domain = rod.mesh
        # the Jacobian's kernel is ~2.6 MB of C (README, "Which principle"): gcc -O0 compiles it
        # in ~10 s, -O1 in ~45 s for assembly 3.5x faster; compiling is paid once per form and
        # machine (JIT cache), so fast compilation is the default
        self.jit_options = {"cffi_extra_compile_args": ["-O0", "-g0"]}

        def const(value: float) -> fem.Constant:
            return fem.Constant(domain, default_scalar_type(value))

        self.section = mixed.Section(const(EA), const(EI1), const(EI2), const(GJ))
        self.load_specs = list(load_specs)
        self.quadrature = quadrature
        self.line = self.line_of(self.u)
        self.nodes = elements.frame_nodes(self.u, layout, self.xi)
        args = mixed.Arguments.of(self.line, self.nodes)
        self.triad = mixed.section_frame(args, self.line.xi, self.line.h)
        self.strain = mixed.strains(args, self.triad)
        # the strains of the discretised stress-free shape (exactly an equilibrium)
        self.reference_state = fem.Function(self.space, name="reference")
        self.reference_state.x.array[:] = self.u.x.array
        self.ref_strain = None
        if self.shaped:
            ref_args = mixed.Arguments.of(
                self.line_of(self.reference_state),
                elements.frame_nodes(self.reference_state, layout, self.xi),
            )
            ref_frame = mixed.section_frame(ref_args, self.line.xi, self.line.h)
            self.ref_strain = mixed.strains(ref_args, ref_frame)

        dx = ufl.Measure("dx", domain=domain, metadata={"quadrature_degree": quadrature.degree})
        jac = self.line.jacobian
        eps = self.strain.eps - (self.ref_strain.eps if self.ref_strain is not None else 0)
        stiffest = ufl.min_value(self.section.EI1, self.section.EI2)
        # the gauge energy of the nodal carriers at the vertices (vertex rule), scaled like
        # the torsional stiffness of a cell so that its block is of the physical magnitude
        dxv = ufl.Measure(
            "dx", domain=domain, metadata={"quadrature_rule": "vertex", "quadrature_degree": 1}
        )
        gauge = mixed.gauge_energy(self.line.r_s_nodal, self.nodes.a_nodal)
        density, gradient, hessian = mixed.bending_torsion_derivatives(
            args, self.line.xi, self.line.h, self.ref_strain, self.section
        )
        self.energy_parts = {
            "bending+torsion": density * jac * dx,
            "axial": four_field.axial_energy_form(
                eps, self.section.EA, stiffest, self.line, domain, quadrature
            ),
            "gauge": self.section.GJ / self.line.cell_length**2 * gauge * dxv,
        }
        self.energy = sum(self.energy_parts.values())

        v, du = ufl.TestFunction(self.space), ufl.TrialFunction(self.space)
        work = self._external_work(load_specs, v, quadrature.degree)
        self.external_work = work
        # the bending-torsion part through its pointwise derivatives (fenics_rods.forms.mixed);
        # the arguments are affine in u, so their variations are their derivatives
        z = args.vector()
        z_v, z_du = ufl.derivative(z, self.u, v), ufl.derivative(z, self.u, du)
        rest = ufl.derivative(self.energy_parts["axial"] + self.energy_parts["gauge"], self.u, v)
        self.residual = ufl.dot(gradient, z_v) * jac * dx + rest - work
        self.jacobian = ufl.dot(z_v, hessian * z_du) * jac * dx + ufl.derivative(
            rest - work, self.u, du
        )

    # -- reference ------------------------------------------------------------------------
    def _reference_frames(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """e1(S) and e1'(S) of the stress-free shape: the curve's frame turned by ``turn``.

        With Omega = K1 e1 + K2 e2 + K3 e3 (the curve's natural curvature), e_i' = Omega x e_i:
        e1' = K3 e2 - K2 e3, e2' = K1 e3 - K3 e1.
        """
        frame = self.rod.curve.frame(s)
        k = self.rod.curve.curvature(s)
        e1, e2, e3 = frame[:, :, 0], frame[:, :, 1], frame[:, :, 2]
        d1 = k[:, 2:3] * e2 - k[:, 1:2] * e3
        d2 = k[:, 0:1] * e3 - k[:, 2:3] * e1
        c, sn = np.cos(self.turn), np.sin(self.turn)
        return c * e1 + sn * e2, c * d1 + sn * d2

    def _reference_axis(self, s: float) -> np.ndarray:
        return self._reference_frames(np.array([s]))[0][0]

    def _set_reference(self) -> None:
        """r, r' as in the four-field model; a = e1 and k = the natural twist rate K3 of the
        stress-free shape's frame at the vertices (the frame turned by a constant angle keeps
        its twist rate)."""
        super()._set_reference()
        s = self.rod.arclength.x.array
        e1, _ = self._reference_frames(s)
        values = self.u.x.array.reshape(-1, self.layout.block_size)
        values[:, self.layout.a] = e1
        values[:, self.layout.twist_rate] = self.rod.curve.curvature(s)[:, 2]
        self.u.x.scatter_forward()

    # -- state checks -----------------------------------------------------------------------
    def state_check(self) -> str | None:
        """The four-field model's checks, and two of the section frame:

        - a cell whose section turns by more than a quarter turn relative to its neighbour
          (|alpha| > pi/2): the drill angle is an atan2, defined modulo 2 pi, so such a cell is
          near the ambiguity and the mesh does not resolve the twist;
        - a vertex frame turned by more than 135 degrees since the last accepted state: the
          load step jumped (a turn of the whole rod's twist by 2 pi, or a snap to another
          equilibrium), which the step cut resolves or the solver reports.
        """
        refused = super().state_check()
        if refused is not None:
            return refused
        if not hasattr(self, "_alpha_form"):
            cells = fem.functionspace(self.rod.mesh, ("DG", 0))
            w = ufl.TestFunction(cells)
            dx = ufl.Measure("dx", domain=self.rod.mesh, metadata={"quadrature_degree": 0})
            self._alpha_form = fem.form(
                abs(self.triad.alpha) * w * dx, jit_options=self.jit_options
            )
            self._owned_cells = cells.dofmap.index_map.size_local
            self._cell_size = fem.assemble_vector(fem.form(w * dx)).array[: self._owned_cells]
        owned = self._owned_cells
        values = fem.assemble_vector(self._alpha_form).array[:owned] / self._cell_size
        comm = self.rod.comm
        worst = comm.allreduce(float(np.max(values, initial=0.0)), op=MPI.MAX)
        if worst > np.pi / 2:
            return (
                f"a cell's section turns by {worst:.2f} rad relative to its neighbour (more than "
                "a quarter turn): the mesh does not resolve the twist; use more elements"
            )
        previous = getattr(self, "_accepted_frames", None)
        if previous is not None:
            turned = self._frame_turn(previous)
            if turned > 0.75 * np.pi:
                return (
                    f"a section frame turned by {turned:.2f} rad in one load step: the state "
                    "jumped (a lost or gained turn of twist, or a snap to another equilibrium)"
                )
        return None

    def _frames(self) -> np.ndarray:
        """Owned vertex frames [e1 | e2 | d], shape (n, 3, 3)."""
        nodal = self.nodal_arrays()
        d, e1 = nodal["d"], nodal["e1"]
        return np.stack([e1, np.cross(d, e1), d], axis=2)

    def _frame_turn(self, previous: np.ndarray) -> float:
        """The largest rotation angle of a vertex frame from ``previous`` to now (all ranks)."""
        now = self._frames()
        trace = np.einsum("nij,nij->n", now, previous)  # tr(F_now F_previous^T)
        angle = np.arccos(np.clip((trace - 1) / 2, -1.0, 1.0))
        return self.rod.comm.allreduce(float(np.max(angle, initial=0.0)), op=MPI.MAX)

    def accept_state(self) -> None:
        """Remember the current state's frames: the next state check compares with them."""
        self._accepted_frames = self._frames()

    # -- Newton ---------------------------------------------------------------------------
    def correct_step(self, x, y) -> bool:
        """Make the Newton update x - y land on the gauge: each nodal carrier a is replaced by
        the axis it stands for, E = (a - (a.d) d)/|...| (module forms.mixed).

        The frame, hence every strain, sees only E, so the corrected iterate is the same
        physical state; its gauge energy and gradient vanish, so Newton's next step is not
        spent on the gauge. ``x``, ``y``: the PETSc vectors of the iterate and the step (owned
        blocks; a Dirichlet row keeps its prescribed value).
        """
        bs, lay = self.layout.block_size, self.layout
        new = (x.array_r - y.array_r).reshape(-1, bs)
        nloc = new.shape[0]
        basis = self.basis.x.array.reshape(-1, 3, 3)[:nloc]
        slope = np.einsum("nij,nj->ni", basis, new[:, lay.q])
        d = slope / np.linalg.norm(slope, axis=1)[:, None]
        a = new[:, lay.a]
        p = a - np.einsum("ni,ni->n", a, d)[:, None] * d
        norm = np.linalg.norm(p, axis=1)
        if not np.all(np.isfinite(norm)) or np.any(norm == 0):
            return False  # a blown-up iterate: left to the solver's tests
        projected = p / norm[:, None]
        step = y.array.reshape(-1, bs)
        step[:, lay.a] = x.array_r.reshape(-1, bs)[:, lay.a] - projected
        return True

    # -- loads ------------------------------------------------------------------------------
    def _external_work(
        self,
        load_specs: list[LoadSpec],
        v: ufl.Argument,
        degree: int,
        line: elements.Centreline | None = None,
    ) -> ufl.Form:
        """Forces as in the four-field model; moments through the section's virtual rotation.

        "moment": M . delta theta at the end (dead, or follower with ``follower``);
        "torque": the psi-conjugate moment T delta psi(end), psi(end) - psi(other end) =
        +-int tau dS (psi is eliminated, eq-mix-el-cons), exact when the other end fixes the
        twist; "distributed_torque" likewise, int t delta psi dS with psi measured from the
        clamped end.
        """
        forces = [spec for spec in load_specs if spec.type not in _ROTATIONAL]
        work = super()._external_work(forces, v, degree, line)
        domain = self.rod.mesh
        dx = ufl.Measure("dx", domain=domain, metadata={"quadrature_degree": degree})
        frame = mixed.nodal_frame(self.line.r_s_nodal, self.nodes.a_nodal)

        def vary(e: ufl.core.expr.Expr) -> ufl.core.expr.Expr:
            return ufl.derivative(e, self.u, v)

        lam = self.load_factor
        for spec in load_specs:
            if spec.type == "moment":
                value = fem.Constant(domain, np.asarray(spec.value, dtype=default_scalar_type))
                follower = bool(getattr(spec, "follower", False))
                term = mixed.moment_work(lam * value, frame, vary, follower)
                work += self.at_point(spec, term)
            elif spec.type == "torque":
                value = fem.Constant(domain, default_scalar_type(spec.value))
                sign = 1.0 if spec.end == "end" else -1.0
                dtau = vary(self.strain.tau)
                work += sign * loads.torque_work(lam * value, dtau) * self.line.jacobian * dx
            elif spec.type == "distributed_torque":
                # int t dpsi dS with dpsi(S) = int_0^S dtau (psi fixed at a clamped start) is,
                # after swapping the integrals, int t (L - S) dtau dS; from a clamped end,
                # dpsi(S) = -int_S^L dtau gives -int t S dtau dS
                value = fem.Constant(domain, default_scalar_type(spec.value))
                s = self.rod.arclength
                start = self.supports.get("start")
                if start is not None and start.type == "clamped":
                    lever = self.rod.curve.length - s
                else:
                    lever = -s
                dtau = vary(self.strain.tau)
                work += loads.torque_work(lam * value, dtau) * lever * self.line.jacobian * dx
        return work

    # -- dynamics -----------------------------------------------------------------------------
    def kinetic_energy(self, velocity: fem.Function, inertia: kinetic.Inertia) -> ufl.Form:
        """T = int k dS with k of eq-mix-kinetic (fenics_rods.forms.kinetic), the rates being
        the linearisations at the current state in the direction of ``velocity``."""
        degree = max(6, self.quadrature.degree)
        dx = ufl.Measure("dx", domain=self.rod.mesh, metadata={"quadrature_degree": degree})
        line = self.line
        r_dot = ufl.derivative(line.r, self.u, velocity)
        d = kinematics.director(line.r_s)
        w_perp = ufl.cross(d, ufl.derivative(d, self.u, velocity))
        e1, e2 = self.triad.e1, self.triad.e2
        density = kinetic.mixed_kinetic_energy_density(inertia, r_dot, w_perp, e1, e2)
        return density * line.jacobian * dx

    def energy_step_forms(self, *args, **kwargs):  # noqa: D102 - refused with a reason
        raise NotImplementedError(
            "the energy-conserving step is written for the four-field energy; the mixed model "
            "integrates with generalised-alpha"
        )

    # -- results ------------------------------------------------------------------------------
    def end_state(self, end: str = "end") -> dict:
        """As the four-field model's, with the section frame (e1, e2) at the end."""
        state = super().end_state(end)
        blocks = elements.vertex_blocks(self.space, self.end_vertices(end))
        blocks = blocks[blocks < self.space.dofmap.index_map.size_local]
        vals = np.zeros(4)
        if blocks.size:
            b = blocks[0]
            vals[:3] = self.u.x.array.reshape(-1, self.layout.block_size)[b, self.layout.a]
            vals[3] = 1.0
        vals = self.rod.comm.allreduce(vals, op=MPI.SUM)
        d = np.asarray(state["director"])
        e1 = vals[:3] - np.dot(vals[:3], d) * d
        e1 /= np.linalg.norm(e1)
        state["e1"] = e1.tolist()
        state["e2"] = np.cross(d, e1).tolist()
        state["twist"] = self._twist_angle() if end == "end" else 0.0
        return state

    def _twist_angle(self) -> float:
        """psi(L) - psi(0) = int tau dS: the twist of the section frame over the rod (the
        paper's psi, eliminated here by psi' = Omega.E3)."""
        if not hasattr(self, "_twist_form"):
            dx = ufl.Measure(
                "dx", domain=self.rod.mesh, metadata={"quadrature_degree": self.quadrature.degree}
            )
            self._twist_form = fem.form(self.strain.tau * self.line.jacobian * dx)
        local = fem.assemble_scalar(self._twist_form)
        return float(self.rod.comm.allreduce(local, op=MPI.SUM))

    def output_expressions(self) -> dict[str, ufl.core.expr.Expr]:
        """Position, displacement, director, the section axes e1, e2, and the contact moment
        m (interpolated at the vertices from a cell: r'' jumps there at O(h^2))."""
        out = super().output_expressions()
        out.pop("twist")
        e1, e2, _ = mixed.nodal_frame(self.line.r_s_nodal, self.nodes.a_nodal)
        return out | {"e1": e1, "e2": e2, "moment": self.contact_moment()}

    def contact_moment(self) -> ufl.core.expr.Expr:
        """m = EI1 (K1 - K1_0) e1 + EI2 (K2 - K2_0) e2 + mu d, mu = GJ (tau - tau_0) the
        twisting moment (the multiplier of psi' = Omega.E3, eq-mix-el-cons).

        The contact force n is recovered by the balance of forces instead
        (:mod:`fenics_rods.resultants`): its shear part d x m'/|r'| differentiates the cubic's
        curvature (first-order accurate) and the vertex axial strain carries the reduced
        rule's controlled remainder times EA (measured: |n| up to 3.4 where n = 0).
        """
        st, ref, sec = self.strain, self.ref_strain, self.section
        k1, k2, tau = st.K1, st.K2, st.tau
        if ref is not None:
            k1, k2, tau = k1 - ref.K1, k2 - ref.K2, tau - ref.tau
        f = self.triad
        return sec.EI1 * k1 * f.e1 + sec.EI2 * k2 * f.e2 + sec.GJ * tau * f.d

    def multipliers(self) -> dict[str, ufl.core.expr.Expr]:
        """mu and eta of eq-mixed-action, eliminated here (the director triad satisfies both
        constraints by construction), recovered from the stationarity conditions:

        mu = GJ (tau - tau_0) = m.d, the twisting moment (eq-mix-el-cons with no distributed
        twisting load), and eta = mu (-K2, K1)/|r'| in the section basis, from
        (Lambda eta) x d = mu d x d'/|r'| (eq-mix-el-proof9) with d' = -K1 e2 + K2 e1. The
        output vector "eta" is (eta_1, eta_2, 0); Lambda eta x d is the multiplier part of the
        shear force. Neither is the shear force itself (eq-mix-el-proof3). With a
        psi-conjugate distributed torque t, eq-mix-el-cons gives mu' = (dU/dtau)' + t instead:
        the output is then the elastic twisting moment GJ (tau - tau_0), not the paper's mu.
        """
        st, ref = self.strain, self.ref_strain
        tau = st.tau if ref is None else st.tau - ref.tau
        mu = self.section.GJ * tau
        stretch = kinematics.stretch(self.line.r_s)
        return {"mu": mu, "eta": ufl.as_vector([-mu * st.K2 / stretch, mu * st.K1 / stretch, 0])}

    def nodal_arrays(self) -> dict[str, np.ndarray]:
        """As the four-field model's (psi = 0: not a field), with the section axis e1 (n, 3)."""
        out = super().nodal_arrays()
        nloc = self.space.dofmap.index_map.size_local
        vals = self.u.x.array.reshape(-1, self.layout.block_size)[:nloc]
        d = out["d"]
        a = vals[:, self.layout.a]
        e1 = a - np.einsum("ni,ni->n", a, d)[:, None] * d
        out["e1"] = e1 / np.linalg.norm(e1, axis=1)[:, None]
        return out
