"""Reference centrelines as NumPy functions of the true arc length S (no DOLFINx): the
:class:`Curve` contract, and the straight, circular and helical curves in closed form.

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

Here: :class:`StraightCentreline`, :class:`Arc`, :class:`Ring`, :class:`Helix`. Elsewhere: the
spline through points (:class:`fenics_rods.meshes.spline.SplineCurve`), exact parametrisations
and gmsh files (:mod:`fenics_rods.meshes.parametric`, :mod:`fenics_rods.meshes.gmsh_curve`),
and :func:`fenics_rods.meshes.files.read_curve`, which reads either kind of file.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

from fenics_rods.meshes.frames import (
    arc_lengths,
    columns,
    finite_vector,
    perpendicular,
    unit_vector,
)


@runtime_checkable
class Curve(Protocol):
    """A reference centreline with its material frame, parametrised by true arc length (the
    contract above); every curve class of fenics_rods.meshes satisfies it."""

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


def _positive(name: str, value: float) -> float:
    value = float(value)
    if not (np.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be a positive finite number, got {value!r}")
    return value


def _constant(k: Sequence[float], n: int) -> np.ndarray:
    return np.tile(np.asarray(k, dtype=np.float64), (n, 1))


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
        s = arc_lengths(s)
        e3 = unit_vector("direction", self.direction)
        a1 = perpendicular("first_axis", e3, self.first_axis)
        a2 = np.cross(e3, a1)
        c, sn = np.cos(self.twist_rate * s)[:, None], np.sin(self.twist_rate * s)[:, None]
        e1 = c * a1 + sn * a2
        e2 = -sn * a1 + c * a2
        return columns(e1, e2, np.tile(e3, (s.size, 1)))

    def curvature(self, s: np.ndarray) -> np.ndarray:
        """K0 = (0, 0, tau0), shape (n, 3)."""
        return _constant((0.0, 0.0, float(self.twist_rate)), arc_lengths(s).size)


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
        self.origin = finite_vector("origin", origin)
        self.start_direction = unit_vector("start_direction", start_direction)
        t0 = self.start_direction
        if normal is not None and towards is not None:
            raise ValueError("give either normal or towards, not both")
        if towards is not None:
            n0 = perpendicular("towards", t0, towards)
        else:
            axis = unit_vector("normal", (0.0, 0.0, 1.0) if normal is None else normal)
            n0 = perpendicular("normal x start_direction", t0, np.cross(axis, t0))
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
        theta = arc_lengths(s) / self.radius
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
        return columns(e1, np.tile(self.normal, (e1.shape[0], 1)), e3)

    def curvature(self, s: np.ndarray) -> np.ndarray:
        """K0 = (0, 1/R, 0), shape (n, 3)."""
        return _constant((0.0, 1.0 / self.radius, 0.0), arc_lengths(s).size)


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
        axis = unit_vector("normal", normal)
        u = perpendicular("start", axis, start)
        super().__init__(
            r, 2.0 * np.pi, finite_vector("centre", centre) + r * u, np.cross(axis, u), axis
        )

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
        self.origin = finite_vector("origin", origin)
        a3 = unit_vector("axis", axis)
        a1 = perpendicular("start", a3, start)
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
        return arc_lengths(s) / self.speed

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
        return self.basis @ columns(n, b, t)

    def curvature(self, s: np.ndarray) -> np.ndarray:
        """K0 = (0, kappa, tau), shape (n, 3)."""
        return _constant((0.0, self.kappa, self.tau), arc_lengths(s).size)
