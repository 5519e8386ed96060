"""Off-screen PNG rendering of a rod centreline as a shaded tube (optional pyvista extra)."""

from __future__ import annotations

import logging
import os
import pathlib
from typing import TYPE_CHECKING, Any

import numpy as np

from fenics_rods.errors import FenicsRodsError, SceneError
from fenics_rods.render_geometry import (
    TWIST_RANGE_MIN,
    arc_length,
    as_polyline,
    drop_repeated,
    fit_camera,
    tube_radius,
)

if TYPE_CHECKING:
    from types import ModuleType

logger = logging.getLogger(__name__)

#: Environment variable that selects VTK's render-window class; EGL needs no X server.
_VTK_WINDOW_ENV = "VTK_DEFAULT_OPENGL_WINDOW"
_VTK_WINDOW_EGL = "vtkEGLRenderWindow"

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


def _support_glyphs(
    pv: ModuleType, kind: str, point: np.ndarray, tangent: np.ndarray, tube_r: float
) -> list[tuple[Any, str]]:
    """The meshes of a support symbol at ``point`` (tangent: the rod's direction there, pointing
    into the rod): a clamp is a wall normal to the tangent behind the end, a pin a ball on a
    cone, a sliding clamp a wall on a rail along the tangent, a sliding pin a pin on one."""
    t = np.asarray(tangent, dtype=float)
    t = t / np.linalg.norm(t)
    p = np.asarray(point, dtype=float)

    def rail() -> tuple[Any, str]:
        shape = pv.Cylinder(
            center=p, direction=t, radius=0.5 * tube_r, height=14 * tube_r, resolution=16
        )
        return shape, "black"

    if kind in ("pinned", "sliding pin"):
        ball = pv.Sphere(radius=1.6 * tube_r, center=p, theta_resolution=24)
        cone = pv.Cone(
            center=p - 4.0 * tube_r * t,
            direction=t,
            height=5.0 * tube_r,
            radius=3.0 * tube_r,
            resolution=24,
        )
        return [(ball, "dimgray"), (cone, "silver")] + ([rail()] if kind != "pinned" else [])
    # a plate normal to the tangent, behind the end
    wall = pv.Cylinder(
        center=p - 0.6 * tube_r * t,
        direction=t,
        radius=4.5 * tube_r,
        height=1.2 * tube_r,
        resolution=32,
    )
    return [(wall, "dimgray")] + ([rail()] if kind == "sliding" else [])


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
    pts = as_polyline("points", points)
    ref = None if reference is None else as_polyline("reference", reference)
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

    s = arc_length(pts)
    length = float(s[-1])
    everything = pts if ref is None else np.vstack((pts, ref))
    diagonal = float(np.linalg.norm(everything.max(axis=0) - everything.min(axis=0)))
    if length <= 0.0 or diagonal <= 0.0:
        raise SceneError("points", "the centreline has zero length")
    ref_length = length if ref is None else float(arc_length(ref)[-1])
    tube_r = tube_radius(radius, ref_length if ref_length > 0.0 else length, diagonal)

    pv = _import_pyvista()
    out.parent.mkdir(parents=True, exist_ok=True)

    tol = 1e-9 * diagonal
    if psi is None:
        pts_c, s_c = drop_repeated(pts, tol, s)
        scalars, scalar_name, cmap, clim = s_c, "arc length s", "viridis", (0.0, length)
        marker_colour = "red"
    else:
        pts_c, psi_c = drop_repeated(pts, tol, psi)
        # Symmetric about zero so that blue/red tell the sign of the twist.
        bound = max(float(np.max(np.abs(psi_c))), TWIST_RANGE_MIN)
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
        kept = drop_repeated(pts, tol, e1)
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
            ref_c = drop_repeated(ref, tol)[0]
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
        fit_camera(plotter.camera, np.vstack(shown), 5.0 * tube_r, width / height, bool(title))
        plotter.reset_camera_clipping_range()
        plotter.screenshot(str(out))
    finally:
        plotter.close()
    logger.debug("rendered rod with %d points to %s", pts.shape[0], out)
    return out
