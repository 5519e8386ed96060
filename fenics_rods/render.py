"""Off-screen PNG rendering of a rod centreline as a shaded tube (optional pyvista extra)."""

from __future__ import annotations

import logging
import os
import pathlib
from typing import TYPE_CHECKING, Any

import numpy as np

from fenics_rods.errors import FenicsRodsError, SceneError

if TYPE_CHECKING:
    from types import ModuleType

logger = logging.getLogger(__name__)

#: Environment variable that selects VTK's render-window class; EGL needs no X server.
_VTK_WINDOW_ENV = "VTK_DEFAULT_OPENGL_WINDOW"
_VTK_WINDOW_EGL = "vtkEGLRenderWindow"

#: Default tube radius as a fraction of the rod length.
_RADIUS_OF_LENGTH = 0.02
#: The tube radius is clamped to these fractions of the bounding-box diagonal.
_RADIUS_MIN_OF_DIAGONAL = 0.006
_RADIUS_MAX_OF_DIAGONAL = 0.05
#: Smallest half-range [rad] of the twist colour scale (keeps zero twist readable).
_TWIST_RANGE_MIN = 1e-3
#: Screen fractions (x from the left, y from the bottom) framing the rod; the scalar bar sits to
#: the right of this box and the title above it.
_FRAME_X = (0.04, 0.84)
_FRAME_Y = (0.04, 0.96)
_FRAME_Y_TITLED = (0.04, 0.88)
#: VTK's embedded default (arial) font draws square brackets as parentheses; times does not.
_FONT = "times"


class RenderDependencyError(FenicsRodsError, ImportError):
    """The optional rendering dependency (pyvista) is not installed."""


def _import_pyvista() -> ModuleType:
    """Import pyvista lazily, selecting the EGL off-screen window first.

    Returns:
        The pyvista module.

    Raises:
        RenderDependencyError: pyvista (or VTK) cannot be imported.
    """
    # Must happen before vtk is first imported; has no effect afterwards.
    os.environ.setdefault(_VTK_WINDOW_ENV, _VTK_WINDOW_EGL)
    try:
        import pyvista  # noqa: PLC0415
    except ImportError as exc:
        msg = (
            "rendering needs pyvista, which is not installed; "
            "install it with `pip install fenics_rods[render]`"
        )
        raise RenderDependencyError(msg) from exc
    return pyvista


def _as_polyline(key: str, value: Any) -> np.ndarray:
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


def _arc_length(points: np.ndarray) -> np.ndarray:
    """Cumulative arc length along a polyline.

    Args:
        points: (n, 3) polyline vertices.

    Returns:
        (n,) arc length at each vertex, starting at 0.
    """
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    return np.concatenate(([0.0], np.cumsum(seg)))


def _drop_repeated(points: np.ndarray, tol: float, *extra: np.ndarray) -> list[np.ndarray]:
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


def _tube_radius(radius: float | None, length: float, diagonal: float) -> float:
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


def _polyline(pv: ModuleType, points: np.ndarray) -> Any:
    """One polyline cell through all points (separate segments would each get end caps).

    Args:
        pv: the pyvista module.
        points: (n, 3) vertices in order.

    Returns:
        A ``pyvista.PolyData`` holding a single polyline.
    """
    n = points.shape[0]
    return pv.PolyData(points, lines=np.concatenate(([n], np.arange(n))))


def _fit_camera(camera: Any, points: np.ndarray, pad: float, aspect: float, titled: bool) -> None:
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


def _support_glyphs(
    pv: ModuleType, kind: str, point: np.ndarray, tangent: np.ndarray, tube_r: float
) -> list[tuple[Any, str]]:
    """The meshes of a support symbol at ``point`` (tangent: the rod's direction there, pointing
    into the rod): a clamp is a wall normal to the tangent behind the end, a pin a ball on a
    cone, a sliding clamp a wall on a rail along the tangent."""
    t = np.asarray(tangent, dtype=float)
    t = t / np.linalg.norm(t)
    p = np.asarray(point, dtype=float)
    if kind == "pinned":
        ball = pv.Sphere(radius=1.6 * tube_r, center=p, theta_resolution=24)
        cone = pv.Cone(
            center=p - 4.0 * tube_r * t,
            direction=t,
            height=5.0 * tube_r,
            radius=3.0 * tube_r,
            resolution=24,
        )
        return [(ball, "dimgray"), (cone, "silver")]
    # a plate normal to the tangent, behind the end
    wall = pv.Cylinder(
        center=p - 0.6 * tube_r * t,
        direction=t,
        radius=4.5 * tube_r,
        height=1.2 * tube_r,
        resolution=32,
    )
    glyphs = [(wall, "dimgray")]
    if kind == "sliding":
        rail = pv.Cylinder(
            center=p, direction=t, radius=0.5 * tube_r, height=14 * tube_r, resolution=16
        )
        glyphs.append((rail, "black"))
    return glyphs


def planar_normal(points: np.ndarray, tol: float = 1e-9) -> np.ndarray | None:
    """The unit normal of the plane the points lie in (to ``tol`` of their extent), or None
    when they do not lie in one plane (or on one line)."""
    pts = np.asarray(points, dtype=float)
    centred = pts - pts.mean(axis=0)
    _, sing, vt = np.linalg.svd(centred, full_matrices=False)
    if sing.size < 3 or sing[0] == 0 or sing[1] <= tol * sing[0] or sing[2] > tol * sing[0]:
        return None
    return vt[2]


def render_rod(
    points: np.ndarray,
    path: str | os.PathLike[str],
    *,
    reference: np.ndarray | None = None,
    radius: float | None = None,
    twist: np.ndarray | None = None,
    title: str | None = None,
    window_size: tuple[int, int] = (1200, 800),
    view_normal: np.ndarray | None = None,
    axis: np.ndarray | None = None,
    supports: list[tuple[str, np.ndarray, np.ndarray]] | None = None,
    up: np.ndarray | None = None,
) -> pathlib.Path:
    """Render a rod centreline off-screen as a shaded tube and save it as a PNG.

    The deformed rod is drawn as a tube along the polyline through ``points``, coloured by
    arc length, or by ``twist`` when given (with a scalar bar labelled ``twist [rad]``). The
    ``s = 0`` end is marked with a red (black when coloured by twist) sphere. The optional
    ``reference`` centreline is drawn as a thin translucent grey tube. The camera shows an
    isometric view fitted to the whole scene, on a white background with an axes widget.

    The tube radius only serves visibility and is not the section radius of the model: it
    defaults to 2 % of the rod length (of ``reference`` when given) and, given or not, is
    clamped to between 0.6 % and 5 % of the bounding-box diagonal of the scene, so that a
    realistic section (say 1 mm on a 1 m rod) still shows up.

    Needs the optional ``render`` extra (pyvista). VTK uses an EGL off-screen window unless
    the environment variable ``VTK_DEFAULT_OPENGL_WINDOW`` is already set; it must be set
    before VTK is first imported to have any effect.

    Args:
        points: (n, 3) deformed centreline positions ordered from s = 0 to s = L. A closed
            curve whose first and last points coincide is fine.
        path: output file; must end in ``.png``. Missing parent directories are created.
        reference: optional (m, 3) reference (undeformed) centreline.
        radius: tube radius for display, or None for the default (see above).
        twist: optional (n,) twist angle psi [rad] at each point of ``points``.
        title: optional text shown at the top of the picture.
        window_size: image (width, height) in pixels.
        view_normal: optional viewing direction (e.g. the normal of a planar rod's plane);
            the default is the isometric view.
        axis: optional (n, 3) first section axis e1 at each point: a dark stripe is drawn
            along the tube surface on that side, so that the section's orientation and
            twist show.
        supports: optional (kind, point, tangent) of each supported end, kind "clamped" (a
            wall normal to the tangent), "pinned" (a dark ball on a cone) or "sliding" (a wall
            on a rail along the tangent); the s = 0 sphere is drawn only where no support is.
        up: optional direction shown upwards in a view along ``view_normal`` (e.g. against
            gravity); the default puts the start tangent to the right.

    Returns:
        The absolute path of the written PNG.

    Raises:
        SceneError: an argument has the wrong shape or value (also a ``ValueError``).
        RenderDependencyError: pyvista is not installed (also an ``ImportError``).
    """
    pts = _as_polyline("points", points)
    ref = None if reference is None else _as_polyline("reference", reference)
    psi = None
    if twist is not None:
        psi = np.asarray(twist, dtype=float)
        if psi.shape != (pts.shape[0],):
            raise SceneError("twist", f"expected shape ({pts.shape[0]},), got shape {psi.shape}")
        if not np.all(np.isfinite(psi)):
            raise SceneError("twist", "contains NaN or infinite values")
    if radius is not None and not (np.isfinite(radius) and radius > 0):
        raise SceneError("radius", f"must be a positive number, got {radius!r}")
    size = np.asarray(window_size)
    if size.shape != (2,) or not np.issubdtype(size.dtype, np.integer) or np.any(size <= 0):
        raise SceneError("window_size", f"must be two positive integers, got {window_size!r}")
    width, height = int(size[0]), int(size[1])
    out = pathlib.Path(path).expanduser().resolve()
    if out.suffix.lower() != ".png":
        raise SceneError("path", f"must end in .png, got {str(path)!r}")

    s = _arc_length(pts)
    length = float(s[-1])
    everything = pts if ref is None else np.vstack((pts, ref))
    diagonal = float(np.linalg.norm(everything.max(axis=0) - everything.min(axis=0)))
    if length <= 0.0 or diagonal <= 0.0:
        raise SceneError("points", "the centreline has zero length")
    ref_length = length if ref is None else float(_arc_length(ref)[-1])
    tube_r = _tube_radius(radius, ref_length if ref_length > 0.0 else length, diagonal)

    pv = _import_pyvista()
    out.parent.mkdir(parents=True, exist_ok=True)

    tol = 1e-9 * diagonal
    if psi is None:
        pts_c, s_c = _drop_repeated(pts, tol, s)
        scalars, scalar_name, cmap, clim = s_c, "arc length s", "viridis", (0.0, length)
        marker_colour = "red"
    else:
        pts_c, psi_c = _drop_repeated(pts, tol, psi)
        # Symmetric about zero so that blue/red tell the sign of the twist.
        bound = max(float(np.max(np.abs(psi_c))), _TWIST_RANGE_MIN)
        scalars, scalar_name, cmap, clim = psi_c, "twist [rad]", "coolwarm", (-bound, bound)
        marker_colour = "black"

    line = _polyline(pv, pts_c)
    line.point_data[scalar_name] = scalars
    tube = line.tube(radius=tube_r, n_sides=32, capping=True, scalars=None)
    stripe = None
    if axis is not None:
        e1 = np.asarray(axis, dtype=float)
        if e1.shape != pts.shape:
            raise SceneError("axis", f"expected shape {pts.shape}, got shape {e1.shape}")
        kept = _drop_repeated(pts, tol, e1)
        side = kept[0] + 1.0 * tube_r * kept[1]
        stripe = _polyline(pv, side).tube(radius=0.25 * tube_r, n_sides=12)

    plotter = pv.Plotter(off_screen=True, window_size=[width, height])
    try:
        plotter.set_background("white")
        plotter.add_mesh(
            tube,
            scalars=scalar_name,
            cmap=cmap,
            clim=clim,
            smooth_shading=True,
            scalar_bar_args={
                "title": scalar_name,
                "color": "black",
                "vertical": True,
                "position_x": 0.88,
                "position_y": 0.1,
                "height": 0.6,
                "width": 0.06,
                "fmt": "%.3g",
                "font_family": _FONT,
            },
        )
        if stripe is not None:
            plotter.add_mesh(stripe, color="black", smooth_shading=True)
        if ref is not None:
            ref_c = _drop_repeated(ref, tol)[0]
            ref_tube = _polyline(pv, ref_c).tube(radius=0.35 * tube_r, n_sides=16)
            plotter.add_mesh(ref_tube, color="grey", opacity=0.35, smooth_shading=True)
        supported = supports or []
        if not any(np.linalg.norm(p - pts[0]) <= tol for _, p, _ in supported):
            marker = pv.Sphere(radius=1.8 * tube_r, center=pts[0], theta_resolution=24)
            plotter.add_mesh(marker, color=marker_colour, smooth_shading=True)
        for kind, point, tangent in supported:
            for mesh, colour in _support_glyphs(pv, kind, point, tangent, tube_r):
                plotter.add_mesh(mesh, color=colour, smooth_shading=True)
        if title:
            plotter.add_text(title, position="upper_edge", font_size=14, color="black", font=_FONT)
        plotter.add_axes(color="black")
        if view_normal is None:
            plotter.view_isometric()
        else:
            # Look against the normal, with the start tangent pointing right: up = n x t.
            n = np.asarray(view_normal, dtype=float)
            n = n / np.linalg.norm(n)
            start = ref if ref is not None else pts
            if up is not None:
                up = np.asarray(up, dtype=float) - np.dot(up, n) * n
            if up is None or np.linalg.norm(up) < 1e-12:
                up = np.cross(n, start[1] - start[0])
            if np.linalg.norm(up) < 1e-12 * np.linalg.norm(start[1] - start[0]):
                up = np.eye(3)[np.argmin(np.abs(n))]
                up = up - np.dot(up, n) * n
            plotter.view_vector(tuple(n), viewup=tuple(up / np.linalg.norm(up)))
        plotter.reset_camera()
        # the support symbols reach ~7 tube radii beyond their ends
        shown = [everything] + [
            np.asarray(p) - 7.0 * tube_r * np.asarray(t) / np.linalg.norm(t)
            for _, p, t in supported
        ]
        _fit_camera(plotter.camera, np.vstack(shown), 5.0 * tube_r, width / height, bool(title))
        plotter.reset_camera_clipping_range()
        plotter.screenshot(str(out))
    finally:
        plotter.close()
    logger.debug("rendered rod with %d points to %s", pts.shape[0], out)
    return out
