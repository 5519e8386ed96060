"""The NumPy geometry of a rod picture: checked polylines, the tube radius, the plane of a
planar rod, and a parallel camera framing the points (no pyvista needed)."""

from __future__ import annotations

import logging
from typing import Any

import numpy as np

from fenics_rods.errors import SceneError

logger = logging.getLogger(__name__)

#: Default tube radius as a fraction of the rod length.
_RADIUS_OF_LENGTH = 0.02
#: The tube radius is clamped to these fractions of the bounding-box diagonal.
_RADIUS_MIN_OF_DIAGONAL = 0.006
_RADIUS_MAX_OF_DIAGONAL = 0.05
#: Smallest half-range [rad] of the twist colour scale (keeps zero twist readable).
TWIST_RANGE_MIN = 1e-3
#: Screen fractions (x from the left, y from the bottom) framing the rod; the scalar bar sits to
#: the right of this box and the title above it.
_FRAME_X = (0.04, 0.84)
_FRAME_Y = (0.04, 0.96)
_FRAME_Y_TITLED = (0.04, 0.88)


def as_polyline(key: str, value: Any) -> np.ndarray:
    """Check and convert an (n, 3) array of finite points, n >= 2.

    Args:
        key: argument name used in error messages.
        value: array-like to check.

    Returns:
        The points as a float64 array of shape (n, 3).

    Raises:
        SceneError: wrong shape, fewer than two points or non-finite values.
    """
    arr = np.asarray(value, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise SceneError(key, f"expected an array of shape (n, 3), got shape {arr.shape}")
    if arr.shape[0] < 2:
        raise SceneError(key, f"need at least 2 points, got {arr.shape[0]}")
    if not np.all(np.isfinite(arr)):
        raise SceneError(key, "contains NaN or infinite values")
    return arr


def arc_length(points: np.ndarray) -> np.ndarray:
    """Cumulative arc length along a polyline.

    Args:
        points: (n, 3) polyline vertices.

    Returns:
        (n,) arc length at each vertex, starting at 0.
    """
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    return np.concatenate(([0.0], np.cumsum(seg)))


def drop_repeated(points: np.ndarray, tol: float, *extra: np.ndarray) -> list[np.ndarray]:
    """Remove vertices that coincide with their predecessor (the tube filter dislikes them).

    Args:
        points: (n, 3) polyline vertices.
        tol: distance below which two consecutive vertices count as the same.
        *extra: per-vertex arrays of length n filtered alongside ``points``.

    Returns:
        ``[points, *extra]`` with the repeated vertices removed; the first vertex is kept.
    """
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    keep = np.concatenate(([True], seg > tol))
    return [points[keep], *(a[keep] for a in extra)]


def tube_radius(radius: float | None, length: float, diagonal: float) -> float:
    """Choose a tube radius that is visible at the scale of the whole picture.

    Args:
        radius: requested radius, or None for the default.
        length: rod length used for the default radius.
        diagonal: bounding-box diagonal of everything drawn.

    Returns:
        ``radius`` (or ``0.02 * length``) clamped to [0.006, 0.05] times ``diagonal``.
    """
    wanted = _RADIUS_OF_LENGTH * length if radius is None else float(radius)
    lo, hi = _RADIUS_MIN_OF_DIAGONAL * diagonal, _RADIUS_MAX_OF_DIAGONAL * diagonal
    chosen = float(np.clip(wanted, lo, hi))
    if radius is not None and chosen != wanted:
        logger.debug("tube radius %g clamped to %g for visibility", wanted, chosen)
    return chosen


def fit_camera(camera: Any, points: np.ndarray, pad: float, aspect: float, titled: bool) -> None:
    """Switch to parallel projection and frame ``points`` tightly in the free part of the view.

    The viewing direction and view-up vector of ``camera`` are kept; the focal point, position
    and parallel scale are chosen so the points (grown by ``pad``) fill the frame box.

    Args:
        camera: the pyvista camera, already looking in the wanted direction.
        points: (n, 3) points that must be visible.
        pad: margin added around the points in world units (tube and marker radius).
        aspect: window width divided by height.
        titled: leave room for a title at the top.
    """
    position = np.asarray(camera.position, dtype=float)
    focal = np.asarray(camera.focal_point, dtype=float)
    forward = focal - position
    distance = float(np.linalg.norm(forward))
    forward /= distance
    up = np.asarray(camera.up, dtype=float)
    up -= forward * (up @ forward)
    up /= np.linalg.norm(up)
    right = np.cross(forward, up)

    x, y = points @ right, points @ up
    x_lo, x_hi = x.min() - pad, x.max() + pad
    y_lo, y_hi = y.min() - pad, y.max() + pad
    fx, fy = _FRAME_X, _FRAME_Y_TITLED if titled else _FRAME_Y
    # Half the view height in world units so that both extents fit in the frame box.
    half_h = max((y_hi - y_lo) / (fy[1] - fy[0]), (x_hi - x_lo) / ((fx[1] - fx[0]) * aspect)) / 2
    half_w = half_h * aspect
    # Screen centre in world units: frame box centre maps to the centre of the points.
    cx = (x_lo + x_hi) / 2 - (sum(fx) - 1.0) * half_w
    cy = (y_lo + y_hi) / 2 - (sum(fy) - 1.0) * half_h
    depth = float(np.mean(points @ forward))
    new_focal = cx * right + cy * up + depth * forward
    camera.parallel_projection = True
    camera.focal_point = tuple(new_focal)
    camera.position = tuple(new_focal - distance * forward)
    camera.up = tuple(up)
    camera.parallel_scale = half_h


def planar_normal(points: np.ndarray, tol: float = 1e-9) -> np.ndarray | None:
    """The unit normal of the plane the points lie in (to ``tol`` of their extent), or None
    when they do not lie in one plane (or on one line)."""
    pts = np.asarray(points, dtype=float)
    centred = pts - pts.mean(axis=0)
    _, sing, vt = np.linalg.svd(centred, full_matrices=False)
    if sing.size < 3 or sing[0] == 0 or sing[1] <= tol * sing[0] or sing[2] > tol * sing[0]:
        return None
    return vt[2]
