"""Pointwise derivatives of an energy density (pure UFL): smaller kernels, same functional."""

from __future__ import annotations

from collections.abc import Callable

import ufl

Expr = ufl.core.expr.Expr


def pointwise(density: Callable[[Expr], Expr], z: Expr) -> tuple[Expr, Expr, Expr]:
    """A density W(z) of a few pointwise quantities z and its gradient and Hessian in them,
    taken pointwise (``ufl.diff``): the residual int dW/dz . z[v] and the Jacobian
    int z[v] . d2W/dz2 z[du] are the functional's exact derivatives when z is affine in the
    unknowns, and the form compiler then differentiates a function of a few numbers instead
    of the chain through the Hermite interpolation of every unknown (smaller kernels)."""
    variable = ufl.variable(z)
    energy = density(variable)
    gradient = ufl.diff(energy, variable)
    return energy, gradient, ufl.diff(gradient, variable)


__all__ = ["pointwise"]
