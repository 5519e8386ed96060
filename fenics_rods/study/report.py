"""study.csv and study.md: one row per run, series, observed orders and the cost split."""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fenics_rods.study import errors
from fenics_rods.study.grid import DT, ELEMENTS, Grid
from fenics_rods.study.reference import Reference
from fenics_rods.study.solution import RunRecord

TIME_PARTS = ("jit", "assembly", "linear", "other", "total")

_HEADERS = {
    "tip_error": "tip error",
    "l2_error": "L2 error",
    "max_error": "max error",
    "energy_error": "energy error",
    "trajectory_error": "trajectory error",
    "energy_drift": "energy drift",
}


@dataclass
class Analysis:
    """The records of a study with their errors, series and observed orders.

    Attributes:
        grid: the study grid.
        records: one per grid point, in grid order.
        errors: the error measures of each record.
        columns: the error columns present, in reporting order.
        primary: the headline error column.
        refinements: the labels of the varied refinement parameters (elements, then dt);
            a run's refinement measure is :meth:`h`.
        series: per refinement label, the series (record indices, coarse to fine) of runs
            that share every other varied parameter.
        orders: per refinement label and error column, the order of each record against the
            previous run of its series (nan for the first, and next to a run that did not
            converge).
        reference: the reference of the first grid point (label, notes, independence).
    """

    grid: Grid
    records: list[RunRecord]
    errors: list[dict[str, float]]
    columns: list[str]
    primary: str | None
    refinements: list[str]
    series: dict[str, list[list[int]]]
    orders: dict[str, dict[str, list[float]]]
    reference: Reference
    notes: list[str] = field(default_factory=list)

    def h(self, label: str, index: int) -> float:
        """The refinement measure of a record: 1/elements, or dt."""
        point = self.grid.points[index]
        return 1.0 / point.elements if label == self.grid.label_of(ELEMENTS) else point.dt

    def error(self, index: int, column: str) -> float:
        """An error of a converged run (nan otherwise: not used for orders and fits)."""
        if not self.records[index].converged:
            return math.nan
        return self.errors[index].get(column, math.nan)

    def fitted(self, label: str, column: str, series: Sequence[int]) -> tuple[float, int]:
        """Fitted order d log(error)/d log(h) over a series (coarse to fine, the reference run
        left out) up to its smallest error, and how many runs that is."""
        e = [self.error(i, column) for i in series]
        n = errors.converging(e)
        h = [self.h(label, i) for i in series[:n]]
        return errors.fitted_slope(h, e[:n]), n


def analyse(grid: Grid, records: Sequence[RunRecord], refs: Sequence[Reference]) -> Analysis:
    """Errors against the references, series and orders in elements and dt."""
    errs = [errors.measure(r, ref) for r, ref in zip(records, refs, strict=True)]
    columns = errors.columns(errs)
    refinements = [
        label for label in (grid.label_of(ELEMENTS), grid.label_of(DT)) if label is not None
    ]
    analysis = Analysis(
        grid, list(records), errs, columns, errors.primary(columns), refinements, {}, {}, refs[0]
    )
    distinct = list({id(ref): ref for ref in refs}.values())
    if len(distinct) > 1:  # the varied parameters change the closed form itself
        analysis.notes.append(
            f"each grid point has its own reference ({len(distinct)} distinct); the label above "
            "is that of the first"
        )
    for ref in distinct[1:]:
        analysis.notes += [note for note in ref.notes if note not in analysis.notes]
    for label in refinements:
        groups: dict[tuple, list[int]] = {}
        for point in grid.points:
            key = tuple((k, repr(v)) for k, v in point.params.items() if k != label)
            groups.setdefault(key, []).append(point.index)
        series = [sorted(g, key=lambda i, lb=label: -analysis.h(lb, i)) for g in groups.values()]
        analysis.series[label] = series
        analysis.orders[label] = {}
        for column in columns:
            orders = [math.nan] * len(records)
            for s in series:
                values = errors.observed_orders(
                    [analysis.h(label, i) for i in s], [analysis.error(i, column) for i in s]
                )
                for i, value in zip(s, values, strict=True):
                    orders[i] = value
            analysis.orders[label][column] = orders
    return analysis


def rows(analysis: Analysis) -> list[dict]:
    """The rows of study.csv."""
    out = []
    for record, errs in zip(analysis.records, analysis.errors, strict=True):
        row: dict = dict(record.params)
        row["dofs"] = record.dofs
        for column in analysis.columns:
            row[column] = errs.get(column, math.nan)
        for part in TIME_PARTS:
            row[f"{part}_s"] = record.times[part]
        row["newton_iterations"] = record.newton_iterations
        row["peak_memory_mb"] = record.peak_memory_mb
        row["converged"] = record.converged
        row["reference"] = record.index == analysis.reference.run_index
        row["rank"] = record.rank
        out.append(row)
    return out


def write_csv(path: Path, analysis: Analysis) -> None:
    """study.csv: one row per run (errors nan where not measured)."""
    table = rows(analysis)
    with open(path, "w", newline="") as stream:
        writer = csv.DictWriter(stream, fieldnames=list(table[0]))
        writer.writeheader()
        for row in table:
            writer.writerow({k: _csv(v) for k, v in row.items()})


def _csv(value: object) -> object:
    if isinstance(value, float | np.floating):
        return repr(float(value))  # round-trips exactly
    return value


def header(column: str) -> str:
    if column.startswith("omega"):
        return f"ω{column[5:-6]} error"
    return _HEADERS.get(column, column)


def _e(value: float) -> str:
    return "" if value is None or not math.isfinite(value) else f"{value:.2e}"


def _o(value: float) -> str:
    return "" if not math.isfinite(value) else f"{value:.2f}"


def _t(value: float) -> str:
    return f"{value:.3f}" if value >= 0.1 else f"{value:.4f}"


def accuracy_table(analysis: Analysis, columns: Sequence[str] | None = None) -> str:
    """Markdown: varied parameters, DOFs, errors with their observed orders, solve time."""
    labels = analysis.grid.labels
    columns = list(analysis.columns if columns is None else columns)
    heads = [*labels, "DOFs"]
    for column in columns:
        heads.append(header(column))
        if column != "energy_drift":
            heads += [
                "order" if len(analysis.refinements) == 1 else f"order ({label})"
                for label in analysis.refinements
            ]
    heads += ["solve [s]", "Newton its", "converged"]
    lines = ["| " + " | ".join(heads) + " |", "|" + "|".join(_align(h) for h in heads) + "|"]
    for record, errs in zip(analysis.records, analysis.errors, strict=True):
        is_ref = record.index == analysis.reference.run_index
        cells = [str(record.params[label]) for label in labels] + [str(record.dofs)]
        for column in columns:
            if is_ref and column != "energy_drift":
                cells.append("reference")
            else:
                cells.append(_e(errs.get(column, math.nan)))
            if column != "energy_drift":
                cells += [
                    _o(analysis.orders[label][column][record.index])
                    for label in analysis.refinements
                ]
        solve = record.times["total"] - record.times["jit"]
        cells += [_t(solve), str(record.newton_iterations), "yes" if record.converged else "NO"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def cost_table(analysis: Analysis) -> str:
    """Markdown: the wall time split and the peak memory of every run."""
    labels = analysis.grid.labels
    heads = [*labels, "DOFs", *(f"{p} [s]" for p in TIME_PARTS), "peak memory [MiB]"]
    lines = ["| " + " | ".join(heads) + " |", "|" + "|".join(_align(h) for h in heads) + "|"]
    for record in analysis.records:
        cells = [str(record.params[label]) for label in labels] + [str(record.dofs)]
        cells += [_t(record.times[p]) for p in TIME_PARTS]
        cells.append(f"{record.peak_memory_mb:.0f}")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _align(head: str) -> str:
    return "---" if head in ("converged",) else "---:"


def fitted_orders(analysis: Analysis) -> list[str]:
    """One line per refinement, series and error column: the fitted order."""
    lines = []
    for label in analysis.refinements:
        for s in analysis.series[label]:
            runs = [i for i in s if i != analysis.reference.run_index]
            if len(runs) < 2:
                continue
            others = {k: v for k, v in analysis.grid.points[runs[0]].params.items() if k != label}
            where = ", ".join(f"{k} = {v}" for k, v in others.items())
            fits = []
            for column in analysis.columns:
                if column == "energy_drift":
                    continue
                value, used = analysis.fitted(label, column, runs)
                if math.isfinite(value):
                    upto = analysis.grid.points[runs[used - 1]].params[label]
                    tail = "" if used == len(runs) else f" (to {label} = {upto}: smallest error)"
                    fits.append(f"{header(column)} {value:.2f}{tail}")
            if fits:
                lines.append(
                    f"- in {label}" + (f" ({where})" if where else "") + ": " + ", ".join(fits)
                )
    return lines


def markdown(analysis: Analysis, context: dict) -> str:
    """The whole study.md.

    Args:
        analysis: the analysed study.
        context: ``scene`` (source), ``command`` (how it was run), ``parallel`` (a sentence
            on how the grid was run), ``memory_note`` (or ""), ``plot`` (file name or None),
            ``wall_time`` (of the runs and their errors [s]).
    """
    ref = analysis.reference
    out = [f"# fenics-rods study: {context['scene']}", ""]
    if not ref.independent:
        out += [
            "> **Warning: the reference is not independent.** It is the finest run of this "
            "study; errors and orders measure self-convergence (too optimistic near the finest "
            "run). Give the scene a [reference] table or a saved run for a real error.",
            "",
        ]
    n = len(analysis.records)
    failed = sum(not r.converged for r in analysis.records)
    out += [
        f"`{context['command']}`",
        "",
        f"- **Reference**: {ref.label}.",
        f"- **Wall time of the study**: {context['wall_time']:.1f} s (every run, its setup "
        "and its errors).",
        f"- **Grid**: {n} runs"
        + (f", {failed} NOT converged" if failed else "")
        + "; "
        + context["parallel"],
        "- **Errors** (lengths relative to the rod length L): tip |r_h(L) - r(L)|/L; L2 and max "
        "of |r_h(S) - r(S)| over the rod, r_h the cubic Hermite interpolant evaluated at 6 "
        "Gauss points and the vertices of every cell; energy |U_h - U|/|U| (stored energy); "
        "ω_k: relative error of the k-th distinct frequency; trajectory: max over the time "
        "steps of the tip distance; energy drift: max |E - E0|/E0 of a dynamic run.",
        "- **Orders**: between successive runs of a series (the runs that share every other "
        "varied parameter), -log(e_i/e_i-1)/log(N_i/N_i-1) in the elements N (h ~ 1/N), "
        "log(e_i/e_i-1)/log(dt_i/dt_i-1) in dt.",
        "- **Times** (wall clock of each rank): jit = building the mesh and model and compiling "
        "the solver's forms (a warm JIT cache after the first run); the solve is split by "
        "PETSc's event log into assembly (SNESFunctionEval + SNESJacobianEval: residual and "
        "Jacobian), linear (PCSetUp + KSPSolve: factorisation and triangular solves, also "
        "SLEPc's shift-and-invert) and other (the rest: Newton's updates, load stepping, "
        "modal: the K and M assembly and eigensolver iterations; dynamic: energies and "
        "history); total = jit + assembly + linear + other."
        + (
            f" Each point was solved {analysis.records[0].repeats} times; the fastest solve "
            "is kept."
            if analysis.records and analysis.records[0].repeats > 1
            else ""
        ),
        "- **Peak memory**: the process's VmHWM during the run (reset before each run)"
        + (f"; {context['memory_note']}" if context.get("memory_note") else "")
        + ".",
        "",
        "## Accuracy",
        "",
        accuracy_table(analysis),
        "",
    ]
    fits = fitted_orders(analysis)
    if fits:
        out += [
            "Fitted orders (least squares of log error against log h per series, up to the "
            "smallest error: a rising tail is a round-off floor):",
            "",
        ]
        out += fits + [""]
    out += ["## Cost", "", cost_table(analysis), ""]
    if context.get("plot"):
        out += [f"![error versus wall time and DOFs]({context['plot']})", ""]
    notes = list(ref.notes) + list(analysis.notes)
    for record in analysis.records:
        if not record.converged:
            where = ", ".join(f"{k} = {v}" for k, v in record.params.items())
            notes.append(f"{where}: NOT converged: {record.message}")
    if notes:
        out += ["## Notes", ""] + [f"- {note}" for note in notes] + [""]
    return "\n".join(out)


def series_values(analysis: Analysis, label: str, column: str) -> list[tuple[str, np.ndarray]]:
    """(name, indices) of each series of a refinement without the reference run and the runs
    that did not converge."""
    out = []
    for s in analysis.series.get(label, []):
        runs = [i for i in s if i != analysis.reference.run_index and analysis.records[i].converged]
        if not runs:
            continue
        others = {k: v for k, v in analysis.grid.points[runs[0]].params.items() if k != label}
        name = ", ".join(f"{k} = {v}" for k, v in others.items())
        out.append((name, np.array(runs)))
    return out


__all__ = [
    "Analysis",
    "TIME_PARTS",
    "accuracy_table",
    "analyse",
    "cost_table",
    "fitted_orders",
    "markdown",
    "rows",
    "series_values",
    "write_csv",
]
