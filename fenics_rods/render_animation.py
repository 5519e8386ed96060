"""rod.gif: the rod's motion, one frame per output step (at most MAX_FRAMES, evenly picked),
drawn as a thick polyline in fixed axes that hold every frame (matplotlib, the ``render``
extra, on the Agg canvas; Pillow writes the GIF)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

#: the most frames a GIF gets (the output steps are sub-sampled evenly beyond)
MAX_FRAMES = 120


def write_animation(
    frames: Sequence[tuple[float, np.ndarray]],
    file: Path,
    title: str = "",
    view_normal: np.ndarray | None = None,
    fps: int = 20,
) -> int:
    """Write ``frames`` [(t, r (n, 3))] to a GIF; returns the number of frames written.

    A scene solved in a plane (``view_normal``) is drawn in that plane, in 2D; else in 3D
    with equal axes. Raises ImportError without matplotlib.
    """
    from matplotlib.animation import PillowWriter
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    if len(frames) > MAX_FRAMES:
        keep = np.unique(np.linspace(0, len(frames) - 1, MAX_FRAMES).round().astype(int))
        frames = [frames[k] for k in keep]
    points = np.vstack([r for _, r in frames])
    fig = Figure(figsize=(5.5, 5.0), dpi=90)
    FigureCanvasAgg(fig)
    if view_normal is not None:  # in-plane coordinates (e1, e2) of the plane normal to n
        n = np.asarray(view_normal, dtype=float) / np.linalg.norm(view_normal)
        e1 = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
        e1 /= np.linalg.norm(e1)
        basis = np.array([e1, np.cross(n, e1)])
        project = basis.T if abs(n[2]) < 0.9 else np.eye(3)[:, :2]
        ax = fig.add_subplot()
        flat = points @ project
        lo, hi = flat.min(axis=0), flat.max(axis=0)
        pad = 0.05 * max(float(np.max(hi - lo)), 1e-300)
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
        ax.set_ylim(lo[1] - pad, hi[1] + pad)
        ax.set_aspect("equal")
        (line,) = ax.plot([], [], "-", color="C0", lw=3, solid_capstyle="round")
        (start,) = ax.plot([], [], "o", color="C3", ms=6)

        def draw(r: np.ndarray) -> None:
            q = r @ project
            line.set_data(q[:, 0], q[:, 1])
            start.set_data(q[:1, 0], q[:1, 1])

    else:
        ax = fig.add_subplot(projection="3d")
        centre = 0.5 * (points.min(axis=0) + points.max(axis=0))
        half = 0.55 * max(float(np.max(points.max(axis=0) - points.min(axis=0))), 1e-300)
        for set_lim, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre, strict=True):
            set_lim(c - half, c + half)
        (line,) = ax.plot([], [], [], "-", color="C0", lw=3)
        (start,) = ax.plot([], [], [], "o", color="C3", ms=6)

        def draw(r: np.ndarray) -> None:
            line.set_data_3d(r[:, 0], r[:, 1], r[:, 2])
            start.set_data_3d(r[:1, 0], r[:1, 1], r[:1, 2])

    ax.grid(True, alpha=0.3)
    writer = PillowWriter(fps=fps)
    with writer.saving(fig, str(file), dpi=90):
        for t, r in frames:
            draw(r)
            ax.set_title(f"{title}  t = {t:.4g}".strip(), fontsize=9)
            writer.grab_frame()
    return len(frames)


__all__ = ["MAX_FRAMES", "write_animation"]
