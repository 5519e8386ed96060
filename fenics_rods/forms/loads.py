"""Virtual work of external loads on the centreline and the twist (pure UFL)."""

from __future__ import annotations

import ufl

from fenics_rods import kinematics

Expr = ufl.core.expr.Expr


def force_work(force: Expr, dr: Expr) -> Expr:
    """F . delta r: point force, distributed force or weight rho A g (dead loads)."""
    return ufl.dot(force, dr)


def centrifugal_force(rho_a: Expr, omega: Expr, arm: Expr) -> Expr:
    """-rho A omega x (omega x (r - c)) = rho A [|omega|^2 (r - c) - (omega.(r - c)) omega]:
    the force per reference length on a rod at rest in a frame spinning at omega about c
    (r - c = ``arm``), the gradient of the potential -rho A |omega x (r - c)|^2 / 2."""
    return rho_a * (ufl.dot(omega, omega) * arm - ufl.dot(omega, arm) * omega)


def torque_work(torque: Expr, dpsi: Expr) -> Expr:
    """T delta psi: the tangent moment conjugate to the twist psi (eq-ti-v)."""
    return torque * dpsi


def bending_moment_work(moment: Expr, r_s: Expr, dr_s: Expr) -> Expr:
    """M . (d x delta d), the virtual work of a dead moment on the end director.

    A virtual rotation delta theta moves the director by delta d = delta theta x d; its part
    normal to d is d x delta d. Written as virtual work, not as a potential in d(L), the load
    distinguishes end rotations of 0, 2 pi and 4 pi, so a rod can roll up through full turns.
    The tangential part (M . d) is zero in the planar scenes the four-field principle accepts.
    """
    d = kinematics.director(r_s)
    dd = (dr_s - ufl.dot(d, dr_s) * d) / kinematics.stretch(r_s)
    return ufl.dot(moment, ufl.cross(d, dd))
