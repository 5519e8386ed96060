"""Centrelines from exact parametrisations r(t), as piecewise Chebyshev series in arc length.

Given only point evaluations of smooth segments r_i(t), t in [0, 1] (CAD curves read by gmsh,
or any NumPy function), :class:`ParametricCurve` builds x(S) with S the true arc length, and the
contract of :class:`fenics_rods.meshes.curves.Curve` (position, tangent, frame, curvature).

Why Chebyshev series and not a spline through samples: a cubic spline through points h apart
gives the curvature to O(h^2) only (1e-8 needs ~1e4 points per radian), while the Chebyshev
interpolant of an analytic piece (a line, a circle, a helix, an ellipse) converges
geometrically with its degree, so that 25 values per piece give positions, tangents and
curvatures to round-off. Where a spline's derivative jumps (a knot) the pieces are cut there,
found by an edge detector, so that no polynomial straddles a knot.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence

import numpy as np
from numpy.polynomial import chebyshev as cheb
from numpy.typing import ArrayLike

from fenics_rods.meshes.frames import (
    arc_lengths,
    carried_frame,
    frame_curvature,
    perpendicular,
    row_dot,
)

log = logging.getLogger(__name__)

#: A segment r(t), t in [0, 1]: an array of n values of t gives the (n, 3) points.
Segment = Callable[[np.ndarray], np.ndarray]

# Chebyshev interpolation of degree _N at the points of the second kind, ends included, so that
# neighbouring pieces share their end points exactly.
_N = 24
_NODES = -np.cos(np.pi * np.arange(_N + 1) / _N)  # ascending from -1 to 1; _NODES[_N // 2] = 0
_VANDERMONDE = cheb.chebvander(_NODES, _N)
_FIT = np.linalg.inv(_VANDERMONDE)  # values at _NODES -> Chebyshev coefficients
#: d/dz at _NODES of the interpolant of values at _NODES.
_DIFF = cheb.chebvander(_NODES, _N - 1) @ cheb.chebder(np.eye(_N + 1), axis=0) @ _FIT
_EPS = np.finfo(float).eps
#: The last three Chebyshev coefficients of a resolved piece, relative to its size.
_TAIL = 1e-13
#: Cuts of a segment's parameter before a piece is kept unresolved.
_MAX_DEPTH = 40
_MAX_PIECES = 10000


def _clenshaw(c: np.ndarray, z: np.ndarray) -> np.ndarray:
    """sum_k c[:, k] T_k(z), vectorised: c (n, K, ...) and z (n,) give (n, ...)."""
    z = z.reshape(z.shape + (1,) * (c.ndim - 2))
    b1 = np.zeros_like(c[:, 0])
    b2 = np.zeros_like(b1)
    for k in range(c.shape[1] - 1, 0, -1):
        b1, b2 = 2.0 * z * b1 - b2 + c[:, k], b1
    return z * b1 - b2 + c[:, 0]


def _fit(values: np.ndarray) -> np.ndarray:
    """Chebyshev coefficients (m, _N + 1, ...) of the values (m, _N + 1, ...) at _NODES."""
    return np.einsum("kj,mj...->mk...", _FIT, values)


def _tail(c: np.ndarray) -> np.ndarray:
    """The size of the last three coefficients of each series, shape (m,)."""
    return np.linalg.norm(c[:, -3:].reshape(c.shape[0], 3, -1), axis=2).max(axis=1)


def _points(r: Segment, t: np.ndarray) -> np.ndarray:
    """r at the parameters t (any shape), shape t.shape + (3,)."""
    x = np.asarray(r(t.reshape(-1)), dtype=np.float64).reshape(t.shape + (3,))
    if not np.all(np.isfinite(x)):
        raise ValueError("the parametrisation gave points that are not finite")
    return x


def _edge(r: Segment, a: float, b: float) -> float:
    """Where to cut [a, b]: at its strongest local loss of smoothness, else at its middle.

    A simplified edge detector after Pachon, Platte and Trefethen (IMA J. Numer. Anal. 30,
    2010): the fourth differences of r on 51 points peak where the curve is least smooth (a
    spline knot, a jump of curvature, a corner). While one peak stands out, 4 times above all
    those away from it, the search zooms into that peak's stencil, until round-off hides it:
    a knot where r''' jumps by J is placed to about (eps |r| / J)^(1/3), a curvature jump
    J2 to (eps |r| / J2)^(1/2).
    """
    cut, lo, hi = 0.5 * (a + b), a, b
    for _ in range(30):
        t = np.linspace(lo, hi, 51)
        d4 = np.linalg.norm(np.diff(_points(r, t), n=4, axis=0), axis=1)
        j = int(np.argmax(d4))
        away = np.concatenate([d4[: max(j - 4, 0)], d4[j + 5 :]])
        if away.size == 0 or d4[j] <= 4.0 * away.max():
            break
        lo, hi = t[j], t[j + 4]
        cut = 0.5 * (lo + hi)
        if hi - lo <= 8.0 * _EPS * max(abs(lo), abs(hi), 1.0):
            break
    return cut


class ParametricCurve:
    """A centreline through parametrised segments, piecewise Chebyshev in true arc length.

    The segments r_i(t), t in [0, 1], follow each other (their ends should meet; this is not
    checked here). Each is cut into pieces [t_a, t_b], at the middle or where
    :func:`_edge` finds a knot, until on every piece

    1. the degree-24 Chebyshev interpolant of r(t) at the Chebyshev points has its last three
       coefficients below 1e-13 of the piece's size (plus 64 eps of the coordinates, their
       round-off);
    2. so has the interpolant of the speed |dr/dt| (from the derivative of 1), whose exact
       integral gives the arc length s(t) along the piece;
    3. the points r(t_j) at t_j = s^(-1)(S_j), for Chebyshev points S_j in arc length (Newton
       on s(t) = S_j), have an interpolant x(S) resolved in the same sense, with |x'| = 1 to
       1e-10.

    So S is the true arc length of x, and positions, tangents t = x'/|x'| and curvature
    vectors t' come from the series: exact up to round-off where the curve is analytic. Series
    coefficients below the coordinates' round-off are dropped (the k-th derivative of T_n grows
    like n^(2k) at the ends, so that noise there only spoils derivatives). A piece still
    unresolved after 40 cuts is kept if its tangent turns by less than ``angle_tolerance``
    (the curvature jumps there); a larger turn across a piece, or between two pieces or
    segments, is a corner, which a C1 (Hermite) rod cannot take: ValueError.

    Frame: rotation-minimising (Bishop), as for SplineCurve: e1(0) = the part of ``normal``
    orthogonal to t(0) (None: the coordinate axis least aligned with t(0)), transported by the
    ODE of parallel transport g' = -(g . t') t, solved on every piece by Chebyshev collocation
    at the same points (spectral, like x) and continued from piece to piece; then projected,
    e1 = (g - (g.t) t) / |g - (g.t) t|, e2 = e3 x e1, e3 = t. The curvature is that of this
    frame, K0 = axial(F^T F'): K0_3, the twist, vanishes to round-off, and (K0_1, K0_2) are the
    Bishop curvatures, |(K0_1, K0_2)| = |t'|.

    Measured (tests/test_gmsh_curve.py): circles against curves.Arc, positions 1e-15, tangents
    and frames 2e-14, K0 1e-12 relative to 1/R; a helix against curves.Helix and its exact
    Bishop frame, 5e-14 and 6e-12; an OpenCASCADE B-spline against gmsh's own evaluation,
    positions 5e-15, tangents 1e-12, twist 1e-11 and curvature 2e-8 at its knots (placed to
    ~1e-9 by the edge detector; 1e-9 between them).

    Args:
        segments: the parametrisations r_i(t), t in [0, 1], in path order.
        normal: the first frame axis at the start (made orthogonal to the tangent).
        angle_tolerance: the largest tangent turn [rad] accepted at a point.
        labels: names of the segments for error messages (default "segment i").
    """

    def __init__(
        self,
        segments: Sequence[Segment],
        normal: ArrayLike | None = None,
        angle_tolerance: float = 1e-6,
        labels: Sequence[str] | None = None,
    ) -> None:
        if len(segments) == 0:
            raise ValueError("a curve needs at least one segment")
        self.labels = tuple(labels or (f"segment {i + 1}" for i in range(len(segments))))
        self.angle_tolerance = float(angle_tolerance)
        #: The file the curve was read from, if any (set by the reader).
        self.source: str | None = None
        #: The file's curves in path order as (tag, reversed), if any (set by the reader).
        self.chain: tuple[tuple[int, bool], ...] = ()
        parts = [_sample(r) for r in segments]
        self._segment = np.concatenate([np.full(p[0].size, i) for i, p in enumerate(parts)])
        self._ell, self._centre, c, self._resolved = (
            np.concatenate([p[i] for p in parts]) for i in range(4)
        )
        scale = (2.0 / self._ell)[:, None, None]  # dz/dS
        self._c0 = c
        self._c1 = cheb.chebder(c, axis=1) * scale
        self._c2 = cheb.chebder(c, m=2, axis=1) * scale**2
        self._breaks = np.concatenate([[0.0], np.cumsum(self._ell)])
        self.length = float(self._breaks[-1])
        self._check_corners()
        self._transport(normal)

    def __repr__(self) -> str:
        return (
            f"ParametricCurve(segments={len(self.labels)}, pieces={self.pieces}, "
            f"length={self.length!r})"
        )

    @property
    def pieces(self) -> int:
        """The number of Chebyshev pieces."""
        return int(self._ell.size)

    def _check_corners(self) -> None:
        """Tangent turns between pieces and across unresolved pieces below angle_tolerance."""
        ones = np.ones(self.pieces)
        start, end = _clenshaw(self._c1, -ones), _clenshaw(self._c1, ones)
        start /= np.linalg.norm(start, axis=1)[:, None]
        end /= np.linalg.norm(end, axis=1)[:, None]
        turns = [(end[i], start[i + 1], i) for i in range(self.pieces - 1)]
        turns += [(start[i], end[i], i) for i in np.flatnonzero(~self._resolved)]
        for u, v, i in turns:
            angle = float(np.arctan2(np.linalg.norm(np.cross(u, v)), u @ v))
            if angle > self.angle_tolerance:
                first, second = self._segment[i], self._segment[min(i + 1, self.pieces - 1)]
                where = f"on {self.labels[first]}"
                if second != first and self._resolved[i]:
                    where = f"between {self.labels[first]} and {self.labels[second]}"
                point = self._centre[i] + _clenshaw(self._c0[i : i + 1], ones[:1])[0]
                raise ValueError(
                    f"the curve has a corner (its tangent turns by {np.degrees(angle):.3g} "
                    f"degrees) {where} near {np.round(point, 6).tolist()}: a rod centreline "
                    "needs a continuous tangent"
                )
        if not np.all(self._resolved):
            log.debug("curvature jumps inside %d pieces", np.count_nonzero(~self._resolved))

    # -- geometry --------------------------------------------------------------------------
    def _locate(
        self, s: ArrayLike, piece: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Piece index k and local z in [-1, 1] of each S (``piece`` forces k: one-sided)."""
        s = arc_lengths(s)
        k = np.searchsorted(self._breaks, s, side="right") - 1 if piece is None else piece
        k = np.clip(k, 0, self.pieces - 1)
        return k, 2.0 * (s - self._breaks[k]) / self._ell[k] - 1.0

    def position(self, s: np.ndarray) -> np.ndarray:
        """x(S), shape (n, 3)."""
        k, z = self._locate(s)
        return self._centre[k] + _clenshaw(self._c0[k], z)

    def tangent(self, s: np.ndarray) -> np.ndarray:
        """x'(S) / |x'(S)|, shape (n, 3)."""
        k, z = self._locate(s)
        d = _clenshaw(self._c1[k], z)
        return d / np.linalg.norm(d, axis=1)[:, None]

    def _tangent_and_derivative(
        self, s: ArrayLike, piece: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """t and t' = (x'' - (t.x'') t) / |x'|, each (n, 3)."""
        k, z = self._locate(s, piece)
        d, dd = _clenshaw(self._c1[k], z), _clenshaw(self._c2[k], z)
        speed = np.linalg.norm(d, axis=1)[:, None]
        t = d / speed
        return t, (dd - row_dot(t, dd)[:, None] * t) / speed

    # -- frame -----------------------------------------------------------------------------
    def _transport(self, normal: ArrayLike | None) -> None:
        """Series of the parallel-transported normal g on every piece.

        On a piece, with D the Chebyshev differentiation matrix at the nodes z_j and dS/dz =
        ell / 2, collocation of g' = A g, A = -t t'^T, reads (2 / ell) D G - diag(A_j) G = 0
        at z_1 ... z_N, with G_0 = g at the piece's start. Its solution is linear in G_0,
        G = P G_0 with P (3 (N+1) x 3) solved for all pieces at once (:func:`_propagators`),
        then chained from piece to piece.
        """
        m, n = self.pieces, _N + 1
        s = self._breaks[:-1, None] + 0.5 * self._ell[:, None] * (1.0 + _NODES)
        piece = np.repeat(np.arange(m), n)
        t, dt = self._tangent_and_derivative(s.reshape(-1), piece)
        t, dt = t.reshape(m, n, 3), dt.reshape(m, n, 3)
        propagate = np.concatenate(
            [
                _propagators(t[i : i + 256], dt[i : i + 256], self._ell[i : i + 256])
                for i in range(0, m, 256)
            ]
        )
        g = np.empty((m, n, 3))
        g_start = perpendicular("normal", t[0, 0], normal)
        for k in range(m):
            # g . t is conserved by the transport: start normal to this piece's own tangent
            # (a tangent may turn, by less than angle_tolerance, between pieces)
            g_start = g_start - (g_start @ t[k, 0]) * t[k, 0]
            g[k] = propagate[k] @ (g_start / np.linalg.norm(g_start))
            g_start = g[k, -1]
        scale = (2.0 / self._ell)[:, None, None]
        self._g0 = _fit(g)
        self._g1 = cheb.chebder(self._g0, axis=1) * scale

    def _frame_and_derivative(self, s: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        k, z = self._locate(s)
        t, dt = self._tangent_and_derivative(s)
        g, dg = _clenshaw(self._g0[k], z), _clenshaw(self._g1[k], z)
        return carried_frame(t, dt, g, dg)

    def frame(self, s: np.ndarray) -> np.ndarray:
        """Rotation-minimising [e1 | e2 | e3](S), shape (n, 3, 3)."""
        return self._frame_and_derivative(s)[0]

    def curvature(self, s: np.ndarray) -> np.ndarray:
        """K0 = axial(F^T F') of :meth:`frame`, shape (n, 3)."""
        return frame_curvature(*self._frame_and_derivative(s))


def _propagators(t: np.ndarray, dt: np.ndarray, ell: np.ndarray) -> np.ndarray:
    """P (m, _N + 1, 3, 3) with G_j = P_j G_0 solving the collocated transport on m pieces.

    Rows z_1 ... z_N: (2 / ell) sum_i D_ji G_i - A_j G_j = 0 with A_j = -t_j t'_j^T; row z_0:
    G_0 = the start value (identity columns).
    """
    m, n = ell.size, _N + 1
    system = np.einsum("mij,ab->miajb", (2.0 / ell)[:, None, None] * _DIFF, np.eye(3))
    j = np.arange(n)
    system[:, j, :, j, :] += np.einsum("mja,mjb->jmab", t, dt)  # - A_j
    system[:, 0] = 0.0
    system[:, 0, :, 0, :] = np.eye(3)
    rhs = np.zeros((m, n, 3, 3))
    rhs[:, 0] = np.eye(3)
    solution = np.linalg.solve(system.reshape(m, 3 * n, 3 * n), rhs.reshape(m, 3 * n, 3))
    return solution.reshape(m, n, 3, 3)


def _sample(r: Segment) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The pieces of one segment, in order: arc lengths (m,), centres (m, 3), series of
    x(S) - centre in the local z in [-1, 1] (m, _N + 1, 3), resolved flags (m,)."""
    done: list[tuple[float, float, np.ndarray, np.ndarray, bool]] = []
    work = [(0.0, 0.5, 0), (0.5, 1.0, 0)]
    while work:
        if len(done) + len(work) > _MAX_PIECES:
            raise ValueError(f"the curve needs more than {_MAX_PIECES} Chebyshev pieces")
        lo, hi = (np.array([w[i] for w in work]) for i in (0, 1))
        mid, half = 0.5 * (lo + hi)[:, None], 0.5 * (hi - lo)[:, None]
        x = _points(r, mid + half * _NODES)
        centre = x[:, _N // 2].copy()
        noise = 64.0 * _EPS * np.abs(x).max(axis=(1, 2))
        y = x - centre[:, None]
        cu = _fit(y)
        ok = _tail(cu) <= _TAIL * np.abs(y).max(axis=(1, 2)) + noise
        # the speed |dr/dz| in the local z, and its integral s(z) from the piece's start
        speed = np.linalg.norm(np.einsum("ij,mjd->mid", _DIFF, y), axis=2)
        if np.any(speed <= 0.0):
            raise ValueError("the parametrisation has a point of zero speed")
        cs = _fit(speed)
        ok &= _tail(cs) <= _TAIL * speed.max(axis=1) + _N**2 * noise
        integral = cheb.chebint(cs, lbnd=-1, axis=1)
        ell = integral.sum(axis=1)  # s(1), as T_k(1) = 1
        # z_j with s(z_j) = ell (1 + node_j) / 2: Newton from the nodes themselves
        target = ell[:, None] * 0.5 * (1.0 + _NODES)
        z = np.tile(_NODES, (ell.size, 1))
        for _ in range(50):
            f = cheb.chebval(z.T, integral.T, tensor=False).T - target
            step = f / cheb.chebval(z.T, cs.T, tensor=False).T
            z = np.clip(z - step, -1.0, 1.0)
            if np.abs(step).max() <= 4.0 * _EPS:
                break
        z[:, 0], z[:, -1] = -1.0, 1.0
        ok &= np.all(np.diff(z, axis=1) > 0.0, axis=1)
        xs = _points(r, mid + half * z) - centre[:, None]
        c = _fit(xs)
        ok &= _tail(c) <= _TAIL * np.abs(xs).max(axis=(1, 2)) + noise
        below = np.linalg.norm(c, axis=2) <= (noise / 64.0)[:, None]  # round-off: drop
        c[np.flip(np.cumprod(np.flip(below, axis=1), axis=1), axis=1).astype(bool)] = 0.0
        unit = np.linalg.norm(np.einsum("ij,mjd->mid", _DIFF, xs), axis=2) * (2.0 / ell)[:, None]
        ok &= np.abs(unit - 1.0).max(axis=1) <= 1e-10 + _N**2 * noise / ell
        follow = []
        for i, (a, b, depth) in enumerate(work):
            if ok[i] or depth >= _MAX_DEPTH:
                done.append((a, ell[i], centre[i], c[i], bool(ok[i])))
            else:
                cut = _edge(r, a, b)
                follow += [(a, cut, depth + 1), (cut, b, depth + 1)]
        work = follow
    done.sort(key=lambda d: d[0])
    return tuple(np.array([d[i] for d in done]) for i in range(1, 5))  # type: ignore[return-value]
