"""The axial energy and the quadrature rules every principle shares (pure UFL).

Axial locking: a cubic Hermite centreline cannot keep |r'| = 1 along a curved cell, so at large
EA L^2/EI the fully integrated axial energy locks the bending response. The reduced rule
integrates it with 2 Gauss points and keeps a fraction beta of the full integral to control
that rule's zero-energy mode (see :func:`axial_energy_form`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import ufl

from fenics_rods import kinematics, materials
from fenics_rods.elements import Centreline, FrameLine
from fenics_rods.forms.pointwise import pointwise

Expr = ufl.core.expr.Expr

#: Quadrature degree of the reduced axial rule: 2 Gauss points per cell.
REDUCED_AXIAL_DEGREE = 3

#: the cells a form is restricted to: (subdomain data, subdomain id), or None for all cells
Cells = tuple[object, int] | None


@dataclass(frozen=True)
class Quadrature:
    """Integration rules: ``degree`` for everything but the reduced axial part."""

    degree: int = 4
    axial: str = "reduced"  # "reduced" | "full"
    stabilisation: float = 0.1


def axial_energy_form(
    eps: Expr,
    EA: Expr | float,
    EI: Expr | float,
    line: Centreline,
    domain: ufl.AbstractDomain,
    quadrature: Quadrature,
) -> ufl.Form:
    """int 1/2 EA eps^2 dS with the locking-free rule (EI: the smaller bending stiffness,
    which sets the retained fraction beta).

    With ``axial = "reduced"`` the axial energy is integrated with 2 Gauss points, which in
    the linearised (straight) case equals replacing eps by its cell-wise linear L2 projection
    Pi eps. Alone, that rule has a zero-energy mode: r' = const + c P2(xi) e_axial (P2 the
    Legendre polynomial of degree 2, zero at both Gauss points), with r unchanged at the
    vertices -- a clamp does not fix |r'|, so nothing else stops it. It is controlled by
    keeping a fraction beta of the full integral,

        1/2 EA [ (1 - beta) int_2pt eps^2 + beta int eps^2 ],   beta = min(1, c EI/(EA h^2)),

    i.e. 1/2 EA (Pi eps)^2 + 1/2 beta EA (eps - Pi eps)^2: the spurious mode gets the
    stiffness c EI/h^3 of a bending mode of the cell, and the locking part of the axial
    strain (the high-order remainder eps - Pi eps) costs only beta EA, vanishing as h -> 0.
    Thick cells (EA h^2 < c EI) are integrated fully.
    """
    jac = line.jacobian
    axial = materials.axial_energy(eps, EA)
    dx = ufl.Measure("dx", domain=domain, metadata={"quadrature_degree": quadrature.degree})
    if quadrature.axial == "full":
        return axial * jac * dx
    dx2 = ufl.Measure("dx", domain=domain, metadata={"quadrature_degree": REDUCED_AXIAL_DEGREE})
    h = line.cell_length
    beta = ufl.min_value(1.0, quadrature.stabilisation * EI / (EA * h**2))
    return beta * axial * jac * dx + (1 - beta) * axial * jac * dx2


def measures(
    domain: ufl.AbstractDomain, quadrature: Quadrature, cells: Cells
) -> tuple[ufl.Measure, ufl.Measure]:
    """The full and the reduced axial rule's measures, on ``cells`` (or all cells)."""
    data, where = (None, "everywhere") if cells is None else cells

    def measure(degree: int) -> ufl.Measure:
        return ufl.Measure(
            "dx",
            domain=domain,
            subdomain_data=data,
            subdomain_id=where,
            metadata={"quadrature_degree": degree},
        )

    return measure(quadrature.degree), measure(REDUCED_AXIAL_DEGREE)


def axial_variations(
    line: FrameLine,
    EA: Expr | float,
    EI: Expr | float,
    vary: Callable[[Expr], Expr],
    increment: Callable[[Expr], Expr],
    domain: ufl.AbstractDomain,
    quadrature: Quadrature,
    cells: Cells = None,
    reference: Expr | None = None,
) -> tuple[ufl.Form, ufl.Form]:
    """The first and second variations of :func:`axial_energy_form` (its density
    1/2 EA (|r'| - 1 - eps_0)^2, eps_0 the ``reference`` strain or 0), by pointwise
    derivatives in r': int g . r'[v] and int r'[v] . H r'[du], the same functional and rules.
    ``line`` may be in the frame coordinates on the ``cells`` where they hold (the density is
    a function of |r'|); ``vary`` and ``increment`` take an expression of the unknowns to its
    derivative along the test and the trial function."""
    dx, dx2 = measures(domain, quadrature, cells)
    jac = line.jacobian

    def axial(r_s: Expr) -> Expr:
        eps = kinematics.axial_strain(r_s)
        return materials.axial_energy(eps if reference is None else eps - reference, EA)

    _, g_a, h_a = pointwise(axial, line.r_s)
    a_v, a_du = vary(line.r_s), increment(line.r_s)
    residual = ufl.dot(g_a, a_v) * jac
    jacobian = ufl.dot(a_v, h_a * a_du) * jac
    if quadrature.axial == "full":
        return residual * dx, jacobian * dx
    beta = ufl.min_value(1.0, quadrature.stabilisation * EI / (EA * line.cell_length**2))
    return (
        beta * residual * dx + (1 - beta) * residual * dx2,
        beta * jacobian * dx + (1 - beta) * jacobian * dx2,
    )


__all__ = [
    "REDUCED_AXIAL_DEGREE",
    "Cells",
    "Quadrature",
    "axial_energy_form",
    "axial_variations",
    "measures",
]
