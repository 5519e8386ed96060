"""history.png of a dynamic run: the kinetic and stored energy, the work of the loads and
the total E = T + V - W against time, and the balance's drift (E - E0) relative to the
largest energy below it (matplotlib, the ``render`` extra, on the Agg canvas)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np


def plot_history(rows: Sequence[dict], file: Path, title: str = "") -> None:
    """Draw the energies of history.csv's rows to ``file``.

    Raises:
        ImportError: without matplotlib.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    t = np.array([float(r["t"]) for r in rows])
    series = {k: np.array([float(r[k]) for r in rows]) for k in ("kinetic", "potential", "work")}
    total = np.array([float(r["total"]) for r in rows])
    scale = max(abs(total[0]), float(np.max(np.abs(series["kinetic"]))), 1e-300)
    fig = Figure(figsize=(6.5, 5.5), dpi=120)
    FigureCanvasAgg(fig)
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(3, 1))
    labels = {"kinetic": "kinetic T", "potential": "stored V", "work": "work of the loads W"}
    for key, values in series.items():
        if key != "work" or np.any(values != 0):
            top.plot(t, values, lw=1.4, label=labels[key])
    top.plot(t, total, "k--", lw=1.2, label="E = T + V - W")
    top.set_ylabel("energy")
    top.grid(True, alpha=0.3)
    top.legend(loc="best", fontsize=8)
    bottom.plot(t, (total - total[0]) / scale, color="C3", lw=1.2)
    bottom.set_ylabel("(E - E0)/max")
    bottom.set_xlabel("time")
    bottom.grid(True, alpha=0.3)
    bottom.ticklabel_format(axis="y", style="sci", scilimits=(-2, 2))
    if title:
        top.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(str(file))


__all__ = ["plot_history"]
