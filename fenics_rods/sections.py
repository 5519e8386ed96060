"""Cross-section geometry, stiffnesses and mass data of rods (pure NumPy/SciPy).

Conventions. The section lies in the plane of the principal axes 1 and 2 of the material frame
(e1, e2, e3 = tangent); y1 and y2 are the section coordinates along e1 and e2, measured from
the centroid. The second moments are

    I1 = int y2^2 dA    (bending about axis 1: the curvature K1, stiffness E I1),
    I2 = int y1^2 dA    (bending about axis 2: the curvature K2, stiffness E I2),

so that a rectangle whose height (along axis 2) is large is stiff in bending about axis 1.
Ip = I1 + I2 is the polar moment and J the Saint-Venant torsion constant (J = Ip only for
circles and annuli). The rotary inertias per unit length are rho I1, rho I2 (about the
bending axes) and rho Ip (about the tangent).

References:
    S. P. Timoshenko, J. N. Goodier, Theory of Elasticity, 3rd ed., McGraw-Hill, 1970,
    sections 106 (ellipse) and 109 (rectangle).
    W. C. Young, R. G. Budynas, Roark's Formulas for Stress and Strain, 7th ed., McGraw-Hill,
    2002, table 10.7 (torsion constants) and table A.1 (section properties).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

#: Riemann's zeta(5) (Apery-like constant, to double precision; scipy.special.zeta(5) gives
#: the same double, whose import alone took 0.37 s of every run's start-up)
ZETA_5 = 1.0369277551433699


__all__ = [
    "MassProperties",
    "SectionProperties",
    "Stiffnesses",
    "annulus",
    "circle",
    "ellipse",
    "mass",
    "rectangle",
    "rectangle_torsion_constant",
    "stiffness",
]


@dataclass(frozen=True)
class SectionProperties:
    """Geometric data of a cross-section (see the module docstring for the axes).

    Attributes:
        A: area.
        I1: second moment int y2^2 dA, for bending about principal axis 1.
        I2: second moment int y1^2 dA, for bending about principal axis 2.
        J: Saint-Venant torsion constant (GJ is the torsional stiffness).
        picture_radius: radius-like half extent for rendering (the radius of a circle, half
            the larger side of a rectangle, the larger semi-axis of an ellipse); not used in
            the mechanics.
    """

    A: float
    I1: float
    I2: float
    J: float
    picture_radius: float

    @property
    def Ip(self) -> float:
        """Polar moment Ip = I1 + I2 = int (y1^2 + y2^2) dA."""
        return self.I1 + self.I2


class Stiffnesses(NamedTuple):
    """Section stiffnesses: axial EA, bending E I1 and E I2, torsional GJ."""

    EA: float
    EI1: float
    EI2: float
    GJ: float


class MassProperties(NamedTuple):
    """Mass per unit length and the rotary inertias per unit length of a section.

    mass_per_length = rho A; rotary_inertia_1 = rho I1 and rotary_inertia_2 = rho I2 (about the
    bending axes 1 and 2); polar_inertia = rho Ip (about the tangent).
    """

    mass_per_length: float
    rotary_inertia_1: float
    rotary_inertia_2: float
    polar_inertia: float


def _positive(name: str, value: float) -> float:
    value = float(value)
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    return value


def circle(radius: float) -> SectionProperties:
    """Solid circle of radius r.

    A = pi r^2, I1 = I2 = pi r^4 / 4, J = Ip = pi r^4 / 2 (Roark, table A.1 and table 10.7).

    Args:
        radius: r > 0.
    """
    r = _positive("radius", radius)
    i = math.pi * r**4 / 4.0
    return SectionProperties(A=math.pi * r**2, I1=i, I2=i, J=2.0 * i, picture_radius=r)


def annulus(outer_radius: float, inner_radius: float) -> SectionProperties:
    """Hollow circle (tube) with radii r_o > r_i >= 0.

    A = pi (r_o^2 - r_i^2), I1 = I2 = pi (r_o^4 - r_i^4) / 4, J = Ip = pi (r_o^4 - r_i^4) / 2
    (Roark, table A.1 and table 10.7). For a thin wall of mean radius r and thickness t,
    J -> 2 pi r^3 t.

    Args:
        outer_radius: r_o > 0.
        inner_radius: 0 <= r_i < r_o (r_i = 0 gives the solid circle).
    """
    ro = _positive("outer_radius", outer_radius)
    ri = float(inner_radius)
    if not (math.isfinite(ri) and 0.0 <= ri < ro):
        raise ValueError(f"inner_radius must satisfy 0 <= inner < outer = {ro!r}, got {ri!r}")
    i = math.pi * (ro**4 - ri**4) / 4.0
    return SectionProperties(
        A=math.pi * (ro - ri) * (ro + ri), I1=i, I2=i, J=2.0 * i, picture_radius=ro
    )


def rectangle_torsion_constant(width: float, height: float) -> float:
    """Saint-Venant torsion constant of a solid rectangle, by the exact series.

    With a = min(width, height) and b = max(width, height) (Timoshenko & Goodier, section 109),

        J = (1/3) a^3 b [1 - (192 / pi^5) (a / b) sum_{n = 1, 3, 5, ...} tanh(n pi b / (2a)) / n^5].

    The sum is evaluated as sum_{n odd} 1/n^5 - sum_{n odd} (1 - tanh(n pi b/(2a))) / n^5, the
    first sum being (1 - 2^-5) zeta(5) and the second converging like exp(-n pi b / a), so it is
    summed to machine precision in a few terms (any aspect ratio). Limits: the square gives
    J = 0.1405770 a^4, the thin strip (b/a -> inf) J = (a^3 b / 3)(1 - 0.630249 a / b).

    Args:
        width: side along principal axis 1 (> 0).
        height: side along principal axis 2 (> 0).
    """
    w = _positive("width", width)
    h = _positive("height", height)
    a, b = min(w, h), max(w, h)
    ratio = b / a
    odd_sum = (1.0 - 2.0**-5) * ZETA_5
    correction = 0.0
    n = 1
    while True:
        x = n * math.pi * ratio  # 2 * (n pi b / (2a))
        term = 2.0 * math.exp(-x) / (1.0 + math.exp(-x)) / n**5  # (1 - tanh(x/2)) / n^5
        correction += term
        if term <= 1e-18 * odd_sum:
            break
        n += 2
    series = odd_sum - correction
    return a**3 * b / 3.0 * (1.0 - 192.0 / math.pi**5 / ratio * series)


def rectangle(width: float, height: float) -> SectionProperties:
    """Solid rectangle, width along principal axis 1 and height along principal axis 2.

    A = w h, I1 = int y2^2 dA = w h^3 / 12 (bending about axis 1, stiff when the height is
    large), I2 = int y1^2 dA = h w^3 / 12, and J by the exact Saint-Venant series of
    :func:`rectangle_torsion_constant` (Timoshenko & Goodier, section 109; Roark, table 10.7).
    Swapping width and height swaps I1 and I2 and leaves A and J unchanged.

    Args:
        width: side w > 0 along axis 1.
        height: side h > 0 along axis 2.
    """
    w = _positive("width", width)
    h = _positive("height", height)
    return SectionProperties(
        A=w * h,
        I1=w * h**3 / 12.0,
        I2=h * w**3 / 12.0,
        J=rectangle_torsion_constant(w, h),
        picture_radius=max(w, h) / 2.0,
    )


def ellipse(semi_axis_1: float, semi_axis_2: float) -> SectionProperties:
    """Solid ellipse with semi-axis a along principal axis 1 and b along principal axis 2.

    A = pi a b, I1 = int y2^2 dA = pi a b^3 / 4, I2 = int y1^2 dA = pi a^3 b / 4 and
    J = pi a^3 b^3 / (a^2 + b^2) (Timoshenko & Goodier, section 106; Roark, table 10.7).
    a = b = r gives the circle.

    Args:
        semi_axis_1: a > 0, along axis 1.
        semi_axis_2: b > 0, along axis 2.
    """
    a = _positive("semi_axis_1", semi_axis_1)
    b = _positive("semi_axis_2", semi_axis_2)
    return SectionProperties(
        A=math.pi * a * b,
        I1=math.pi * a * b**3 / 4.0,
        I2=math.pi * a**3 * b / 4.0,
        J=math.pi * a**3 * b**3 / (a**2 + b**2),
        picture_radius=max(a, b),
    )


def stiffness(props: SectionProperties, E: float, G: float) -> Stiffnesses:
    """Section stiffnesses of a homogeneous isotropic material.

    EA = E A, EI1 = E I1, EI2 = E I2, GJ = G J (for an isotropic material G = E / (2 (1 + nu))).

    Args:
        props: the section.
        E: Young's modulus (> 0).
        G: shear modulus (> 0).

    Returns:
        (EA, EI1, EI2, GJ) as a named tuple.
    """
    E = _positive("E", E)
    G = _positive("G", G)
    return Stiffnesses(EA=E * props.A, EI1=E * props.I1, EI2=E * props.I2, GJ=G * props.J)


def mass(props: SectionProperties, density: float) -> MassProperties:
    """Mass per unit length and rotary inertias per unit length of a homogeneous section.

    rho A (translational), rho I1 and rho I2 (rotation about the bending axes 1 and 2) and
    rho Ip = rho (I1 + I2) (rotation about the tangent): the diagonal of the convected inertia
    I_rho = rho (I1 E1 x E1 + I2 E2 x E2 + Ip E3 x E3) of the section.

    Args:
        props: the section.
        density: mass density rho (> 0).

    Returns:
        (rho A, rho I1, rho I2, rho Ip) as a named tuple (mass_per_length, rotary_inertia_1,
        rotary_inertia_2, polar_inertia).
    """
    rho = _positive("density", density)
    return MassProperties(
        mass_per_length=rho * props.A,
        rotary_inertia_1=rho * props.I1,
        rotary_inertia_2=rho * props.I2,
        polar_inertia=rho * props.Ip,
    )
