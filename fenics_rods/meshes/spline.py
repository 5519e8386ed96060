"""A reference centreline through given points: a C2 cubic spline in true arc length (NumPy,
SciPy when built)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from fenics_rods.meshes.frames import (
    arc_lengths,
    carried_frame,
    double_reflection,
    frame_curvature,
    perpendicular,
    row_dot,
)

#: Gauss-Legendre rule for the arc-length integrals (per sub-interval).
_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(20)
#: Arc lengths inverted per call of SplineCurve.parameter (bounds the work arrays).
_CHUNK = 8192


class SplineCurve:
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

    Build with :meth:`from_points`; :func:`fenics_rods.meshes.files.read_curve` reads one from a
    text file of points.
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
    ) -> SplineCurve:
        """The spline centreline through ``points``, shape (m, 3), m >= 2.

        Args:
            points: the points in order.
            bc_type: end conditions of ``scipy.interpolate.CubicSpline`` ("not-a-knot",
                "natural", "clamped", or "periodic" for a closed curve, points[0] = points[-1]).
            normal: initial first frame axis (projected orthogonal to the initial tangent).
            frame_resolution: double-reflection steps per spline interval.
        """
        return cls(np.asarray(points, dtype=np.float64), bc_type, normal, frame_resolution)

    def __repr__(self) -> str:
        return f"SplineCurve(points={len(self.points)}, length={self.length!r})"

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
        s = arc_lengths(s)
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
        return t, (dd - row_dot(t, dd)[:, None] * t) / speed**2

    def _build_frame(self, normal: ArrayLike | None, resolution: int) -> None:
        """Double-reflection transport of e1 on a fine grid, then its cubic spline g(S)."""
        u, knots = self._u, self.knot_arc_lengths
        fraction = np.arange(resolution) / resolution
        grid_u = np.concatenate([(u[:-1, None] + np.diff(u)[:, None] * fraction).ravel(), u[-1:]])
        grid_s = np.concatenate([self._arc_length_at(grid_u[:-1]), knots[-1:]])
        x = self._x(grid_u)
        d = self._dx(grid_u)
        t = d / np.linalg.norm(d, axis=1)[:, None]
        r = double_reflection(x, t, perpendicular("normal", t[0], normal))
        from scipy.interpolate import CubicSpline  # only for point curves (start-up time)

        self._g = CubicSpline(grid_s, r, axis=0)
        self._dg = self._g.derivative(1)

    def _frame_and_derivative(self, s: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        s = arc_lengths(s)
        t, dt = self._tangent_and_derivative(s)
        g, dg = self._g(s), self._dg(s)
        return carried_frame(t, dt, g, dg)

    def frame(self, s: np.ndarray) -> np.ndarray:
        """Rotation-minimising [e1 | e2 | e3](S), shape (n, 3, 3)."""
        return self._frame_and_derivative(s)[0]

    def curvature(self, s: np.ndarray) -> np.ndarray:
        """K0 = axial(F^T F') of :meth:`frame`, shape (n, 3)."""
        return frame_curvature(*self._frame_and_derivative(s))
