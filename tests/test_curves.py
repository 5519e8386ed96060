"""Reference centrelines: arc-length parametrisation, frames and natural curvature (NumPy only)."""

from __future__ import annotations

import numpy as np
import pytest

from fenics_rods.meshes.curves import (
    Arc,
    Helix,
    Ring,
    StraightCentreline,
    graded_parameters,
)
from fenics_rods.meshes.files import read_curve
from fenics_rods.meshes.spline import SplineCurve


def axial(w: np.ndarray) -> np.ndarray:
    """Axial vectors of (the skew parts of) matrices w, shape (n, 3, 3) -> (n, 3)."""
    return 0.5 * np.column_stack(
        [w[:, 2, 1] - w[:, 1, 2], w[:, 0, 2] - w[:, 2, 0], w[:, 1, 0] - w[:, 0, 1]]
    )


def central(f, s: np.ndarray, h: float) -> np.ndarray:
    return (f(s + h) - f(s - h)) / (2 * h)


def helix_points(helix: Helix, per_turn: int, jitter: float = 0.0, seed: int = 0) -> np.ndarray:
    """Points of the helix at (optionally jittered) equal steps of arc length."""
    n = int(round(per_turn * helix.turns))
    s = np.linspace(0.0, helix.length, n + 1)
    if jitter:
        step = helix.length / n
        s[1:-1] += jitter * step * np.random.default_rng(seed).uniform(-1, 1, n - 1)
    return helix.position(s)


def wiggly_points() -> np.ndarray:
    """A non-planar curve (a trefoil arc) sampled at jittered, non-uniform parameter steps."""
    t = np.linspace(0.0, 0.95 * 2 * np.pi, 61)
    t[1:-1] += 0.4 * (t[1] - t[0]) * np.random.default_rng(1).uniform(-1, 1, 59)
    return np.column_stack(
        [np.sin(t) + 2 * np.sin(2 * t), np.cos(t) - 2 * np.cos(2 * t), -np.sin(3 * t)]
    )


CURVES = {
    "straight": lambda: StraightCentreline(np.array([1.0, 2.0, 3.0]), np.array([0.0, 0.6, 0.8]), 2),
    "straight-twisted": lambda: StraightCentreline(
        np.zeros(3), np.array([1.0, 0.0, 0.0]), 3.0, np.array([1.0, 1.0, 1.0]), 0.7
    ),
    "arc": lambda: Arc(1.5, 2.0, origin=(1, -1, 0.5), start_direction=(1, 1, 0), normal=(0, 1, 3)),
    "arc-towards": lambda: Arc(0.8, 4.0, start_direction=(0, 0, 1), towards=(1, 1, 1)),
    "ring": lambda: Ring(2.0, centre=(0, 1, 0), normal=(1, 1, 0)),
    "helix-right": lambda: Helix(1.2, 0.8, 2.5, axis=(0, 1, 1), origin=(1, 0, 0)),
    "helix-left": lambda: Helix(0.7, 2.0, 1.5, handedness="left", start=(1, 1, 0)),
    "spline-helix": lambda: SplineCurve.from_points(
        helix_points(Helix(1.0, 0.6, 2.0), 24, jitter=0.3)
    ),
    "spline-wiggly": lambda: SplineCurve.from_points(wiggly_points(), normal=(0, 0, 1)),
}


@pytest.fixture(params=list(CURVES), scope="module")
def curve(request):
    return CURVES[request.param]()


def sample(curve, n: int = 97) -> np.ndarray:
    """Interior arc lengths (away from the ends by more than the FD steps), incl. knots."""
    s = np.linspace(0.0, curve.length, n)[1:-1]
    if isinstance(curve, SplineCurve):
        s = np.concatenate([s, curve.knot_arc_lengths[1:-1]])
    return s


def test_tangent_is_unit_and_derivative_of_position(curve):
    s = sample(curve)
    t = curve.tangent(s)
    assert t.shape == (s.size, 3)
    np.testing.assert_allclose(np.linalg.norm(t, axis=1), 1.0, atol=1e-14)
    np.testing.assert_allclose(central(curve.position, s, 1e-5), t, atol=1e-8)
    assert curve.position(s).shape == (s.size, 3)


def test_frame_orthonormal_right_handed_and_adapted(curve):
    s = sample(curve)
    f = curve.frame(s)
    assert f.shape == (s.size, 3, 3)
    np.testing.assert_allclose(np.einsum("nji,njk->nik", f, f), np.tile(np.eye(3), (s.size, 1, 1)),
                               atol=1e-13)  # fmt: skip
    np.testing.assert_allclose(np.linalg.det(f), 1.0, atol=1e-13)
    np.testing.assert_allclose(f[:, :, 2], curve.tangent(s), atol=1e-14)


def test_curvature_is_axial_of_frame_derivative(curve):
    s = sample(curve)
    f = curve.frame(s)
    df = central(curve.frame, s, 1e-6)
    if isinstance(curve, SplineCurve):
        # At the knots F is C1 only (t'' jumps): one-sided differences from the right.
        knots = np.isin(s, curve.knot_arc_lengths)
        h, sk = 1e-5, s[knots]
        df[knots] = (-3 * f[knots] + 4 * curve.frame(sk + h) - curve.frame(sk + 2 * h)) / (2 * h)
    k_fd = axial(np.einsum("nji,njk->nik", f, df))
    k = curve.curvature(s)
    assert k.shape == (s.size, 3)
    np.testing.assert_allclose(k, k_fd, atol=1e-6)
    # F^T F' is skew: the FD estimate has no symmetric part beyond its own error.
    w = np.einsum("nji,njk->nik", f, df)
    np.testing.assert_allclose(w + w.transpose(0, 2, 1), 0.0, atol=1e-6)


def test_scalar_and_list_arguments(curve):
    s = [0.1 * curve.length, 0.5 * curve.length]
    np.testing.assert_allclose(curve.position(np.array(s)), curve.position(np.asarray(s)))
    if not isinstance(curve, StraightCentreline):  # the original StraightCentreline wants arrays
        assert curve.position(0.3).shape == (1, 3)
        np.testing.assert_allclose(curve.frame(s), curve.frame(np.array(s)))


# -- straight ------------------------------------------------------------------------------------


def test_straight_unchanged_and_default_frame():
    line = StraightCentreline(np.zeros(3), np.array([1.0, 0.0, 0.0]), 2.0)
    s = np.array([0.0, 1.0, 2.0])
    np.testing.assert_allclose(line.position(s), [[0, 0, 0], [1, 0, 0], [2, 0, 0]])
    np.testing.assert_allclose(line.tangent(s), np.tile([1.0, 0, 0], (3, 1)))
    np.testing.assert_allclose(line.frame(s), np.tile(np.eye(3)[:, [1, 2, 0]], (3, 1, 1)))
    np.testing.assert_allclose(line.curvature(s), 0.0)


def test_straight_pre_twist():
    tau0 = 0.4
    line = StraightCentreline(
        np.zeros(3), np.array([0.0, 0.0, 1.0]), 5.0, np.array([1, 0, 3]), tau0
    )
    s = np.array([0.0, np.pi / (2 * tau0)])
    f = line.frame(s)
    np.testing.assert_allclose(f[0, :, 0], [1, 0, 0], atol=1e-15)  # first_axis projected
    np.testing.assert_allclose(f[1, :, 0], [0, 1, 0], atol=1e-15)  # quarter turn about e3
    np.testing.assert_allclose(f[1, :, 1], [-1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(line.curvature(s), [[0, 0, tau0]] * 2)
    with pytest.raises(ValueError):
        StraightCentreline(np.zeros(3), np.array([0, 0, 1.0]), 1.0, np.array([0, 0, 2.0])).frame(s)


def test_graded_parameters_unchanged():
    s = graded_parameters(3.0, 4, grading=8.0)
    np.testing.assert_allclose(np.diff(s)[-1] / np.diff(s)[0], 8.0)
    assert s[0] == 0.0 and s[-1] == 3.0


# -- arcs ----------------------------------------------------------------------------------------


def test_arc_geometry_and_frame():
    arc = Arc(2.0, np.pi / 2, origin=(1, 0, 0), start_direction=(0, 1, 0), normal=(0, 0, 1))
    assert arc.length == pytest.approx(np.pi)
    np.testing.assert_allclose(arc.centre, [-1, 0, 0])  # normal x t0 = -E1
    np.testing.assert_allclose(arc.position(arc.length)[0], [-1, 2, 0], atol=1e-15)
    np.testing.assert_allclose(arc.tangent(arc.length)[0], [-1, 0, 0], atol=1e-15)
    s = np.linspace(0, arc.length, 9)
    f = arc.frame(s)
    # e1 points to the centre, e2 is the plane normal.
    np.testing.assert_allclose(arc.position(s) + 2.0 * f[:, :, 0], np.tile(arc.centre, (9, 1)),
                               atol=1e-14)  # fmt: skip
    np.testing.assert_allclose(f[:, :, 1], np.tile([0, 0, 1.0], (9, 1)))
    np.testing.assert_allclose(arc.curvature(s), np.tile([0, 0.5, 0], (9, 1)))


def test_arc_towards():
    arc = Arc(0.5, 1.0, origin=(0, 0, 1), start_direction=(0, 0, 2), towards=(0, 3, 7))
    np.testing.assert_allclose(arc.centre, [0, 0.5, 1])
    np.testing.assert_allclose(arc.normal, [-1, 0, 0])
    with pytest.raises(ValueError):
        Arc(1.0, 1.0, normal=(0, 0, 1), towards=(0, 1, 0))
    with pytest.raises(ValueError):
        Arc(1.0, 1.0, start_direction=(1, 0, 0), towards=(2, 0, 0))


def test_arc_closes_into_a_circle():
    r = 1.3
    arc = Arc(r, 2 * np.pi, origin=(0.5, 0, 0), start_direction=(0, 1, 1), normal=(1, 0, 0))
    ends = np.array([0.0, arc.length])
    x, t, f = arc.position(ends), arc.tangent(ends), arc.frame(ends)
    np.testing.assert_allclose(x[1], x[0], atol=1e-14)
    np.testing.assert_allclose(t[1], t[0], atol=1e-14)
    np.testing.assert_allclose(f[1], f[0], atol=1e-14)
    s = np.linspace(0, arc.length, 50)
    np.testing.assert_allclose(np.linalg.norm(arc.position(s) - arc.centre, axis=1), r, rtol=1e-15)
    np.testing.assert_allclose((arc.position(s) - arc.centre) @ arc.normal, 0.0, atol=1e-15)
    # The chord polygon's length tends to 2 pi r.
    fine = arc.position(np.linspace(0, arc.length, 20001))
    chords = np.linalg.norm(np.diff(fine, axis=0), axis=1).sum()
    assert chords == pytest.approx(2 * np.pi * r, rel=1e-8)


def test_ring_is_the_full_arc():
    ring = Ring(2.0, centre=(1, 2, 3), normal=(0, 0, 1), start=(1, 0, 0))
    assert ring.length == pytest.approx(4 * np.pi)
    np.testing.assert_allclose(ring.centre, [1, 2, 3])
    np.testing.assert_allclose(ring.position(0.0)[0], [3, 2, 3])
    np.testing.assert_allclose(ring.tangent(0.0)[0], [0, 1, 0])  # counter-clockwise about E3
    np.testing.assert_allclose(ring.position(ring.length), ring.position(0.0), atol=1e-14)
    np.testing.assert_allclose(ring.frame(0.0)[0, :, 0], [-1, 0, 0])
    np.testing.assert_allclose(ring.curvature([0.0]), [[0, 0.5, 0]])


# -- helix ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("handedness", ["right", "left"])
def test_helix_pitch_and_length_per_turn(handedness):
    R, p = 0.9, 1.7
    axis = np.array([1.0, 2.0, 2.0]) / 3
    helix = Helix(R, p, 3.0, handedness=handedness, axis=axis, origin=(1, 1, 1))
    c = p / (2 * np.pi)
    per_turn = 2 * np.pi * np.sqrt(R**2 + c**2)
    assert helix.length == pytest.approx(3 * per_turn, rel=1e-15)
    x = helix.position(np.array([0.0, per_turn, 2 * per_turn]))
    rise = np.diff(x, axis=0)
    sign = 1.0 if handedness == "right" else -1.0
    np.testing.assert_allclose(rise, np.tile(sign * p * axis, (2, 1)), atol=1e-14)
    # Independent length: the chord polygon of one turn.
    fine = helix.position(np.linspace(0.0, per_turn, 20001))
    assert np.linalg.norm(np.diff(fine, axis=0), axis=1).sum() == pytest.approx(per_turn, 1e-8)
    # On the cylinder of radius R about the axis through the origin.
    d = helix.position(np.linspace(0, helix.length, 40)) - [1, 1, 1]
    np.testing.assert_allclose(np.linalg.norm(d - np.outer(d @ axis, axis), axis=1), R, 1e-14)


def test_helix_curvature_and_handedness():
    R, p = 1.0, 2 * np.pi * 0.5  # c = 0.5
    right, left = Helix(R, p, 1.0), Helix(R, p, 1.0, handedness="left")
    s = np.linspace(0, right.length, 7)
    kappa, tau = R / 1.25, 0.5 / 1.25
    np.testing.assert_allclose(right.curvature(s), np.tile([0, kappa, tau], (7, 1)), rtol=1e-15)
    np.testing.assert_allclose(left.curvature(s), np.tile([0, kappa, -tau], (7, 1)), rtol=1e-15)
    # Right-handed: the tangent turns counter-clockwise about the axis while rising.
    t = right.tangent(s)
    assert np.all(np.cross(right.position(s) * [1, 1, 0], t)[:, 2] > 0) and np.all(t[:, 2] > 0)
    # The left helix is the mirror image of the right one in the plane normal to the axis.
    np.testing.assert_allclose(left.position(s), right.position(s) * [1, 1, -1], atol=1e-15)
    # e1 is the principal normal, towards the axis.
    np.testing.assert_allclose(right.frame(s)[:, :, 0], -right.position(s) * [1, 1, 0], 1e-15)


def test_helix_rejects_bad_input():
    with pytest.raises(ValueError):
        Helix(1.0, 1.0, 1.0, handedness="up")
    with pytest.raises(ValueError):
        Helix(1.0, -1.0, 1.0)
    with pytest.raises(ValueError):
        Helix(1.0, 1.0, 1.0, axis=(0, 0, 1), start=(0, 0, 5))


# -- spline through points -----------------------------------------------------------------------


def test_spline_recovers_helix():
    helix = Helix(1.0, 0.5, 3.0, axis=(0, 0, 1))
    curve = SplineCurve.from_points(helix_points(helix, 100))
    assert curve.length == pytest.approx(helix.length, rel=1e-6)
    s = np.linspace(0.0, curve.length, 1001)
    np.testing.assert_allclose(curve.position(s), helix.position(s), atol=1e-6)
    np.testing.assert_allclose(curve.tangent(s), helix.tangent(s), atol=1e-4)
    # Bishop frame: no twist, the bending curvatures have the helix's curvature as modulus.
    k = curve.curvature(s)
    np.testing.assert_allclose(k[:, 2], 0.0, atol=1e-6)
    np.testing.assert_allclose(np.hypot(k[:, 0], k[:, 1]), helix.kappa, rtol=5e-3)


def test_spline_interpolates_its_points_at_their_arc_lengths():
    points = wiggly_points()
    curve = SplineCurve.from_points(points)
    np.testing.assert_allclose(curve.position(curve.knot_arc_lengths), points, atol=1e-12)
    assert curve.knot_arc_lengths[-1] == curve.length
    # S is the true arc length: the chord polygons of fine samplings (Richardson-extrapolated,
    # error O(h^4)) have the same length, also between two arbitrary arc lengths.
    for a, b in [(0.0, curve.length), (0.23 * curve.length, 0.61 * curve.length)]:
        polygon = [
            np.linalg.norm(np.diff(curve.position(np.linspace(a, b, n + 1)), axis=0), axis=1).sum()
            for n in (50000, 100000)
        ]
        assert (4 * polygon[1] - polygon[0]) / 3 == pytest.approx(b - a, rel=1e-11)


def test_spline_resample_equal_arc_length():
    helix = Helix(0.8, 0.4, 2.0)
    curve = SplineCurve.from_points(helix_points(helix, 160, jitter=0.4))
    s = curve.resample(40)
    np.testing.assert_array_equal(s, np.linspace(0.0, curve.length, 41))
    chords = np.linalg.norm(np.diff(curve.position(s), axis=0), axis=1)
    assert chords.max() / chords.min() - 1 < 1e-6
    # Equal arc length, not equal parameter: resampling in the chord parameter is uneven here.
    u = np.linspace(0.0, curve._u[-1], 41)
    uneven = np.linalg.norm(np.diff(curve._x(u), axis=0), axis=1)
    assert uneven.max() / uneven.min() - 1 > 1e-5


def test_spline_frame_start_and_straight_line():
    points = np.outer(np.linspace(0, 1, 5) ** 2, [0.0, 3.0, 4.0])  # a straight line
    curve = SplineCurve.from_points(points, normal=(1.0, 1.0, 0.0))
    assert curve.length == pytest.approx(5.0, rel=1e-14)
    s = np.linspace(0, 5.0, 11)
    f = curve.frame(s)
    np.testing.assert_allclose(f[:, :, 2], np.tile([0, 0.6, 0.8], (11, 1)), atol=1e-14)
    e1 = np.array([1.0, 0.64, -0.48]) / np.sqrt(1.64)  # (1, 1, 0) orthogonal to the line
    np.testing.assert_allclose(f[:, :, 0], np.tile(e1, (11, 1)), atol=1e-14)
    np.testing.assert_allclose(curve.curvature(s), 0.0, atol=1e-13)
    np.testing.assert_allclose(curve.position(s), np.outer(s / 5, [0, 3, 4]), atol=1e-14)


def test_read_curve_of_a_points_file(tmp_path):
    points = wiggly_points()
    path = tmp_path / "points.txt"
    np.savetxt(path, points)
    curve = read_curve(str(path))
    assert curve.length == pytest.approx(SplineCurve.from_points(points).length, rel=1e-15)


@pytest.mark.parametrize(
    "points", [np.zeros((1, 3)), np.zeros((4, 2)), np.array([[0, 0, 0], [0, 0, 0], [1, 0, 0.0]])]
)
def test_spline_rejects_bad_points(points):
    with pytest.raises(ValueError):
        SplineCurve.from_points(points)
