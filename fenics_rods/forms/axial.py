"""The axial energy and the quadrature rules every principle shares (pure UFL).

Axial locking: a cubic Hermite centreline cannot keep |r'| = 1 along a curved cell, so at large
EA L^2/EI the fully integrated axial energy locks the bending response. The reduced rule
integrates it with 2 Gauss points and keeps a fraction beta of the full integral to control
that rule's zero-energy mode (see :func:`axial_energy_form`).
"""

from __future__ import annotations

from dataclasses import dataclass

import ufl

from fenics_rods import materials
from fenics_rods.elements import Centreline

Expr = ufl.core.expr.Expr

#: Quadrature degree of the reduced axial rule: 2 Gauss points per cell.
REDUCED_AXIAL_DEGREE = 3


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


__all__ = ["REDUCED_AXIAL_DEGREE", "Quadrature", "axial_energy_form"]
