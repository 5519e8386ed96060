"""path.png: the load factor of a continuation against a tip quantity, stable parts solid,
unstable parts dashed, critical points marked (matplotlib, the ``render`` extra, on the Agg
canvas: no display needed)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

#: what "auto" chooses from: the tip quantity that moves most along the path
AUTO_CHOICES = ("tip_x", "tip_y", "tip_z", "twist")

_LABELS = {
    "tip_x": "tip x",
    "tip_y": "tip y",
    "tip_z": "tip z",
    "twist": "tip twist [rad]",
    "arclength": "path arclength",
}


def chosen_quantity(rows: Sequence[dict], which: str) -> str:
    """``which``, or for "auto" the tip quantity with the largest range along the path."""
    if which != "auto":
        return which
    ranges = [np.ptp([float(r[k]) for r in rows]) for k in AUTO_CHOICES]
    return AUTO_CHOICES[int(np.argmax(ranges))]


def plot_path(rows: Sequence[dict], which: str, file: Path, title: str = "") -> str:
    """Draw the path (rows of path.csv) to ``file``; returns the quantity plotted.

    Raises:
        ImportError: without matplotlib.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    key = chosen_quantity(rows, which)
    x = np.array([float(r[key]) for r in rows])
    lam = np.array([float(r["load_factor"]) for r in rows])
    stable = [r["stable"] for r in rows]
    fig = Figure(figsize=(6.0, 4.5), dpi=120)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    # each segment drawn as its end states are: solid where both are stable, dashed where
    # either is unstable (a critical point, of unknown stability, takes its neighbour's)
    for i in range(len(rows) - 1):
        a, b = stable[i], stable[i + 1]
        unstable = (a is False) or (b is False)
        ax.plot(x[i : i + 2], lam[i : i + 2], "-" if not unstable else "--", color="C0", lw=1.6)
    for r, xi, li in zip(rows, x, lam, strict=True):
        if r["kind"] == "critical":
            ax.plot([xi], [li], "o", color="C3", ms=6)
    ax.plot([], [], "-", color="C0", label="stable")
    ax.plot([], [], "--", color="C0", label="unstable")
    if any(r["kind"] == "critical" for r in rows):
        ax.plot([], [], "o", color="C3", label="critical point")
    ax.set_xlabel(_LABELS.get(key, key))
    ax.set_ylabel("load factor")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    if title:
        ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(str(file))
    return key


__all__ = ["AUTO_CHOICES", "chosen_quantity", "plot_path"]
