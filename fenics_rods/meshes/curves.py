"""Reference centrelines as NumPy functions of the true arc length S (no DOLFINx).

Every curve is parametrised by its true arc length S in [0, length] and provides, vectorised
over a 1D array S of n values:

- ``position(S)``: r0(S), shape (n, 3);
- ``tangent(S)``: r0'(S), unit, shape (n, 3);
- ``frame(S)``: a smooth reference material frame F = [e1 | e2 | e3], shape (n, 3, 3), whose
  columns are orthonormal, right-handed (det F = +1) and e3 = tangent;
- ``curvature(S)``: the natural (convected) curvature K0 = axial(F^T F'), shape (n, 3), with
  components in the frame: K0_1 = e3 . e2' and K0_2 = e1 . e3' (bending about e1 and e2) and
  K0_3 = e2 . e1' (twist rate), so that F' = F skew(K0) and e_i' = (F K0) x e_i;
- ``length``.

The section axes 1 and 2 of :mod:`fenics_rods.sections` are e1 and e2.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np
from numpy.typing import ArrayLike


class ReferenceCurve(Protocol):
    """A reference centreline with its material frame, parametrised by true arc length."""

    length: float

    def position(self, s: np.ndarray) -> np.ndarray: ...

    def tangent(self, s: np.ndarray) -> np.ndarray: ...

    def frame(self, s: np.ndarray) -> np.ndarray: ...

    def curvature(self, s: np.ndarray) -> np.ndarray: ...


def graded_parameters(length: float, elements: int, grading: float = 1.0) -> np.ndarray:
    """Vertex arc lengths 0 = S_0 < ... < S_N = L with geometric grading.

    The cell lengths are h_i = h_0 q^i with q = grading^(1/(N-1)), so that grading is the ratio
    of the last to the first cell length (1: uniform).
    """
    if elements == 1 or grading == 1.0:
        return np.linspace(0.0, length, elements + 1)
    q = grading ** (1.0 / (elements - 1))
    h = q ** np.arange(elements)
    s = np.concatenate([[0.0], np.cumsum(h)])
    s *= length / s[-1]
    s[-1] = length
    return s


# -- helpers -------------------------------------------------------------------------------------


def _arc_lengths(s: ArrayLike) -> np.ndarray:
    """S as a 1D float array (a scalar gives one value)."""
    return np.atleast_1d(np.asarray(s, dtype=np.float64)).reshape(-1)


def _vector(name: str, v: ArrayLike) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64).reshape(-1)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{name} must be a finite 3-vector, got {v!r}")
    return v


def _unit(name: str, v: ArrayLike) -> np.ndarray:
    v = _vector(name, v)
    norm = np.linalg.norm(v)
    if norm == 0.0:
        raise ValueError(f"{name} must be non-zero")
    return v / norm


def _perpendicular(name: str, t: np.ndarray, hint: ArrayLike | None) -> np.ndarray:
    """The unit vector along the part of hint orthogonal to the unit vector t.

    Without a hint, the coordinate axis least aligned with t is used (for t = E1: E2).
    """
    if hint is None:
        h = np.eye(3)[np.argmin(np.abs(t))]
    else:
        h = _vector(name, hint)
    w = h - np.dot(h, t) * t
    norm = np.linalg.norm(w)
    if norm <= 1e-8 * np.linalg.norm(h):
        raise ValueError(f"{name} {h!r} is parallel to the tangent {t!r}")
    return w / norm


def _positive(name: str, value: float) -> float:
    value = float(value)
    if not (np.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    return value


def _columns(e1: np.ndarray, e2: np.ndarray, e3: np.ndarray) -> np.ndarray:
    """Frames (n, 3, 3) with columns e1, e2, e3."""
    return np.stack([e1, e2, e3], axis=-1)


def _constant(k: Sequence[float], n: int) -> np.ndarray:
    return np.tile(np.asarray(k, dtype=np.float64), (n, 1))


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.einsum("ni,ni->n", a, b)


def carried_frame(
    t: np.ndarray, dt: np.ndarray, g: np.ndarray, dg: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The frame [e1 | e2 | t] with e1 = the part of a carrier g normal to the tangent t,
    normalised, and its S-derivative from t' and g' (shapes (n, 3, 3))."""
    tg = _dot(t, g)[:, None]
    w = g - tg * t
    dw = dg - (_dot(dt, g) + _dot(t, dg))[:, None] * t - tg * dt
    norm = np.linalg.norm(w, axis=1)[:, None]
    e1 = w / norm
    de1 = (dw - _dot(e1, dw)[:, None] * e1) / norm
    e2 = np.cross(t, e1)
    de2 = np.cross(dt, e1) + np.cross(t, de1)
    return _columns(e1, e2, t), _columns(de1, de2, dt)


def frame_curvature(f: np.ndarray, df: np.ndarray) -> np.ndarray:
    """K = axial(F^T F'), shape (n, 3): the curvature vector in the frame F."""
    w = np.einsum("nji,njk->nik", f, df)  # F^T F'
    return 0.5 * np.column_stack(
        [w[:, 2, 1] - w[:, 1, 2], w[:, 0, 2] - w[:, 2, 0], w[:, 1, 0] - w[:, 0, 1]]
    )


# -- straight ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class StraightCentreline:
    """The straight reference r0(S) = origin + S direction, S in [0, length].

    The reference frame: e3 = direction (unit), e1(0) = the part of ``first_axis`` orthogonal to
    the direction (normalised; None picks the coordinate axis least aligned with the direction,
    E2 for direction E1), e2 = e3 x e1; with the constant pre-twist rate ``twist_rate`` tau0,
    e1 and e2 rotate about the tangent by the angle tau0 S. Curvature K0 = (0, 0, tau0).
    """

    origin: np.ndarray
    direction: np.ndarray
    length: float
    first_axis: np.ndarray | None = None
    twist_rate: float = 0.0

    def position(self, s: np.ndarray) -> np.ndarray:
        """r0(S), shape (n, 3)."""
        return self.origin[None, :] + np.asarray(s)[:, None] * self.direction[None, :]

    def tangent(self, s: np.ndarray) -> np.ndarray:
        """r0'(S) (unit), shape (n, 3)."""
        return np.tile(self.direction, (np.asarray(s).size, 1))

    def frame(self, s: np.ndarray) -> np.ndarray:
        """[e1 | e2 | e3](S), shape (n, 3, 3); e1, e2 turned by tau0 S about e3."""
        s = _arc_lengths(s)
        e3 = _unit("direction", self.direction)
        a1 = _perpendicular("first_axis", e3, self.first_axis)
        a2 = np.cross(e3, a1)
        c, sn = np.cos(self.twist_rate * s)[:, None], np.sin(self.twist_rate * s)[:, None]
        e1 = c * a1 + sn * a2
        e2 = -sn * a1 + c * a2
        return _columns(e1, e2, np.tile(e3, (s.size, 1)))

    def curvature(self, s: np.ndarray) -> np.ndarray:
        """K0 = (0, 0, tau0), shape (n, 3)."""
        return _constant((0.0, 0.0, float(self.twist_rate)), _arc_lengths(s).size)


# -- circular arcs -------------------------------------------------------------------------------


class Arc:
    """Circular arc of radius R and angle theta_max, length R theta_max.

    The arc starts at ``origin`` with the unit tangent t0 = ``start_direction`` and bends
    towards the in-plane unit vector n0, the direction from the start point to the centre
    (centre = origin + R n0). n0 is ``normal x t0`` (normalised), so that the arc turns
    counter-clockwise about ``normal`` (right-hand rule); or, when ``towards`` is given instead
    of ``normal``, the part of ``towards`` orthogonal to t0. The default is normal = E3. The
    plane normal (binormal) is b = t0 x n0 (= normal when normal is orthogonal to t0).

    With theta = S / R:

        r0(S) = origin + R sin(theta) t0 + R (1 - cos(theta)) n0,
        t(S)  = cos(theta) t0 + sin(theta) n0.

    Frame (the Frenet frame): e1 = n(S) = -sin(theta) t0 + cos(theta) n0, the in-plane normal
    towards the centre; e2 = b, the binormal (constant); e3 = t. The curvature is
    K0 = (0, 1/R, 0): bending about e2 (section axis 2, stiffness E I2), no twist.

    Args:
        radius: R > 0.
        angle: theta_max > 0 [rad] (2 pi closes the circle).
        origin: start point.
        start_direction: tangent at the start (normalised).
        normal: plane normal (rotation axis of the tangent); excludes ``towards``.
        towards: in-plane bending direction at the start; excludes ``normal``.
    """

    def __init__(
        self,
        radius: float,
        angle: float,
        origin: ArrayLike = (0.0, 0.0, 0.0),
        start_direction: ArrayLike = (1.0, 0.0, 0.0),
        normal: ArrayLike | None = None,
        towards: ArrayLike | None = None,
    ) -> None:
        self.radius = _positive("radius", radius)
        self.angle = _positive("angle", angle)
        self.length = self.radius * self.angle
        self.origin = _vector("origin", origin)
        self.start_direction = _unit("start_direction", start_direction)
        t0 = self.start_direction
        if normal is not None and towards is not None:
            raise ValueError("give either normal or towards, not both")
        if towards is not None:
            n0 = _perpendicular("towards", t0, towards)
        else:
            axis = _unit("normal", (0.0, 0.0, 1.0) if normal is None else normal)
            n0 = _perpendicular("normal x start_direction", t0, np.cross(axis, t0))
        self.bending_direction = n0
        self.normal = np.cross(t0, n0)
        self.centre = self.origin + self.radius * n0

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(radius={self.radius!r}, angle={self.angle!r}, "
            f"origin={self.origin.tolist()!r}, start_direction={self.start_direction.tolist()!r},"
            f" normal={self.normal.tolist()!r})"
        )

    def _angles(self, s: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        theta = _arc_lengths(s) / self.radius
        return np.cos(theta)[:, None], np.sin(theta)[:, None]

    def position(self, s: np.ndarray) -> np.ndarray:
        """r0(S), shape (n, 3)."""
        c, sn = self._angles(s)
        t0, n0 = self.start_direction, self.bending_direction
        return self.origin + self.radius * (sn * t0 + (1.0 - c) * n0)

    def tangent(self, s: np.ndarray) -> np.ndarray:
        """Unit tangent, shape (n, 3)."""
        c, sn = self._angles(s)
        return c * self.start_direction + sn * self.bending_direction

    def frame(self, s: np.ndarray) -> np.ndarray:
        """[n | b | t](S), shape (n, 3, 3): e1 towards the centre, e2 the binormal."""
        c, sn = self._angles(s)
        t0, n0 = self.start_direction, self.bending_direction
        e3 = c * t0 + sn * n0
        e1 = -sn * t0 + c * n0
        return _columns(e1, np.tile(self.normal, (e1.shape[0], 1)), e3)

    def curvature(self, s: np.ndarray) -> np.ndarray:
        """K0 = (0, 1/R, 0), shape (n, 3)."""
        return _constant((0.0, 1.0 / self.radius, 0.0), _arc_lengths(s).size)


class Ring(Arc):
    """Closed circle (an :class:`Arc` of angle 2 pi) of radius R about ``centre``.

    The ring lies in the plane through ``centre`` orthogonal to ``normal`` and runs
    counter-clockwise about ``normal``. It starts at centre + R u, u = the part of ``start``
    orthogonal to normal (normalised; None picks the coordinate axis least aligned with
    normal), with tangent normal x u. The frame is that of :class:`Arc`: e1 towards the centre
    (e1(0) = -u), e2 = normal, e3 = tangent; K0 = (0, 1/R, 0).

    Args:
        radius: R > 0.
        centre: centre of the circle.
        normal: plane normal (E3 by default).
        start: direction from the centre to the start point.
    """

    def __init__(
        self,
        radius: float,
        centre: ArrayLike = (0.0, 0.0, 0.0),
        normal: ArrayLike = (0.0, 0.0, 1.0),
        start: ArrayLike | None = None,
    ) -> None:
        r = _positive("radius", radius)
        axis = _unit("normal", normal)
        u = _perpendicular("start", axis, start)
        super().__init__(r, 2.0 * np.pi, _vector("centre", centre) + r * u, np.cross(axis, u), axis)

    def __repr__(self) -> str:
        return (
            f"Ring(radius={self.radius!r}, centre={self.centre.tolist()!r}, "
            f"normal={self.normal.tolist()!r})"
        )


# -- helix ---------------------------------------------------------------------------------------


class Helix:
    """Circular helix of radius R and pitch p (rise per turn), ``turns`` turns.

    With c = p / (2 pi), w = sqrt(R^2 + c^2), phi = S / w and h = +1 (right-handed) or -1
    (left-handed):

        r0(S) = origin + R cos(phi) a1 + R sin(phi) a2 + h c phi a3,

    where a3 = ``axis`` (normalised), a1 = the part of ``start`` orthogonal to a3 (normalised;
    None picks the coordinate axis least aligned with a3, E1 for a3 = E3) and a2 = a3 x a1.
    ``origin`` is on the axis, r0(0) = origin + R a1. A right-handed helix rises along +a3, a
    left-handed one (the mirror image) along -a3, by p per turn. The arc length per turn is
    2 pi w, the length 2 pi w turns.

    Frame (the Frenet frame): e1 = n = -cos(phi) a1 - sin(phi) a2 (the principal normal, towards
    the axis), e2 = b = t x n (the binormal), e3 = t. The curvature is constant,
    K0 = (0, kappa, tau) with kappa = R / w^2 and tau = h c / w^2 (the Frenet torsion; positive
    for a right-handed helix): bending about e2 (section axis 2) and twist rate tau.

    Args:
        radius: R > 0.
        pitch: p >= 0 (0 gives a multiply covered circle).
        turns: number of turns > 0 (need not be an integer).
        handedness: "right" or "left".
        axis: helix axis a3.
        origin: point on the axis at the start.
        start: direction from the axis to the start point.
    """

    def __init__(
        self,
        radius: float,
        pitch: float,
        turns: float,
        handedness: Literal["right", "left"] = "right",
        axis: ArrayLike = (0.0, 0.0, 1.0),
        origin: ArrayLike = (0.0, 0.0, 0.0),
        start: ArrayLike | None = None,
    ) -> None:
        self.radius = _positive("radius", radius)
        self.pitch = float(pitch)
        if not (np.isfinite(self.pitch) and self.pitch >= 0.0):
            raise ValueError(f"pitch must be a finite number >= 0, got {pitch!r}")
        self.turns = _positive("turns", turns)
        if handedness not in ("right", "left"):
            raise ValueError(f'handedness must be "right" or "left", got {handedness!r}')
        self.handedness = handedness
        self.origin = _vector("origin", origin)
        a3 = _unit("axis", axis)
        a1 = _perpendicular("start", a3, start)
        self.basis = np.column_stack([a1, np.cross(a3, a1), a3])  # [a1 | a2 | a3]
        self.sign = 1.0 if handedness == "right" else -1.0
        c = self.pitch / (2.0 * np.pi)
        self.rise_rate = c  # c = p / (2 pi)
        self.speed = float(np.hypot(self.radius, c))  # w = sqrt(R^2 + c^2) = dS / dphi
        self.length = 2.0 * np.pi * self.speed * self.turns
        self.kappa = self.radius / self.speed**2
        self.tau = self.sign * c / self.speed**2

    def __repr__(self) -> str:
        return (
            f"Helix(radius={self.radius!r}, pitch={self.pitch!r}, turns={self.turns!r}, "
            f"handedness={self.handedness!r}, axis={self.basis[:, 2].tolist()!r}, "
            f"origin={self.origin.tolist()!r})"
        )

    def _phi(self, s: ArrayLike) -> np.ndarray:
        return _arc_lengths(s) / self.speed

    def position(self, s: np.ndarray) -> np.ndarray:
        """r0(S), shape (n, 3)."""
        phi = self._phi(s)
        local = np.column_stack(
            [self.radius * np.cos(phi), self.radius * np.sin(phi), self.sign * self.rise_rate * phi]
        )
        return self.origin + local @ self.basis.T

    def tangent(self, s: np.ndarray) -> np.ndarray:
        """Unit tangent, shape (n, 3)."""
        phi = self._phi(s)
        r, hc = self.radius, self.sign * self.rise_rate
        local = np.column_stack([-r * np.sin(phi), r * np.cos(phi), np.full(phi.shape, hc)])
        return local @ self.basis.T / self.speed

    def frame(self, s: np.ndarray) -> np.ndarray:
        """[n | b | t](S), shape (n, 3, 3)."""
        phi = self._phi(s)
        c, sn = np.cos(phi), np.sin(phi)
        r, hc, w = self.radius, self.sign * self.rise_rate, self.speed
        n = np.column_stack([-c, -sn, np.zeros_like(c)])
        b = np.column_stack([hc * sn, -hc * c, np.full(c.shape, r)]) / w
        t = np.column_stack([-r * sn, r * c, np.full(c.shape, hc)]) / w
        return self.basis @ _columns(n, b, t)

    def curvature(self, s: np.ndarray) -> np.ndarray:
        """K0 = (0, kappa, tau), shape (n, 3)."""
        return _constant((0.0, self.kappa, self.tau), _arc_lengths(s).size)


# -- spline through points -----------------------------------------------------------------------

#: Gauss-Legendre rule for the arc-length integrals (per sub-interval).
_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(20)
#: Arc lengths inverted per call of PolylineCurve.parameter (bounds the work arrays).
_CHUNK = 8192


def double_reflection(points: np.ndarray, tangents: np.ndarray, r0: np.ndarray) -> np.ndarray:
    """Rotation-minimising (Bishop) transport of the normal r0 along sampled points and unit
    tangents (W. Wang, B. Juettler, D. Zheng, Y. Liu, ACM TOG 27 (2008): the double-reflection
    method, fourth-order accurate in the spacing). Returns the (n, 3) transported normals."""
    x, t = np.asarray(points, dtype=float), np.asarray(tangents, dtype=float)
    r = np.empty_like(x)
    r[0] = r0
    for i in range(x.shape[0] - 1):
        v1 = x[i + 1] - x[i]
        c1 = v1 @ v1
        if c1 <= 1e-300:  # coincident points: nothing to reflect
            r_l, t_l = r[i], t[i]
        else:
            r_l = r[i] - (2.0 / c1) * (v1 @ r[i]) * v1
            t_l = t[i] - (2.0 / c1) * (v1 @ t[i]) * v1
        v2 = t[i + 1] - t_l
        c2 = v2 @ v2
        r_next = r_l if c2 <= 1e-300 else r_l - (2.0 / c2) * (v2 @ r_l) * v2
        r_next = r_next - (r_next @ t[i + 1]) * t[i + 1]  # remove round-off drift
        r[i + 1] = r_next / np.linalg.norm(r_next)
    return r


class PolylineCurve:
    """A C2 cubic-spline centreline through given points, parametrised by true arc length.

    The points p_0, ..., p_m are interpolated by the cubic spline x(u) of
    ``scipy.interpolate.CubicSpline`` over the chord-length parameter u_i = sum |p_j - p_(j-1)|
    (bc_type "not-a-knot" by default). The arc length s(u) = int |x'(u)| du is computed by
    composite Gauss-Legendre quadrature, refined until converged to ~1e-15 relative, and
    inverted by a safeguarded Newton iteration, so that ``position(S) = x(u(S))`` and
    ``tangent(S) = x'/|x'|`` are those of the spline with S its true arc length (the spline
    passes through p_i at S = ``knot_arc_lengths[i]``). Beyond [0, length] the spline's end
    polynomials are extrapolated.

    Frame: rotation-minimising (Bishop) transport of e1(0) = the part of ``normal`` orthogonal
    to t(0) (None picks the coordinate axis least aligned with t(0)), computed by the
    double-reflection method (W. Wang, B. Juettler, D. Zheng, Y. Liu, "Computation of rotation
    minimizing frames", ACM Trans. Graph. 27(1), 2008) on a fine grid (``frame_resolution``
    steps per spline interval), interpolated by a cubic spline g(S) and projected,
    e1 = (g - (g.t) t) / |g - (g.t) t|, e2 = e3 x e1, e3 = t. The curvature is that of this
    smooth frame, K0 = axial(F^T F'), computed analytically from the splines: K0_3 (the twist)
    vanishes up to the O(h^4) discretisation error of the transport and (K0_1, K0_2) are the
    Bishop curvatures, |(K0_1, K0_2)| = the curvature of the spline. The Bishop frame of a
    closed curve does not close in general (holonomy).

    Build with :meth:`from_points` or :meth:`from_file`.
    """

    def __init__(
        self,
        points: np.ndarray,
        bc_type: str = "not-a-knot",
        normal: ArrayLike | None = None,
        frame_resolution: int = 16,
    ) -> None:
        points = np.array(points, dtype=np.float64)
        if points.ndim != 2 or points.shape[1] != 3 or points.shape[0] < 2:
            raise ValueError(f"points must have shape (m, 3), m >= 2, got {points.shape}")
        if not np.all(np.isfinite(points)):
            raise ValueError("points must be finite")
        chords = np.linalg.norm(np.diff(points, axis=0), axis=1)
        if np.any(chords <= 1e-12 * max(chords.max(), 1e-300)):
            raise ValueError("consecutive points must be distinct")
        if int(frame_resolution) < 1:
            raise ValueError("frame_resolution must be >= 1")
        self.points = points
        self.bc_type = bc_type
        u = np.concatenate([[0.0], np.cumsum(chords)])
        self._u = u
        from scipy.interpolate import CubicSpline  # only for point curves (start-up time)

        self._x = CubicSpline(u, points, axis=0, bc_type=bc_type)
        self._dx = self._x.derivative(1)
        self._ddx = self._x.derivative(2)

        # Composite Gauss rule: split every spline interval into 2^j equal pieces, j increased
        # until the interval lengths settle; keep the arc lengths at all the piece edges.
        pieces = 1
        lengths = self._gauss(u[:-1], u[1:])
        while pieces < 1024:
            pieces *= 2
            edges = u[:-1, None] + np.diff(u)[:, None] * (np.arange(pieces + 1) / pieces)
            parts = self._gauss(edges[:, :-1].ravel(), edges[:, 1:].ravel()).reshape(-1, pieces)
            finer = parts.sum(axis=1)
            converged = np.max(np.abs(finer - lengths)) <= 2e-15 * finer.sum()
            lengths = finer
            if converged:
                break
        self._edge_u = np.concatenate([edges[:, :-1].ravel(), u[-1:]])
        self._edge_s = np.concatenate([[0.0], np.cumsum(parts.ravel())])
        #: Arc lengths S_i of the given points along the spline.
        self.knot_arc_lengths = self._edge_s[::pieces].copy()
        self.length = float(self.knot_arc_lengths[-1])
        self._build_frame(normal, int(frame_resolution))

    # -- construction ----------------------------------------------------------------------
    @classmethod
    def from_points(
        cls,
        points: ArrayLike,
        *,
        bc_type: str = "not-a-knot",
        normal: ArrayLike | None = None,
        frame_resolution: int = 16,
    ) -> PolylineCurve:
        """The spline centreline through ``points``, shape (m, 3), m >= 2.

        Args:
            points: the points in order.
            bc_type: end conditions of ``scipy.interpolate.CubicSpline`` ("not-a-knot",
                "natural", "clamped", or "periodic" for a closed curve, points[0] = points[-1]).
            normal: initial first frame axis (projected orthogonal to the initial tangent).
            frame_resolution: double-reflection steps per spline interval.
        """
        return cls(np.asarray(points, dtype=np.float64), bc_type, normal, frame_resolution)

    @classmethod
    def from_file(cls, path: str, **kwargs) -> ReferenceCurve:
        """The centreline of a file: a gmsh geometry (.geo, .brep, .step, .stp), read by
        :func:`fenics_rods.meshes.gmsh_curve.read_gmsh_curve` (exact, not a spline), or else
        the spline through the points of a text file (``numpy.loadtxt``, 3 columns)."""
        from fenics_rods.meshes import gmsh_curve  # imports curves: not at the top

        if str(path).lower().endswith(gmsh_curve.GEOMETRY_SUFFIXES):
            return gmsh_curve.read_gmsh_curve(path, **kwargs)
        return cls.from_points(np.loadtxt(path, ndmin=2), **kwargs)

    def __repr__(self) -> str:
        return f"PolylineCurve(points={len(self.points)}, length={self.length!r})"

    # -- arc length ------------------------------------------------------------------------
    def _speed(self, u: np.ndarray) -> np.ndarray:
        return np.linalg.norm(self._dx(u), axis=-1)

    def _gauss(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """int_lo^hi |x'(u)| du, elementwise, by one Gauss-Legendre rule."""
        half = 0.5 * (hi - lo)[:, None]
        nodes = 0.5 * (lo + hi)[:, None] + half * _GAUSS_X
        values = self._speed(nodes.reshape(-1)).reshape(nodes.shape)
        return half[:, 0] * (values @ _GAUSS_W)

    def _arc_length_at(self, u: np.ndarray) -> np.ndarray:
        """s(u): the tabulated value at the piece edge below u plus one Gauss rule."""
        edges = self._edge_u
        j = np.clip(np.searchsorted(edges, u, side="right") - 1, 0, edges.size - 2)
        return self._edge_s[j] + self._gauss(edges[j], u)

    def parameter(self, s: ArrayLike) -> np.ndarray:
        """The spline parameter u(S) (chord-length scale) at the arc lengths S, shape (n,).

        Newton's method on s(u) = S, safeguarded by bisection inside the bracketing piece.
        """
        s = _arc_lengths(s)
        if s.size > _CHUNK:
            return np.concatenate(
                [self.parameter(s[i : i + _CHUNK]) for i in range(0, s.size, _CHUNK)]
            )
        eu, es = self._edge_u, self._edge_s
        last = eu.size - 2
        j = np.clip(np.searchsorted(es, s, side="right") - 1, 0, last)
        lo = np.where(j == 0, -np.inf, eu[j])
        hi = np.where(j == last, np.inf, eu[j + 1])
        x = eu[j] + (s - es[j]) / (es[j + 1] - es[j]) * (eu[j + 1] - eu[j])
        tol = 1e-13 * eu[-1]
        for _ in range(60):
            f = self._arc_length_at(x) - s
            lo = np.where(f <= 0.0, np.maximum(lo, x), lo)
            hi = np.where(f >= 0.0, np.minimum(hi, x), hi)
            newton = x - f / self._speed(x)
            inside = (newton >= lo) & (newton <= hi)
            mid = np.where(np.isfinite(lo) & np.isfinite(hi), 0.5 * (lo + hi), newton)
            step = np.where(inside, newton, mid)
            done = np.max(np.abs(step - x), initial=0.0) <= tol
            x = step
            if done:
                break
        return x

    def resample(self, elements: int) -> np.ndarray:
        """Arc lengths of elements + 1 points of equal arc-length spacing, 0 to length.

        Since S is the true arc length this is ``np.linspace(0, length, elements + 1)``; the
        cells between them have equal arc length along the spline.
        """
        if int(elements) < 1:
            raise ValueError(f"elements must be >= 1, got {elements!r}")
        return np.linspace(0.0, self.length, int(elements) + 1)

    # -- geometry --------------------------------------------------------------------------
    def position(self, s: np.ndarray) -> np.ndarray:
        """x(u(S)), shape (n, 3)."""
        return self._x(self.parameter(s))

    def tangent(self, s: np.ndarray) -> np.ndarray:
        """x'(u) / |x'(u)| at u(S), shape (n, 3)."""
        d = self._dx(self.parameter(s))
        return d / np.linalg.norm(d, axis=1)[:, None]

    def _tangent_and_derivative(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """t and t' = dt/dS = (x'' - (t.x'') t) / |x'|^2, each (n, 3)."""
        u = self.parameter(s)
        d, dd = self._dx(u), self._ddx(u)
        speed = np.linalg.norm(d, axis=1)[:, None]
        t = d / speed
        return t, (dd - _dot(t, dd)[:, None] * t) / speed**2

    def _build_frame(self, normal: ArrayLike | None, resolution: int) -> None:
        """Double-reflection transport of e1 on a fine grid, then its cubic spline g(S)."""
        u, knots = self._u, self.knot_arc_lengths
        fraction = np.arange(resolution) / resolution
        grid_u = np.concatenate([(u[:-1, None] + np.diff(u)[:, None] * fraction).ravel(), u[-1:]])
        grid_s = np.concatenate([self._arc_length_at(grid_u[:-1]), knots[-1:]])
        x = self._x(grid_u)
        d = self._dx(grid_u)
        t = d / np.linalg.norm(d, axis=1)[:, None]
        r = double_reflection(x, t, _perpendicular("normal", t[0], normal))
        from scipy.interpolate import CubicSpline  # only for point curves (start-up time)

        self._g = CubicSpline(grid_s, r, axis=0)
        self._dg = self._g.derivative(1)

    def _frame_and_derivative(self, s: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        s = _arc_lengths(s)
        t, dt = self._tangent_and_derivative(s)
        g, dg = self._g(s), self._dg(s)
        return carried_frame(t, dt, g, dg)

    def frame(self, s: np.ndarray) -> np.ndarray:
        """Rotation-minimising [e1 | e2 | e3](S), shape (n, 3, 3)."""
        return self._frame_and_derivative(s)[0]

    def curvature(self, s: np.ndarray) -> np.ndarray:
        """K0 = axial(F^T F') of :meth:`frame`, shape (n, 3)."""
        return frame_curvature(*self._frame_and_derivative(s))
