"""Extensible Kirchhoff elastica of a cantilever under a dead transverse tip load, by shooting."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import OdeSolution, solve_ivp
from scipy.interpolate import CubicSpline
from scipy.optimize import OptimizeResult, brentq

from fenics_rods.errors import ConvergenceError

__all__ = ["ElasticaSolution", "extensible_elastica"]

_RTOL = 1e-13
_ATOL = 1e-14
_N_GRID = 2001


@dataclass(frozen=True, eq=False)
class ElasticaSolution:
    r"""Converged elastica: tip values, the solution on a fine grid and its dense output.

    Attributes:
        x_tip: tip position along :math:`e_1` (not the displacement; ``u_tip = L - x_tip``).
        y_tip: tip position along :math:`e_2` (the transverse deflection ``v_tip``).
        theta_tip: tip rotation in radians.
        s: reference arc lengths of the grid, shape ``(n,)``, from 0 to :math:`L`.
        x: :math:`x(s)` on the grid.
        y: :math:`y(s)` on the grid.
        theta: :math:`\theta(s)` on the grid.
        kappa: curvature :math:`\theta'(s)` on the grid.
        length: rod length :math:`L`.
        residual: the boundary residual :math:`|\theta'(L)|` of the converged shot.
    """

    x_tip: float
    y_tip: float
    theta_tip: float
    s: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    kappa: np.ndarray = field(default_factory=lambda: np.empty(0))
    length: float = 1.0
    residual: float = 0.0
    _dense: Callable[[np.ndarray], np.ndarray] | None = field(default=None, repr=False)

    @property
    def u_tip(self) -> float:
        """Axial tip displacement :math:`L - x_L` (positive when the tip moves back)."""
        return self.length - self.x_tip

    @property
    def v_tip(self) -> float:
        """Transverse tip displacement :math:`y_L`."""
        return self.y_tip

    def position(self, s: np.ndarray) -> np.ndarray:
        """Centreline position at reference arc lengths ``s``.

        Evaluates the dense output of the DOP853 integration (8th-order continuous
        extension, error of the order of the integration tolerance); falls back to cubic
        interpolation of the grid if no dense output is stored.

        Args:
            s: arc lengths in :math:`[0, L]`, shape ``(n,)`` (a scalar is accepted).

        Returns:
            Positions :math:`(x(s), y(s))`, shape ``(n, 2)``.
        """
        s = np.atleast_1d(np.asarray(s, dtype=float))
        if np.any(s < -1e-14 * self.length) or np.any(s > self.length * (1.0 + 1e-14)):
            raise ValueError("s must lie in [0, L]")
        if self._dense is not None:
            state = np.atleast_2d(self._dense(s))
            return np.column_stack([state[2], state[3]])
        return np.column_stack([CubicSpline(self.s, self.x)(s), CubicSpline(self.s, self.y)(s)])


def extensible_elastica(
    alpha: float, slenderness: float, *, length: float = 1.0, EI: float = 1.0
) -> ElasticaSolution:
    r"""Extensible (unshearable) Kirchhoff elastica of a cantilever under a dead tip load.

    The rod, clamped at :math:`s=0` along :math:`e_1`, carries the dead tip load
    :math:`P e_2` with :math:`\alpha = P L^2/EI` and :math:`EA = \lambda\,EI/L^2`
    (:math:`\lambda` = ``slenderness`` :math:`= EA L^2/EI`; ``math.inf`` is inextensible).
    The internal force is :math:`P e_2` everywhere, its tangential part is the axial force
    :math:`N = P\sin\theta` and the axial strain is :math:`\varepsilon = N/EA`. Moment
    balance :math:`m' + r'\times n = 0` with :math:`m = EI\,\theta'` and
    :math:`r' = (1+\varepsilon)(\cos\theta, \sin\theta)` gives

    .. math::

        EI\,\theta'' + (1 + \varepsilon)\,P\cos\theta = 0, \qquad
        x' = (1+\varepsilon)\cos\theta, \qquad y' = (1+\varepsilon)\sin\theta,

        \theta(0) = 0, \quad x(0) = y(0) = 0, \quad \theta'(L) = 0.

    The first integral
    :math:`\tfrac12 EI\,\theta'^2 + P\sin\theta + P^2\sin^2\theta/(2EA) = \text{const}`
    bounds the initial curvature of the fundamental (no-inflection, stable) branch by
    :math:`\kappa_{\max} = \sqrt{(2\alpha + \alpha^2/\lambda)}/L` (the separatrix that
    reaches :math:`\theta = \pi/2` only as :math:`s\to\infty`). That branch is the unique
    :math:`\kappa_0 = \theta'(0) \in (0, \kappa_{\max})` for which the *first* zero of
    :math:`\theta'` is at :math:`s = L`. It is found with ``brentq`` on the shooting
    function

    .. math::

        h(\kappa_0) = \begin{cases} \theta'(L) & \text{if } \theta' > 0 \text{ on } [0, L),\\
        \theta''(s_*)\,(L - s_*) & \text{if } \theta'(s_*) = 0 \text{ first at } s_* < L,
        \end{cases}

    (continuous with a continuous slope at the root; negative below it, positive above, so
    higher, inflected branches are never picked). Integration: ``solve_ivp`` with DOP853,
    ``rtol=1e-13``, ``atol=1e-14``. Negative ``alpha`` is the mirror image
    (:math:`y, \theta \to -y, -\theta`).

    Args:
        alpha: load parameter :math:`P L^2/EI`.
        slenderness: :math:`EA L^2/EI > 0`; ``math.inf`` for an inextensible rod.
        length: rod length :math:`L`.
        EI: bending stiffness.

    Returns:
        The converged :class:`ElasticaSolution`.

    Raises:
        ValueError: for non-finite ``alpha`` or non-positive ``slenderness``/``length``/``EI``.
        ConvergenceError: if the boundary residual :math:`L|\theta'(L)|` exceeds
            :math:`10^{-12}\max(1, |\alpha|)`.
    """
    alpha = float(alpha)
    slenderness = float(slenderness)
    if not math.isfinite(alpha):
        raise ValueError(f"alpha must be finite, got {alpha!r}")
    if not slenderness > 0.0:
        raise ValueError(f"slenderness must be > 0, got {slenderness!r}")
    if not (length > 0.0 and EI > 0.0 and math.isfinite(length) and math.isfinite(EI)):
        raise ValueError(f"length and EI must be finite and > 0, got {length!r}, {EI!r}")

    L = float(length)
    sign = 1.0 if alpha >= 0.0 else -1.0
    a = abs(alpha)
    p_over_ei = a / L**2  # P/EI
    # P/EA = alpha / slenderness (dimensionless); 0 for the inextensible rod.
    p_over_ea = 0.0 if math.isinf(slenderness) else a / slenderness

    def rhs(_s: float, q: np.ndarray) -> np.ndarray:
        th, k = q[0], q[1]
        sin_th, cos_th = math.sin(th), math.cos(th)
        stretch = 1.0 + p_over_ea * sin_th
        return np.array([k, -stretch * p_over_ei * cos_th, stretch * cos_th, stretch * sin_th])

    def turning(_s: float, q: np.ndarray) -> float:
        return q[1]

    turning.terminal = True  # type: ignore[attr-defined]
    turning.direction = -1.0  # type: ignore[attr-defined]

    q0 = np.zeros(4)

    def shoot(kappa0: float, *, dense: bool = False) -> OptimizeResult:
        q0[1] = kappa0
        return solve_ivp(
            rhs,
            (0.0, L),
            q0.copy(),
            method="DOP853",
            rtol=_RTOL,
            atol=_ATOL,
            events=None if dense else turning,
            dense_output=dense,
        )

    def h(kappa0: float) -> float:
        sol = shoot(kappa0)
        if sol.status == 1 and sol.t_events[0].size and sol.t_events[0][0] < L:
            s_star = float(sol.t_events[0][0])
            q_star = sol.y_events[0][0]
            return float(rhs(s_star, q_star)[1]) * (L - s_star)
        return float(sol.y[1, -1])

    if a == 0.0:
        kappa_root = 0.0
    else:
        kappa_max = math.sqrt(2.0 * a + a * p_over_ea) / L
        hi = kappa_max
        h_hi = h(hi)
        if not h_hi > 0.0:
            raise ConvergenceError(f"elastica shooting: no bracket at alpha = {alpha!r}")
        lo = 0.5 * kappa_max
        h_lo = h(lo)
        while h_lo >= 0.0:
            hi, h_hi = lo, h_lo
            lo *= 0.5
            if lo < 1e-300:
                raise ConvergenceError(f"elastica shooting: no bracket at alpha = {alpha!r}")
            h_lo = h(lo)
        kappa_root = brentq(h, lo, hi, xtol=1e-300, rtol=4.0 * np.finfo(float).eps, maxiter=200)

    sol = shoot(kappa_root, dense=True)
    if not sol.success:
        raise ConvergenceError(f"elastica integration failed: {sol.message}")
    residual = abs(float(sol.y[1, -1]))
    if L * residual > 1e-12 * max(1.0, a):
        raise ConvergenceError(
            f"elastica shooting: residual |theta'(L)| = {residual:.3e} at alpha = {alpha!r}"
        )

    s_grid = np.linspace(0.0, L, _N_GRID)
    q = sol.sol(s_grid)
    q[:, 0] = 0.0  # exact initial state (dense output reproduces it to round-off)
    q[1, 0] = kappa_root
    tip = sol.y[:, -1]
    dense = sol.sol if sign > 0 else _Mirrored(sol.sol)
    return ElasticaSolution(
        x_tip=float(tip[2]),
        y_tip=sign * float(tip[3]),
        theta_tip=sign * float(tip[0]),
        s=s_grid,
        x=q[2].copy(),
        y=sign * q[3],
        theta=sign * q[0],
        kappa=sign * q[1],
        length=L,
        residual=residual,
        _dense=dense,
    )


class _Mirrored:
    """Dense output of the mirrored (negative-load) solution: flips theta, kappa and y."""

    _FLIP = np.array([-1.0, -1.0, 1.0, -1.0])

    def __init__(self, sol: OdeSolution) -> None:
        self._sol = sol

    def __call__(self, s: np.ndarray) -> np.ndarray:
        return self._FLIP[:, None] * self._sol(np.atleast_1d(s))
