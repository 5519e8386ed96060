"""The joint (mixed) principle for general rods, statics (Section 6, eq-mix-v, eq-mixed-action).

Fields: the centreline r (cubic Hermite, as in the four-field principle) and the section
rotation Lambda = [e1, e2, e3]. Strains (eq-mix-strains, eq-mix-strains2): eps = r'.d - 1,
K = Lambda^T kappa with kappa = d x d', and the twist tau.

Parametrisation of Lambda: a director triad with e3 = d = r'/|r'| by construction, so that
Kirchhoff's constraint (Lambda^T r') x E3 = 0 of eq-mixed-action holds strongly (its multiplier
eta is not a field; the reaction it carries is the shear force mu d/|r'| x d' of
eq-mix-el-proof9). The first section
axis is carried by a cubic Hermite vector field a(S),

    e1 = p/|p|,  p = a - (a.d) d,   e2 = d x e1,

and the twist is the third convected curvature of this frame, tau = Omega.E3 = e1'.e2, so the
second constraint of eq-mixed-action, psi' = Omega.E3, also holds by construction (psi is
eliminated: psi(S) - psi(0) = int_0^S tau; its multiplier mu equals the twisting moment m.d,
eq-mix-el-cons). Why this choice:

- no singularity for rotations of any size: Lambda is a total (not incremental) function of the
  current nodal values; e1 is undefined only where a is parallel to d, and a is kept normal to d
  and of unit length at the vertices (the gauge conditions below), so that would take a turn of
  the section by ~180 degrees within one cell;
- objective: a rigid rotation Q of (r, a) maps every interpolant to Q times itself, so the
  strains are unchanged exactly (test_mixed);
- path independent: the equations depend on the nodal values only, not on a load history.

Cost: 16 unknowns per vertex (r, r', a, a' and 4 multipliers) against 8 for the four-field
principle. The nodal values of a have two gauge freedoms per vertex (its length and its part
along d) and its slopes two more; they are fixed by four conditions per vertex, imposed with
multipliers lam by a vertex quadrature rule (exactly at the vertices):

    a.d = 0,  (|a|^2 - 1)/2 = 0,  (a.d)' = 0,  a'.a = 0.

The first two make e1 = a at a vertex; the last two make a' = e1' there up to its component
along e2, the twist rate, which is the one slope unknown left. Between vertices the frame is
the projected interpolant.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import ufl

from fenics_rods import kinematics
from fenics_rods.elements import Centreline, FrameCarrier

Expr = ufl.core.expr.Expr


@dataclass(frozen=True)
class Section:
    """Stiffnesses of a general section: EA, EI1 (about e1), EI2 (about e2), GJ."""

    EA: Expr | float
    EI1: Expr | float
    EI2: Expr | float
    GJ: Expr | float


@dataclass(frozen=True)
class Strains:
    """eps, K1 = kappa.e1, K2 = kappa.e2 and the twist tau at a point of the rod."""

    eps: Expr
    K1: Expr
    K2: Expr
    tau: Expr


def strains(line: Centreline, carrier: FrameCarrier) -> Strains:
    """eps, K1, K2, tau (eq-mix-strains) as rational functions of r', r'', a, a'.

    With A = |r'|^2, kappa = d x d' = r' x r''/A and p = a - (a.d) d (|p|^2 = |a|^2 -
    (a.r')^2/A; kappa.p = kappa.a, d x p = d x a):

        K1 = (r' x r'').a / (A |p|),
        K2 = [A (r''.a) - (r'.a)(r'.r'')] / (A^(3/2) |p|),
        tau = e1'.e2 = [d.(a x a') + (a.d)(a.kappa)] / |p|^2.

    Written without the normalised vectors d, e1, e2, whose nested quotients made the
    Jacobian's generated C code 7 MB and its compilation take 5.5 minutes (measured).
    """
    r_s, r_ss = line.r_s, line.r_ss
    a, a_s = carrier.a, carrier.a_s
    big_a = ufl.dot(r_s, r_s)
    root = ufl.sqrt(big_a)
    ar = ufl.dot(a, r_s)
    p2 = ufl.dot(a, a) - ar**2 / big_a
    p = ufl.sqrt(p2)
    binormal = ufl.cross(r_s, r_ss)  # A kappa
    k1 = ufl.dot(binormal, a) / (big_a * p)
    k2 = (big_a * ufl.dot(r_ss, a) - ar * ufl.dot(r_s, r_ss)) / (big_a * root * p)
    tau = (ufl.dot(r_s, ufl.cross(a, a_s)) / root + ar * ufl.dot(a, binormal) / big_a / root) / p2
    return Strains(eps=root - 1, K1=k1, K2=k2, tau=tau)


def section_axes(d: Expr, a: Expr) -> tuple[Expr, Expr]:
    """e1 = p/|p| with p = a - (a.d) d, and e2 = d x e1."""
    p = a - ufl.dot(a, d) * d
    e1 = p / ufl.sqrt(ufl.dot(p, p))
    return e1, ufl.cross(d, e1)


def nodal_frame(r_s_nodal: Expr, a_nodal: Expr) -> tuple[Expr, Expr, Expr]:
    """(e1, e2, d) from the nodal slope and carrier (exact at vertices)."""
    d = kinematics.director(r_s_nodal)
    return (*section_axes(d, a_nodal), d)


def bending_torsion_energy(strain: Strains, reference: Strains | None, section: Section) -> Expr:
    """1/2 EI1 (K1 - K1_0)^2 + 1/2 EI2 (K2 - K2_0)^2 + 1/2 GJ (tau - tau_0)^2 (eq-mix-v).

    The reference strains are those of the discretised stress-free shape (None: straight and
    untwisted), so that the reference is exactly an equilibrium of the discrete problem.
    """
    k1, k2, tau = strain.K1, strain.K2, strain.tau
    if reference is not None:
        k1, k2, tau = k1 - reference.K1, k2 - reference.K2, tau - reference.tau
    return 0.5 * section.EI1 * k1**2 + 0.5 * section.EI2 * k2**2 + 0.5 * section.GJ * tau**2


def gauge_conditions(line: Centreline, carrier: FrameCarrier) -> Expr:
    """(a.r', (|a|^2 - 1)/2, (a.r')', a'.a): the four gauge conditions, imposed at the vertices.

    a.r' = 0 is a.d = 0; with it, (a.r')' = a'.r' + a.r'' = 0 is (a.d)' = 0, which makes a'
    carry e1''s part -K2 along d, as e1 = a does at a vertex (e1' = tau e2 - K2 d): with
    a'.d = 0 instead, the interpolated frame was only second-order accurate (measured: helix
    tip errors falling as h^2). r'' jumps at a vertex; the vertex rule then imposes the
    cell-length weighted mean of its two one-sided values. All four are polynomial.
    """
    a, a_s = carrier.a_nodal, carrier.a_s_nodal
    return ufl.as_vector(
        [
            ufl.dot(a, line.r_s),
            0.5 * (ufl.dot(a, a) - 1),
            ufl.dot(a_s, line.r_s) + ufl.dot(a, line.r_ss),
            ufl.dot(a_s, a),
        ]
    )


def spin(frame: tuple[Expr, Expr, Expr], vary: Callable[[Expr], Expr]) -> Expr:
    """The virtual rotation delta theta of an orthonormal frame: 1/2 sum_i e_i x delta e_i.

    (delta e_i = delta theta x e_i for a rotation; the formula inverts that exactly.)
    """
    return 0.5 * sum(ufl.cross(e, vary(e)) for e in frame)


def moment_work(
    moment: Expr, frame: tuple[Expr, Expr, Expr], vary: Callable[[Expr], Expr], follower: bool
) -> Expr:
    """M . delta theta: a dead moment (spatial M) or a follower one (M given in the section
    frame, M = M1 e1 + M2 e2 + M3 d). Virtual work, not a potential: a dead moment on SO(3) has
    none in general, and this form tells end rotations of 0, 2 pi and 4 pi apart.
    """
    if follower:
        moment = sum(moment[i] * frame[i] for i in range(3))
    return ufl.dot(moment, spin(frame, vary))
