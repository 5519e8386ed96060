"""Checks of the straight-beam frequency references against literature values and the BVP."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm

from fenics_rods.references import (
    axial_clamped_free,
    euler_bernoulli_clamped_free_beta,
    pinned_pinned_beam_column,
    rayleigh_clamped_free,
    rayleigh_clamped_free_matrix,
    rayleigh_pinned_pinned,
    torsional_clamped_free,
)

# Clamped-free Rayleigh beam, Omega_k = omega_k L^2 sqrt(rho A/EI), by slenderness L/r_g.
BENCHMARKS = {
    20.0: (3.49574815927, 21.1906897363, 56.4862559302, 103.823753341),
    100.0: (3.51519844340, 21.9988593928, 61.4601268506, 120.047181187),
    1000.0: (3.51600709770, 22.0341344225, 61.6948299881, 120.893278421),
    math.inf: (3.51601526850, 22.0344915647, 61.6972144135, 120.901916052),
}
EB_BETA = (1.875104068711961, 4.694091132974175, 7.854757438237613, 10.99554073487547)

# Dimensional beam used for the independent boundary-condition check.
LENGTH, YOUNG, AREA, DENSITY = 2.5, 2.1, 0.3, 1.7


@pytest.mark.parametrize("slenderness", sorted(BENCHMARKS))
def test_rayleigh_clamped_free_matches_literature(slenderness: float) -> None:
    """The first four roots reproduce the 12-digit table to 1e-10 relative."""
    got = rayleigh_clamped_free(slenderness, 4)
    ref = np.array(BENCHMARKS[slenderness])
    assert got.shape == (4,)
    np.testing.assert_allclose(got, ref, rtol=1e-10, atol=0.0)


def test_euler_bernoulli_beta() -> None:
    """Roots of 1 + cos x cosh x = 0 to 1e-12; their squares are the slenderness-inf row."""
    beta = euler_bernoulli_clamped_free_beta(4)
    np.testing.assert_allclose(beta, EB_BETA, rtol=1e-12, atol=0.0)
    assert np.max(np.abs(1.0 + np.cos(beta) * np.cosh(beta))) < 1e-10
    np.testing.assert_allclose(beta**2, BENCHMARKS[math.inf], rtol=1e-10, atol=0.0)
    np.testing.assert_allclose(
        rayleigh_clamped_free(math.inf, 12), euler_bernoulli_clamped_free_beta(12) ** 2, rtol=1e-13
    )
    # Asymptotics beta_k -> (2k - 1) pi/2.
    k = 30
    assert euler_bernoulli_clamped_free_beta(k)[-1] == pytest.approx((2 * k - 1) * math.pi / 2)


def test_rayleigh_tends_to_euler_bernoulli() -> None:
    """Rotary inertia lowers every frequency; the gap closes like 1/s^2 as s -> inf."""
    n = 6
    eb = euler_bernoulli_clamped_free_beta(n) ** 2
    slenderness = np.array([5.0, 20.0, 100.0, 1e3, 1e4, 1e5])
    omegas = np.array([rayleigh_clamped_free(s, n) for s in slenderness])
    assert np.all(np.diff(omegas, axis=0) > 0.0)  # increasing with slenderness
    assert np.all(omegas < eb)
    gap = (eb - omegas) / eb
    scaled = gap * slenderness[:, None] ** 2
    # For s >> k: gap * s^2 tends to a constant per mode.
    np.testing.assert_allclose(scaled[-1], scaled[-2], rtol=1e-3)
    np.testing.assert_allclose(rayleigh_clamped_free(1e7, n), eb, rtol=1e-11)


def _basis_derivative(kind: str, lam: float, m: int, x: float) -> float:
    """m-th x-derivative of one basis function of the Rayleigh mode, written generically."""
    if kind == "exp":  # exp(lam (x - x0)) with x0 = 0 (lam < 0) or L (lam > 0)
        x0 = LENGTH if lam > 0.0 else 0.0
        return lam**m * math.exp(lam * (x - x0))
    phase = m * math.pi / 2.0
    if kind == "cos":
        return lam**m * math.cos(lam * x + phase)
    return lam**m * math.sin(lam * x + phase)


def _boundary_terms(slenderness: float, omega_nd: float) -> np.ndarray:
    """Dimensional boundary functionals applied to each basis function, shape (4, 4).

    Rows: W(0), W'(0), EI W''(L), EI W'''(L) + rho I omega^2 W'(L); the wavenumbers solve
    EI k^4 + rho I omega^2 k^2 - rho A omega^2 = 0 for this test's own beam.
    """
    if math.isfinite(slenderness):
        inertia = AREA * (LENGTH / slenderness) ** 2
        ei, rho_i = YOUNG * inertia, DENSITY * inertia
    else:  # Euler-Bernoulli: any EI, no rotary inertia
        ei, rho_i = YOUNG * AREA * (LENGTH / 50.0) ** 2, 0.0
    rho_a = DENSITY * AREA
    omega = omega_nd / LENGTH**2 * math.sqrt(ei / rho_a)
    # Quadratic in k^2: ei q^2 + b q - c = 0.
    b, c = rho_i * omega**2, rho_a * omega**2
    disc = math.sqrt(b * b + 4.0 * ei * c)
    q_pos = 2.0 * c / (b + disc)
    q_neg = -(b + disc) / (2.0 * ei)
    for q in (q_pos, q_neg):
        assert abs(ei * q * q + b * q - c) < 1e-14 * (ei * q * q + abs(b * q) + c)
    a, bb = math.sqrt(q_pos), math.sqrt(-q_neg)
    basis = [("exp", a), ("exp", -a), ("cos", bb), ("sin", bb)]

    def d(m: int, x: float) -> list[float]:
        return [_basis_derivative(kind, lam, m, x) for kind, lam in basis]

    shear = [
        ei * t3 + rho_i * omega**2 * t1 for t3, t1 in zip(d(3, LENGTH), d(1, LENGTH), strict=True)
    ]
    rows = [d(0, 0.0), d(1, 0.0), [ei * t for t in d(2, LENGTH)], shear]
    return np.array(rows)


def _bc_residuals(slenderness: float, omega_nd: float) -> np.ndarray:
    """Relative residual of each boundary condition for the numerical null vector."""
    m = _boundary_terms(slenderness, omega_nd)
    scale = np.abs(m).max(axis=0)
    _, _, vt = np.linalg.svd(m / scale)
    v = vt[-1] / scale
    terms = m * v
    return np.abs(terms.sum(axis=1)) / np.abs(terms).sum(axis=1)


@pytest.mark.parametrize("slenderness", [3.0, 20.0, 100.0, 1000.0, math.inf])
def test_rayleigh_root_satisfies_boundary_conditions(slenderness: float) -> None:
    """Null vector at each computed root satisfies all four BCs; midpoints do not."""
    omegas = rayleigh_clamped_free(slenderness, 6)
    for om in omegas:
        assert np.max(_bc_residuals(slenderness, om)) < 1e-9
        sv = np.linalg.svd(rayleigh_clamped_free_matrix(slenderness, om), compute_uv=False)
        assert sv[-1] / sv[0] < 1e-12
    for om in 0.5 * (omegas[1:] + omegas[:-1]):
        assert np.max(_bc_residuals(slenderness, om)) > 1e-3


def _shooting_determinant(slenderness: float, omega: float) -> float:
    """Free-end determinant from the exact fundamental matrix of W'''' + g W'' - Omega^2 W = 0.

    Nondimensional, g = Omega^2/s^2; starts from W(0) = W'(0) = 0 and needs no wavenumbers.
    """
    g = omega**2 / slenderness**2
    a = np.zeros((4, 4))
    a[0, 1] = a[1, 2] = a[2, 3] = 1.0
    a[3, 0], a[3, 2] = omega**2, -g
    cols = expm(a)[:, 2:]  # unit W''(0), W'''(0)
    r = np.array([cols[2], cols[3] + g * cols[1]])
    r /= np.abs(r).max(axis=1, keepdims=True)
    return float(np.linalg.det(r) / (np.linalg.norm(r[:, 0]) * np.linalg.norm(r[:, 1])))


@pytest.mark.parametrize("slenderness", sorted(BENCHMARKS))
def test_rayleigh_root_brackets_shooting_determinant(slenderness: float) -> None:
    """The basis-free shooting determinant changes sign within Omega (1 +- 1e-9)."""
    for om in rayleigh_clamped_free(slenderness, 4):
        lo = _shooting_determinant(slenderness, om * (1.0 - 1e-9))
        hi = _shooting_determinant(slenderness, om * (1.0 + 1e-9))
        assert lo * hi < 0.0


def test_rayleigh_many_modes_and_low_slenderness() -> None:
    """Roots are distinct and increasing, also for stubby beams and many modes."""
    for s in (0.5, 2.0, 50.0):
        om = rayleigh_clamped_free(s, 40)
        assert np.all(np.diff(om) > 0.0)
        # Every root, not only the first ones, is a genuine eigenvalue.
        assert np.max([np.max(_bc_residuals(s, w)) for w in om[::7]]) < 1e-9


def test_invalid_arguments() -> None:
    with pytest.raises(ValueError):
        rayleigh_clamped_free(0.0, 3)
    with pytest.raises(ValueError):
        rayleigh_clamped_free(20.0, 0)
    with pytest.raises(ValueError):
        euler_bernoulli_clamped_free_beta(1.5)  # type: ignore[arg-type]


def test_axial_and_torsional_clamped_free() -> None:
    """omega_k = (2k - 1) pi/(2L) c, c the wave speed; quarter-wave mode shapes."""
    L, EA, rhoA, GJ, i_par = 1.7, 3.0e4, 2.5, 900.0, 0.04
    k = np.arange(1, 6)
    np.testing.assert_allclose(
        axial_clamped_free(5, L, EA, rhoA), (2 * k - 1) * np.pi / (2 * L) * np.sqrt(EA / rhoA)
    )
    om = torsional_clamped_free(5, L, GJ, i_par)
    np.testing.assert_allclose(om, (2 * k - 1) * np.pi / (2 * L) * np.sqrt(GJ / i_par))
    # sin(omega x / c) has zero slope at x = L.
    c = math.sqrt(GJ / i_par)
    np.testing.assert_allclose(np.cos(om * L / c), 0.0, atol=1e-14)


def test_pinned_pinned_beam_column() -> None:
    """omega_k^2 = omega_k0^2 (1 - P/P_k); NaN once mode k has buckled."""
    L, EI, rhoA = 3.0, 12.0, 0.8
    k = np.arange(1, 5)
    om0 = (k * np.pi / L) ** 2 * math.sqrt(EI / rhoA)
    np.testing.assert_allclose(pinned_pinned_beam_column(4, L, EI, rhoA, 0.0), om0, rtol=1e-15)
    p_euler = np.pi**2 * EI / L**2
    for p in (-2.0 * p_euler, 0.3 * p_euler):
        got = pinned_pinned_beam_column(4, L, EI, rhoA, p)
        # Direct substitution of w = sin(k pi x/L) into rho A w_tt + P w_xx + EI w_xxxx = 0.
        kl = k * np.pi / L
        np.testing.assert_allclose(rhoA * got**2, EI * kl**4 - p * kl**2, rtol=1e-13)
    buckled = pinned_pinned_beam_column(4, L, EI, rhoA, 2.0 * p_euler)
    assert math.isnan(buckled[0])
    assert np.all(np.isfinite(buckled[1:]))
    assert pinned_pinned_beam_column(1, L, EI, rhoA, p_euler)[0] == pytest.approx(0.0, abs=1e-6)


def test_rayleigh_pinned_pinned() -> None:
    """sin(k pi xi) solves W'''' + (Omega/s)^2 W'' - Omega^2 W = 0; EB limit (k pi)^2."""
    kp = np.arange(1, 6) * np.pi
    np.testing.assert_allclose(rayleigh_pinned_pinned(math.inf, 5), kp**2, rtol=1e-15)
    for s in (3.0, 20.0, 1e3):
        om = rayleigh_pinned_pinned(s, 5)
        np.testing.assert_allclose(kp**4 - (om / s) ** 2 * kp**2, om**2, rtol=1e-13)
    assert np.all(rayleigh_pinned_pinned(20.0, 5) < kp**2)
