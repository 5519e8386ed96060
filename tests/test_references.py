"""Checks of the independent reference solutions against literature values and exact identities."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from fenics_rods.references import (
    ElasticaSolution,
    axial_pull_tip,
    elastica_inextensible,
    end_torque_twist,
    extensible_elastica,
    helix_under_end_moment,
    rollup_centreline,
    rollup_tip,
)

# Inextensible cantilever elastica under a dead transverse tip load (Bisshopp & Drucker 1945;
# Mattiasson 1981): alpha = P L^2/EI -> (u_tip/L, v_tip/L, theta_tip [rad]).
LITERATURE = {
    1.0: (0.0564332362833769, 0.301720773799814, 0.461351949711879),
    2.0: (0.160641720825167, 0.493457480396712, 0.781749831556543),
    5.0: (0.387628360724430, 0.713791523611913, 1.21536811761168),
    10.0: (0.554995597753751, 0.810609024880296, 1.43028553880386),
}
TOL = 1e-11


def _tip(sol: ElasticaSolution) -> np.ndarray:
    return np.array([sol.u_tip, sol.v_tip, sol.theta_tip])


@pytest.mark.parametrize("alpha", sorted(LITERATURE))
def test_closed_form_matches_literature(alpha: float) -> None:
    """Elliptic-integral elastica reproduces the Bisshopp-Drucker/Mattiasson table."""
    got = np.array(elastica_inextensible(alpha))
    np.testing.assert_allclose(got, LITERATURE[alpha], rtol=0.0, atol=TOL)


@pytest.mark.parametrize("alpha", sorted(LITERATURE))
def test_shooting_inextensible_matches_literature(alpha: float) -> None:
    """Shooting with an inextensible rod reproduces the literature table."""
    sol = extensible_elastica(alpha, math.inf)
    np.testing.assert_allclose(_tip(sol), LITERATURE[alpha], rtol=0.0, atol=TOL)
    assert sol.residual < 1e-12
    assert sol.x_tip == pytest.approx(1.0 - LITERATURE[alpha][0], abs=TOL)
    assert sol.y_tip == pytest.approx(LITERATURE[alpha][1], abs=TOL)


def test_closed_form_small_load_is_linear_beam_theory() -> None:
    """Small loads: Euler-Bernoulli v/L = alpha/3, theta = alpha/2, shortening u/L = alpha^2/15."""
    alpha = 1e-3
    u, v, theta = elastica_inextensible(alpha)
    assert v == pytest.approx(alpha / 3.0, rel=1e-5)
    assert u == pytest.approx(alpha**2 / 15.0, rel=1e-5)
    assert theta == pytest.approx(alpha / 2.0, rel=1e-5)
    assert elastica_inextensible(0.0) == (0.0, 0.0, 0.0)


@pytest.mark.parametrize("alpha", [0.01, 0.5, 20.0])
def test_shooting_agrees_with_closed_form_off_table(alpha: float) -> None:
    """Shooting and elliptic integrals agree away from the tabulated loads."""
    sol = extensible_elastica(alpha, math.inf)
    np.testing.assert_allclose(_tip(sol), elastica_inextensible(alpha), rtol=0.0, atol=TOL)


def test_fundamental_branch_for_large_load() -> None:
    """At alpha = 20 the stable branch is picked: theta' > 0 on [0, L), theta_L < pi/2."""
    sol = extensible_elastica(20.0, math.inf)
    assert np.all(sol.kappa[:-1] > 0.0)
    assert np.all(np.diff(sol.theta) > 0.0)
    assert 0.0 < sol.theta_tip < math.pi / 2


def test_negative_load_is_mirror_image() -> None:
    """A negative load mirrors the solution about e1."""
    pos = extensible_elastica(5.0, 1e3)
    neg = extensible_elastica(-5.0, 1e3)
    assert neg.x_tip == pytest.approx(pos.x_tip, abs=1e-14)
    assert neg.y_tip == pytest.approx(-pos.y_tip, abs=1e-14)
    assert neg.theta_tip == pytest.approx(-pos.theta_tip, abs=1e-14)
    s = np.linspace(0.0, 1.0, 7)
    np.testing.assert_allclose(neg.position(s), pos.position(s) * [1.0, -1.0], atol=1e-14)
    u, v, th = elastica_inextensible(-5.0)
    np.testing.assert_allclose((u, -v, -th), LITERATURE[5.0], atol=TOL)


@pytest.mark.parametrize("alpha", [1.0, 10.0])
def test_extensible_differs_by_order_inverse_slenderness(alpha: float) -> None:
    """Slenderness 1e8 changes the tip by O(1/slenderness)."""
    diff = np.abs(_tip(extensible_elastica(alpha, 1e8)) - LITERATURE[alpha]).max()
    assert 1e-10 < diff < 1e-6


def test_extensible_converges_linearly_in_inverse_slenderness() -> None:
    """The extensible tip tends to the inextensible one like c/slenderness."""
    alpha = 5.0
    ref = np.array(elastica_inextensible(alpha))
    slender = np.array([1e6, 1e8, 1e10])
    diffs = np.array([_tip(extensible_elastica(alpha, lam)) - ref for lam in slender])
    # diff = c / slenderness + O(1/slenderness^2): the scaled differences agree.
    scaled = diffs * slender[:, None]
    np.testing.assert_allclose(scaled, np.broadcast_to(scaled[0], scaled.shape), rtol=1e-4)
    norms = np.abs(diffs).max(axis=1)
    assert np.all(norms[1:] < norms[:-1])
    np.testing.assert_allclose(norms[:-1] / norms[1:], 100.0, rtol=1e-3)


def test_extensible_stretch_and_first_integral() -> None:
    """|r'| = 1 + eps along s, the first integral is conserved, dense output is consistent."""
    alpha, slender, length, ei = 5.0, 50.0, 2.0, 3.0
    sol = extensible_elastica(alpha, slender, length=length, EI=ei)
    p = alpha * ei / length**2
    ea = slender * ei / length**2
    eps = p * np.sin(sol.theta) / ea
    assert eps.max() > 0.05  # the rod is stretched noticeably: the check below means something
    # |r'| = 1 + eps, r' by a fourth-order central difference of the dense output.
    h = 1e-3
    s = sol.s[(sol.s > 3 * h) & (sol.s < length - 3 * h)]
    keep = np.isin(sol.s, s)
    d = (
        -sol.position(s + 2 * h) + 8 * sol.position(s + h) - 8 * sol.position(s - h)
    ) + sol.position(s - 2 * h)
    d /= 12 * h
    np.testing.assert_allclose(np.sum(d**2, axis=1), (1.0 + eps[keep]) ** 2, rtol=0, atol=1e-9)
    # EI theta'^2/2 + P sin(theta) + P^2 sin^2(theta)/(2 EA) is constant along s.
    first = ei * sol.kappa**2 / 2 + p * np.sin(sol.theta) + p**2 * np.sin(sol.theta) ** 2 / (2 * ea)
    assert np.ptp(first) < 1e-11 * p
    assert sol.kappa[-1] == pytest.approx(0.0, abs=1e-12)
    # Dense output reproduces the grid and the tip.
    np.testing.assert_allclose(sol.position(sol.s), np.column_stack([sol.x, sol.y]), atol=1e-15)
    np.testing.assert_allclose(sol.position(length)[0], [sol.x_tip, sol.y_tip], atol=1e-15)


@pytest.mark.parametrize("turns", [1, 2])
def test_rollup_closes(turns: int) -> None:
    """An end moment 2 pi n EI/L rolls the rod into n closed circles."""
    length, ei = 2.0, 3.0
    moment = 2 * math.pi * turns * ei / length
    x, y, theta = rollup_tip(moment, length, ei)
    assert abs(x) < 1e-14
    assert abs(y) < 1e-14
    assert theta == pytest.approx(2 * math.pi * turns, rel=1e-15)
    s = np.linspace(0.0, length, 50)
    r = rollup_centreline(moment, length, ei, s)
    radius = ei / moment
    np.testing.assert_allclose(np.hypot(r[:, 0], r[:, 1] - radius), radius, rtol=1e-14)
    np.testing.assert_allclose(r[:, 2], 0.0)
    np.testing.assert_allclose(r[-1], 0.0, atol=1e-14)


def test_rollup_small_moment_limit() -> None:
    """The t -> 0 limit and the series/trigonometric switch of the roll-up."""
    assert rollup_tip(0.0, 2.0, 1.0) == (2.0, 0.0, 0.0)
    x, y, theta = rollup_tip(1e-9, 2.0, 1.0)
    assert x == pytest.approx(2.0, rel=1e-15)
    assert y == pytest.approx(2.0 * 2e-9 / 2, rel=1e-12)  # L t/2 for t = 2e-9
    assert theta == pytest.approx(2e-9, rel=1e-15)
    # Series branch (|t| < 1e-3) and trigonometric branch agree across the switch.
    a = np.array(rollup_tip(0.999e-3, 1.0, 1.0))
    b = np.array(rollup_tip(1.001e-3, 1.0, 1.0))
    assert np.abs(a - b).max() < 3e-6
    r = rollup_centreline(0.0, 1.0, 1.0, np.array([0.0, 0.5, 1.0]))
    np.testing.assert_allclose(r, [[0, 0, 0], [0.5, 0, 0], [1, 0, 0]])


def test_axial_and_torsion() -> None:
    """Axial pull and end torque formulas."""
    assert axial_pull_tip(2.0, 3.0, 4.0) == pytest.approx(4.5)
    assert end_torque_twist(2.0, 3.0, 4.0) == pytest.approx(1.5)


def _harsch() -> tuple[np.ndarray, float, float, float]:
    r0, height, coils = 10.0, 50.0, 2
    c = height / (2 * math.pi * r0 * coils)
    length = math.sqrt(1 + c**2) * r0 * 2 * math.pi * coils
    k = 1.0 / (r0 * (1 + c**2))
    return k * np.array([c, 0.0, 1.0]), length, c, r0


def test_helix_harsch_tip() -> None:
    """Harsch helix (R0 = 10, h = 50, 2 coils): tip and radius."""
    moment, length, c, r0 = _harsch()
    s = np.linspace(0.0, length, 401)
    r, twist = helix_under_end_moment(moment, np.array([1.0, 0.0, 0.0]), 1.0, 1.0, s)
    np.testing.assert_allclose(r[-1], [18.4848923784809, 0.0, 46.4576016789069], atol=1e-9)
    assert np.linalg.norm(r[-1]) == pytest.approx(50.0, abs=1e-9)
    np.testing.assert_allclose(r[0], 0.0)
    assert twist == pytest.approx(c / (r0 * (1 + c**2)), rel=1e-14)
    # Every point lies at distance R0 from the axis through the origin along M.
    axis = moment / np.linalg.norm(moment)
    radial = r - np.outer(r @ axis, axis)
    centre = np.cross(axis, np.array([1.0, 0.0, 0.0]) - axis[0] * axis) * r0 * math.sqrt(1 + c**2)
    np.testing.assert_allclose(np.linalg.norm(radial - centre, axis=1), r0, rtol=1e-12)


def test_helix_matches_integrated_director() -> None:
    """The helix formula matches a numerical integration of d3' = (M/EI) x d3."""
    moment = np.array([0.3, -0.7, 0.5])
    d0 = np.array([0.2, 0.9, -0.4])
    d0 /= np.linalg.norm(d0)
    ei, gj, length = 1.7, 0.9, 6.0
    s = np.linspace(0.0, length, 31)

    def rhs(_s: float, q: np.ndarray) -> np.ndarray:
        return np.concatenate([q[3:], np.cross(moment / ei, q[3:])])

    ivp = solve_ivp(
        rhs, (0, length), np.r_[0, 0, 0, d0], t_eval=s, method="DOP853", rtol=1e-13, atol=1e-14
    )
    r, twist = helix_under_end_moment(moment, d0, ei, gj, s)
    np.testing.assert_allclose(r, ivp.y[:3].T, atol=1e-11)
    assert twist == pytest.approx(moment @ d0 / gj, rel=1e-15)
    r0, twist0 = helix_under_end_moment(np.zeros(3), d0, ei, gj, s)
    np.testing.assert_allclose(r0, np.outer(s, d0))
    assert twist0 == 0.0
