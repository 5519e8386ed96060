r"""Snap-through of DaDeppo & Schmidt's deep clamped-hinged circular arch, by shooting.

Conventions: a circular arch of radius :math:`R`, opening angle :math:`\beta` (literature case
:math:`R = 100`, :math:`\beta = 215^\circ`, :math:`EI = 10^6`), stress free, in the
:math:`x`-:math:`y` plane, centre at the origin, crown at :math:`(0, R)`. The arc length
:math:`S \in [0, L = R\beta]` runs clockwise from the left end over the crown
(:math:`S = L/2`) to the right end: :math:`r_0 = R(\cos\varphi, \sin\varphi)`,
:math:`\varphi = \pi/2 + \beta/2 - S/R`, tangent angle (from :math:`+e_x`, counter-clockwise)
:math:`\theta_0 = \varphi - \pi/2`, :math:`\theta_0' = -1/R`. :math:`S = 0` is clamped
(:math:`r, \theta` fixed), :math:`S = L` hinged (:math:`r` fixed, :math:`m = 0`), a dead force
:math:`(0, -P)` acts at the crown. :math:`n` (global) and :math:`m` (about :math:`+e_z`) are
the force and moment of the part :math:`(S, L]` on :math:`[0, S]`; :math:`n` is the full
internal force (Kirchhoff: the shear force is a reaction), :math:`\varepsilon = n\cdot t/EA`,
:math:`t = (\cos\theta, \sin\theta)` (:math:`EA = \infty`: :math:`\varepsilon = 0`). For
:math:`q = (x, y, \theta, n_x, n_y, m)`:

.. math::

    x' = (1+\varepsilon)\cos\theta, \quad y' = (1+\varepsilon)\sin\theta, \quad
    \theta' = -\frac1R + \frac{m}{EI}, \quad n_x' = n_y' = 0,

    m' = -(r'\times n)_z = -(1+\varepsilon)\,(n_y\cos\theta - n_x\sin\theta), \qquad
    n(L/2^+) - n(L/2^-) = -(0, -P),

    r(0) = r_0(0), \quad \theta(0) = \beta/2, \quad r(L) = r_0(L), \quad m(L) = 0.

Method: shooting on :math:`(n_x, n_y, m)(0)` with ``solve_ivp`` (DOP853, ``rtol = 1e-12``,
``atol = 1e-13`` times the scales :math:`R, 1, EI/R^2, EI/R`) split at the crown, with the
variational equations for an exact Newton Jacobian. The path is parametrised by the crown's
vertical displacement :math:`v = y(L/2) - R` (monotone through the limit point; :math:`P`
joins the unknowns :math:`z`, :math:`y(L/2) = R + v` the conditions :math:`F`), followed by
natural continuation from the stress-free arch started on the tangent :math:`-F_z^{-1}F_v`;
the limit point is the root of :math:`dP/dv` in the first step where it changes sign.

The clamped-hinged arch is not symmetric: it deflects asymmetrically (the crown moves towards
the hinge, :math:`u > 0`) from the first load increment, with no bifurcation from a symmetric
branch, and the first maximum of :math:`P` on this fundamental path is the snap-through limit
point. Measured :math:`P_{lim} R^2/EI` and :math:`(u, v)/R` at the limit (halved tolerances
move :math:`P_{lim}` by :math:`\sim 10^{-14}` relative; literature: about 897, DaDeppo &
Schmidt 1975, Simo & Vu-Quoc 1986):

- :math:`EA = \infty`: 8.9730899697228, (0.61141465795, -1.13732063125);
- :math:`EA R^2/EI = 10^8`: 8.9730885647199, (0.61141468021, -1.13732050790);
- :math:`EA R^2/EI = 10^3`: 8.838831583847, (0.6134453783, -1.1252837671).

Past the limit :math:`P` falls steeply and :math:`v` turns (snap-back) at :math:`-1.204 R`
(:math:`P \approx 5.8\,EI/R^2`; :math:`u` turns just after): :func:`arch_path` covers
:math:`-1.2 R \le v \le 0`.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from fenics_rods.errors import ConvergenceError

__all__ = ["ArchLimit", "ArchPath", "ArchState", "DeepArch", "arch_limit_load", "arch_path"]

_RTOL, _ATOL, _MAX_NEWTON, _NEWTON_TOL = 1e-12, 1e-13, 12, 1e-12
_STEP, _MAX_CUTS = 0.1, 10  # continuation step in v / R, halved up to 10 times where one fails
_MIN_COS, _Z_MAX = 0.8, 1e3  # steps turn the path by < 37 degrees; Newton keeps |z| < 1e3


@dataclass(frozen=True)
class ArchState:
    """One equilibrium: the crown load ``P`` and displacement ``(u, v)``, the force ``n0`` and
    moment ``m0`` at the clamp, ``tangent`` = d(n0_x, n0_y, m0, P)/dv along the path (``None``
    when solved at a given ``P``) and the max-norm ``residual`` of the scaled conditions."""

    P: float
    u: float
    v: float
    n0: tuple[float, float]
    m0: float
    tangent: np.ndarray | None
    residual: float

    @property
    def slope(self) -> float:
        """:math:`dP/dv` along the path (``nan`` when solved at a given ``P``)."""
        return math.nan if self.tangent is None else float(self.tangent[3])

    def predict(self, v: float) -> np.ndarray:
        """The unknowns :math:`(n_x(0), n_y(0), m(0), P)` moved along the tangent to ``v``."""
        z = np.array([*self.n0, self.m0, self.P])
        return z if self.tangent is None else z + self.tangent * (v - self.v)


@dataclass(frozen=True)
class ArchLimit:
    """The limit point: ``P_lim``, crown ``(u, v)``, clamp ``n0``, ``m0``, ``P_lim R^2/EI``."""

    P_lim: float
    u: float
    v: float
    n0: tuple[float, float]
    m0: float
    load_parameter: float


@dataclass(frozen=True)
class ArchPath:
    """Path samples: arrays ``P``, ``u``, ``v`` in the order the ``v`` were given."""

    P: np.ndarray
    u: np.ndarray
    v: np.ndarray


class DeepArch:
    r"""The shooting problem of the arch (module docstring); ValueError names a bad argument.

    Args:
        R: radius. beta: opening angle in radians, in :math:`(0, 2\pi)`.
        EI: bending stiffness. EA: axial stiffness (``math.inf``: inextensible).
        rtol, atol: DOP853 tolerances (``atol`` relative to the scales
            :math:`R, 1, EI/R^2, EI/R` of position, angle, force and moment).
    """

    def __init__(
        self, R: float = 100.0, beta: float = math.radians(215.0), EI: float = 1e6,
        EA: float = math.inf, *, rtol: float = _RTOL, atol: float = _ATOL,
    ) -> None:  # fmt: skip
        values = {"R": R, "beta": beta, "EI": EI, "EA": EA, "rtol": rtol, "atol": atol}
        for name, ok, need in (
            ("R", 0 < R < math.inf, "finite > 0"), ("beta", 0 < beta < 2 * math.pi, "in (0, 2 pi)"),
            ("EI", 0 < EI < math.inf, "finite > 0"), ("EA", EA > 0, "> 0 (inf: inextensible)"),
            ("rtol", 0 < rtol <= 1e-6, "in (0, 1e-6]"), ("atol", 0 < atol < math.inf, "finite > 0"),
        ):  # fmt: skip
            if not ok:
                raise ValueError(f"{name} must be {need}, got {values[name]!r}")
        self.R, self.beta, self.EI, self.EA = float(R), float(beta), float(EI), float(EA)
        self.length, self.rtol = self.R * self.beta, float(rtol)
        self._k = 0.0 if math.isinf(EA) else 1.0 / self.EA
        self._units = np.array([EI / R**2, EI / R**2, EI / R, EI / R**2])  # of z
        a, b = 0.5 * (math.pi + self.beta), 0.5 * (math.pi - self.beta)
        self._q0 = np.array([R * math.cos(a), R * math.sin(a), 0.5 * self.beta, 0, 0, 0])
        self.hinge = (self.R * math.cos(b), self.R * math.sin(b))
        self._atol = atol * np.array([R, R, 1.0, *self._units[:3]])

    def _rhs(self, _s: float, q: np.ndarray) -> np.ndarray:
        """The strong form, then its variational equations (jac: d(x', y', m')/d(theta, n))."""
        c, s = math.cos(q[2]), math.sin(q[2])
        axial, shear = q[3] * c + q[4] * s, q[4] * c - q[3] * s
        k, stretch = self._k, 1.0 + self._k * axial
        ks, sc, ss = k * shear, stretch * c, stretch * s
        jac = np.array([[ks * c - ss, k * c * c, k * c * s], [ks * s + sc, k * c * s, k * s * s],
                        [stretch * axial - ks * shear, ss - ks * c, -sc - ks * s]])  # fmt: skip
        f = (sc, ss, q[5] / self.EI - 1.0 / self.R, 0.0, 0.0, -stretch * shear)
        phi = q[6:].reshape(6, -1)
        rows, zero = jac @ phi[2:5], np.zeros(phi.shape[1])
        return np.concatenate((f, rows[0], rows[1], phi[5] / self.EI, zero, zero, rows[2]))

    def _integrate(self, q: np.ndarray, phi: np.ndarray, a: float, b: float) -> np.ndarray:
        atol = np.concatenate([self._atol, np.repeat(self._atol, phi.shape[1])])
        sol = solve_ivp(self._rhs, (a, b), np.append(q, phi), "DOP853", rtol=self.rtol, atol=atol)
        if not sol.success:
            raise ConvergenceError(f"arch integration failed: {sol.message}")
        return sol.y[:, -1]

    def _shoot(self, z: np.ndarray, P: float | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Scaled (x, y, m)(L) residual, its Jacobian in ``z`` = (n_x, n_y, m)(0)[, P] / units
        (P in ``z`` if ``P is None``) and the crown state with its sensitivities."""
        q, phi = self._q0.copy(), np.zeros((6, 3))
        q[3:], phi[3:] = z[:3] * self._units[:3], np.diag(self._units[:3])
        crown = self._integrate(q, phi, 0.0, 0.5 * self.length)
        q, phi = crown[:6].copy(), crown[6:].reshape(6, 3)
        if P is None:
            P = z[3] * self._units[3]
            phi = np.column_stack([phi, np.eye(6)[4] * self._units[3]])
        q[4] += P  # the jump of n at the crown
        end = self._integrate(q, phi, 0.5 * self.length, self.length)
        scale = np.array([self.R, self.R, self.EI / self.R])[:, None]
        res = (end[[0, 1, 5]] - (*self.hinge, 0.0)) / scale[:, 0]
        return res, end[6:].reshape(6, -1)[[0, 1, 5]] / scale, crown

    def solve(
        self, *, P: float | None = None, v: float | None = None, start: np.ndarray | None = None
    ) -> ArchState:
        """Equilibrium at a given load ``P`` or crown displacement ``v`` (exactly one).

        Args:
            P: the crown load; the solution Newton finds from ``start``.
            v: the crown's vertical displacement :math:`y(L/2) - R`; :math:`P` is an unknown.
            start: initial guess :math:`(n_x(0), n_y(0), m(0), P)` (default zeros).

        Raises:
            ValueError: unless exactly one of ``P``, ``v`` is given, and finite.
            ConvergenceError: if the scaled residual stays above :math:`10^{-9}`.
        """
        if (P is None) == (v is None) or not math.isfinite(P if v is None else v):
            raise ValueError(f"give exactly one of P and v, finite; got P={P!r}, v={v!r}")
        z = np.zeros(4) if start is None else np.asarray(start, dtype=float) / self._units
        z, last = (z if P is None else z[:3]), math.inf
        for _ in range(_MAX_NEWTON):
            res, jac, crown = self._shoot(z, P)
            if v is not None:
                res = np.append(res, (crown[1] - self.R - v) / self.R)
                jac = np.vstack([jac, np.append(crown[6:].reshape(6, 3)[1] / self.R, 0.0)])
            if not (_NEWTON_TOL <= (norm := np.max(np.abs(res))) < 10.0 * last):
                break  # converged, or diverging or nan (refused below)
            z, last = z - np.linalg.solve(jac, res), norm
            if not np.max(np.abs(z)) < _Z_MAX:  # diverged: refuse before integrating
                raise ConvergenceError(f"arch shooting: Newton diverged at P={P!r}, v={v!r}")
        if not (residual := float(np.max(np.abs(res)))) < 1e-9:
            raise ConvergenceError(f"arch shooting: residual {residual:.3e}, P={P!r}, v={v!r}")
        tangent = None if v is None else np.linalg.solve(jac, np.eye(4)[3] / self.R) * self._units
        z = (z if P is None else np.append(z, P / self._units[3])) * self._units
        v_out = float(crown[1] - self.R) if v is None else float(v)
        return ArchState(float(z[3]), float(crown[0]), v_out, (float(z[0]), float(z[1])),
                         float(z[2]), tangent, residual)  # fmt: skip

    def step(self, state: ArchState, v: float) -> ArchState:
        """A continuation step from ``state`` to ``v``, started on its tangent; refused if the
        path's direction in the scaled :math:`(z, v/R)` turns by over 37 degrees (a jump to
        another branch: 80 degrees at the snap-back; steps on the path turn by 30 at most)."""
        new = self.solve(v=v, start=state.predict(v))
        old_dir, new_dir = (np.append(s.tangent * self.R / self._units, 1.0) for s in (state, new))
        if old_dir @ new_dir < _MIN_COS * np.linalg.norm(old_dir) * np.linalg.norm(new_dir):
            raise ConvergenceError(f"arch continuation: the step to v={v!r} left the path")
        return new

    def march(self, state: ArchState, v: float, step: float) -> Iterator[ArchState]:
        """Natural continuation from ``state`` towards the crown displacement ``v``: yields the
        states of steps of at most ``step``, halved where one fails, doubled after success;
        ``ConvergenceError`` once it falls below ``step / 1024`` (past the snap-back)."""
        h = step
        while state.v != v:
            nxt = v if abs(v - state.v) <= h else state.v + math.copysign(h, v - state.v)
            try:
                state = self.step(state, nxt)
            except (ConvergenceError, np.linalg.LinAlgError):
                if (h := 0.5 * h) < step * 0.5**_MAX_CUTS:  # past the snap-back?
                    raise ConvergenceError(f"arch continuation stalled at v={state.v!r}") from None
                continue
            h = min(step, 2.0 * h)
            yield state


def arch_path(
    v: Sequence[float], R: float = 100.0, beta: float = math.radians(215.0), EI: float = 1e6,
    EA: float = math.inf, *, rtol: float = _RTOL, atol: float = _ATOL,
) -> ArchPath:  # fmt: skip
    """Path samples :math:`(P, u, v)` at crown displacements ``v`` (:math:`\\le 0`, any order,
    above the snap-back at about :math:`-1.204 R`) continued from the stress-free arch; the
    other arguments as for :class:`DeepArch`.

    Raises:
        ValueError: for a non-finite or positive ``v``, or bad arch arguments.
        ConvergenceError: for a ``v`` below the snap-back (the continuation stalls).
    """
    targets = np.asarray(v, dtype=float).ravel()
    if not np.all(np.isfinite(targets) & (targets <= 0.0)):
        raise ValueError(f"v must be finite and <= 0, got {v!r}")
    arch = DeepArch(R, beta, EI, EA, rtol=rtol, atol=atol)
    out, state = np.empty((targets.size, 3)), arch.solve(v=0.0)
    for i in np.argsort(-targets):
        state = [state, *arch.march(state, float(targets[i]), _STEP * arch.R)][-1]
        out[i] = state.P, state.u, state.v
    return ArchPath(P=out[:, 0], u=out[:, 1], v=out[:, 2])


def arch_limit_load(
    R: float = 100.0, beta: float = math.radians(215.0), EI: float = 1e6, EA: float = math.inf,
    *, rtol: float = _RTOL, atol: float = _ATOL,
) -> ArchLimit:  # fmt: skip
    """The snap-through limit: the first maximum of :math:`P` along the path from the
    stress-free arch in :math:`v` (module docstring; arguments as for :class:`DeepArch`).

    Raises:
        ValueError: for bad arch arguments.
        ConvergenceError: if :math:`dP/dv` keeps its sign down to :math:`v = -2R`.
    """
    arch = DeepArch(R, beta, EI, EA, rtol=rtol, atol=atol)
    prev = arch.solve(v=0.0)
    for state in arch.march(prev, -2.0 * arch.R, _STEP * arch.R):
        if state.slope >= 0.0:  # P grows as the crown goes down (v < 0) up to the limit
            break
        prev = state
    else:
        raise ConvergenceError("arch_limit_load: no maximum of P down to v = -2 R")
    states = [prev, state]

    def slope(v: float) -> float:
        near = min(states, key=lambda s: abs(s.v - v))
        states.append(arch.solve(v=v, start=near.predict(v)))
        return states[-1].slope

    v_lim = brentq(slope, state.v, prev.v, xtol=1e-10 * arch.R, rtol=4 * np.finfo(float).eps)
    lim = min(states, key=lambda s: abs(s.v - v_lim))  # brentq returns an evaluated point
    lim = lim if lim.v == v_lim else arch.solve(v=v_lim, start=lim.predict(v_lim))
    return ArchLimit(lim.P, lim.u, lim.v, lim.n0, lim.m0, lim.P * arch.R**2 / arch.EI)
