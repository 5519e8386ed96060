"""Pointwise derivatives of an energy density (pure UFL): smaller kernels, same functional."""

from __future__ import annotations

from collections.abc import Callable

import ufl

Expr = ufl.core.expr.Expr


def symmetric(matrix: Expr) -> Expr:
    """A symmetric n x n matrix rebuilt from its upper triangle: entry (j, i) is the very
    expression of entry (i, j) for i < j. ``ufl.diff`` of a gradient gives d(g_i)/dz_j and
    d(g_j)/dz_i as two expressions of one value, and the form compiler, which shares equal
    subexpressions only, computed both (the mixed stored energy's Jacobian at 256 elements:
    21.5 -> 16.6 ms per assembly, its cold compile 7.1-7.7 -> 6.4 s; docs/NOTES.md)."""
    n = matrix.ufl_shape[0]
    return ufl.as_matrix([[matrix[min(i, j), max(i, j)] for j in range(n)] for i in range(n)])


def pointwise(density: Callable[[Expr], Expr], z: Expr) -> tuple[Expr, Expr, Expr]:
    """A density W(z) of a few pointwise quantities z and its gradient and Hessian in them,
    taken pointwise (``ufl.diff``): the residual int dW/dz . z[v] and the Jacobian
    int z[v] . d2W/dz2 z[du] are the functional's exact derivatives when z is affine in the
    unknowns, and the form compiler then differentiates a function of a few numbers instead
    of the chain through the Hermite interpolation of every unknown (smaller kernels). The
    Hessian is :func:`symmetric`."""
    variable = ufl.variable(z)
    energy = density(variable)
    gradient = ufl.diff(energy, variable)
    return energy, gradient, symmetric(ufl.diff(gradient, variable))


__all__ = ["pointwise", "symmetric"]
