"""Cross-section data: closed forms, the rectangle torsion series and its limits."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fenics_rods import sections


def test_circle_closed_forms():
    p = sections.circle(0.5)
    assert p.A == pytest.approx(math.pi * 0.25, rel=1e-15)
    assert p.I1 == pytest.approx(math.pi * 0.0625 / 4, rel=1e-15)
    assert p.I2 == pytest.approx(p.I1, rel=1e-15)
    assert p.J == pytest.approx(math.pi * 0.0625 / 2, rel=1e-15)
    assert p.Ip == pytest.approx(p.J, rel=1e-15)
    assert p.picture_radius == 0.5


def test_annulus_closed_forms_and_solid_limit():
    p = sections.annulus(2.0, 1.0)
    assert p.A == pytest.approx(3 * math.pi, rel=1e-15)
    assert p.I1 == pytest.approx(15 * math.pi / 4, rel=1e-15)
    assert p.I2 == pytest.approx(15 * math.pi / 4, rel=1e-15)
    assert p.J == pytest.approx(15 * math.pi / 2, rel=1e-15)
    assert p.picture_radius == 2.0
    assert sections.annulus(0.3, 0.0) == sections.circle(0.3)


@pytest.mark.parametrize("t", [1e-2, 1e-3, 1e-4])
def test_annulus_thin_wall_limit(t):
    r = 0.7  # mean radius
    p = sections.annulus(r + t / 2, r - t / 2)
    # J = 2 pi r^3 t (1 + (t / 2r)^2): the relative error of the limit is O((t / r)^2).
    assert p.J == pytest.approx(2 * math.pi * r**3 * t, rel=(t / r) ** 2)
    assert p.A == pytest.approx(2 * math.pi * r * t, rel=1e-12)


@pytest.mark.parametrize("outer, inner", [(1.0, 1.0), (1.0, 2.0), (1.0, -0.1)])
def test_annulus_rejects_bad_radii(outer, inner):
    with pytest.raises(ValueError):
        sections.annulus(outer, inner)


def test_rectangle_closed_forms():
    p = sections.rectangle(0.2, 0.6)  # width along axis 1, height along axis 2
    assert p.A == pytest.approx(0.12, rel=1e-15)
    assert p.I1 == pytest.approx(0.2 * 0.6**3 / 12, rel=1e-15)  # stiff about axis 1 (tall)
    assert p.I2 == pytest.approx(0.6 * 0.2**3 / 12, rel=1e-15)
    assert p.I1 > p.I2
    assert p.picture_radius == pytest.approx(0.3)
    # b/a = 3: Timoshenko & Goodier's table, J = 0.263 a^3 b.
    assert p.J / (0.2**3 * 0.6) == pytest.approx(0.263, abs=6e-4)


def test_rectangle_square_torsion_constant():
    a = 0.3
    assert sections.rectangle(a, a).J / a**4 == pytest.approx(0.1405770, abs=5e-8)
    assert sections.rectangle_torsion_constant(1.0, 1.0) == pytest.approx(0.14057701495515, 1e-12)


@pytest.mark.parametrize(
    "ratio, k1",
    # Timoshenko & Goodier, Theory of Elasticity, section 109, table: J = k1 a^3 b.
    [(1.0, 0.141), (1.5, 0.196), (2.0, 0.229), (2.5, 0.249), (3.0, 0.263), (4.0, 0.281)]
    + [(5.0, 0.291), (10.0, 0.312)],
)
def test_rectangle_torsion_table(ratio, k1):
    a = 0.05
    assert sections.rectangle_torsion_constant(a, ratio * a) / (a**4 * ratio) == pytest.approx(
        k1, abs=6e-4
    )


@pytest.mark.parametrize("ratio", [1e2, 1e4, 1e8])
def test_rectangle_thin_strip_limit(ratio):
    a = 0.01
    b = ratio * a
    J = sections.rectangle(b, a).J
    # J = a^3 b / 3 (1 - c a / b) up to exponentially small terms, c = (192/pi^5)(31/32)zeta(5).
    c = (1 - 3 * J / (a**3 * b)) * ratio
    assert c == pytest.approx(0.630, abs=5e-4)
    assert c == pytest.approx(0.6302488762838, rel=1e-12 * ratio)
    assert J == pytest.approx(a**3 * b / 3, rel=0.64 / ratio)


def test_rectangle_series_matches_brute_force_sum():
    for w, h in [(1.0, 1.0), (0.3, 0.1), (1.0, 1.7)]:
        a, b = min(w, h), max(w, h)
        n = np.arange(1, 400001, 2, dtype=float)
        s = np.sum(np.tanh(n * np.pi * b / (2 * a)) / n**5)
        brute = a**3 * b / 3 * (1 - 192 / np.pi**5 * a / b * s)
        assert sections.rectangle_torsion_constant(w, h) == pytest.approx(brute, rel=1e-14)


def test_rectangle_swap_sides():
    p, q = sections.rectangle(0.3, 0.7), sections.rectangle(0.7, 0.3)
    assert (p.I1, p.I2) == pytest.approx((q.I2, q.I1), rel=1e-15)
    assert p.J == q.J
    assert p.A == q.A
    assert p.I1 == pytest.approx(0.3 * 0.7**3 / 12, rel=1e-15)


def test_ellipse_closed_forms():
    p = sections.ellipse(2.0, 0.5)  # a along axis 1, b along axis 2
    assert p.A == pytest.approx(math.pi, rel=1e-15)
    assert p.I1 == pytest.approx(math.pi * 2.0 * 0.125 / 4, rel=1e-15)
    assert p.I2 == pytest.approx(math.pi * 8.0 * 0.5 / 4, rel=1e-15)
    assert p.J == pytest.approx(math.pi * 8.0 * 0.125 / 4.25, rel=1e-15)
    assert p.I2 > p.I1  # wide along axis 1: stiff about axis 2
    assert p.picture_radius == 2.0
    q = sections.ellipse(0.5, 2.0)
    assert (p.I1, p.I2, p.J) == pytest.approx((q.I2, q.I1, q.J), rel=1e-15)


def test_ellipse_reduces_to_circle():
    p, c = sections.ellipse(0.4, 0.4), sections.circle(0.4)
    for name in ("A", "I1", "I2", "J", "Ip", "picture_radius"):
        assert getattr(p, name) == pytest.approx(getattr(c, name), rel=1e-15), name


def test_stiffness_and_mass():
    p = sections.rectangle(0.02, 0.05)
    E, G, rho = 210e9, 80e9, 7850.0
    EA, EI1, EI2, GJ = sections.stiffness(p, E, G)
    assert (EA, EI1, EI2, GJ) == pytest.approx((E * p.A, E * p.I1, E * p.I2, G * p.J), 1e-15)
    m = sections.mass(p, rho)
    assert tuple(m) == pytest.approx((rho * p.A, rho * p.I1, rho * p.I2, rho * (p.I1 + p.I2)))
    assert m.polar_inertia == pytest.approx(m.rotary_inertia_1 + m.rotary_inertia_2, rel=1e-15)
    assert sections.stiffness(p, E, G).GJ == GJ
    assert m.mass_per_length == rho * p.A


@pytest.mark.parametrize(
    "make",
    [lambda: sections.circle(0.0), lambda: sections.rectangle(1.0, -1.0)]
    + [lambda: sections.ellipse(float("nan"), 1.0), lambda: sections.circle(float("inf"))]
    + [lambda: sections.mass(sections.circle(1.0), 0.0)]
    + [lambda: sections.stiffness(sections.circle(1.0), 1.0, -1.0)],
)
def test_rejects_non_positive_input(make):
    with pytest.raises(ValueError):
        make()
