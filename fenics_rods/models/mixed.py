"""The discretised joint (mixed) model of general rods (Section 6): the DOLFINx side of
:mod:`fenics_rods.forms.mixed` -- nodal section frames (the axis carrier a and the twist rate
k at each vertex), their gauge, the rotational loads, and the shared machinery of
:class:`~fenics_rods.models.base.RodModel`."""

from __future__ import annotations

import numpy as np
import ufl
from dolfinx import default_scalar_type, fem
from mpi4py import MPI

from fenics_rods import elements, kinematics
from fenics_rods.forms import kinetic, mixed, mixed_pointwise
from fenics_rods.forms.axial import Cells, Quadrature, axial_energy_form
from fenics_rods.layout import Layout
from fenics_rods.meshes.interval import RodMesh
from fenics_rods.models import description
from fenics_rods.models.base import LoadSpec
from fenics_rods.models.mixed_loads import MixedLoads
from fenics_rods.models.resolution import FrameCheck
from fenics_rods.supports import Support


def reference_frames(curve, turn: float, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """e1(S) and e1'(S) of the stress-free shape: the curve's frame turned by ``turn``.

    With Omega = K1 e1 + K2 e2 + K3 e3 (the curve's natural curvature), e_i' = Omega x e_i:
    e1' = K3 e2 - K2 e3, e2' = K1 e3 - K3 e1.
    """
    frame = curve.frame(s)
    k = curve.curvature(s)
    e1, e2, e3 = frame[:, :, 0], frame[:, :, 1], frame[:, :, 2]
    d1 = k[:, 2:3] * e2 - k[:, 1:2] * e3
    d2 = k[:, 0:1] * e3 - k[:, 2:3] * e1
    c, sn = np.cos(turn), np.sin(turn)
    return c * e1 + sn * e2, c * d1 + sn * d2


def gauge_axis(slope: np.ndarray, a: np.ndarray) -> np.ndarray | None:
    """The axis E = (a - (a.d) d)/|a - (a.d) d| each nodal carrier a stands for, d = r'/|r'|
    (rows: vertices); None where it is undefined (a blown-up iterate)."""
    d = slope / np.linalg.norm(slope, axis=1)[:, None]
    p = a - np.einsum("ni,ni->n", a, d)[:, None] * d
    norm = np.linalg.norm(p, axis=1)
    if not np.all(np.isfinite(norm)) or np.any(norm == 0):
        return None
    return p / norm[:, None]


class MixedModel(MixedLoads):
    """General rods by the joint principle (eq-mix-v, eq-mixed-action), statics and motion.

    Args:
        rod: mesh, reference centreline and arc length.
        EA, EI1, EI2, GJ: stiffnesses (EI1 about the first section axis e1).
        supports: the two end conditions (a clamp fixes the section rotation).
        load_specs: loads, scaled by the load factor; a "moment" may carry ``follower``.
        quadrature: integration rules and the axial treatment.
        mass_per_length: rho A, for gravity loads.
        axis: the first section axis at S = 0 (made normal to the tangent): the reference
            curve's frame is turned about the tangent to it; None keeps the curve's frame.
        seam_twist: a closed rod's total twist imposed through its seam (scaled with the
            load factor; :func:`fenics_rods.forms.mixed.cell_frame`).
        natural: whether the curve's curvature is natural (stress free); False: the rod is
            straight when stress free and bent into the curve.

    The stress-free shape is the reference curve (``rod.curve``: position, tangent, and its
    section frame and natural curvature, see :mod:`fenics_rods.meshes`).
    """

    principle = "mixed"
    #: generalised-alpha's inertial tangent: the mass only (models.inertia.alpha_forms)
    inertial_tangent = "mass"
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
        quadrature: Quadrature,
        mass_per_length: float | None = None,
        axis: np.ndarray | None = None,
        seam_twist: float = 0.0,
        natural: bool = True,
    ) -> None:
        self.turn = 0.0  # angle about the tangent from the curve's e1 to the section's e1
        if axis is not None:
            frame0 = rod.curve.frame(np.array([0.0]))[0]
            e1, e2 = frame0[:, 0], frame0[:, 1]
            if np.hypot(np.dot(axis, e1), np.dot(axis, e2)) < 1e-12 * np.linalg.norm(axis):
                raise ValueError("the section axis must not be parallel to the tangent")
            self.turn = float(np.arctan2(np.dot(axis, e2), np.dot(axis, e1)))
        curvature = rod.curve.curvature(np.asarray(rod.arclength.x.array))
        # curved or pre-twisted; ``natural`` false: a straight rod bent into the curve (a
        # ring closed from a straight rod is an equilibrium, bent by EI/R everywhere)
        self.shaped = natural and bool(np.abs(curvature).max() > 0.0)
        layout = Layout(3, with_psi=False, with_frame=True)
        super().__init__(rod, layout, supports, load_specs, quadrature, mass_per_length)
        # the Jacobian's kernel is large: optimising it costs minutes of gcc for a few times
        # faster assembly, paid once per form and machine (JIT cache), so fast compilation is
        # the default (docs/NOTES.md)
        self.jit_options = {"cffi_extra_compile_args": ["-O0", "-g0"]}
        domain = rod.mesh

        def const(value: float) -> fem.Constant:
            return fem.Constant(domain, default_scalar_type(value))

        self.section = mixed.Section(const(EA), const(EI1), const(EI2), const(GJ))
        self.nodes = elements.frame_nodes(self.u, layout, self.xi)
        args = mixed.Arguments.of(self.line, self.nodes)
        self.seam_twist = float(seam_twist)
        seam = self._seam() if self.seam_twist else None
        #: a closed rod's seam (the torques' work uses it too)
        self.seam = seam
        self.triad = mixed.section_frame(args, self.line.xi, self.line.h, seam)
        self.strain = mixed.strains(args, self.triad)
        # the strains of the discretised stress-free shape (exactly an equilibrium)
        self.reference_state = fem.Function(self.space, name="reference")
        self.reference_state.x.array[:] = self.u.x.array
        self.ref_strain = self._reference_strains(self.line_of(self.reference_state))

        eps = self.strain.eps - (self.ref_strain.eps if self.ref_strain is not None else 0)
        stiffest = ufl.min_value(self.section.EI1, self.section.EI2)
        # the gauge energy of the nodal carriers at the vertices (vertex rule), scaled like
        # the torsional stiffness of a cell so that its block is of the physical magnitude
        gauge = mixed.gauge_energy(self.line.r_s_nodal, self.nodes.a_nodal)
        self.energy_parts = {
            "bending+torsion": mixed.bending_torsion_energy(
                self.strain, self.ref_strain, self.section
            )
            * self.line.jacobian
            * self.dx(),
            "axial": axial_energy_form(
                eps, self.section.EA, stiffest, self.line, domain, quadrature
            ),
            "gauge": self.section.GJ / self.line.cell_length**2 * gauge * self.dx_vertex(),
        }
        self.energy = sum(self.energy_parts.values())

        v, du = ufl.TestFunction(self.space), ufl.TrialFunction(self.space)

        def vary(e: ufl.core.expr.Expr) -> ufl.core.expr.Expr:
            return ufl.derivative(e, self.u, v)

        def increment(e: ufl.core.expr.Expr) -> ufl.core.expr.Expr:
            return ufl.derivative(e, self.u, du)

        rest = vary(self.energy_parts["gauge"])
        residual, tangent = rest, increment(rest)
        # the bending-torsion and axial parts through pointwise derivatives, the Hessian with
        # the torques' linearisation (their potential -q tau, q from
        # MixedLoads.torque_coefficient; the loads' Jacobian form leaves them out)
        for (line, cells), (ref_line, _) in zip(
            self.split_lines(self.u), self.split_lines(self.reference_state), strict=True
        ):
            res, jac = mixed_pointwise.internal_forms(
                mixed.Arguments.of(line, self.nodes),
                line,
                (self.line.xi, self.line.h),
                self._reference_strains(ref_line),
                self.section,
                vary,
                increment,
                domain,
                quadrature,
                cells,
                seam,
                self.torque_coefficient(),
            )
            residual, tangent = residual + res, tangent + jac
        self.finish(residual, tangent)
        self.frames_check = FrameCheck(self, self.triad.alpha, self._frames)

    def _reference_strains(self, line: elements.FrameLine) -> mixed.Strains | None:
        """The strains of the discretised stress-free shape (exactly an equilibrium) from
        ``line``, the reference state's centreline; None for a straight, untwisted rod."""
        if not self.shaped:
            return None
        nodes = elements.frame_nodes(self.reference_state, self.layout, self.xi)
        args = mixed.Arguments.of(line, nodes)
        return mixed.strains(args, mixed.section_frame(args, self.line.xi, self.line.h))

    def split_lines(self, nodal: ufl.core.expr.Expr) -> list[tuple[elements.FrameLine, Cells]]:
        """A nodal field's centreline on the parts of the cell split (models.measures): in
        the frame coordinates on the plain cells, through T on a turned clamp's. Those are
        the global coordinates here (Q is the identity, so r' and the carriers a share them);
        a frame Q that is not (a sliding end's) takes every cell through T."""
        if not np.array_equal(self.frame_matrix, np.eye(3)):
            return [(self.line_of(nodal), None)]
        frame = elements.frame_line(nodal, self.layout, self.xi, self.rod.cell_arclength)
        return self.cells.parts(frame, self.line_of(nodal))

    def _seam(self) -> mixed.Seam:
        """The seam's turn (theta_0, theta_1) = lambda Phi (w_0, w_1) of a closed rod
        twisted through its seam: w_k = 1 in the cell whose local vertex k sits at S = L (the
        far side of the seam: cell_arclength jumps from L to 0 there), else 0."""
        if not self.rod.closed:
            raise ValueError("a seam twist needs a closed rod")
        dg0 = fem.functionspace(self.rod.mesh, ("DG", 0))
        S = self.rod.cell_arclength
        dofs = S.function_space.dofmap.list
        far = S.x.array[dofs] > self.rod.curve.length * (1 - 1e-9)
        weights = []
        for k in (0, 1):
            w = fem.Function(dg0)
            w.x.array[dg0.dofmap.list.ravel()] = far[:, k].astype(float)
            w.x.scatter_forward()
            weights.append(w)
        phi = self.load_factor * self.seam_twist
        return phi * weights[0], phi * weights[1]

    @property
    def loaded(self) -> bool:
        return super().loaded or self.seam_twist != 0.0

    @property
    def frame_turn_rate(self) -> float:
        """As every model's, and the seam's twist: it turns the seam cell's far nodal axis."""
        return max(super().frame_turn_rate, abs(self.seam_twist))

    # -- reference ------------------------------------------------------------------------
    def reference_axis(self, s: float) -> np.ndarray:
        return reference_frames(self.rod.curve, self.turn, np.array([s]))[0][0]

    def _set_reference(self) -> None:
        """r, r' as in the four-field model; a = e1 and k = the natural twist rate K3 of the
        stress-free shape's frame at the vertices (the frame turned by a constant angle keeps
        its twist rate)."""
        super()._set_reference()
        s = self.rod.arclength.x.array
        e1, _ = reference_frames(self.rod.curve, self.turn, s)
        values = self.u.x.array.reshape(-1, self.layout.block_size)
        values[:, self.layout.a] = e1
        values[:, self.layout.twist_rate] = self.rod.curve.curvature(s)[:, 2]
        self.u.x.scatter_forward()

    def describe(self) -> dict:
        """Principle, fields, DOFs and notes of this model."""
        return description.mixed(self.rod.cell_count, self.rod.closed) | {"dofs": self.dofs}

    # -- state checks and Newton --------------------------------------------------------------
    def state_check(self) -> str | None:
        """The centreline's checks (RodModel) and the section frame's (models.resolution:
        no cell turns by more than a quarter turn relative to its neighbour, no vertex frame
        by more than 135 degrees in one load step)."""
        return super().state_check() or self.frames_check()

    def accept_state(self) -> None:
        """Remember the current state's frames: the next state check compares with them."""
        self.frames_check.accept()

    def _frames(self) -> np.ndarray:
        """Owned vertex frames [e1 | e2 | d], shape (n, 3, 3)."""
        nodal = self.nodal_arrays()
        d, e1 = nodal["d"], nodal["e1"]
        return np.stack([e1, np.cross(d, e1), d], axis=2)

    def polar_blocks(self) -> None:
        """None: the slopes' polar tangent is left out. Here the frame turns with both the
        slope and the carrier a, so the slope's polar coordinates alone are not the frame's:
        measured, they took the mixed roll-up from 83 to 128 Newton iterations at 64 elements
        (a frame-wide version would rotate (q, a) together; not done)."""
        return None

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
        axis = gauge_axis(self.slopes_of(new), new[:, lay.a])
        if axis is None:
            return False  # a blown-up iterate: left to the solver's tests
        step = y.array.reshape(-1, bs)
        step[:, lay.a] = x.array_r.reshape(-1, bs)[:, lay.a] - axis
        return True

    # -- motion -------------------------------------------------------------------------------
    def kinetic_energy(self, velocity: fem.Function, inertia: kinetic.Inertia) -> ufl.Form:
        """T = int k dS with k of eq-mix-kinetic, or of eq-kirchhoff-t for kind "full"
        (fenics_rods.forms.kinetic), the rates being the linearisations at the current state
        in the direction of ``velocity``: d_dot = Dd[w], and the spin e1_dot.e2 from the
        interpolated section frame (its drill angle carries the spin between the vertices)."""
        line = self.line
        r_dot = ufl.derivative(line.r, self.u, velocity)
        d = kinematics.director(line.r_s)
        w_perp = ufl.cross(d, ufl.derivative(d, self.u, velocity))
        e1, e2 = self.triad.e1, self.triad.e2
        spin = self.spin_rate(velocity) if inertia.kind == "full" else None
        density = kinetic.mixed_kinetic_energy_density(inertia, r_dot, w_perp, e1, e2, spin)
        return density * line.jacobian * self.mass_dx()

    def spin_rate(self, velocity: fem.Function) -> ufl.core.expr.Expr:
        """The section's spin W_3 = w.d = e1_dot.e2 at a point, e1_dot = De1[velocity]."""
        return ufl.dot(ufl.derivative(self.triad.e1, self.u, velocity), self.triad.e2)

    # -- results ------------------------------------------------------------------------------
    def end_state(self, end: str = "end") -> dict:
        """As every model's, with the section frame (e1, e2) and the twist int tau dS."""
        state = super().end_state(end)
        a = self.end_block(end, self.u.x.array.reshape(-1, self.layout.block_size))[self.layout.a]
        d = np.asarray(state["director"])
        e1 = a - np.dot(a, d) * d
        e1 /= np.linalg.norm(e1)
        state["e1"] = e1.tolist()
        state["e2"] = np.cross(d, e1).tolist()
        state["twist"] = self._twist_angle() if end == "end" else 0.0
        return state

    def _twist_angle(self) -> float:
        """psi(L) - psi(0) = int tau dS: the twist of the section frame over the rod (the
        paper's psi, eliminated here by psi' = Omega.E3)."""
        if not hasattr(self, "_twist_form"):
            tau = self.strain.tau * self.line.jacobian * self.dx()
            self._twist_form = fem.form(tau, jit_options=self.jit_options)
        local = fem.assemble_scalar(self._twist_form)
        return float(self.rod.comm.allreduce(local, op=MPI.SUM))

    def mode_expressions(self, mode: fem.Function) -> dict[str, ufl.core.expr.Expr]:
        """Vertex fields of a mode shape: the displacement Dr[mode] (the twist is not a
        field)."""
        return {
            "mode_displacement": ufl.derivative(self.line.r_nodal, self.u, mode),
            "mode_twist": fem.Constant(self.rod.mesh, 0.0),
        }

    def output_expressions(self) -> dict[str, ufl.core.expr.Expr]:
        """Position, displacement, director, the section axes e1, e2, and the contact moment
        m (interpolated at the vertices from a cell: r'' jumps there at O(h^2))."""
        x = ufl.SpatialCoordinate(self.rod.mesh)
        e1, e2, d = mixed.nodal_frame(self.line.r_s_nodal, self.nodes.a_nodal)
        return {
            "position": self.line.r_nodal,
            "displacement": self.line.r_nodal - x,
            "director": d,
            "e1": e1,
            "e2": e2,
            "moment": self.contact_moment(),
        }

    def contact_moment(self) -> ufl.core.expr.Expr:
        """m relative to the reference strains (forms.mixed.contact_moment). The contact force
        n is recovered by the balance of forces instead (:mod:`fenics_rods.resultants`): its
        shear part d x m'/|r'| differentiates the cubic's curvature (first-order accurate) and
        the vertex axial strain carries the reduced rule's controlled remainder times EA
        (measured: |n| up to 3.4 where n = 0)."""
        return mixed.contact_moment(self.strain, self.ref_strain, self.section, self.triad)

    def resultant_fields(self) -> dict[str, ufl.core.expr.Expr]:
        """m and the multipliers mu, eta (forms.mixed.multipliers)."""
        out = {"moment": self.contact_moment()}
        return out | mixed.multipliers(self.strain, self.ref_strain, self.section, self.line.r_s)

    #: the section frame is a field: nothing to recover
    recovers_frame = False

    def picture_fields(self, nodal: dict) -> tuple[np.ndarray | None, np.ndarray | None]:
        """(twist to colour by: none, the section axis e1 for the stripe) at the vertices."""
        return None, nodal["e1"]

    def nodal_arrays(self) -> dict[str, np.ndarray]:
        """As every model's (psi = 0: not a field), with the section axis e1 (n, 3)."""
        out = super().nodal_arrays()
        nloc = self.space.dofmap.index_map.size_local
        a = self.u.x.array.reshape(-1, self.layout.block_size)[:nloc, self.layout.a]
        d = out["d"]
        e1 = a - np.einsum("ni,ni->n", a, d)[:, None] * d
        out["e1"] = e1 / np.linalg.norm(e1, axis=1)[:, None]
        return out


__all__ = ["MixedModel"]
