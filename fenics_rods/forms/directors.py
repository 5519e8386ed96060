"""The canonical constrained principle (Section 4, eq-kirchhoff-t) with director unknowns:
the stored energy, its discrete gradient, the constraints and the section's kinetic energy
(pure UFL).

Fields: the centreline r (cubic Hermite, fenics_rods.elements) and two section directors
d1, d2 (P1 vectors: nodal values, linear in a cell); the third director is d3 = r'/|r'|. At
each vertex five quadratic constraints, held by multipliers lambda (P1, vertex rule),

    g = (d1.d1 - 1, d2.d2 - 1, d1.d2, d1.r', d2.r'),

make (d1, d2, d3) an orthonormal frame there: the first three the section's rigidity, the last
two Kirchhoff's constraint Lambda^T r' x E3 = 0 of eq-kirchhoff-t, whose multipliers are the
shear force (the paper's eta).

Strains at a point, from invariants that are dot products of quantities linear in the nodal
unknowns (so every one is quadratic or bilinear in them):

    a = r'.r',  b_i = r''.d_i,  nu = d1.d1 + d2.d2 - 1,  t = (d1'.d2 - d2'.d1)/2,

eps = sqrt(a) - 1, K1 = -b2/sqrt(a) (= -d3'.d2 where r'.d2 = 0), K2 = b1/sqrt(a), K3 = t, and
the shortening nu of the interpolated directors divided out of the bending energy
(:func:`bending_torsion_density`). The interpolated directors are orthonormal and normal to r'
only at the vertices: inside a cell of relative turn theta they deviate by O(theta^2), which
the strains see at second order (a uniform twist gives t = sin(theta)/h). Why these
invariants:
- objectivity is exact: a rigid rotation of every nodal vector leaves them unchanged;
- a stretch of r' (r' -> (1 + w) r') changes b1, b2 by w' (r'.d), which is zero at the vertices:
  the bending quotients b^2/a do not give the slopes' axial mode the negative stiffness that
  (r''.r'', r'.r'') gave the four-field step (fenics_rods.forms.four_field.discrete_gradient);
- the handedness needs no triple product: it is that of the initial frame, kept by continuity;
- the mass of the section's rotation is constant. With x = r + X1 d1 + X2 d2 over a plane
  section, 1/2 int rho |x_dot|^2 dA = 1/2 A_rho |r_dot|^2 + 1/2 (rho I2 |d1_dot|^2 +
  rho I1 |d2_dot|^2) exactly, which is the canonical 1/2 w . i_rho w with rho I3 = rho (I1 + I2)
  (a plane section's polar moment), spin included.

So a midpoint-rule step with a discrete gradient in these invariants, and the constraints'
midpoint derivatives (exact on increments, g being quadratic), conserves the energy and the
linear and angular momenta of a free rod exactly (Simo-Tarnow, Gonzalez; Romero and Armero's
director rods): :func:`discrete_gradient`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import ufl

from fenics_rods import kinematics, materials
from fenics_rods.elements import Centreline
from fenics_rods.forms import discrete_gradient as dg
from fenics_rods.forms.axial import REDUCED_AXIAL_DEGREE, Quadrature, axial_energy_form
from fenics_rods.forms.mixed import Section

Expr = ufl.core.expr.Expr

#: number of constraints per vertex (and of multipliers)
CONSTRAINTS = 5


@dataclass(frozen=True)
class Directors:
    """The section directors d1, d2 at a point (P1 interpolants) and their arc-length
    derivatives (constant per cell)."""

    d1: Expr
    d2: Expr
    d1_s: Expr
    d2_s: Expr


def directors(d1: Expr, d2: Expr, h: Expr, domain: ufl.AbstractDomain) -> Directors:
    """The directors of P1 vector fields d1, d2; h the signed arc length of the cell from its
    local vertex 0 to 1 (the jump of a P1 field over the cell, divided by h, is its
    arc-length derivative)."""
    jac = ufl.Jacobian(domain)
    tangent = ufl.as_vector([jac[i, 0] for i in range(3)])

    def jump(f: Expr) -> Expr:
        return ufl.dot(ufl.grad(f), tangent)

    return Directors(d1, d2, jump(d1) / h, jump(d2) / h)


@dataclass(frozen=True)
class Invariants:
    """a = r'.r', b1 = r''.d1, b2 = r''.d2, nu = d1.d1 + d2.d2 - 1 and
    t = (d1'.d2 - d2'.d1)/2 (module docstring)."""

    a: Expr
    b1: Expr
    b2: Expr
    nu: Expr
    t: Expr


def invariants(line: Centreline, dirs: Directors) -> Invariants:
    return Invariants(
        ufl.dot(line.r_s, line.r_s),
        ufl.dot(line.r_ss, dirs.d1),
        ufl.dot(line.r_ss, dirs.d2),
        ufl.dot(dirs.d1, dirs.d1) + ufl.dot(dirs.d2, dirs.d2) - 1,
        0.5 * (ufl.dot(dirs.d1_s, dirs.d2) - ufl.dot(dirs.d2_s, dirs.d1)),
    )


def _bending(section: Section) -> tuple[Expr, Expr]:
    """(EIbar, dEI) = ((EI1 + EI2)/2, (EI2 - EI1)/2): EI1 K1^2 + EI2 K2^2 =
    EIbar (K1^2 + K2^2) + dEI (K2^2 - K1^2)."""
    return 0.5 * (section.EI1 + section.EI2), 0.5 * (section.EI2 - section.EI1)


def bending_torsion_density(inv: Invariants, section: Section, twist0: Expr | float) -> Expr:
    """1/2 EI1 K1^2 + 1/2 EI2 K2^2 + 1/2 GJ (K3 - K3_0)^2 (eq-kirchhoff-t's stored energy
    without the axial part), with K1^2 + K2^2 = (b1^2 + b2^2)/(a nu), K2^2 - K1^2 =
    (b1^2 - b2^2)/a and K3 = t.

    Why nu: inside a cell the interpolated directors are shortened by the turn of the frame
    (a chord of the arc), and the bending energy with them by the same factor: on the
    elastica P L^2/EI = 5, a tip error of 2.7e-3 at 16 elements against the four-field
    model's 1.5e-6. The interpolant is d_i(xi) = A(xi) d_i(0) with one linear map A for both
    directors; for a turn about an axis m, A scales the plane normal to m by sigma and keeps
    m, so the Gram matrix of (d1, d2) has the eigenvalues sigma^2 and 1, and its trace less
    one, nu = |d1|^2 + |d2|^2 - 1, is sigma^2: the factor itself, whatever the orientation of
    the section. A normalisation by each |d_i|^2 instead depends on the section's orientation
    to the bending plane: it twisted an isotropic rod bent about an oblique axis (measured:
    0.28 rad where the motion is planar)."""
    mean, half = _bending(section)
    squares, difference = inv.b1**2 + inv.b2**2, inv.b1**2 - inv.b2**2
    bending = 0.5 * (mean * squares / inv.nu + half * difference) / inv.a
    return bending + materials.torsion_energy(inv.t - twist0, section.GJ)


def stored_energy(
    line: Centreline,
    dirs: Directors,
    section: Section,
    twist0: Expr | float,
    domain: ufl.AbstractDomain,
    quadrature: Quadrature,
) -> ufl.Form:
    """int [bending + torsion] dS + the axial energy with the locking-free rule of
    :func:`fenics_rods.forms.axial.axial_energy_form`."""
    dx = ufl.Measure("dx", domain=domain, metadata={"quadrature_degree": quadrature.degree})
    density = bending_torsion_density(invariants(line, dirs), section, twist0)
    stiffest = ufl.min_value(section.EI1, section.EI2)
    eps = kinematics.axial_strain(line.r_s)
    axial = axial_energy_form(eps, section.EA, stiffest, line, domain, quadrature)
    return density * line.jacobian * dx + axial


def constraints(d1: Expr, d2: Expr, r_s: Expr) -> Expr:
    """g = (d1.d1 - 1, d2.d2 - 1, d1.d2, d1.r', d2.r') at a vertex (all quadratic)."""
    return ufl.as_vector(
        [
            ufl.dot(d1, d1) - 1,
            ufl.dot(d2, d2) - 1,
            ufl.dot(d1, d2),
            ufl.dot(d1, r_s),
            ufl.dot(d2, r_s),
        ]
    )


def discrete_gradient(
    start: tuple[Centreline, Directors],
    end: tuple[Centreline, Directors],
    mid: tuple[Centreline, Directors],
    vary: Callable[[Expr], Expr],
    section: Section,
    twist0: Expr | float,
    domain: ufl.AbstractDomain,
    quadrature: Quadrature,
) -> ufl.Form:
    """A symmetric discrete gradient of :func:`stored_energy` between the states start and
    end, in the midpoint unknowns (``mid``; ``vary`` its first variation): its value at the
    increment u_1 - u_0 is exactly V(u_1) - V(u_0).

    The invariants are quadratic (a) or bilinear (b1, b2, t) in the unknowns, so their midpoint
    derivatives are exact on the increment; the density's divided differences between the
    two states' invariants are taken in closed form, averaged over the forward and the reverse
    order (fenics_rods.forms.discrete_gradient), which keeps the step symmetric (second
    order). The torsion energy is quadratic in t, whose divided difference is GJ/2 (t_0 + t_1 -
    2 K3_0) (t is bilinear: t(u_m) is not the mean).
    """
    dx = ufl.Measure("dx", domain=domain, metadata={"quadrature_degree": quadrature.degree})
    (line0, dirs0), (line1, dirs1), (line_m, dirs_m) = start, end, mid
    i0, i1, im = invariants(line0, dirs0), invariants(line1, dirs1), invariants(line_m, dirs_m)
    mean, half = _bending(section)

    def bending(k: int, args: list[Expr], new: Expr) -> Expr:
        # W = [EIbar (b1^2 + b2^2)/nu + dEI (b1^2 - b2^2)]/(2 a) in (a, b1, b2, nu), closed form
        a, b1, b2, nu = args
        if k == 0:
            return -0.5 * (mean * (b1**2 + b2**2) / nu + half * (b1**2 - b2**2)) / (a * new)
        if k == 1:
            return 0.5 * (mean / nu + half) * (b1 + new) / a
        if k == 2:
            return 0.5 * (mean / nu - half) * (b2 + new) / a
        return -0.5 * mean * (b1**2 + b2**2) / (a * nu * new)

    quotients = dg.symmetric_quotients(
        bending, [i0.a, i0.b1, i0.b2, i0.nu], [i1.a, i1.b1, i1.b2, i1.nu]
    )
    q_t = 0.5 * section.GJ * (i0.t + i1.t - 2 * twist0)
    jac = line_m.jacobian
    parts = (im.a, im.b1, im.b2, im.nu)
    work = sum(q * vary(part) for q, part in zip(quotients, parts, strict=True))
    form = (work + q_t * vary(im.t)) * jac * dx

    def axial(k: int, args: list[Expr], new: Expr) -> Expr:
        # W = EA/2 (sqrt(a) - 1)^2: [W(a1) - W(a0)]/(a1 - a0) = EA/2 (1 - 2/(sqrt a0 + sqrt a1))
        return 0.5 * section.EA * (1 - 2 / (ufl.sqrt(args[0]) + ufl.sqrt(new)))

    (q_axial,) = dg.symmetric_quotients(axial, [i0.a], [i1.a])
    axial_work = q_axial * vary(im.a) * jac
    if quadrature.axial == "full":
        return form + axial_work * dx
    dx2 = ufl.Measure("dx", domain=domain, metadata={"quadrature_degree": REDUCED_AXIAL_DEGREE})
    h = line_m.cell_length
    stiffest = ufl.min_value(section.EI1, section.EI2)
    beta = ufl.min_value(1.0, quadrature.stabilisation * stiffest / (section.EA * h**2))
    return form + beta * axial_work * dx + (1 - beta) * axial_work * dx2


def section_kinetic_density(i1: Expr | float, i2: Expr | float, d1_dot: Expr, d2_dot: Expr) -> Expr:
    """1/2 (rho I2 |d1_dot|^2 + rho I1 |d2_dot|^2): the section's rotational kinetic energy
    1/2 w . i_rho w with rho I3 = rho (I1 + I2) (module docstring); I1 about d1."""
    return 0.5 * (i2 * ufl.dot(d1_dot, d1_dot) + i1 * ufl.dot(d2_dot, d2_dot))


def virtual_rotation(frame: tuple[Expr, Expr, Expr], deltas: tuple[Expr, Expr, Expr]) -> Expr:
    """delta theta = 1/2 sum_i d_i x delta d_i: the virtual rotation of an orthonormal frame
    (exact on its admissible variations delta d_i = delta theta x d_i; elsewhere the
    multipliers take the difference)."""
    return 0.5 * sum(ufl.cross(d, dd) for d, dd in zip(frame, deltas, strict=True))


def director_variation(r_s: Expr, dr_s: Expr) -> Expr:
    """delta d3 for d3 = r'/|r'|: (delta r' - (d3.delta r') d3)/|r'|."""
    d3 = kinematics.director(r_s)
    return (dr_s - ufl.dot(d3, dr_s) * d3) / kinematics.stretch(r_s)


__all__ = [
    "CONSTRAINTS",
    "Directors",
    "Invariants",
    "bending_torsion_density",
    "constraints",
    "director_variation",
    "directors",
    "discrete_gradient",
    "invariants",
    "section_kinetic_density",
    "stored_energy",
    "virtual_rotation",
]
