"""The Hermite centreline in UFL: exact for cubics in S on graded, flipped meshes."""

from __future__ import annotations

import numpy as np
import pytest
import ufl
from dolfinx import fem
from mpi4py import MPI
from scenes import cantilever

from fenics_rods import elements, kinematics
from fenics_rods.runner import build_model
from fenics_rods.scene import parse_scene


def cubic(s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """p(S) = (S + 0.3 S^2, 0.5 S^3 - S^2, 0.2 S - 0.7 S^3) and p'(S)."""
    p = np.column_stack([s + 0.3 * s**2, 0.5 * s**3 - s**2, 0.2 * s - 0.7 * s**3])
    dp = np.column_stack([1 + 0.6 * s, 1.5 * s**2 - 2 * s, 0.2 - 2.1 * s**2])
    return p, dp


def squared_error(model, expr, exact) -> float:
    dx = ufl.Measure("dx", domain=model.rod.mesh, metadata={"quadrature_degree": 8})
    form = fem.form(ufl.dot(expr - exact, expr - exact) * model.line.jacobian * dx)
    return model.rod.comm.allreduce(fem.assemble_scalar(form), op=MPI.SUM)


@pytest.mark.parametrize("orientation", ["forward", "reversed", "alternate"])
def test_hermite_reproduces_cubics_on_graded_flipped_meshes(orientation):
    data = cantilever(13, rod={"grading": 20.0}, effects={"planar": False})
    model = build_model(parse_scene(data), orientation=orientation)
    s = model.rod.arclength.x.array
    p, dp = cubic(s)
    basis = model.basis.x.array.reshape(-1, 3, 3)
    q = np.einsum("nji,nj->ni", basis, dp)
    elements.set_nodal(model.u, model.layout, p - model.offset_point, q)
    S = ufl.SpatialCoordinate(model.rod.mesh)[0]  # the rod lies along e1 from the origin
    exact = ufl.as_vector([S + 0.3 * S**2, 0.5 * S**3 - S**2, 0.2 * S - 0.7 * S**3])
    exact_s = ufl.as_vector([1 + 0.6 * S, 1.5 * S**2 - 2 * S, 0.2 - 2.1 * S**2])
    exact_ss = ufl.as_vector([0.6, 3 * S - 2, -4.2 * S])
    line = model.line
    assert squared_error(model, line.r, exact) < 1e-26
    assert squared_error(model, line.r_s, exact_s) < 1e-24
    assert squared_error(model, line.r_ss, exact_ss) < 1e-20


def test_reference_configuration_is_exact_and_stress_free():
    """Value and slope at every vertex, zero energy, zero residual (graded and flipped)."""
    direction = np.array([2.0, -1.0, 2.0]) / 3.0
    data = cantilever(
        17, direction=tuple(direction), rod={"grading": 0.1}, effects={"planar": False}
    )
    model = build_model(parse_scene(data), orientation="alternate")
    nodal = model.nodal_arrays()
    assert np.allclose(nodal["r"], nodal["S"][:, None] * direction, atol=1e-15)
    jit = model.jit_options  # the forms the solver compiles (JIT cache)
    energy = fem.assemble_scalar(fem.form(model.energy, jit_options=jit))
    assert abs(model.rod.comm.allreduce(energy, op=MPI.SUM)) < 1e-20  # energy scale EI/L = 1
    residual = sum(  # the terms the solver compiles (an unloaded rod's loads: none)
        fem.assemble_vector(fem.form(f, jit_options=jit)).array
        for f in model.residual_forms
        if not f.empty()
    )
    assert np.max(np.abs(residual)) < 1e-9  # round-off of EA = 1e4 forces
    tip = model.end_state()
    assert np.allclose(tip["director"], direction, atol=1e-15)
    assert tip["stretch"] == pytest.approx(1.0, abs=1e-15)


def test_section_and_material_give_the_stiffnesses():
    """A steel wire given by its section solves like the same wire given by EA, EI."""
    r, E, nu, P = 1e-3, 2.1e11, 0.3, 0.1
    EI, EA = E * np.pi * r**4 / 4, E * np.pi * r**2
    loads = [{"type": "force", "end": "end", "value": [0.0, P, 0.0]}]
    by_section = cantilever(32, loads=loads)
    del by_section["rod"]["stiffness"]
    by_section["rod"] |= {
        "section": {"shape": "circle", "radius": r},
        "material": {"E": E, "nu": nu},
    }
    from scenes import solve, tip

    a = tip(solve(by_section))
    b = tip(solve(cantilever(32, EA=EA, EI=EI, loads=loads)))
    assert np.allclose(a, b, rtol=0, atol=1e-13)
    assert a[1] > 0.1  # a large deflection: P L^2/EI = 0.61


def _assembled(form, jit_options=None):
    """A form's global values: a vector's or a matrix's dense array on rank 0's view."""
    from dolfinx.fem.petsc import assemble_matrix, assemble_vector

    compiled = fem.form(form, jit_options=jit_options)
    if len(form.arguments()) == 1:
        vec = assemble_vector(compiled)
        vec.ghostUpdate(addv=2, mode=1)  # ADD_VALUES, REVERSE
        return vec.getArray().copy()
    mat = assemble_matrix(compiled)
    mat.assemble()
    return mat.convert("dense").getDenseArray().copy()


@pytest.mark.parametrize("planar", [False, True])
def test_frame_coordinates_give_the_discrete_equations_written_through_T(planar):
    """The four-field stored energy is written in the frame coordinates away from the supports
    (elements.frame_line) and through the nodal slope bases T at them: its residual,
    Jacobian and energy-step forms equal those of the one formulation through T on every cell,
    at a bent, stretched and twisted state, on a graded mesh of alternating orientation, with
    the clamp turned out of the frame (T != Q's completion there) and a sliding end."""
    from fenics_rods.forms import four_field

    direction = (0.6, 0.8, 0.0)
    loads = [{"type": "torque", "end": "end", "value": 1.0}] if not planar else []
    data = cantilever(
        9,
        GJ=0.7,
        direction=direction,
        loads=loads,
        rod={"grading": 8.0},
        effects={"planar": planar},
        bc=[
            {"end": "start", "type": "clamped", "direction": [0.0, 0.6, 0.8]},
            {"end": "end", "type": "pinned", "slide": True},
        ],
    )
    if planar:
        data["bc"][0]["direction"] = [-0.8, 0.6, 0.0]
    model = build_model(parse_scene(data), orientation="alternate")
    model.set_load_factor(0.7)  # the clamp's basis T turned by 0.7 of its target
    s = model.rod.arclength.x.array
    values = model.u.x.array.reshape(-1, model.layout.block_size)
    rng = np.random.default_rng(3)
    values[:, model.layout.rho] += 0.05 * np.sin(3.0 * s)[:, None] + 0.01 * rng.normal(
        size=values[:, model.layout.rho].shape
    )
    values[:, model.layout.q] *= 1.0 + 0.1 * rng.normal(size=values[:, model.layout.q].shape)
    if model.psi_field:
        values[:, model.layout.psi] = 0.4 * s**2
        values[:, model.layout.psi_s] = 0.8 * s + 0.1 * rng.normal(size=s.size)
    model.u.x.scatter_forward()
    v, du = ufl.TestFunction(model.space), ufl.TrialFunction(model.space)

    def vary(e):
        return ufl.derivative(e, model.u, v)

    def increment(e):
        return ufl.derivative(e, model.u, du)

    args = (model.section, model.rod.mesh, model.quadrature)
    through_t = four_field.internal_forms(model.line, vary, *args, increment)
    split = [*model.residual_forms[:2], model.jacobian_forms[0]]
    for ours, theirs in zip(split, through_t, strict=True):
        a, b = _assembled(ours), _assembled(theirs)
        assert np.abs(a - b).max() <= 1e-11 * np.abs(b).max()
    start = fem.Function(model.space)
    start.x.array[:] = model.u.x.array
    start.x.array[:] *= 1.0 - 0.02 * rng.normal(size=start.x.array.size)
    start.x.scatter_forward()
    parts = [
        four_field.discrete_gradient(a, b, vary, increment, *args, cells)
        for (a, cells), (b, _) in zip(
            model.split_lines(start), model.split_lines(model.u), strict=True
        )
    ]
    whole = four_field.discrete_gradient(model.line_of(start), model.line, vary, increment, *args)
    for k in range(2):
        a, b = _assembled(parts[0][k] + parts[1][k]), _assembled(whole[k])
        assert np.abs(a - b).max() <= 1e-11 * np.abs(b).max()
    # the kinetic energy's mass and the energy step's constant mass, every inertia term
    from fenics_rods.forms import kinetic

    kind = "rotary+spin" if model.psi_field else "rotary"
    inertia = kinetic.Inertia(kind, 1.3, 0.02, 0.05, slope_rate=True)
    w = fem.Function(model.space)
    line = model.line
    r_dot, r_s_dot = ufl.derivative(line.r, model.u, w), ufl.derivative(line.r_s, model.u, w)
    d_dot = ufl.derivative(kinematics.director(line.r_s), model.u, w)
    psi_dot = ufl.derivative(line.psi, model.u, w) if model.psi_field else None
    density = kinetic.kinetic_energy_density(inertia, r_dot, d_dot, psi_dot, r_s_dot)
    masses = [
        ufl.derivative(ufl.derivative(energy, w, v), w, du)
        for energy in (model.kinetic_energy(w, inertia), density * line.jacobian * model.mass_dx())
    ]
    z = ufl.TrialFunction(model.space)
    line_z, line_v = model.line_of(z, linear=True), model.line_of(v, linear=True)
    through_t = 1.3 * ufl.dot(line_z.r, line_v.r) + 0.02 * ufl.dot(line_z.r_s, line_v.r_s)
    if model.psi_field:
        through_t += 0.05 * line_z.psi * line_v.psi
    constant = [model.inertia_form(z, v, inertia), through_t * line.jacobian * model.mass_dx()]
    for ours, theirs in (masses, constant):
        a, b = _assembled(ours), _assembled(theirs)
        assert np.abs(a - b).max() <= 1e-12 * np.abs(b).max()


def _through_t_everywhere(model, v, du):
    """The mixed model's internal residual and Jacobian, and the loads' work, written through
    T on every cell (the formulation before the cell split)."""
    from fenics_rods.forms import mixed, mixed_pointwise

    def vary(e):
        return ufl.derivative(e, model.u, v)

    def increment(e):
        return ufl.derivative(e, model.u, du)

    line = model.line
    args = mixed.Arguments.of(line, model.nodes)
    residual, tangent = mixed_pointwise.internal_forms(
        args,
        line,
        (line.xi, line.h),
        model.ref_strain,
        model.section,
        vary,
        increment,
        model.rod.mesh,
        model.quadrature,
        seam=model.seam,
        torque=model.torque_coefficient(),
    )
    gauge = vary(model.energy_parts["gauge"])
    # the torques' work q int tau_z . z[v] dS (models.mixed_loads)
    external = model._plain_work
    if model.torque_coefficient() is not None:
        tau_z = mixed_pointwise.twist_gradient(args, line.xi, line.h, model.seam)
        torque = model.torque_coefficient() * ufl.dot(tau_z, vary(args.vector()))
        external = external + torque * line.jacobian * model.dx()
    return residual + gauge, tangent + increment(gauge), external


@pytest.mark.parametrize("clamp", ["turned", "arc"])
def test_mixed_frame_coordinates_give_the_discrete_equations_written_through_T(clamp):
    """The mixed model's stored energy and torque work are written in the global coordinates'
    Hermite interpolant of the nodal values away from a clamp that turns T
    (elements.frame_line) and through T at one: its residual, Jacobian and loads' work equal
    those through T on every cell, at a bent, stretched and twisted state with turned
    carriers, on a graded mesh of alternating orientation, with a torque (its linearisation is
    in the Hessian). The arc's clamp is along Q's first column, so it needs no kernel through T
    (one cell part), and its curved reference exercises the reference strains."""
    loads = [{"type": "torque", "end": "end", "value": 0.8}]
    if clamp == "arc":
        from fenics_rods.scene.examples import bathe_bolourchi

        data = bathe_bolourchi(9, 300.0)
    else:
        data = cantilever(9, GJ=0.7, loads=loads, rod={"grading": 8.0})
        data["rod"]["stiffness"] |= {"EI1": 1.0, "EI2": 2.5}
        data["rod"]["stiffness"].pop("EI")
        if clamp == "turned":
            data["bc"][0]["direction"] = [0.0, 0.6, 0.8]
    data.setdefault("analysis", {})["principle"] = "mixed"
    model = build_model(parse_scene(data), orientation="alternate")
    assert len(model.split_lines(model.u)) == (2 if clamp == "turned" else 1)
    model.set_load_factor(0.7)
    s = model.rod.arclength.x.array
    lay = model.layout
    values = model.u.x.array.reshape(-1, lay.block_size)
    rng = np.random.default_rng(5)
    scale = model.rod.curve.length
    values[:, lay.rho] += scale * (0.05 * np.sin(3.0 * s / scale)[:, None])
    values[:, lay.rho] += scale * 0.01 * rng.normal(size=values[:, lay.rho].shape)
    values[:, lay.q] *= 1.0 + 0.1 * rng.normal(size=values[:, lay.q].shape)
    values[:, lay.a] += 0.2 * rng.normal(size=values[:, lay.a].shape)
    values[:, lay.twist_rate] += rng.normal(size=s.size) / scale
    model.u.x.scatter_forward()
    v, du = ufl.TestFunction(model.space), ufl.TrialFunction(model.space)
    ours = (model.internal_residual, model.jacobian_forms[0], model.external_work)
    for a, b in zip(ours, _through_t_everywhere(model, v, du), strict=True):
        a, b = _assembled(a, model.jit_options), _assembled(b, model.jit_options)
        assert np.abs(a - b).max() <= 1e-11 * np.abs(b).max()
