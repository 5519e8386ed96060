"""The joint (mixed) principle for general rods, statics (Section 6, eq-mix-v, eq-mixed-action).

Fields: the centreline r (cubic Hermite, as in the four-field principle) and the section
rotation Lambda = [e1, e2, e3]. Strains (eq-mix-strains, eq-mix-strains2): eps = r'.d - 1,
K = Lambda^T kappa with kappa = d x d', and the twist tau = Omega.E3.

Parametrisation of Lambda: e3 = d = r'/|r'| by construction, so Kirchhoff's constraint
(Lambda^T r') x E3 = 0 of eq-mixed-action holds strongly (its multiplier eta is not a field;
the reaction it carries is the shear force mu d/|r'| x d' of eq-mix-el-proof9). The section
frame is known at the vertices -- the nodal axis E = a projected normal to d, a the nodal
carrier -- and between them it is the paper's split rotation (eq-general-rotation)

    Lambda(S) = exp[phi(S) d^] Lambda_nd[d_0, d(S)] Lambda_0,

in a cell from its local vertex 0: Lambda_nd the smallest ("no-drill") rotation from d_0 to
d(S) (eq-no-drill), and phi the drill angle, a cubic Hermite in the cell with phi(0) = 0,
phi(1) = alpha -- the angle about d_1 from the transported axis to the nodal axis E_1 -- and
slopes that make the twist rate tau = tau_nd + phi' equal the nodal twist rate k at both
vertices. tau_nd = -(d_0 x d).d'/(1 + d_0.d) is the twist of the transported frame. So
psi' = Omega.E3, the second constraint of eq-mixed-action, holds by construction too (psi is
eliminated: psi(S) - psi(0) = int_0^S tau; its multiplier mu is the twisting moment m.d,
eq-mix-el-cons). Why this choice:

- the twist of a cell is tied to its nodal frames: int_cell tau dS = int tau_nd dS + alpha
  exactly, and e1 is a unit vector normal to d everywhere (no projection inside a cell), so a
  cell cannot hide twist between its quadrature points (an interpolated, projected carrier
  did: it nearly lined up with the tangent inside a cell, tau peaked between the Gauss points,
  and Newton found spurious low-energy states);
- no singularity for rotations of any size: Lambda is a total function of the current nodal
  values, defined unless a cell's tangent turns by pi (d = -d_0) or its section by pi relative
  to its neighbour (alpha = +-pi): both are unresolved states the model's state check refuses;
- objective: a rigid rotation Q of (r, a) maps every interpolant to Q times itself, so the
  strains are unchanged exactly (test_mixed); path independent: the equations depend on the
  nodal values only, not on a load history.

Gauge. The nodal carrier a has two freedoms the frame does not see (its length and its part
along d). They are fixed by the gauge energy c [(a.d)^2/2 + (|a|^2 - 1)^2/8] at each vertex,
not by multipliers: the stored energy does not change along the gauge directions, so at any
stationary point the gauge energy is stationary along them too, which holds only at a.d = 0,
|a| = 1 where it vanishes with its gradient. The solution is therefore exactly that of the
principle for any c > 0, the Jacobian is symmetric and, at a stable state, positive definite
(no saddle point: the inertia of the tangent counts only physical instabilities), and 10
unknowns per vertex suffice (r, r', a, k).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import ufl

from fenics_rods import kinematics
from fenics_rods.elements import FrameLine, FrameNodes, hermite

Expr = ufl.core.expr.Expr


@dataclass(frozen=True)
class Section:
    """Stiffnesses of a general section: EA, EI1 (about e1), EI2 (about e2), GJ."""

    EA: Expr | float
    EI1: Expr | float
    EI2: Expr | float
    GJ: Expr | float


@dataclass(frozen=True)
class Frame:
    """The interpolated section frame at a point of a cell.

    Attributes:
        e1, e2: the section axes (e3 = d).
        d: the director r'/|r'|.
        tau: the twist rate Omega.E3 = e1'.e2.
        alpha: the cell's relative drill angle between its nodal frames (constant per cell).
    """

    e1: Expr
    e2: Expr
    d: Expr
    tau: Expr
    alpha: Expr


@dataclass(frozen=True)
class Strains:
    """eps, K1 = kappa.e1, K2 = kappa.e2 and the twist tau at a point of the rod."""

    eps: Expr
    K1: Expr
    K2: Expr
    tau: Expr


def nodal_axis(d: Expr, a: Expr) -> Expr:
    """E = p/|p|, p = a - (a.d) d: the section axis the carrier a stands for."""
    p = a - ufl.dot(a, d) * d
    return p / ufl.sqrt(ufl.dot(p, p))


def _no_drill(d0: Expr, d: Expr, v: Expr) -> Expr:
    """Lambda_nd[d0, d] v for v normal to d0 (eq-no-drill): v - (d.v)/(1 + d0.d) (d0 + d)."""
    return v - (ufl.dot(d, v) / (1 + ufl.dot(d0, d))) * (d0 + d)


def _no_drill_twist(d0: Expr, r_s: Expr, r_ss: Expr) -> Expr:
    """Twist rate of the frame transported by Lambda_nd[d0, d(S)]: -(d0 x d).d'/(1 + d0.d),
    with (d0 x d).d' = (d0 x d).r''/|r'| (the part of d' along d drops out)."""
    d = kinematics.director(r_s)
    return -ufl.dot(ufl.cross(d0, d), r_ss) / (kinematics.stretch(r_s) * (1 + ufl.dot(d0, d)))


@dataclass(frozen=True)
class Arguments:
    """The pointwise quantities the section frame and the strains depend on, all linear in
    the nodal unknowns: r', r'' at the point; r' at the cell's local vertices 0 and 1 and the
    cell's r'' at vertex 1; the carrier a and the twist rate k at both vertices."""

    r_s: Expr
    r_ss: Expr
    s0: Expr
    s1: Expr
    r_ss_end: Expr
    a0: Expr
    a1: Expr
    k0: Expr
    k1: Expr

    @staticmethod
    def of(line: FrameLine, nodes: FrameNodes) -> Arguments:
        return Arguments(
            line.r_s, line.r_ss, *line.r_s_ends, line.r_ss_end, *nodes.a_ends, *nodes.k_ends
        )

    def vector(self) -> Expr:
        """The 23 components as one UFL vector (for pointwise derivatives)."""
        parts = [self.r_s, self.r_ss, self.s0, self.s1, self.r_ss_end, self.a0, self.a1]
        return ufl.as_vector([p[i] for p in parts for i in range(3)] + [self.k0, self.k1])

    @staticmethod
    def unpack(z: Expr) -> Arguments:
        """The inverse of :meth:`vector` (z may be a ufl.variable)."""
        vecs = [ufl.as_vector([z[3 * k + i] for i in range(3)]) for k in range(7)]
        return Arguments(*vecs, z[21], z[22])


@dataclass(frozen=True)
class CellFrame:
    """What the frame inside a cell takes from its vertices: d_0 and E_0 at local vertex 0,
    the relative drill angle alpha and the end slope phi'(1) = k_1 - tau_nd(1) of the drill
    angle, and the twist rate k_0 at vertex 0 (all constant in the cell)."""

    d0: Expr
    e0: Expr
    alpha: Expr
    k0: Expr
    slope_1: Expr


#: a closed rod's seam: the angles (theta_0, theta_1) by which the nodal axes at a cell's
#: local vertices 0 and 1 are turned about their tangents (0 but at the seam's far side)
Seam = tuple[Expr, Expr]


def _turned(e: Expr, d: Expr, angle: Expr) -> Expr:
    """e turned about d by ``angle`` (e normal to d): cos e + sin d x e."""
    return ufl.cos(angle) * e + ufl.sin(angle) * ufl.cross(d, e)


def cell_frame(args: Arguments, seam: Seam | None = None) -> CellFrame:
    """The cell constants of the frame from the nodal unknowns (module docstring).

    ``seam``: a closed rod twisted through its seam by Phi (Michell's ring): the cell whose
    vertex sits at S = L on the far side of the seam sees that vertex's nodal axis turned by
    Phi about the tangent (the frame at S = L is the frame at S = 0 turned by the total
    twist). Turning the axis before the drill angle is measured keeps alpha the cell's own
    small relative turn, whatever Phi (no branch cut of atan2 crossed as Phi grows), and the
    arguments z stay linear in the unknowns (the turn is inside the pointwise density)."""
    d0, d1 = kinematics.director(args.s0), kinematics.director(args.s1)
    e_0 = nodal_axis(d0, args.a0)
    e_1 = nodal_axis(d1, args.a1)
    if seam is not None:
        e_0, e_1 = _turned(e_0, d0, seam[0]), _turned(e_1, d1, seam[1])
    at_1 = _no_drill(d0, d1, e_0)
    alpha = ufl.atan2(ufl.dot(ufl.cross(at_1, e_1), d1), ufl.dot(at_1, e_1))
    slope_1 = args.k1 - _no_drill_twist(d0, args.s1, args.r_ss_end)
    return CellFrame(d0, e_0, alpha, args.k0, slope_1)


def point_frame(r_s: Expr, r_ss: Expr, cell: CellFrame, xi: Expr, h: Expr) -> Frame:
    """The frame at a point of the cell: Lambda = exp[phi d^] Lambda_nd[d_0, d] Lambda_0
    (eq-general-rotation) with the cubic drill angle phi(0) = 0, phi(1) = alpha, phi'(0) = k_0,
    phi'(1) = slope_1 (d/dS)."""
    d = kinematics.director(r_s)
    transported = _no_drill(cell.d0, d, cell.e0)
    normal = ufl.cross(d, transported)
    (_, h10, h01, h11), (_, d10, d01, d11), _ = hermite(xi)
    phi = h01 * cell.alpha + h * (h10 * cell.k0 + h11 * cell.slope_1)
    phi_s = d01 * cell.alpha / h + d10 * cell.k0 + d11 * cell.slope_1
    c, s = ufl.cos(phi), ufl.sin(phi)
    return Frame(
        e1=c * transported + s * normal,
        e2=c * normal - s * transported,
        d=d,
        tau=_no_drill_twist(cell.d0, r_s, r_ss) + phi_s,
        alpha=cell.alpha,
    )


def section_frame(args: Arguments, xi: Expr, h: Expr, seam: Seam | None = None) -> Frame:
    """The section frame inside a cell from its two nodal frames (module docstring); ``xi``
    the reference coordinate in the cell, ``h`` its signed arc length (``seam``: as
    :func:`cell_frame`)."""
    return point_frame(args.r_s, args.r_ss, cell_frame(args, seam), xi, h)


def strains(args: Arguments, frame: Frame) -> Strains:
    """eps = |r'| - 1, K1 = kappa.e1, K2 = kappa.e2 with kappa = r' x r''/|r'|^2, and tau."""
    return strains_at(args.r_s, args.r_ss, frame)


def strains_at(r_s: Expr, r_ss: Expr, frame: Frame) -> Strains:
    """:func:`strains` from r', r'' and the frame at the point."""
    kappa = ufl.cross(r_s, r_ss) / ufl.dot(r_s, r_s)
    return Strains(
        eps=kinematics.axial_strain(r_s),
        K1=ufl.dot(kappa, frame.e1),
        K2=ufl.dot(kappa, frame.e2),
        tau=frame.tau,
    )


def nodal_frame(r_s_nodal: Expr, a_nodal: Expr) -> tuple[Expr, Expr, Expr]:
    """(e1, e2, d) from the nodal slope and carrier (exact at vertices)."""
    d = kinematics.director(r_s_nodal)
    e1 = nodal_axis(d, a_nodal)
    return e1, ufl.cross(d, e1), d


def bending_torsion_energy(strain: Strains, reference: Strains | None, section: Section) -> Expr:
    """1/2 EI1 (K1 - K1_0)^2 + 1/2 EI2 (K2 - K2_0)^2 + 1/2 GJ (tau - tau_0)^2 (eq-mix-v).

    The reference strains are those of the discretised stress-free shape (None: straight and
    untwisted), so that the reference is exactly an equilibrium of the discrete problem.
    """
    k1, k2, tau = strain.K1, strain.K2, strain.tau
    if reference is not None:
        k1, k2, tau = k1 - reference.K1, k2 - reference.K2, tau - reference.tau
    return 0.5 * section.EI1 * k1**2 + 0.5 * section.EI2 * k2**2 + 0.5 * section.GJ * tau**2


def gauge_energy(r_s_nodal: Expr, a_nodal: Expr) -> Expr:
    """(a.d)^2/2 + (|a|^2 - 1)^2/8 of the nodal carrier (module docstring: it vanishes with
    its gradient exactly where a = e1, and only there along the gauge directions)."""
    d = kinematics.director(r_s_nodal)
    return 0.5 * ufl.dot(a_nodal, d) ** 2 + 0.125 * (ufl.dot(a_nodal, a_nodal) - 1) ** 2


def _relative(strain: Strains, reference: Strains | None) -> tuple[Expr, Expr, Expr]:
    if reference is None:
        return strain.K1, strain.K2, strain.tau
    return strain.K1 - reference.K1, strain.K2 - reference.K2, strain.tau - reference.tau


def contact_moment(
    strain: Strains, reference: Strains | None, section: Section, frame: Frame
) -> Expr:
    """m = EI1 (K1 - K1_0) e1 + EI2 (K2 - K2_0) e2 + mu d, mu = GJ (tau - tau_0) the twisting
    moment (the multiplier of psi' = Omega.E3, eq-mix-el-cons)."""
    k1, k2, tau = _relative(strain, reference)
    return section.EI1 * k1 * frame.e1 + section.EI2 * k2 * frame.e2 + section.GJ * tau * frame.d


def multipliers(
    strain: Strains, reference: Strains | None, section: Section, r_s: Expr
) -> dict[str, Expr]:
    """mu and eta of eq-mixed-action, eliminated here (the director triad satisfies both
    constraints by construction), recovered from the stationarity conditions:

    mu = GJ (tau - tau_0) = m.d, the twisting moment (eq-mix-el-cons with no distributed
    twisting load), and eta = mu (-K2, K1)/|r'| in the section basis, from
    (Lambda eta) x d = mu d x d'/|r'| (eq-mix-el-proof9) with d' = -K1 e2 + K2 e1. The output
    vector "eta" is (eta_1, eta_2, 0); Lambda eta x d is the multiplier part of the shear
    force. Neither is the shear force itself (eq-mix-el-proof3). With a psi-conjugate
    distributed torque t, eq-mix-el-cons gives mu' = (dU/dtau)' + t instead: the output is
    then the elastic twisting moment GJ (tau - tau_0), not the paper's mu.
    """
    _, _, tau = _relative(strain, reference)
    mu = section.GJ * tau
    stretch = kinematics.stretch(r_s)
    return {
        "mu": mu,
        "eta": ufl.as_vector([-mu * strain.K2 / stretch, mu * strain.K1 / stretch, 0]),
    }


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
