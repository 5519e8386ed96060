"""A heavy rod hanging from a pin: its equilibrium under a side force at the free end, by
shooting, and the frequencies of its small transverse oscillations about the straight state.

Conventions: the rod hangs from the pin at the origin along -e_y in its reference (arc
length S from the pin, length L), its weight w = rho A g per unit reference length acts along
-e_y, and the dead tip force P along +e_x. The tangent is d = (sin theta, -cos theta).

Equilibrium (Kirchhoff, extensible, no shear). The contact force on [0, S] from (S, L] is the
load beyond S, n(S) = (P, -w (L - S)) (statically determinate), the axial strain
eps = n.d/EA and the moment balance m' + r' x n = 0 with m = EI theta' gives

    EI theta'' = -(1 + eps) [P cos theta - w (L - S) sin theta],
    theta'(0) = 0 (pin), theta'(L) = 0 (free end),

shot on theta(0). As EI grows the rod turns rigidly by tan theta = 2 P/(w L).

Small oscillations about the straight hanging state (P = 0; the axial strain w L/EA is left
out, so compare with EA large): the transverse deflection W(S) cos(omega t) solves

    EI W'''' - (T W')' - rho A omega^2 W = 0,   T(S) = w (L - S),
    W(0) = W''(0) = 0 (pin), W''(L) = 0, EI W'''(L) - T(L) W'(L) = W'''(L) = 0 (free end),

found by shooting from the pin on the two free initial values and a root of the 2 x 2
boundary determinant in omega (the heavy chain, EI -> 0, has omega_n = sqrt(g/L) j0_n/2 with
j0_n the zeros of the Bessel function J0; the rigid pendulum omega^2 = 3 g/(2 L)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from fenics_rods.errors import ConvergenceError

_RTOL = 1e-12
_ATOL = 1e-14


@dataclass(frozen=True)
class HangingRod:
    """The equilibrium of the hanging rod: the tip and the shape on a grid.

    Attributes:
        tip: (x, y) of the free end.
        theta_pin: the tangent angle at the pin (0: hanging straight).
        s, x, y, theta: the shape on a grid of reference arc lengths.
        tension: n.d on the grid.
    """

    tip: tuple[float, float]
    theta_pin: float
    s: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    tension: np.ndarray


def _check_positive(**values: float) -> None:
    for name, value in values.items():
        if not (value > 0 and math.isfinite(value)):
            raise ValueError(f"{name} must be positive and finite, got {value!r}")


def hanging_rod(L: float, EI: float, EA: float, w: float, P: float, n: int = 401) -> HangingRod:
    """The equilibrium of a rod hanging from a pin under its weight w per length and a
    horizontal tip force P >= 0 (module docstring)."""
    _check_positive(L=L, EI=EI, EA=EA, w=w)
    if not (P >= 0 and math.isfinite(P)):
        raise ValueError(f"P must be >= 0 and finite, got {P!r}")

    def rhs(s: float, y: np.ndarray) -> list[float]:
        theta, kappa, x, yy = y
        n_x, n_y = P, -w * (L - s)
        d = (math.sin(theta), -math.cos(theta))
        eps = (n_x * d[0] + n_y * d[1]) / EA
        moment = (1 + eps) * (P * math.cos(theta) - w * (L - s) * math.sin(theta))
        return [kappa, -moment / EI, (1 + eps) * d[0], (1 + eps) * d[1]]

    def shoot(theta0: float, dense: bool = False):
        return solve_ivp(
            rhs, (0.0, L), [theta0, 0.0, 0.0, 0.0], rtol=_RTOL, atol=_ATOL, dense_output=dense
        )

    def mismatch(theta0: float) -> float:
        return float(shoot(theta0).y[1, -1])

    if P == 0.0:
        theta0 = 0.0
    else:
        rigid = math.atan(2 * P / (w * L))
        # theta(0) lies between the rigid angle and a quarter turn: the rod bends towards the
        # force below the pin, so its top is turned less than its mean
        grid = np.linspace(1e-9, math.pi / 2 - 1e-9, 181)
        values = [mismatch(t) for t in grid]
        brackets = [
            (grid[k], grid[k + 1])
            for k in range(len(grid) - 1)
            if np.sign(values[k]) != np.sign(values[k + 1])
        ]
        if not brackets:
            raise ConvergenceError("hanging_rod: no equilibrium angle at the pin was bracketed")
        lo, hi = min(brackets, key=lambda b: abs(0.5 * (b[0] + b[1]) - rigid))
        theta0 = brentq(mismatch, lo, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps)
    sol = shoot(theta0, dense=True)
    s = np.linspace(0.0, L, n)
    theta, _, x, y = sol.sol(s)
    n_x, n_y = P, -w * (L - s)
    tension = n_x * np.sin(theta) - n_y * np.cos(theta)
    return HangingRod((float(x[-1]), float(y[-1])), float(theta0), s, x, y, theta, tension)


def hanging_rod_frequencies(
    L: float, EI: float, rhoA: float, g: float, count: int = 3, omega_max: float | None = None
) -> np.ndarray:
    """The lowest ``count`` angular frequencies of small transverse oscillations of the rod
    hanging straight from a pin (module docstring), in one plane."""
    _check_positive(L=L, EI=EI, rhoA=rhoA, g=g)
    w = rhoA * g
    if EI < 5e-3 * w * L**3:
        # the shooting basis grows like exp(L sqrt(w L/EI)): below this its determinant
        # cancels to round-off (measured: spurious roots at EI = 1e-4 w L^3)
        raise ValueError(
            f"EI = {EI:g} is below 5e-3 w L^3 = {5e-3 * w * L**3:g}: the shooting is "
            "ill-conditioned for a nearly flexible chain"
        )

    def rhs(s: float, y: np.ndarray, omega2: float) -> np.ndarray:
        # y = (W, W', W'', W''') for two initial vectors at once: shape (8,)
        y = y.reshape(4, 2)
        tension, slope = w * (L - s), -w
        fourth = (slope * y[1] + tension * y[2] + rhoA * omega2 * y[0]) / EI
        return np.concatenate([y[1], y[2], y[3], fourth])

    def determinant(omega: float) -> float:
        start = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0], [0.0, 1.0]]).ravel()
        sol = solve_ivp(
            rhs, (0.0, L), start, args=(omega**2,), rtol=_RTOL, atol=_ATOL, method="DOP853"
        )
        end = sol.y[:, -1].reshape(4, 2)
        return float(end[2, 0] * end[3, 1] - end[2, 1] * end[3, 0])

    # scan omega upwards from below the rigid pendulum in steps of a fraction of the smaller
    # of the two spacings (chain: ~ sqrt(g/L); beam: ~ sqrt(EI/(rho A L^4)))
    pendulum = math.sqrt(1.5 * g / L)
    beam = math.sqrt(EI / (rhoA * L**4))
    step = 0.05 * min(pendulum, beam)
    top = omega_max or 1e3 * (count + 1) ** 2 * (beam + pendulum)
    roots: list[float] = []
    lo, f_lo = 0.05 * pendulum, determinant(0.05 * pendulum)
    while lo < top:
        hi = lo + step
        f_hi = determinant(hi)
        if np.sign(f_lo) != np.sign(f_hi):
            roots.append(brentq(determinant, lo, hi, xtol=1e-14, rtol=1e-15))
            if len(roots) == count:
                return np.array(roots)
        lo, f_lo = hi, f_hi
        step = 0.05 * min(pendulum, beam) * max(1.0, lo / (pendulum + beam))
    raise ConvergenceError(f"hanging_rod_frequencies: found {len(roots)} of {count} roots")


__all__ = ["HangingRod", "hanging_rod", "hanging_rod_frequencies"]
