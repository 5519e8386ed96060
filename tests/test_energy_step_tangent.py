"""The energy step's Jacobian, written by pointwise derivatives (forms.four_field
.discrete_gradient), is the derivative of its residual: checked against central finite
differences of the assembled residual at a nonlinear 3D state with twist, for either axial rule,
and the residual is a discrete gradient (its value on u_1 - u_0 is V(u_1) - V(u_0))."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import ufl
from dolfinx import fem
from dolfinx.fem.petsc import assemble_matrix, assemble_vector
from mpi4py import MPI

from fenics_rods.forms import four_field
from fenics_rods.runner.build import build_model, section_inertia
from fenics_rods.scene import parse_scene
from fenics_rods.scene.examples import cantilever


@pytest.mark.parametrize("axial", ["reduced", "full"])
def test_energy_step_jacobian_is_the_residual_derivative(axial):
    data = cantilever(
        6,
        GJ=0.7,
        rod={"inertia": {"rhoA": 1.0, "i_perp": 1e-3, "i_par": 2e-3}},
        effects={"inertia": "rotary+spin", "torsion": True},
        analysis={"type": "dynamic", "t_end": 0.1, "dt": 0.05},
        discretisation={"axial": axial},
    )
    data["effects"]["planar"] = False
    scene = parse_scene(data)
    model = build_model(scene, MPI.COMM_SELF)
    inertia = dataclasses.replace(section_inertia(scene, model.rod.mesh), slope_rate=True)
    start, velocity = fem.Function(model.space), fem.Function(model.space)
    dt = fem.Constant(model.rod.mesh, 0.05)
    rng = np.random.default_rng(7)
    n = model.u.x.array.size
    # a state far from the reference (bent, stretched, twisted) and a finite step from it
    start.x.array[:] = model.u.x.array + 0.2 * rng.standard_normal(n)
    velocity.x.array[:] = rng.standard_normal(n)
    model.u.x.array[:] = start.x.array + 0.05 * rng.standard_normal(n)
    residuals, jacobians = model.energy_step_forms(start, velocity, dt, inertia)
    F = fem.form(residuals[0], jit_options=model.jit_options)
    J = fem.form(jacobians[0], jit_options=model.jit_options)

    def residual() -> np.ndarray:
        return assemble_vector(F).array.copy()

    A = assemble_matrix(J)
    A.assemble()
    dense = A.convert("dense").getDenseArray()
    u_m = model.u.x.array.copy()
    fd = np.empty_like(dense)
    eps = 1e-6
    for k in range(n):
        model.u.x.array[:] = u_m
        model.u.x.array[k] += eps
        plus = residual()
        model.u.x.array[k] -= 2 * eps
        fd[:, k] = (plus - residual()) / (2 * eps)
    model.u.x.array[:] = u_m
    assert np.abs(dense - fd).max() < 1e-6 * np.abs(dense).max()

    # the stored part is a discrete gradient: <DG, u_1 - u_0> = V(u_1) - V(u_0)
    v = ufl.TestFunction(model.space)
    dgrad, _ = four_field.discrete_gradient(
        model.line_of(start),
        model.line,
        lambda e: ufl.derivative(e, model.u, v),
        lambda e: ufl.derivative(e, model.u, ufl.TrialFunction(model.space)),
        model.section,
        model.rod.mesh,
        model.quadrature,
    )
    increment = 2 * (u_m - start.x.array)
    work = assemble_vector(fem.form(dgrad, jit_options=model.jit_options)).array @ increment
    energy = fem.form(model.energy, jit_options=model.jit_options)
    v_end = _energy_at(model, energy, 2 * u_m - start.x.array)
    v_start = _energy_at(model, energy, start.x.array)
    assert abs(work - (v_end - v_start)) < 1e-10 * max(abs(v_end), abs(v_start))


def _energy_at(model, energy: fem.Form, values: np.ndarray) -> float:
    model.u.x.array[:] = values
    return fem.assemble_scalar(energy)
