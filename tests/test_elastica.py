"""Extensible elastica (dead tip load normal to the rod) against a high-accuracy shooting solve."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scenes import cantilever, observed_order, solve, tip

from fenics_rods.references import extensible_elastica


def tip_error(alpha: float, slenderness: float, elements: int, **kw) -> float:
    """|r_h(L) - r(L)| relative to the reference tip displacement."""
    ref = extensible_elastica(alpha, slenderness)
    data = cantilever(
        elements,
        EA=slenderness,
        loads=[{"type": "force", "end": "end", "value": [0.0, alpha, 0.0]}],
        **kw.pop("scene", {}),
    )
    r = tip(solve(data, **kw))
    disp = math.hypot(ref.x_tip - 1.0, ref.y_tip)
    return math.hypot(r[0] - ref.x_tip, r[1] - ref.y_tip) / disp


@pytest.mark.parametrize("slenderness", [1e4, 1e8])
@pytest.mark.parametrize("alpha", [1, 2, 5, 10])
def test_tip_error_at_64_elements(alpha, slenderness):
    assert tip_error(alpha, slenderness, 64) <= 1e-6


@pytest.mark.parametrize("alpha", [1, 10])
def test_graded_mesh_with_flipped_cells(alpha):
    """Grading 16 (cells 16x finer at the clamp) with every other cell reversed: still C1 in S."""
    for slenderness in (1e4, 1e8):
        err = tip_error(
            alpha,
            slenderness,
            64,
            orientation="alternate",
            scene={"rod": {"grading": 16.0}},
        )
        assert err <= 1e-6, (slenderness, err)


def test_convergence_order():
    """Observed order of the tip error over 8..256 elements (cubic Hermite: about 3 or more)."""
    n = [8, 16, 32, 64, 128, 256]
    for flip in ("forward", "alternate"):
        err = [tip_error(5, 1e4, k, orientation=flip) for k in n]
        order = observed_order(n[:5], err[:5])  # the finest point is at the round-off floor
        print(f"elastica alpha=5, EA L^2/EI=1e4, {flip}: errors {err}, order {order:.2f}")
        assert order >= 3.0
        assert err[-1] < 1e-9


def test_full_integration_locks_where_reduced_does_not():
    """At EA L^2/EI = 1e8 the fully integrated axial energy locks; the reduced rule does not."""
    full = tip_error(10, 1e8, 64, scene={"discretisation": {"axial": "full"}})
    reduced = tip_error(10, 1e8, 64)
    assert full > 1e-6
    assert reduced < full / 20


def test_reduced_axial_rule_has_no_zero_energy_mode():
    """The stiffness at the straight state is nonsingular (clamped-free and pinned-pinned).

    The 2-point axial rule alone leaves the mode r' = const + c P2(xi) e1 with r fixed at the
    vertices; the retained fraction beta of the full integral must give it stiffness.
    """
    from dolfinx.fem import form
    from dolfinx.fem.petsc import assemble_matrix

    from fenics_rods.runner import build_model
    from fenics_rods.scene import parse_scene

    for bcs in (
        [{"end": "start", "type": "clamped"}],
        [{"end": "start", "type": "pinned"}, {"end": "end", "type": "pinned"}],
    ):
        eig = {}
        for axial in ("reduced", "full"):
            data = cantilever(12, EA=1e8, discretisation={"axial": axial}, bc=bcs)
            model = build_model(parse_scene(data))
            model.set_load_factor(0.0)
            a = assemble_matrix(form(model.jacobian), bcs=model.bcs)
            a.assemble()
            dense = a.convert("dense").getDenseArray()
            eig[axial] = np.linalg.eigvalsh(0.5 * (dense + dense.T))
            a.destroy()
        assert eig["reduced"][0] > 0
        # bending-mode stiffness scale EI/h^3 ~ 1.7e3: the controlled mode is well above 0
        assert eig["reduced"][0] > 1e-3 * eig["full"][0]
