"""The discretised canonical principle with director unknowns (Section 4): the DOLFINx side of
:mod:`fenics_rods.forms.directors`, for the energy-momentum step of the canonical kinetic
energy (``inertia = "full"``), whose section mass it keeps constant.

Unknowns per vertex (17): r, r' (Hermite, as every model), the directors d1 (in the slot of the
mixed model's axis carrier a, so that a clamp fixes it the same way) and d2, and the five
multipliers of the constraints g (forms.directors.constraints), imposed with the vertex rule.
A clamp fixes r, the direction of r', d1, d2 and the multipliers at its vertex (its
constraints hold by the prescribed values there); a pin fixes r.
"""

from __future__ import annotations

import numpy as np
import ufl
from dolfinx import default_scalar_type, fem
from mpi4py import MPI

from fenics_rods import kinematics
from fenics_rods.forms import directors as forms
from fenics_rods.forms import kinetic
from fenics_rods.forms.axial import Quadrature
from fenics_rods.forms.mixed import Section
from fenics_rods.layout import Layout
from fenics_rods.meshes.interval import RodMesh
from fenics_rods.models import description
from fenics_rods.models.base import FORCES, TAGS, LoadSpec, RodModel
from fenics_rods.supports import Support

Expr = ufl.core.expr.Expr


def section_frames(curve, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(e1, e2)(S) of the stress-free shape, the curve's frame (rows: points)."""
    frame = curve.frame(s)
    return frame[:, :, 0], frame[:, :, 1]


class DirectorModel(RodModel):
    """General straight rods by the canonical principle with directors, for motion.

    Args:
        rod: mesh, reference centreline (straight) and arc length.
        EA, EI1, EI2, GJ: stiffnesses (EI1 about d1).
        supports: the two end conditions (fixed clamps, pins, free ends).
        load_specs: forces and dead moments, scaled by the load factor (and f(t)).
        quadrature: integration rules and the axial treatment.
        mass_per_length: rho A, for gravity loads.

    The section frame of the stress-free rod is its curve's (a straight curve carries the
    scene's orientation and pre-twist).
    """

    principle = "canonical"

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
    ) -> None:
        layout = Layout(3, with_psi=False, with_frame=True, directors=True)
        super().__init__(rod, layout, supports, load_specs, quadrature, mass_per_length)
        # the constraints make the tangent a saddle-point matrix: an LU that pivots
        self.solver_defaults = {"pc_factor_mat_solver_type": "mumps"}
        domain = rod.mesh

        def const(value: float) -> fem.Constant:
            return fem.Constant(domain, default_scalar_type(value))

        self.section = Section(const(EA), const(EI1), const(EI2), const(GJ))
        self._fix_clamped_frames()
        self.reference_state = fem.Function(self.space, name="reference")
        self.reference_state.x.array[:] = self.u.x.array
        self.dirs = self.directors_of(self.u)
        # the stress-free twist of the interpolated reference frame (a pre-twist's sin(th)/h)
        reference = forms.invariants(
            self.line_of(self.reference_state), self.directors_of(self.reference_state)
        )
        self.twist0 = reference.t
        self.energy = forms.stored_energy(
            self.line, self.dirs, self.section, self.twist0, domain, quadrature
        )
        v, du = ufl.TestFunction(self.space), ufl.TrialFunction(self.space)
        held = ufl.dot(self.multipliers(self.u), self.constraints_of(self.u)) * self.dx_vertex()
        internal = ufl.derivative(self.energy + held, self.u, v)
        self.finish(internal, ufl.derivative(internal, self.u, du))

    # -- fields ---------------------------------------------------------------------------
    def _vec(self, w: Expr, rng: slice) -> Expr:
        return ufl.as_vector([w[i] for i in range(rng.start, rng.stop)])

    def directors_of(self, nodal: Expr) -> forms.Directors:
        """d1, d2 of a nodal field (or expression) and their arc-length derivatives."""
        lay = self.layout
        return forms.directors(
            self._vec(nodal, lay.a), self._vec(nodal, lay.d2), self.line.h, self.rod.mesh
        )

    def multipliers(self, nodal: Expr) -> Expr:
        return self._vec(nodal, self.layout.multipliers)

    def constraints_of(self, nodal: Expr) -> Expr:
        dirs = self.directors_of(nodal)
        return forms.constraints(dirs.d1, dirs.d2, self.line_of(nodal).r_s_nodal)

    def nodal_frame(self, nodal: Expr) -> tuple[Expr, Expr, Expr]:
        """(d1, d2, d3) at the vertices of a nodal field (P1 expressions)."""
        dirs = self.directors_of(nodal)
        return dirs.d1, dirs.d2, kinematics.director(self.line_of(nodal).r_s_nodal)

    def reference_axis(self, s: float) -> np.ndarray:
        return section_frames(self.rod.curve, np.array([s]))[0][0]

    def _set_reference(self) -> None:
        """r, r' as every model's; d1, d2 the stress-free shape's section frame, lambda = 0."""
        super()._set_reference()
        s = self.rod.arclength.x.array
        e1, e2 = section_frames(self.rod.curve, s)
        values = self.u.x.array.reshape(-1, self.layout.block_size)
        values[:, self.layout.a] = e1
        values[:, self.layout.d2] = e2
        values[:, self.layout.multipliers] = 0.0
        self.u.x.scatter_forward()

    def _fix_clamped_frames(self) -> None:
        """A clamp fixes d1 (RodModel, as the mixed model's carrier) and here also d2 and the
        multipliers at its vertex: its constraints hold by the prescribed values."""
        lay = self.layout
        for end, support in self.supports.items():
            if support.type != "clamped":
                continue
            s_end = 0.0 if end == "start" else self.rod.curve.length
            e2 = section_frames(self.rod.curve, np.array([s_end]))[1][0]
            vertices = self.rod.end_vertices(TAGS[end])
            values = list(e2) + [0.0] * forms.CONSTRAINTS
            for i, value in zip(range(lay.d2.start, lay.multipliers.stop), values, strict=True):
                sub = self.space.sub(i)
                dofs = fem.locate_dofs_topological(sub, 0, vertices)
                self.bcs.append(fem.dirichletbc(default_scalar_type(value), dofs, sub))

    # -- loads ----------------------------------------------------------------------------
    def external_work_form(self, v: ufl.Argument) -> ufl.Form:
        """Forces as in every model; a dead moment M . delta theta at its vertex, delta theta =
        1/2 sum_i d_i x delta d_i (forms.directors.virtual_rotation). In the energy step the
        unknown is the midpoint state, so this is the moment's midpoint work."""
        work = super().external_work_form(v)
        rotation = self._section_turn(self.u, v)
        for spec in self.load_specs:
            if spec.type in FORCES:
                continue
            if spec.type != "moment":  # pragma: no cover - the scene checks
                raise ValueError(f"the canonical model takes no {spec.type!r} load")
            value = fem.Constant(self.rod.mesh, np.asarray(spec.value, dtype=default_scalar_type))
            work += self.at_point(spec, ufl.dot(self.scale(spec) * value, rotation))
        return work

    def moment_increments(self, previous: fem.Function) -> list[tuple[object, ufl.Form]]:
        """(spec, M . Dtheta) of each dead moment between the state ``previous`` and the
        current one: the virtual rotation at their midpoint on their difference, the work the
        energy step's midpoint moment does over the step (at lambda = f = 1), so that the
        energy balance is the step's own."""
        rotation = self._section_turn(0.5 * (previous + self.u), self.u - previous)
        out = []
        for spec in self.load_specs:
            if spec.type == "moment":
                value = fem.Constant(
                    self.rod.mesh, np.asarray(spec.value, dtype=default_scalar_type)
                )
                out.append((spec, self.at_point(spec, ufl.dot(value, rotation))))
        return out

    def _section_turn(self, at: Expr, delta: Expr) -> Expr:
        """The virtual rotation of the vertex frames of the nodal state ``at`` along the nodal
        increment ``delta`` (a test function, or a step's difference): every nodal vector is
        linear in u, so delta's directors and slopes are its own components."""
        lay = self.layout
        deltas = (
            self._vec(delta, lay.a),
            self._vec(delta, lay.d2),
            forms.director_variation(
                self.line_of(at).r_s_nodal, self.line_of(delta, linear=True).r_s_nodal
            ),
        )
        return forms.virtual_rotation(self.nodal_frame(at), deltas)

    # -- motion ---------------------------------------------------------------------------
    def _section_inertia(self, inertia: kinetic.Inertia) -> tuple[Expr, Expr]:
        """(rho I1, rho I2): about d1 and d2."""
        if inertia.i_axes is not None:
            return inertia.i_axes
        return inertia.i_perp, inertia.i_perp

    def kinetic_energy(self, velocity: fem.Function, inertia: kinetic.Inertia) -> ufl.Form:
        """T = int 1/2 A_rho |r_dot|^2 + 1/2 (rho I2 |d1_dot|^2 + rho I1 |d2_dot|^2) dS: the
        canonical kinetic energy (eq-kirchhoff-t) of a plane section, rho I3 = rho (I1 + I2)."""
        return self.inertia_form(velocity, velocity, inertia, 0.5)

    def inertia_form(
        self, z: Expr, v: ufl.Argument, inertia: kinetic.Inertia, factor: float = 1.0
    ) -> ufl.Form:
        """int A_rho Dr[z].Dr[v] + rho I2 d1[z].d1[v] + rho I1 d2[z].d2[v]: the constant mass
        (times ``factor``)."""
        line_z, line_v = self.line_of(z, linear=True), self.line_of(v, linear=True)
        form = inertia.rho_a * ufl.dot(line_z.r, line_v.r)
        if inertia.kind == "full":
            i1, i2 = self._section_inertia(inertia)
            lay = self.layout
            form = form + i2 * ufl.dot(self._vec(z, lay.a), self._vec(v, lay.a))
            form = form + i1 * ufl.dot(self._vec(z, lay.d2), self._vec(v, lay.d2))
        return factor * form * self.line.jacobian * self.mass_dx()

    def spin_rate(self, velocity: fem.Function) -> Expr:
        """The section's spin w.d3 = d1_dot.d2."""
        return ufl.dot(self._vec(velocity, self.layout.a), self.dirs.d2)

    def energy_step_forms(
        self,
        start: fem.Function,
        velocity: fem.Function,
        dt: fem.Constant,
        inertia: kinetic.Inertia,
        damping: tuple[fem.Constant, fem.Constant] | None = None,
    ) -> tuple[list[ufl.Form], list[ufl.Form]]:
        """Residual and Jacobian sums of one energy-momentum step, in the midpoint unknowns.

        With u_m = self.u, u_1 = 2 u_m - u_0 and v_1 = 4 (u_m - u_0)/dt - v_0:
        M (v_1 - v_0)/dt + DG(u_0, u_1) + lambda . Dg(u_m) = F_ext(u_m), g(u_1) = 0. The mass
        M is constant, DG a discrete gradient in rotation invariants (forms.directors), and
        the constraints quadratic, so lambda . Dg(u_m)[u_1 - u_0] = g(u_1) - g(u_0) = 0: the
        constraint forces do no work and the total energy changes by the loads' work alone;
        for a free unloaded rod it and the linear and angular momenta are conserved to the
        solver's tolerance. The multipliers are the step's (their entries of u_1 are not a
        state). ``damping`` is not supported (the scene refuses it)."""
        if damping is not None:  # pragma: no cover - the scene refuses it
            raise ValueError("the canonical model's energy step takes no damping")
        v, du = ufl.TestFunction(self.space), ufl.TrialFunction(self.space)
        end, z = self.midpoint_step(start, velocity, dt)

        def vary(e: Expr) -> Expr:
            return ufl.derivative(e, self.u, v)

        dgrad = forms.discrete_gradient(
            (self.line_of(start), self.directors_of(start)),
            (self.line_of(end), self.directors_of(end)),
            (self.line, self.dirs),
            vary,
            self.section,
            self.twist0,
            self.rod.mesh,
            self.quadrature,
        )
        held = ufl.dot(self.multipliers(self.u), vary(self.constraints_of(self.u)))
        held = held + ufl.dot(self.multipliers(v), self.constraints_of(end))
        step = dgrad + held * self.dx_vertex() + self.inertia_form(z, v, inertia)
        residuals = [step, -self.external_work]
        return residuals, [ufl.derivative(step, self.u, du), self.load_jacobian(residuals[1], du)]

    # -- results --------------------------------------------------------------------------
    def describe(self) -> dict:
        """Principle, fields, DOFs and notes of this model."""
        return description.canonical(self.rod.cell_count) | {"dofs": self.dofs}

    def polar_blocks(self) -> None:
        """None: the slopes turn with the directors (the mixed model's reason)."""
        return None

    def end_state(self, end: str = "end") -> dict:
        """As every model's, with the section axes d1, d2 and the twist int (K3 - K3_0) dS."""
        state = super().end_state(end)
        values = self.end_block(end, self.u.x.array.reshape(-1, self.layout.block_size))
        state["e1"] = values[self.layout.a].tolist()
        state["e2"] = values[self.layout.d2].tolist()
        state["twist"] = self._twist_angle() if end == "end" else 0.0
        return state

    def _twist_angle(self) -> float:
        if not hasattr(self, "_twist_form"):
            tau = forms.invariants(self.line, self.dirs).t - self.twist0
            self._twist_form = fem.form(tau * self.line.jacobian * self.dx())
        local = fem.assemble_scalar(self._twist_form)
        return float(self.rod.comm.allreduce(local, op=MPI.SUM))

    def mode_expressions(self, mode: fem.Function) -> dict[str, Expr]:
        return {
            "mode_displacement": ufl.derivative(self.line.r_nodal, self.u, mode),
            "mode_twist": fem.Constant(self.rod.mesh, 0.0),
        }

    def output_expressions(self) -> dict[str, Expr]:
        """Position, displacement, director d3 and the section axes d1, d2 at the vertices."""
        x = ufl.SpatialCoordinate(self.rod.mesh)
        d1, d2, d3 = self.nodal_frame(self.u)
        return {
            "position": self.line.r_nodal,
            "displacement": self.line.r_nodal - x,
            "director": d3,
            "e1": d1,
            "e2": d2,
        }

    #: the section frame is a field: nothing to recover
    recovers_frame = False

    def picture_fields(self, nodal: dict) -> tuple[np.ndarray | None, np.ndarray | None]:
        return None, nodal["e1"]

    def nodal_arrays(self) -> dict[str, np.ndarray]:
        """As every model's, with the section axis d1 (n, 3)."""
        out = super().nodal_arrays()
        nloc = self.space.dofmap.index_map.size_local
        out["e1"] = self.u.x.array.reshape(-1, self.layout.block_size)[:nloc, self.layout.a]
        return out


__all__ = ["DirectorModel"]
