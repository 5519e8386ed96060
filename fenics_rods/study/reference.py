"""What a study's errors are measured against: a closed form, the finest run, or a saved run.

* ``analytic``: the scene's [reference] table (fenics_rods.scene.reference), evaluated with
  fenics_rods.references for the scene's own length, stiffnesses, load and clamp;
* ``finest``: the run of the grid with the most elements and the smallest time step; it is
  not an independent reference (the observed orders then measure self-convergence);
* a path: a run's output folder (or its summary.json) as ``fenics-rods run`` writes it: the
  tip position and the frequencies from summary.json, the tip trajectory from history.csv.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.integrate import simpson
from scipy.interpolate import CubicHermiteSpline

from fenics_rods.errors import ConvergenceError, SceneError
from fenics_rods.references import (
    euler_bernoulli_clamped_free_beta,
    extensible_elastica,
    helix_under_end_moment,
    rayleigh_clamped_free,
)
from fenics_rods.scene import Scene
from fenics_rods.study.grid import Grid, GridPoint
from fenics_rods.study.solution import RunRecord

#: frequencies compared with the finest run or a saved one
DEFAULT_FREQUENCIES = 4


@dataclass
class Reference:
    """Reference values; None where this reference has no such value.

    Attributes:
        label: what it is, for the report.
        independent: False for the finest run of the study itself.
        tip: tip position, shape (3,).
        curve: r(S), arc lengths (n,) -> positions (n, 3).
        energy: stored energy of the equilibrium.
        omega: angular frequencies compared in order with the run's distinct ones.
        omega_kind: the kind of mode ("bending") those are, or None for any.
        trajectory: (t, tip(t)) of a dynamic run, shapes (n,), (n, 3).
        run_index: the grid point that is the reference (finest), else None.
        notes: caveats for the report.
    """

    label: str
    independent: bool = True
    tip: np.ndarray | None = None
    curve: Callable[[np.ndarray], np.ndarray] | None = None
    energy: float | None = None
    omega: np.ndarray | None = None
    omega_kind: str | None = None
    trajectory: tuple[np.ndarray, np.ndarray] | None = None
    run_index: int | None = None
    notes: list[str] = field(default_factory=list)


@dataclass(frozen=True)
class Choice:
    """The --reference given: "analytic", "finest", or a saved run's summary.json."""

    mode: str
    path: Path | None = None
    saved: dict | None = None


def choose(option: str | None, grid: Grid) -> Choice:
    """Validate --reference (None: analytic if the scene has [reference], else finest).

    Raises:
        SceneError: with key ``--reference``.
    """
    if option is None:
        option = "analytic" if grid.base.reference is not None else "finest"
    if option == "analytic":
        if grid.base.reference is None:
            raise SceneError(
                "--reference",
                'analytic needs a [reference] table in the scene (e.g. kind = "elastica"); '
                "use --reference finest or the path of a saved run",
            )
        return Choice("analytic")
    if option == "finest":
        if grid.label_of("rod.elements") is None and grid.label_of("analysis.dt") is None:
            raise SceneError(
                "--reference", "finest needs --vary elements or --vary dt (a finest run)"
            )
        return Choice("finest")
    return Choice("saved", *_read_saved(Path(option)))


def _read_saved(path: Path) -> tuple[Path, dict]:
    summary = path / "summary.json" if path.is_dir() else path
    if not summary.is_file():
        raise SceneError(
            "--reference",
            f"{str(path)!r} is neither analytic, finest, a run's output folder nor its "
            "summary.json",
        )
    try:
        data = json.loads(summary.read_text())
        tip = np.array(data["tip"]["position"], dtype=float).reshape(3)
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise SceneError(
            "--reference", f"{str(summary)!r} is not a summary.json of fenics-rods run: {err}"
        ) from None
    saved = {"tip": tip, "source": str(summary), "converged": data.get("converged")}
    modes = data.get("modes")
    if modes:
        saved["omega"] = [np.nan if w is None else float(w) for w in modes["omega"]]
        saved["kinds"] = list(modes["kind"])
    history = summary.parent / "history.csv"
    if "time" in data and history.is_file():
        with history.open(newline="") as stream:
            rows = list(csv.DictReader(stream))
        saved["trajectory"] = (
            np.array([float(r["t"]) for r in rows]),
            np.array([[float(r[f"tip_{c}"]) for c in "xyz"] for r in rows]),
        )
    return summary, saved


def finest_point(grid: Grid) -> GridPoint:
    """The grid point with the most elements, then the smallest dt (the first of ties)."""
    return min(
        grid.points,
        key=lambda p: (-p.elements, p.dt if p.dt is not None else 0.0, p.index),
    )


def references(choice: Choice, grid: Grid, records: Sequence[RunRecord]) -> list[Reference]:
    """The reference of every grid point (in grid order)."""
    if choice.mode == "analytic":
        cache: dict = {}
        return [_cached_analytic(point.scene, cache) for point in grid.points]
    if choice.mode == "finest":
        point = finest_point(grid)
        ref = from_record(records[point.index], point)
        return [ref] * len(grid.points)
    assert choice.saved is not None
    ref = from_saved(choice.saved)
    return [ref] * len(grid.points)


def from_record(record: RunRecord, point: GridPoint) -> Reference:
    """The finest run as the reference (its own Hermite interpolant as the curve)."""
    where = ", ".join(f"{k} = {v}" for k, v in point.params.items())
    ref = Reference(
        label=f"the finest run of this study ({where})",
        independent=False,
        run_index=point.index,
        notes=[
            "the reference is the finest run of the study itself, not an independent "
            "solution: the errors and orders measure self-convergence and are too optimistic "
            "near the finest run"
        ],
    )
    if not record.converged:
        ref.notes.append("the finest run did not converge: its errors are not meaningful")
    ref.tip = record.tip
    if record.samples is not None:
        S, r, slope = record.samples.nodes
        ref.curve = CubicHermiteSpline(S, r, slope, axis=0)
    ref.energy = record.energy
    if record.omega is not None:
        omega = distinct(record.omega, record.kinds or [], None)
        ref.omega = omega[:DEFAULT_FREQUENCIES]
    ref.trajectory = record.trajectory
    return ref


def from_saved(saved: dict) -> Reference:
    """A run's summary.json (and history.csv) as the reference."""
    ref = Reference(
        label=f"the saved run {saved['source']}",
        notes=[
            "a saved run's files hold its tip, frequencies and tip trajectory, not its "
            "centreline between the vertices or its energy: only those errors are measured"
        ],
    )
    if saved.get("converged") is False:
        ref.notes.append("the saved run did not converge")
    ref.tip = saved["tip"]
    if "omega" in saved:
        ref.omega = distinct(saved["omega"], saved["kinds"], None)[:DEFAULT_FREQUENCIES]
    ref.trajectory = saved.get("trajectory")
    return ref


def distinct(omega: Sequence[float], kinds: Sequence[str], kind: str | None) -> np.ndarray:
    """Frequencies of one kind (or all), sorted, with degenerate pairs (3D bending) merged."""
    out: list[float] = []
    for w, k in sorted(zip(omega, kinds, strict=True)):
        if not np.isfinite(w) or (kind is not None and k != kind):
            continue
        if not out or abs(w - out[-1]) > 1e-6 * w:
            out.append(float(w))
    return np.array(out)


# --------------------------------------------------------------------------- closed forms


def _cached_analytic(scene: Scene, cache: dict) -> Reference:
    # the discretisation does not change the closed form: one per distinct physical problem
    key = (
        scene.reference,
        dataclasses.replace(scene.rod, elements=1, grading=1.0),
        scene.bcs,
        scene.loads,
        scene.inertia,
        scene.plane_normal,
    )
    if key not in cache:
        try:
            cache[key] = analytic(scene)
        except (ConvergenceError, ValueError, RuntimeError) as err:  # no closed-form value
            kind = scene.reference.kind if scene.reference else "?"
            cache[key] = Reference(
                f'{kind} (not available for this grid point: "{err}")',
                notes=[f"the {kind} reference failed for one of the grid points: {err}"],
            )
    return cache[key]


def analytic(scene: Scene) -> Reference:
    """The closed form the scene's [reference] names, for the scene's own data."""
    spec = scene.reference
    assert spec is not None  # choose() checked
    rod = scene.rod
    L, EI = rod.length, rod.stiffness.EI
    origin, d0 = np.array(rod.origin), np.array(rod.direction)
    if spec.kind == "tip":
        assert spec.position is not None
        return Reference("the tip position of [reference]", tip=np.array(spec.position))
    if spec.kind == "elastica":
        return _elastica(scene, origin, d0)
    if spec.kind in ("rollup", "helix"):
        M = np.array(scene.loads[0].value, dtype=float)
        GJ = rod.stiffness.GJ
        along = float(M @ d0)
        GJ = GJ if GJ is not None else 1.0  # a moment normal to the rod does not twist it

        def curve(s: np.ndarray) -> np.ndarray:
            return origin + helix_under_end_moment(M, d0, EI, GJ, np.asarray(s, float))[0]

        energy = L * ((M @ M - along**2) / (2 * EI) + along**2 / (2 * GJ))
        name = "circle of radius EI/|M|" if spec.kind == "rollup" else "helix about M"
        return Reference(
            f"{spec.kind}: the {name} (fenics_rods.references.helix_under_end_moment)",
            tip=curve(np.array([L]))[0],
            curve=curve,
            energy=float(energy),
        )
    rho_a = rod.rhoA
    assert rho_a is not None  # modal scenes have it
    n = spec.frequencies
    if spec.kind == "rayleigh":
        assert rod.i_perp is not None  # check_reference: rotary inertia
        slenderness = L * math.sqrt(rho_a / rod.i_perp)
        omega = rayleigh_clamped_free(slenderness, n) * math.sqrt(EI / rho_a) / L**2
        label = f"rayleigh: clamped-free Rayleigh beam, L/r_g = {slenderness:.6g}"
    else:
        omega = euler_bernoulli_clamped_free_beta(n) ** 2 * math.sqrt(EI / (rho_a * L**4))
        label = "euler-bernoulli: clamped-free Euler-Bernoulli beam"
    return Reference(f"{label}, first {n} bending frequencies", omega=omega, omega_kind="bending")


def _elastica(scene: Scene, origin: np.ndarray, d0: np.ndarray) -> Reference:
    """The extensible elastica in the plane of the rod and its tip force."""
    rod = scene.rod
    L, EI, EA = rod.length, rod.stiffness.EI, rod.stiffness.EA
    F = np.array(scene.loads[0].value, dtype=float)
    P = float(np.linalg.norm(F))
    e2 = F / P if P > 0 else np.cross([0.0, 0.0, 1.0], d0)
    sol = extensible_elastica(P * L**2 / EI, EA * L**2 / EI, length=L, EI=EI)

    def curve(s: np.ndarray) -> np.ndarray:
        xy = sol.position(np.clip(np.asarray(s, float), 0.0, L))
        return origin + np.outer(xy[:, 0], d0) + np.outer(xy[:, 1], e2)

    # U = int 1/2 EI theta'^2 + 1/2 EA eps^2, eps = N/EA = P sin(theta)/EA (on the fine grid)
    density = 0.5 * EI * sol.kappa**2 + 0.5 * (P * np.sin(sol.theta)) ** 2 / EA
    return Reference(
        f"elastica: extensible elastica, P L^2/EI = {P * L**2 / EI:.6g}, "
        f"EA L^2/EI = {EA * L**2 / EI:.6g} (shooting, fenics_rods.references)",
        tip=curve(np.array([L]))[0],
        curve=curve,
        energy=float(simpson(density, x=sol.s)),
    )


__all__ = [
    "Choice",
    "Reference",
    "analytic",
    "choose",
    "distinct",
    "finest_point",
    "from_record",
    "from_saved",
    "references",
]
