"""The four-field (r, psi) principle for transversely isotropic rods, statics (Section 5.1).

V = int Ubar(eps, |K|, tau) dS - int (nbar . r + mbar psi) dS - ntilde . r(L) - mtilde psi(L)
(eq-ti-v) with eps = r'.d - 1, |K| = |d'|, tau = psi', d = r'/|r'| (eq-ti-strains) on the
configuration space eq-ti-q. Its stationarity conditions are eq-ti-equilibrium; here they come
from ``ufl.derivative`` of V, and the Jacobian from differentiating once more.
"""

from __future__ import annotations

from collections.abc import Callable

import ufl

from fenics_rods import kinematics, materials
from fenics_rods.elements import Centreline, FrameLine
from fenics_rods.forms import discrete_gradient as dg
from fenics_rods.forms.axial import (
    Cells,
    Quadrature,
    axial_energy_form,
    axial_variations,
    measures,
)
from fenics_rods.forms.pointwise import pointwise

Expr = ufl.core.expr.Expr


def energy_parts(
    line: Centreline,
    section: materials.TransverselyIsotropic,
    domain: ufl.AbstractDomain,
    quadrature: Quadrature,
) -> dict[str, ufl.Form]:
    """The axial, bending and (with a twist field) torsion parts of :func:`stored_energy`."""
    dx = ufl.Measure("dx", domain=domain, metadata={"quadrature_degree": quadrature.degree})
    jac = line.jacobian
    eps = kinematics.axial_strain(line.r_s)
    k2 = kinematics.curvature_squared(line.r_s, line.r_ss)
    parts = {"bending": materials.bending_energy(k2, section.EI) * jac * dx}
    if line.psi_s is not None:
        parts["torsion"] = materials.torsion_energy(line.psi_s, section.GJ) * jac * dx
    parts["axial"] = axial_energy_form(eps, section.EA, section.EI, line, domain, quadrature)
    return parts


def stored_energy(
    line: Centreline,
    section: materials.TransverselyIsotropic,
    domain: ufl.AbstractDomain,
    quadrature: Quadrature,
) -> ufl.Form:
    """int Ubar dS with Ubar = 1/2 EA eps^2 + 1/2 EI |K|^2 + 1/2 GJ tau^2 (eq-ti-energy),
    the axial part with the locking-free rule of :func:`fenics_rods.forms.axial.axial_energy_form`.
    """
    parts = list(energy_parts(line, section, domain, quadrature).values())
    total = parts[0]
    for part in parts[1:]:
        total = total + part
    return total


def internal_forms(
    line: FrameLine,
    vary: Callable[[Expr], Expr],
    section: materials.TransverselyIsotropic,
    domain: ufl.AbstractDomain,
    quadrature: Quadrature,
    increment: Callable[[Expr], Expr],
    cells: Cells = None,
) -> tuple[ufl.Form, ufl.Form, ufl.Form]:
    """The first and second variations of :func:`stored_energy`, by pointwise derivatives:
    (the residual of the bending and torsion energies, that of the axial energy, the Jacobian).

    The bending density is a function of (r', r'') at the point, the axial one of r', the
    torsion density (quadratic) of psi'; ``vary`` and ``increment`` take a UFL expression of
    the unknowns to its derivative along the test and the trial function. Same functional as
    :func:`stored_energy`, same quadrature rules (the reduced axial one included). ``line``
    may be in the frame coordinates (:func:`~fenics_rods.elements.frame_line`) on the
    ``cells`` where they hold: the densities are invariant under rigid rotations.
    """
    dx, _ = measures(domain, quadrature, cells)
    jac = line.jacobian
    z = ufl.as_vector([line.r_s[i] for i in range(3)] + [line.r_ss[i] for i in range(3)])

    def bending(zz: Expr) -> Expr:
        r_s = ufl.as_vector([zz[i] for i in range(3)])
        r_ss = ufl.as_vector([zz[3 + i] for i in range(3)])
        return materials.bending_energy(kinematics.curvature_squared(r_s, r_ss), section.EI)

    _, g_b, h_b = pointwise(bending, z)
    z_v, z_du = vary(z), increment(z)
    residual = ufl.dot(g_b, z_v) * jac * dx
    jacobian = ufl.dot(z_v, h_b * z_du) * jac * dx
    if line.psi_s is not None:
        residual += section.GJ * line.psi_s * vary(line.psi_s) * jac * dx
        jacobian += section.GJ * increment(line.psi_s) * vary(line.psi_s) * jac * dx

    axial, axial_jacobian = axial_variations(
        line, section.EA, section.EI, vary, increment, domain, quadrature, cells
    )
    return residual, axial, jacobian + axial_jacobian


def discrete_gradient(
    start: FrameLine,
    mid: FrameLine,
    vary: Callable[[Expr], Expr],
    increment: Callable[[Expr], Expr],
    section: materials.TransverselyIsotropic,
    domain: ufl.AbstractDomain,
    quadrature: Quadrature,
    cells: Cells = None,
) -> tuple[ufl.Form, ufl.Form]:
    """A symmetric discrete gradient of :func:`stored_energy` between two states, and its
    derivative in the midpoint unknowns: (residual, Jacobian) of the energy step's stored part.

    The bending density is EI/2 |K|^2 = EI/2 p/a^2 with a = r'.r' (quadratic) and p = X.X,
    X = r' x r'' (bilinear), the axial one EA/2 (sqrt(a) - 1)^2, the torsion one quadratic in
    tau = psi' (fenics_rods.forms.discrete_gradient). ``mid`` is the centreline of the midpoint
    state and ``vary`` its first variation (the derivative with respect to the midpoint
    unknowns), so that the form evaluated at v = u_1 - u_0 is exactly V(u_1) - V(u_0): the
    energy-conserving time step of Gonzalez's type. The torsion energy is quadratic, so its
    midpoint derivative is already exact.

    Why p and not (b, c) = (r''.r'', r'.r''), in which the density EI/2 (b/a - c^2/a^2) is a
    quotient of quadratic invariants: |K| is blind to the stretch of r' (r' -> (1 + w) r'
    leaves d = r'/|r'| alone), and b and c see it, r'' gaining w' r', a term of order w/h;
    only their combination cancels it, exactly at one state and not between two. With a
    stretch e = (a_1 - a_0)/2 between the states, the discrete gradient in (a, b, c) gives the
    vertex slopes' stretch a stiffness -EI e/2 int w'^2 dS, which beside the axial EA int w^2
    dS makes the step's Jacobian singular once e > ~EA h^2/EI. Newton's first iterate has such
    a stretch, the second-order remainder of its linearised rotation (e ~ 1e-2 on the released
    cantilever of bench_dynamics, EA L^2/EI = 1e4, dt = T1/20, against e ~ 2e-4 between the
    converged states): measured there at 1024 elements, the Jacobian at that iterate had a
    smallest singular value of 1e-10 (2e-2 at the start), a null vector of the slopes' axial
    components over 24 vertices, and the next iterate was 1e16 off, in 5 to 6 of 20 steps; at
    4096 elements from the second step on, at every step cut. X = r' x (r'' + w' r') does not
    see w' r', so in (a, p) the stretch's stiffness is of order EI |K|^2 e instead of EI e/h^2.

    The end state is u_1 = 2 u_m - u_0 (``mid`` is the centreline of u_m, ``start`` of u_0).
    As in :func:`internal_forms`, the form is written pointwise: its integrand is
    G(z_m; z_0) . z[v] with z = (r', r'') affine in the unknowns, and its Jacobian
    z[v] . dG/dz_m z[du] is taken by ``ufl.diff`` in the six numbers z_m. The same functional
    as differentiating the form through the Hermite interpolation (which made the Jacobian's
    kernel assemble 11 times slower than the residual's: 3.3 against 0.29 ms at 256 elements).
    ``start`` and ``mid`` may be in the frame coordinates on the ``cells`` where they
    hold, as in :func:`internal_forms`.
    """
    dx, dx2 = measures(domain, quadrature, cells)
    jac = mid.jacobian
    EI, EA = section.EI, section.EA

    def bending(k: int, args: list[Expr], new: Expr) -> Expr:
        # W = EI/2 p/a^2: divided differences in a and p in closed form
        a, p = args
        if k == 0:
            return -0.5 * EI * p * (a + new) / (a**2 * new**2)
        return 0.5 * EI / a**2

    def axial(k: int, args: list[Expr], new: Expr) -> Expr:
        # W = EA/2 (sqrt(a) - 1)^2: [W(a1) - W(a0)]/(a1 - a0) = EA/2 (1 - 2/(sqrt a0 + sqrt a1))
        return 0.5 * EA * (1 - 2 / (ufl.sqrt(args[0]) + ufl.sqrt(new)))

    def split(z: Expr) -> tuple[Expr, Expr]:
        return ufl.as_vector([z[i] for i in range(3)]), ufl.as_vector([z[3 + i] for i in range(3)])

    z0 = ufl.as_vector([start.r_s[i] for i in range(3)] + [start.r_ss[i] for i in range(3)])
    z = ufl.as_vector([mid.r_s[i] for i in range(3)] + [mid.r_ss[i] for i in range(3)])
    zm = ufl.variable(z)
    a0, x0 = kinematics.bending_invariants(*split(z0))
    a1, x1 = kinematics.bending_invariants(*split(2 * zm - z0))
    a_m, x_m = kinematics.bending_invariants(*split(zm))
    # the invariants' discrete gradients, exact on the increment (module docstring of
    # fenics_rods.forms.discrete_gradient): the midpoint derivative of the quadratic a, and
    # (X0 + X1).DX(u_mid) of p = X.X
    da, dp = ufl.diff(a_m, zm), ufl.dot(x0 + x1, ufl.diff(x_m, zm))
    q_a, q_p = dg.symmetric_quotients(bending, [a0, ufl.dot(x0, x0)], [a1, ufl.dot(x1, x1)])
    (q_axial,) = dg.symmetric_quotients(axial, [a0], [a1])
    g_bend, g_axial = q_a * da + q_p * dp, q_axial * da
    h_bend, h_axial = ufl.diff(g_bend, zm), ufl.diff(g_axial, zm)
    z_v, z_du = vary(z), increment(z)
    form = ufl.dot(g_bend, z_v) * jac * dx
    tangent = ufl.dot(z_v, h_bend * z_du) * jac * dx
    if mid.psi_s is not None:
        # the torsion energy is quadratic: its midpoint derivative is exact
        form = form + section.GJ * mid.psi_s * vary(mid.psi_s) * jac * dx
        tangent = tangent + section.GJ * increment(mid.psi_s) * vary(mid.psi_s) * jac * dx
    axial_work = ufl.dot(g_axial, z_v) * jac
    axial_tangent = ufl.dot(z_v, h_axial * z_du) * jac
    if quadrature.axial == "full":
        return form + axial_work * dx, tangent + axial_tangent * dx
    h = mid.cell_length
    beta = ufl.min_value(1.0, quadrature.stabilisation * section.EI / (section.EA * h**2))
    form = form + beta * axial_work * dx + (1 - beta) * axial_work * dx2
    tangent = tangent + beta * axial_tangent * dx + (1 - beta) * axial_tangent * dx2
    return form, tangent
