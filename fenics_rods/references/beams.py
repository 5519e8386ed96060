r"""Closed forms and frequency-equation roots for the free vibration of straight beams.

Independent references (numpy/scipy only) for the modal tests:

* clamped-free Rayleigh beam (rotary inertia, no shear deformation), Euler-Bernoulli as the
  limit :math:`L/r_g \to \infty`;
* clamped-free axial and torsional bars;
* pinned-pinned Euler-Bernoulli beam-column under an axial force;
* pinned-pinned Rayleigh beam.

Nondimensional bending frequencies are :math:`\Omega = \omega L^2\sqrt{\rho A/EI}`, and the
slenderness is :math:`s = L/r_g` with :math:`r_g^2 = I/A`.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

__all__ = [
    "axial_clamped_free",
    "euler_bernoulli_clamped_free_beta",
    "pinned_pinned_beam_column",
    "rayleigh_clamped_free",
    "rayleigh_clamped_free_matrix",
    "rayleigh_pinned_pinned",
    "torsional_clamped_free",
]

_EPS = np.finfo(float).eps
# Grid step of the sign-change scan in beta L; consecutive roots are about pi apart.
_SCAN_STEP = math.pi / 64.0
# Relative smallest singular value above which a bracketed sign change is rejected as spurious.
_SINGULAR_TOL = 1e-8


def _check_n(n: int) -> int:
    """Return ``n`` as an ``int``, raising ``ValueError`` unless it is a positive integer."""
    if int(n) != n or n < 1:
        raise ValueError(f"n must be a positive integer, got {n!r}")
    return int(n)


def _check_slenderness(slenderness: float) -> float:
    """Return the slenderness as a float, raising ``ValueError`` unless it is positive."""
    s = float(slenderness)
    if not s > 0.0:
        raise ValueError(f"slenderness must be positive (math.inf for Euler-Bernoulli), got {s!r}")
    return s


def _rayleigh_parameters(
    slenderness: float, beta: np.ndarray | float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""Return :math:`(u, 1-u, \alpha)` for the wavenumber :math:`\beta` (all times :math:`L`).

    With :math:`t = \beta/s`: :math:`u = \alpha^2/\beta^2 = 1/(1+t^2)`,
    :math:`1 - u = t^2/(1+t^2)` and :math:`\alpha = \beta\sqrt u`; :math:`s = \infty` gives
    :math:`t = 0`, :math:`u = 1`, :math:`\alpha = \beta`.
    """
    beta = np.asarray(beta, dtype=float)
    t2 = (beta / slenderness) ** 2
    u = 1.0 / (1.0 + t2)
    return u, t2 * u, beta * np.sqrt(u)


def _rayleigh_characteristic(slenderness: float, beta: np.ndarray | float) -> np.ndarray:
    r"""Well-conditioned clamped-free Rayleigh frequency function of :math:`\beta L`.

    .. math::

        g(\beta) = 2u\,\operatorname{sech}\alpha + (1+u^2)\cos\beta
                   - (1-u)\sqrt u\,\tanh\alpha\,\sin\beta,

    which is :math:`\Delta/(\beta^4\cosh\alpha)` with :math:`\Delta` the determinant of the
    reduced boundary matrix (see :func:`rayleigh_clamped_free`). It is smooth and bounded
    (:math:`|g| \le 4`), so it has no poles and cannot overflow.
    """
    beta = np.asarray(beta, dtype=float)
    u, one_minus_u, alpha = _rayleigh_parameters(slenderness, beta)
    return (
        2.0 * u / np.cosh(alpha)
        + (1.0 + u * u) * np.cos(beta)
        - one_minus_u * np.sqrt(u) * np.tanh(alpha) * np.sin(beta)
    )


def _rayleigh_wavenumbers(slenderness: float, omega: float) -> tuple[float, float, float]:
    r"""Return :math:`(\alpha, \beta, \gamma)` (times :math:`L`) for :math:`\Omega`.

    The roots of :math:`\kappa^4 + \gamma\kappa^2 - \Omega^2 = 0`,
    :math:`\gamma = \Omega^2/s^2`, are :math:`\kappa^2 = \alpha^2` and
    :math:`\kappa^2 = -\beta^2` with

    .. math::

        \beta^2 = \tfrac12\bigl(\gamma + \sqrt{\gamma^2 + 4\Omega^2}\bigr), \qquad
        \alpha^2 = \Omega^2/\beta^2 \quad(\text{no cancellation}).
    """
    gamma = omega * omega / slenderness**2
    beta2 = 0.5 * (gamma + math.sqrt(gamma * gamma + 4.0 * omega * omega))
    alpha2 = omega * omega / beta2
    return math.sqrt(alpha2), math.sqrt(beta2), gamma


def rayleigh_clamped_free_matrix(slenderness: float, omega: float) -> np.ndarray:
    r"""Row-normalised clamped-free boundary matrix of the Rayleigh beam at :math:`\Omega`.

    The mode is written in the well-conditioned basis (:math:`\xi = x/L`, wavenumbers times
    :math:`L` from :math:`\kappa^4 + \gamma\kappa^2 - \Omega^2 = 0`,
    :math:`\gamma = \Omega^2/s^2 = \beta^2 - \alpha^2`)

    .. math::

        W(\xi) = P\,e^{\alpha(\xi - 1)} + Q\,e^{-\alpha\xi} + C\cos\beta\xi + D\sin\beta\xi,

    which spans the same space as :math:`\cosh, \sinh, \cos, \sin` but has no growing
    exponentials. The rows are :math:`W(0)`, :math:`W'(0)`, :math:`W''(1)` and
    :math:`W'''(1) + \gamma W'(1)` (using :math:`\alpha^3 + \gamma\alpha = \alpha\beta^2`,
    :math:`\beta^3 - \gamma\beta = \alpha^2\beta`), with :math:`e = e^{-\alpha}`,
    :math:`c = \cos\beta`, :math:`\sigma = \sin\beta`:

    .. math::

        M = \begin{pmatrix}
            e & 1 & 1 & 0 \\
            \alpha e & -\alpha & 0 & \beta \\
            \alpha^2 & \alpha^2 e & -\beta^2 c & -\beta^2 \sigma \\
            \alpha\beta^2 & -\alpha\beta^2 e & \alpha^2\beta\,\sigma & -\alpha^2\beta\,c
        \end{pmatrix},

    each row divided by its largest entry. :math:`\Omega` is an eigenfrequency exactly when
    :math:`M` is singular; its smallest singular value is then :math:`O(\varepsilon)`.

    Args:
        slenderness: :math:`s = L/r_g` (``math.inf`` for Euler-Bernoulli).
        omega: nondimensional angular frequency :math:`\Omega > 0`.

    Returns:
        The 4x4 matrix acting on :math:`(P, Q, C, D)`.
    """
    s = _check_slenderness(slenderness)
    a, b, _ = _rayleigh_wavenumbers(s, float(omega))
    e = math.exp(-a)
    c, sn = math.cos(b), math.sin(b)
    m = np.array(
        [
            [e, 1.0, 1.0, 0.0],
            [a * e, -a, 0.0, b],
            [a * a, a * a * e, -b * b * c, -b * b * sn],
            [a * b * b, -a * b * b * e, a * a * b * sn, -a * a * b * c],
        ]
    )
    return m / np.abs(m).max(axis=1, keepdims=True)


def rayleigh_clamped_free(slenderness: float, n: int) -> np.ndarray:
    r"""First ``n`` nondimensional angular frequencies of a clamped-free Rayleigh beam.

    The beam obeys :math:`\rho A\,w_{tt} - \rho I\,w_{xxtt} + EI\,w_{xxxx} = 0` with
    :math:`W(0) = W'(0) = 0`, :math:`EI\,W''(L) = 0` and the free-end shear condition
    :math:`EI\,W'''(L) + \rho I\omega^2 W'(L) = 0` (from the action; rotary inertia enters
    the shear force). With :math:`\xi = x/L`, :math:`\Omega = \omega L^2\sqrt{\rho A/EI}` and
    :math:`s = L/r_g`, :math:`W = e^{\kappa\xi}` gives

    .. math::

        \kappa^4 + \gamma\kappa^2 - \Omega^2 = 0, \qquad \gamma = \Omega^2/s^2,

    with roots :math:`\alpha^2 > 0` and :math:`-\beta^2 < 0`, so
    :math:`\alpha\beta = \Omega`, :math:`\beta^2 - \alpha^2 = \gamma`, and
    :math:`W = A\cosh\alpha\xi + B\sinh\alpha\xi + C\cos\beta\xi + D\sin\beta\xi`. The clamp
    gives :math:`C = -A`, :math:`D = -(\alpha/\beta)B`; the free end then gives a 2x2 system
    whose determinant (times :math:`\beta`) is

    .. math::

        \Delta = 2\alpha^2\beta^2 + (\alpha^4 + \beta^4)\cosh\alpha\cos\beta
                 - \alpha\beta(\beta^2 - \alpha^2)\sinh\alpha\sin\beta .

    It is parametrised by :math:`\beta`: :math:`u = \alpha^2/\beta^2 = 1/(1 + \beta^2/s^2)`,
    :math:`\alpha = \beta\sqrt u`, :math:`\Omega = \beta^2\sqrt u` (monotone in
    :math:`\beta`). Dividing by :math:`\beta^4\cosh\alpha > 0` gives the bounded, pole-free

    .. math::

        g(\beta) = 2u\,\operatorname{sech}\alpha + (1+u^2)\cos\beta
                   - (1-u)\sqrt u\,\tanh\alpha\,\sin\beta .

    For :math:`s = \infty` (:math:`u = 1`) this is :math:`2(\cos\beta + \operatorname{sech}
    \beta)`, i.e. :math:`1 + \cos\beta\cosh\beta = 0` and :math:`\Omega = \beta^2`. The roots
    are bracketed by sign changes on a grid of step :math:`\pi/64` in :math:`\beta`, refined
    with ``brentq`` (relative tolerance :math:`10^{-14}`), and each is checked to make the
    row-normalised boundary matrix :func:`rayleigh_clamped_free_matrix` singular (smallest
    singular value over largest below :math:`10^{-8}`); a failing bracket raises
    ``RuntimeError``.

    Args:
        slenderness: :math:`s = L/r_g`, :math:`r_g^2 = I/A` (``math.inf`` for
            Euler-Bernoulli).
        n: number of frequencies.

    Returns:
        :math:`\Omega_1 < \dots < \Omega_n`, shape ``(n,)``.
    """
    s = _check_slenderness(slenderness)
    n = _check_n(n)

    def g(beta: float) -> float:
        return float(_rayleigh_characteristic(s, beta))

    betas: list[float] = []
    lo = 0.0
    while len(betas) < n:
        hi = lo + (n - len(betas) + 2) * math.pi
        grid = np.arange(lo, hi + 0.5 * _SCAN_STEP, _SCAN_STEP)
        vals = _rayleigh_characteristic(s, grid)
        for i in range(grid.size - 1):
            if len(betas) == n:
                break
            if vals[i] == 0.0 and grid[i] > 0.0:
                betas.append(float(grid[i]))
            elif vals[i] * vals[i + 1] < 0.0:
                root = brentq(
                    g,
                    grid[i],
                    grid[i + 1],
                    xtol=1e-14 * grid[i + 1],
                    rtol=4.0 * _EPS,
                    maxiter=200,
                )
                betas.append(float(root))
        lo = float(grid[-1])  # the next scan re-examines this point

    beta = np.asarray(betas)
    u, _, _ = _rayleigh_parameters(s, beta)
    omegas = beta * beta * np.sqrt(u)
    for k, om in enumerate(omegas, start=1):
        sv = np.linalg.svd(rayleigh_clamped_free_matrix(s, float(om)), compute_uv=False)
        if sv[-1] > _SINGULAR_TOL * sv[0]:
            raise RuntimeError(
                f"spurious root {k} at Omega = {om!r}: boundary matrix is not singular "
                f"(sigma_min/sigma_max = {sv[-1] / sv[0]:.3e})"
            )
    return omegas


def euler_bernoulli_clamped_free_beta(n: int) -> np.ndarray:
    r"""First ``n`` roots :math:`\beta_k L` of :math:`1 + \cos x\cosh x = 0`.

    Solved as :math:`\cos x + \operatorname{sech} x = 0` (no overflow); root :math:`k` is the
    only one in :math:`((k-1)\pi, k\pi)`, where the function changes sign because
    :math:`0 < \operatorname{sech} x < 1` there. Clamped-free Euler-Bernoulli frequencies are
    :math:`\omega_k = (\beta_k L)^2\sqrt{EI/(\rho A L^4)}`.

    Args:
        n: number of roots.

    Returns:
        :math:`\beta_1 L = 1.8751\ldots`, :math:`4.6941\ldots`, ..., shape ``(n,)``.
    """
    n = _check_n(n)

    def f(x: float) -> float:
        return math.cos(x) + 1.0 / math.cosh(x)

    return np.array(
        [
            brentq(f, (k - 1) * math.pi, k * math.pi, xtol=1e-15, rtol=4.0 * _EPS, maxiter=200)
            for k in range(1, n + 1)
        ]
    )


def axial_clamped_free(n: int, L: float, EA: float, rhoA: float) -> np.ndarray:
    r"""First ``n`` angular frequencies of a clamped-free bar in axial vibration.

    :math:`\rho A\,u_{tt} = EA\,u_{xx}`, :math:`u(0) = 0`, :math:`u'(L) = 0`:

    .. math::

        \omega_k = \frac{(2k - 1)\pi}{2L}\sqrt{\frac{EA}{\rho A}}, \qquad k = 1, \dots, n.

    Args:
        n: number of frequencies.
        L: bar length.
        EA: axial stiffness.
        rhoA: mass per unit length.

    Returns:
        :math:`\omega_k` [rad/time], shape ``(n,)``.
    """
    n = _check_n(n)
    k = np.arange(1, n + 1, dtype=float)
    return (2.0 * k - 1.0) * math.pi / (2.0 * L) * math.sqrt(EA / rhoA)


def torsional_clamped_free(n: int, L: float, GJ: float, i_par: float) -> np.ndarray:
    r"""First ``n`` angular frequencies of a clamped-free shaft in torsional vibration.

    :math:`i\,\phi_{tt} = GJ\,\phi_{xx}` (:math:`i` the polar mass moment of inertia per unit
    length, :math:`\rho J` for a circular section), :math:`\phi(0) = 0`, :math:`\phi'(L) = 0`:

    .. math::

        \omega_k = \frac{(2k - 1)\pi}{2L}\sqrt{\frac{GJ}{i}}, \qquad k = 1, \dots, n.

    Args:
        n: number of frequencies.
        L: shaft length.
        GJ: torsional stiffness.
        i_par: rotational inertia per unit length about the axis.

    Returns:
        :math:`\omega_k` [rad/time], shape ``(n,)``.
    """
    n = _check_n(n)
    k = np.arange(1, n + 1, dtype=float)
    return (2.0 * k - 1.0) * math.pi / (2.0 * L) * math.sqrt(GJ / i_par)


def pinned_pinned_beam_column(n: int, L: float, EI: float, rhoA: float, P: float) -> np.ndarray:
    r"""First ``n`` bending frequencies of a pinned-pinned Euler-Bernoulli beam-column.

    :math:`\rho A\,w_{tt} + P\,w_{xx} + EI\,w_{xxxx} = 0` with :math:`P` the axial
    compressive force (tension negative) and :math:`w = w'' = 0` at both ends. The modes are
    :math:`\sin(k\pi x/L)` and

    .. math::

        \omega_k = \Bigl(\frac{k\pi}{L}\Bigr)^2\sqrt{\frac{EI}{\rho A}}
                   \sqrt{1 - \frac{P L^2}{EI\,k^2\pi^2}},

    i.e. :math:`\omega_k^2 = \omega_{k,0}^2\,(1 - P/P_k)` with the Euler loads
    :math:`P_k = k^2\pi^2 EI/L^2`.

    Args:
        n: number of frequencies.
        L: beam length.
        EI: bending stiffness.
        rhoA: mass per unit length.
        P: axial compressive force (negative in tension).

    Returns:
        :math:`\omega_k`, shape ``(n,)``; ``NaN`` where :math:`P > P_k` (that mode has
        buckled: the radicand is negative beyond :math:`8\varepsilon` of rounding), ``0`` at
        :math:`P = P_k`.
    """
    n = _check_n(n)
    k = np.arange(1, n + 1, dtype=float)
    kl = k * math.pi / L
    radicand = 1.0 - P / (EI * kl * kl)
    # Rounding at P = P_k exactly may leave a radicand of a few -eps: that mode is at 0.
    radicand = np.where(radicand >= -8.0 * _EPS, np.maximum(radicand, 0.0), np.nan)
    root = np.sqrt(radicand)
    return kl * kl * math.sqrt(EI / rhoA) * root


def rayleigh_pinned_pinned(slenderness: float, n: int) -> np.ndarray:
    r"""First ``n`` nondimensional frequencies of a pinned-pinned Rayleigh beam.

    With :math:`W = \sin(k\pi\xi)` in
    :math:`W'''' + (\Omega^2/s^2)\,W'' - \Omega^2 W = 0` (:math:`\Omega = \omega L^2
    \sqrt{\rho A/EI}`, :math:`s = L/r_g`):

    .. math::

        \Omega_k = \frac{(k\pi)^2}{\sqrt{1 + (k\pi/s)^2}},

    which is :math:`(k\pi)^2` for ``slenderness = math.inf`` (Euler-Bernoulli).

    Args:
        slenderness: :math:`s = L/r_g` (``math.inf`` for Euler-Bernoulli).
        n: number of frequencies.

    Returns:
        :math:`\Omega_k`, shape ``(n,)``.
    """
    s = _check_slenderness(slenderness)
    n = _check_n(n)
    kp = np.arange(1, n + 1, dtype=float) * math.pi
    return kp * kp / np.sqrt(1.0 + (kp / s) ** 2)
