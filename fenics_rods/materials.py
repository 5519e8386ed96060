"""Sections' stiffnesses and the quadratic stored-energy densities of Kirchhoff rods."""

from __future__ import annotations

from dataclasses import dataclass

import ufl

Expr = ufl.core.expr.Expr


@dataclass(frozen=True)
class TransverselyIsotropic:
    """Stiffnesses of a transversely isotropic section (eq-ti-energy): EA, EI, GJ."""

    EA: Expr | float
    EI: Expr | float
    GJ: Expr | float | None


def axial_energy(eps: Expr, EA: Expr | float) -> Expr:
    """1/2 EA epsilon^2."""
    return 0.5 * EA * eps**2


def bending_energy(kappa_sq: Expr, EI: Expr | float) -> Expr:
    """1/2 EI |K|^2, written in |K|^2 (smooth at the straight state)."""
    return 0.5 * EI * kappa_sq


def torsion_energy(tau: Expr, GJ: Expr | float) -> Expr:
    """1/2 GJ tau^2."""
    return 0.5 * GJ * tau**2
