"""Pointwise derivatives of the joint (mixed) principle's bending-torsion density (pure UFL).

The density of fenics_rods.forms.mixed is a function of 23 pointwise arguments z, all linear
in the nodal unknowns (:class:`~fenics_rods.forms.mixed.Arguments`). Its gradient and Hessian
in z, taken by ``ufl.diff`` and contracted with z[v], z[du], are the functional's exact
derivatives, and the form compiler differentiates a function of 23 numbers instead of the
chain through the Hermite interpolation of every unknown (smaller kernels, issue 14).
"""

from __future__ import annotations

from collections.abc import Callable

import ufl

from fenics_rods.elements import FrameLine, hermite
from fenics_rods.forms.axial import Cells, Quadrature, axial_variations, measures
from fenics_rods.forms.mixed import (
    Arguments,
    Seam,
    Section,
    Strains,
    bending_torsion_energy,
    cell_frame,
    section_frame,
)
from fenics_rods.forms.pointwise import symmetric

Expr = ufl.core.expr.Expr


def _point_strains(x: Expr, xi: Expr, h: Expr) -> Strains:
    """The bending and twist strains in x = (d, d', d_0, E_0, alpha, k_0, phi'(1)).

    With T = E_0 - beta (d_0 + d), beta = d.E_0/(1 + d_0.d) the transported axis, N = d x T
    and kappa = d x d': kappa.T = kappa.E_0 - beta kappa.d_0 and kappa.N = d'.E_0 - beta
    d'.d_0 (kappa x d = d'), so K1 = c kappa.T + s kappa.N, K2 = c kappa.N - s kappa.T with
    (c, s) = (cos phi, sin phi), and tau = -(d_0 x d).d'/(1 + d_0.d) + phi' (as
    :func:`point_frame`): rational functions of low degree (eps is not among them: 0).
    """

    def vec(k: int) -> Expr:
        return ufl.as_vector([x[k + i] for i in range(3)])

    d, dp, d0, e0 = vec(0), vec(3), vec(6), vec(9)
    alpha, k0, slope_1 = x[12], x[13], x[14]
    denominator = 1 + ufl.dot(d0, d)
    beta = ufl.dot(d, e0) / denominator
    kappa = ufl.cross(d, dp)
    along = ufl.dot(kappa, e0) - beta * ufl.dot(kappa, d0)
    across = ufl.dot(dp, e0) - beta * ufl.dot(dp, d0)
    (_, h10, h01, h11), (_, d10, d01, d11), _ = hermite(xi)
    phi = h01 * alpha + h * (h10 * k0 + h11 * slope_1)
    phi_s = d01 * alpha / h + d10 * k0 + d11 * slope_1
    c, s = ufl.cos(phi), ufl.sin(phi)
    tau = -ufl.dot(ufl.cross(d0, d), dp) / denominator + phi_s
    return Strains(eps=0, K1=c * along + s * across, K2=c * across - s * along, tau=tau)


def _derivatives_through_directors(
    density_of: Callable[[Strains], Expr],
    args: Arguments,
    xi: Expr,
    h: Expr,
    seam: Seam | None,
    hessian_extra: Callable[[Strains], Expr] | None = None,
) -> tuple[Expr, Expr, Expr]:
    """A density of the bending and twist strains, its gradient g and Hessian H in the 23
    pointwise arguments z (:class:`Arguments`), taken pointwise (``ufl.diff``); with
    ``hessian_extra`` H is that of the density plus the extra term (g stays the density's).

    The residual is then int g . z[v] and the Jacobian int z[v] . H z[du], the same
    functional's exact derivatives (z is linear in the unknowns), written so that the form
    compiler differentiates a function of 23 numbers instead of the chain through the Hermite
    interpolation of every unknown. Two levels: the strains are low-degree rational functions
    of x = (d, d', d_0, E_0, alpha, k_0, phi'(1)) (:func:`_point_strains`), and by the chain
    rule H = J^T (d2W/dx2) J + sum_k dW/dx_k d2x_k/dz2 with J = dx/dz.
    """
    z = ufl.variable(args.vector())
    unpacked = Arguments.unpack(z)
    cell = cell_frame(unpacked, seam)
    r_s, r_ss = unpacked.r_s, unpacked.r_ss
    big_a = ufl.dot(r_s, r_s)
    d = r_s / ufl.sqrt(big_a)
    dp = (big_a * r_ss - ufl.dot(r_s, r_ss) * r_s) / big_a**1.5  # d' = dd/dS
    x_of_z = ufl.as_vector(
        [d[i] for i in range(3)]
        + [dp[i] for i in range(3)]
        + [cell.d0[i] for i in range(3)]
        + [cell.e0[i] for i in range(3)]
        + [cell.alpha, cell.k0, cell.slope_1]
    )
    x = ufl.variable(x_of_z)
    strain = _point_strains(x, xi, h)
    density = density_of(strain)
    g_x = ufl.diff(density, x)
    g_h = g_x if hessian_extra is None else ufl.diff(density + hessian_extra(strain), x)
    h_x = ufl.diff(g_h, x)
    jac = ufl.diff(x_of_z, z)
    curv = ufl.diff(jac, z)
    i, j, k, m = ufl.indices(4)
    gradient = ufl.as_vector(jac[k, i] * g_x[k], i)
    hessian = ufl.as_matrix(jac[k, i] * h_x[k, m] * jac[m, j] + g_h[k] * curv[k, i, j], (i, j))
    # from its upper triangle (forms.pointwise.symmetric); h_x rebuilt so as well only added
    # compile time (docs/NOTES.md)
    return density, gradient, symmetric(hessian)


def bending_torsion_derivatives(
    args: Arguments,
    xi: Expr,
    h: Expr,
    reference: Strains | None,
    section: Section,
    seam: Seam | None = None,
    torque: Expr | None = None,
) -> tuple[Expr, Expr, Expr]:
    """The density W of :func:`bending_torsion_energy`, its gradient and Hessian in the 23
    pointwise arguments z (:func:`_derivatives_through_directors`).

    ``torque``: the coefficient q of psi-conjugate torques (their work int q delta tau dS, q
    independent of the state). The Hessian returned is then that of W - q tau, the stored
    energy's and the torques' linearisation in one (the gradient stays W's: the torques'
    work is a load, :func:`twist_gradient`). A Jacobian of their own would repeat the
    contraction z[v] . H z[du] (measured at 256 elements: 15 ms per assembly against 33 for
    the stored energy's; by ``ufl.derivative`` of tau through the frame, 44 ms); here their
    part costs a few terms.
    """

    def density(strain: Strains) -> Expr:
        return bending_torsion_energy(strain, reference, section)

    def potential(strain: Strains) -> Expr:
        return -torque * strain.tau

    extra = None if torque is None else potential
    return _derivatives_through_directors(density, args, xi, h, seam, extra)


def twist_gradient(args: Arguments, xi: Expr, h: Expr, seam: Seam | None = None) -> Expr:
    """The gradient of the twist rate tau in the 23 pointwise arguments z, taken pointwise: a
    psi-conjugate torque's work T delta psi = T int delta tau dS = T int tau_z . z[v] dS (psi
    eliminated, eq-mix-el-cons)."""
    z = ufl.variable(args.vector())
    return ufl.diff(section_frame(Arguments.unpack(z), xi, h, seam).tau, z)


def internal_forms(
    args: Arguments,
    line: FrameLine,
    cell: tuple[Expr, Expr],
    reference: Strains | None,
    section: Section,
    vary: Callable[[Expr], Expr],
    increment: Callable[[Expr], Expr],
    domain: ufl.AbstractDomain,
    quadrature: Quadrature,
    cells: Cells = None,
    seam: Seam | None = None,
    torque: Expr | None = None,
) -> tuple[ufl.Form, ufl.Form]:
    """The first and second variations of the bending-torsion and axial energies, by
    pointwise derivatives (:func:`bending_torsion_derivatives`, and in r' for the axial one,
    fenics_rods.forms.axial.axial_variations), on ``cells``: (residual, Jacobian).

    ``args`` are the pointwise arguments made of ``line`` (through T, or in the frame
    coordinates where those hold: the densities are invariant under rigid rotations of r'
    and the carriers together), ``cell`` the reference coordinate xi and the signed cell
    length h, ``reference`` the stress-free shape's strains; ``vary`` and ``increment`` take
    an expression of the unknowns to its derivative along the test and the trial function
    (the arguments are affine in the unknowns, so their variations are their derivatives).
    """
    dx, _ = measures(domain, quadrature, cells)
    _, gradient, hessian = bending_torsion_derivatives(
        args, *cell, reference, section, seam, torque=torque
    )
    z = args.vector()
    z_v, z_du = vary(z), increment(z)
    stiffest = ufl.min_value(section.EI1, section.EI2)
    eps = None if reference is None else reference.eps
    axial, axial_tangent = axial_variations(
        line, section.EA, stiffest, vary, increment, domain, quadrature, cells, eps
    )
    residual = ufl.dot(gradient, z_v) * line.jacobian * dx + axial
    return residual, ufl.dot(z_v, hessian * z_du) * line.jacobian * dx + axial_tangent


__all__ = ["bending_torsion_derivatives", "internal_forms", "twist_gradient"]
