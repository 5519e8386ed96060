"""study.png: error versus solve wall time and versus DOFs (or dt), log-log, fitted slopes.

matplotlib (the ``render`` extra) is drawn through its object API on the Agg canvas, so no
global backend is set. One line per series (the runs sharing every non-element parameter) of
the headline error; a study with a single series draws every error measure instead.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from fenics_rods.study import errors
from fenics_rods.study.report import Analysis, header, series_values


def plot(analysis: Analysis, path: Path, title: str) -> bool:
    """Draw study.png; False (nothing written) if there is nothing to draw.

    Raises:
        ImportError: without matplotlib.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    if not analysis.refinements or analysis.primary is None:
        return False
    label = analysis.refinements[0]  # elements if varied, else dt
    by_dofs = label == analysis.grid.label_of("rod.elements")
    series = series_values(analysis, label, analysis.primary)
    measures = [c for c in analysis.columns if c != "energy_drift"]
    lines = (
        [(header(c), c, runs) for _, runs in series for c in measures]
        if len(series) == 1
        else [(name or header(analysis.primary), analysis.primary, runs) for name, runs in series]
    )
    fig = Figure(figsize=(11, 4.4))
    FigureCanvasAgg(fig)
    ax_time, ax_size = fig.subplots(1, 2)
    drawn = False
    for name, column, runs in lines:
        e = np.array([analysis.errors[i].get(column, math.nan) for i in runs])
        t = np.array(
            [analysis.records[i].times["total"] - analysis.records[i].times["jit"] for i in runs]
        )
        x = np.array(
            [analysis.records[i].dofs if by_dofs else analysis.h(label, i) for i in runs],
            dtype=float,
        )
        ok = np.isfinite(e) & (e > 0)
        if ok.sum() < 1:
            continue
        drawn = True
        fit = np.arange(e.size) < errors.converging(e.tolist())  # up to the smallest error
        slope_t = errors.fitted_slope(t[fit].tolist(), e[fit].tolist())
        slope_x = errors.fitted_slope(x[fit].tolist(), e[fit].tolist())
        ax_time.loglog(t[ok], e[ok], "o-", label=f"{name} (slope {slope_t:.2f})")
        ax_size.loglog(x[ok], e[ok], "o-", label=f"{name} (slope {slope_x:.2f})")
    if not drawn:
        return False
    ax_time.set_xlabel("solve wall time [s] (JIT excluded)")
    ax_size.set_xlabel("DOFs" if by_dofs else label)
    for ax in (ax_time, ax_size):
        ax.set_ylabel("error")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    suffix = "" if analysis.reference.independent else " (reference: finest run, not independent)"
    fig.suptitle(title + suffix, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return True


__all__ = ["plot"]
