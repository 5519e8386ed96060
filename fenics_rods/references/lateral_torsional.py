r"""Nonlinear lateral-torsional buckling of a cantilever strip under a dead tip load.

Problem
-------
A straight rod of length :math:`L` along :math:`E_x` is clamped at :math:`S = 0` with the
section frame :math:`[e_1\ e_2\ d] = [E_z\ {-E_y}\ E_x]` (right-handed, :math:`d` the
tangent). Stiffnesses: :math:`EI_1 = \text{ratio}\cdot EI_{\text{weak}}` about :math:`e_1`
(in-plane bending in the :math:`xy` plane, the strong axis), :math:`EI_2 = EI_{\text{weak}}`
about :math:`e_2` (out of plane), :math:`GJ` and :math:`EA` (``math.inf``: inextensible).
With the material curvature :math:`K = (K_1, K_2, \tau)` of the straight stress-free rod
(:math:`\Lambda' = \Lambda\hat K`) the strong form is

.. math::

    n' = 0, \qquad m' + r'\times n = 0, \qquad r' = (1 + \varepsilon)\,d, \qquad
    \varepsilon = n\cdot d/EA,

    m = EI_1 K_1 e_1 + EI_2 K_2 e_2 + GJ\,\tau\,d, \qquad
    r(0) = 0,\ \Lambda(0) = [E_z\ {-E_y}\ E_x], \qquad n(L) = F = -P E_y,\ m(L) = 0,

so :math:`n \equiv F`. Below the critical load the equilibrium is planar: bending about the
strong axis, :math:`m = M(S) E_z`. The lateral-torsional buckling load :math:`P_{cr}` is the
smallest :math:`P` at which the planar state has a non-trivial out-of-plane neighbour.

Method
------
The shooting map :math:`m(0) \mapsto m(L)` and its exact Jacobian (variational equations,
DOP853) come from :func:`fenics_rods.references.kirchhoff.kirchhoff_shot`. The planar state
is the root of :math:`m_z(L)` in :math:`M_0 = m_z(0)` (Newton, continued in :math:`P`). The
reflection :math:`z \to -z` maps it to itself, so the Jacobian decouples into the in-plane
entry and the out-of-plane block :math:`B = \partial(m_x, m_y)(L)/\partial(m_x, m_y)(0)`;
a neighbour exists iff
:math:`\det B = 0`. (As :math:`n \parallel E_y`, :math:`m_y' = -(r'\times n)_y = 0`, so
:math:`B_{yx} = 0`, :math:`B_{yy} = 1` and :math:`\det B = \partial m_x(L)/\partial m_x(0)`.)
:math:`\det B = 1` at :math:`P = 0`; its first sign change in :math:`P` is bracketed by a
scan from below and polished by ``brentq``.

As :math:`\text{ratio}\to\infty` the pre-buckling bending vanishes and the classical
linear theory applies: :math:`EI_2\,GJ\,\varphi'' + P^2 (L - S)^2\varphi = 0`,
:math:`\varphi(0) = 0`, :math:`\varphi'(L) = 0`, solved by
:math:`\sqrt{t}\,J_{-1/4}(kt^2/2)` with :math:`t = L - S`, :math:`k = P/\sqrt{EI_2GJ}`, so
:math:`P_{\text{classical}} = \gamma\sqrt{EI_2\,GJ}/L^2`, :math:`\gamma = 2x_1`,
:math:`J_{-1/4}(x_1) = 0` (:math:`\gamma = 4.0126`). The nonlinear load exceeds it by a
relative amount of order :math:`1/\text{ratio}`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq
from scipy.special import jv

from fenics_rods.errors import ConvergenceError
from fenics_rods.references.kirchhoff import KirchhoffSection, kirchhoff_shot

__all__ = [
    "PlanarCantilever",
    "classical_lateral_torsional_load",
    "lateral_torsional_critical_load",
    "planar_cantilever",
]

_RTOL = 1e-13
_ATOL = 1e-13
#: [e1 e2 d] = [E_z, -E_y, E_x] at the clamp (columns).
_FRAME = np.array([[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]])
_MAX_NEWTON = 30
_MAX_CUTS = 10
_SCAN_START = 0.5
_SCAN_STEP = 0.25  # the next root of det B is about 1.5 P_classical higher
_SCAN_MAX = 10.0


@dataclass(frozen=True, eq=False)
class PlanarCantilever:
    r"""Planar (pre-buckling) equilibrium of the strip and its out-of-plane shooting block.

    Attributes:
        load: the tip load :math:`P` (force :math:`-P E_y`).
        root_moment: :math:`M_0 = m(0)\cdot E_z` (negative for :math:`P > 0`).
        tip_position: :math:`r(L)`, shape ``(3,)``.
        block: :math:`B = \partial(m_x, m_y)(L)/\partial(m_x, m_y)(0)`, shape ``(2, 2)``.
        in_plane_slope: :math:`\partial m_z(L)/\partial m_z(0)` (> 0 on the stable branch).
        load_slope: :math:`dM_0/dP` along the planar branch.
        length: rod length :math:`L`.
    """

    load: float
    root_moment: float
    tip_position: np.ndarray
    block: np.ndarray
    in_plane_slope: float
    load_slope: float
    length: float

    @property
    def determinant(self) -> float:
        r""":math:`\det B`; zero at a lateral-torsional bifurcation."""
        return float(np.linalg.det(self.block))

    @property
    def tip_displacement(self) -> np.ndarray:
        r"""Tip displacement :math:`r(L) - L E_x`, shape ``(3,)``."""
        return self.tip_position - np.array([self.length, 0.0, 0.0])


def _positive(name: str, value: float, *, inf_ok: bool = False) -> float:
    value = float(value)
    if not (value > 0.0 and (inf_ok or math.isfinite(value))):
        allowed = " (math.inf allowed)" if inf_ok else ""
        raise ValueError(f"{name} must be finite and > 0{allowed}, got {value!r}")
    return value


def _section(
    ratio: float, EA: float, L: float, EI_weak: float, GJ: float
) -> tuple[KirchhoffSection, float]:
    """The checked section (EI1 = ratio EI_weak) and length."""
    for name, value in (("ratio", ratio), ("L", L), ("EI_weak", EI_weak), ("GJ", GJ)):
        _positive(name, value)
    _positive("EA", EA, inf_ok=True)
    return KirchhoffSection(EA=EA, EI1=ratio * EI_weak, EI2=EI_weak, GJ=GJ), float(L)


def classical_lateral_torsional_load(
    L: float = 1.0, EI_weak: float = 1.0, GJ: float = 1.0
) -> float:
    r"""Classical (linear, rigid in-plane) buckling load :math:`\gamma\sqrt{EI_2\,GJ}/L^2`.

    :math:`\gamma = 2x_1` with :math:`x_1` the first positive root of :math:`J_{-1/4}`
    (``brentq`` on :func:`scipy.special.jv`), :math:`\gamma = 4.0126` (module docstring).

    Args:
        L: rod length (> 0).
        EI_weak: out-of-plane bending stiffness :math:`EI_2` (> 0).
        GJ: torsional stiffness (> 0).
    """
    L, EI_weak, GJ = _positive("L", L), _positive("EI_weak", EI_weak), _positive("GJ", GJ)
    x1 = brentq(lambda x: jv(-0.25, x), 1.5, 2.5, xtol=1e-15, rtol=4.0 * np.finfo(float).eps)
    return 2.0 * x1 * math.sqrt(EI_weak * GJ) / L**2


def _planar(
    section: KirchhoffSection, L: float, P: float, guess: float, rtol: float, atol: float
) -> PlanarCantilever:
    """Newton on m_z(L)(M0) = 0 from ``guess``; the last shot gives the blocks."""
    force = np.array([0.0, -P, 0.0])
    # det B depends on M0 at order one (the coupling moment is M ~ P L): converge tightly.
    tol = 1e-14 * abs(P) * L
    m0 = float(guess)
    for _ in range(_MAX_NEWTON):
        shot = kirchhoff_shot(
            section, L, np.array([0.0, 0.0, m0]), force, Lambda0=_FRAME, rtol=rtol, atol=atol
        )
        res, slope = float(shot.tip_moment[2]), float(shot.jacobian[8, 2])
        if abs(res) <= tol:
            if not slope > 0.0:  # not the stable, uninflected branch
                break
            return PlanarCantilever(
                load=float(P),
                root_moment=m0,
                tip_position=shot.tip_position,
                block=shot.jacobian[6:8, 0:2].copy(),
                in_plane_slope=slope,
                load_slope=float(shot.jacobian[8, 4]) / slope,  # dM0/dP = -(dm_z/dP)/slope
                length=L,
            )
        # Trust region: |dM0| <= EI1/(2L) turns the tip by at most about half a radian.
        m0 += float(np.clip(-res / slope, -0.5 * section.EI1 / L, 0.5 * section.EI1 / L))
    raise ConvergenceError(f"planar cantilever: Newton failed at P = {P!r}")


def _march(
    section: KirchhoffSection, L: float, state: PlanarCantilever, P: float, rtol: float, atol: float
) -> PlanarCantilever:
    """Continue the planar state to the load P: Euler predictor, steps halved on failure."""
    h_max = section.EI1 / L**2
    cuts = 0
    while state.load != P:
        dp = P - state.load
        target = P if abs(dp) <= h_max else state.load + math.copysign(h_max, dp)
        try:
            guess = state.root_moment + state.load_slope * (target - state.load)
            state = _planar(section, L, target, guess, rtol, atol)
            cuts = 0
        except ConvergenceError:
            cuts += 1
            if cuts > _MAX_CUTS:
                raise
            h_max *= 0.5
    return state


def planar_cantilever(
    P: float,
    ratio: float,
    EA: float = math.inf,
    L: float = 1.0,
    EI_weak: float = 1.0,
    GJ: float = 1.0,
    *,
    rtol: float = _RTOL,
    atol: float = _ATOL,
) -> PlanarCantilever:
    r"""Planar equilibrium under the tip force :math:`-P E_y` and its out-of-plane block.

    Newton on :math:`m_z(L) = 0` in :math:`M_0 = m_z(0)` (exact slope, steps limited to
    :math:`EI_1/(2L)`), continued from :math:`P = 0` in load steps of at most
    :math:`EI_1/L^2` with the Euler predictor :math:`dM_0/dP` (halved on failure). The
    solution must have :math:`\partial m_z(L)/\partial M_0 > 0`, which holds on the stable,
    uninflected branch of the planar cantilever elastica followed from :math:`P = 0`.

    Args:
        P: tip load (>= 0).
        ratio: :math:`EI_1/EI_2` (> 0; values <= 1 are allowed here).
        EA, L, EI_weak, GJ, rtol, atol: as in :func:`lateral_torsional_critical_load`.

    Returns:
        The :class:`PlanarCantilever`.
    """
    section, L = _section(ratio, EA, L, EI_weak, GJ)
    P = float(P)
    if not (P >= 0.0 and math.isfinite(P)):
        raise ValueError(f"P must be finite and >= 0, got {P!r}")
    return _march(section, L, _planar(section, L, 0.0, 0.0, rtol, atol), P, rtol, atol)


def lateral_torsional_critical_load(
    ratio: float,
    EA: float = math.inf,
    L: float = 1.0,
    EI_weak: float = 1.0,
    GJ: float = 1.0,
    *,
    rtol: float = _RTOL,
    atol: float = _ATOL,
) -> float:
    r"""Nonlinear lateral-torsional buckling load :math:`P_{cr}` of the cantilever strip.

    The smallest :math:`P` with :math:`\det B(P) = 0`, :math:`B` the out-of-plane block of
    the shooting Jacobian at the planar state (module docstring). The sign of
    :math:`\det B` is scanned from :math:`P_{\text{classical}}/2` upwards in steps of
    :math:`P_{\text{classical}}/4` (:func:`classical_lateral_torsional_load`), continuing
    the planar state, and the first sign change is refined by ``brentq``
    (``xtol`` :math:`10^{-14}P_{\text{classical}}`). With ``rtol = atol = 1e-13`` the result
    is converged to about :math:`10^{-12}` relative.

    Args:
        ratio: :math:`EI_1/EI_2`, the in-plane over the out-of-plane bending stiffness (> 1).
        EA: axial stiffness (> 0, ``math.inf``: inextensible).
        L: rod length (> 0).
        EI_weak: out-of-plane bending stiffness :math:`EI_2` (> 0).
        GJ: torsional stiffness (> 0).
        rtol: DOP853 relative tolerance (nondimensional states).
        atol: DOP853 absolute tolerance (nondimensional states).

    Returns:
        :math:`P_{cr}`.

    Raises:
        ValueError: for invalid input.
        ConvergenceError: if :math:`\det B > 0` up to :math:`10\,P_{\text{classical}}` (for
            :math:`GJ = EI_2 = L = 1`, :math:`P_{cr}` = 13.96, 17.83, 35.94 at ratio 3, 2.9, 2.8; at
            2.75 and below :math:`\det B` has a positive minimum), or a planar solve fails.
    """
    section, L = _section(ratio, EA, L, EI_weak, GJ)
    if not ratio > 1.0:
        raise ValueError(
            f"ratio must be > 1 (in-plane bending about the strong axis), got {ratio!r}"
        )
    p_classical = classical_lateral_torsional_load(L, EI_weak, GJ)
    start = _march(
        section, L, _planar(section, L, 0.0, 0.0, rtol, atol), _SCAN_START * p_classical, rtol, atol
    )
    cache = {start.load: start}

    def det(P: float) -> float:
        near = cache[min(cache, key=lambda p: abs(p - P))]
        cache[P] = _march(section, L, near, P, rtol, atol)
        return cache[P].determinant

    lower = start.load
    if not start.determinant > 0.0:
        raise ConvergenceError("det B <= 0 already at P_classical/2: not bracketed")
    while lower < _SCAN_MAX * p_classical:
        upper = lower + _SCAN_STEP * p_classical
        if det(upper) <= 0.0:
            return float(
                brentq(det, lower, upper, xtol=1e-14 * p_classical, rtol=4.0 * np.finfo(float).eps)
            )
        lower = upper
    raise ConvergenceError(
        f"no lateral-torsional buckling below {_SCAN_MAX:g} P_classical for ratio = {ratio!r}"
    )
