"""Error measures of a run against its reference, and observed convergence orders (NumPy).

Lengths are relative to the rod length L:

* ``tip_error`` = |r_h(L) - r(L)| / L (static runs);
* ``l2_error`` = sqrt(int_0^L |r_h(S) - r(S)|^2 dS / L) / L and ``max_error`` = max_S |r_h - r| / L
  over the Gauss points and vertices of every cell (the interpolant, not only its nodes);
* ``energy_error`` = |U_h - U| / |U| (stored energy);
* ``omega<k>_error`` = |omega_h,k - omega_k| / omega_k for the first frequencies;
* ``trajectory_error`` = max_t |r_h(L, t) - r(L, t)| / L at the run's time steps (the reference
  trajectory linearly interpolated where its steps differ);
* ``energy_drift`` (dynamic runs, not an error against the reference): max_t |E - E0| / E0.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from fenics_rods.study.reference import Reference, distinct
from fenics_rods.study.solution import RunRecord

#: error columns in the order they are reported (omega<k>_error are inserted after energy)
ERROR_ORDER = ("tip_error", "l2_error", "max_error", "energy_error")
TAIL = ("trajectory_error", "energy_drift")


def measure(record: RunRecord, ref: Reference) -> dict[str, float]:
    """The error measures this record and reference both have (see the module docstring)."""
    L = record.length
    out: dict[str, float] = {}
    if record.energy_drift is not None:
        out["energy_drift"] = record.energy_drift
    if record.index == ref.run_index:
        return out  # the reference itself
    if ref.tip is not None and record.tip is not None and record.analysis == "static":
        out["tip_error"] = float(np.linalg.norm(record.tip - ref.tip)) / L
    if ref.curve is not None and record.samples is not None:
        s = record.samples
        diff = np.linalg.norm(s.r - ref.curve(s.S), axis=1)
        out["l2_error"] = math.sqrt(float(np.sum(s.weights * diff**2)) / L) / L
        out["max_error"] = float(np.max(diff)) / L
    if ref.energy is not None and record.energy is not None and ref.energy != 0.0:
        out["energy_error"] = abs(record.energy - ref.energy) / abs(ref.energy)
    if ref.omega is not None and record.omega is not None:
        omega = distinct(record.omega, record.kinds or [], ref.omega_kind)
        for k, w in enumerate(ref.omega, start=1):
            found = omega[k - 1] if k <= omega.size else math.nan
            out[f"omega{k}_error"] = float(abs(found - w) / w)
    if ref.trajectory is not None and record.trajectory is not None:
        out["trajectory_error"] = _trajectory_error(record.trajectory, ref.trajectory) / L
    return out


def _trajectory_error(
    run: tuple[np.ndarray, np.ndarray], ref: tuple[np.ndarray, np.ndarray]
) -> float:
    t, tip = run
    t_ref, tip_ref = ref
    inside = t <= t_ref[-1] * (1 + 1e-12)
    if not np.any(inside):
        return math.nan
    interp = np.column_stack([np.interp(t[inside], t_ref, tip_ref[:, c]) for c in range(3)])
    return float(np.max(np.linalg.norm(tip[inside] - interp, axis=1)))


def columns(errors: Sequence[dict[str, float]]) -> list[str]:
    """The error columns present in any row, in reporting order."""
    present = set().union(*errors) if errors else set()
    omegas = sorted((c for c in present if c.startswith("omega")), key=lambda c: int(c[5:-6]))
    ordered = [c for c in ERROR_ORDER if c in present] + omegas
    return ordered + [c for c in TAIL if c in present]


def primary(names: Sequence[str]) -> str | None:
    """The headline error: the tip, else the first frequency, else the trajectory."""
    for name in ("tip_error", "omega1_error", "trajectory_error", *names):
        if name in names and name != "energy_drift":
            return name
    return None


def observed_orders(h: Sequence[float], errors: Sequence[float]) -> list[float]:
    """Orders between successive runs, log(e_i-1 / e_i) / log(h_i-1 / h_i); nan for the first
    and wherever an error is zero, missing or not finite."""
    orders = [math.nan]
    for k in range(1, len(h)):
        h0, e0, h1, e1 = h[k - 1], errors[k - 1], h[k], errors[k]
        ok = all(np.isfinite(x) and x > 0 for x in (e0, e1)) and h0 != h1
        orders.append(math.log(e0 / e1) / math.log(h0 / h1) if ok else math.nan)
    return orders


def converging(errors: Sequence[float]) -> int:
    """How many leading runs of a series (coarse to fine) to fit: up to its smallest error.

    Beyond it the error grows again: a round-off floor, not the discretisation.
    """
    values = np.array([e if e is not None and np.isfinite(e) and e > 0 else np.inf for e in errors])
    return int(np.argmin(values)) + 1 if np.isfinite(values).any() else 0


def fitted_slope(x: Sequence[float], errors: Sequence[float]) -> float:
    """Least-squares slope of log(error) against log(x) (nan with fewer than two points)."""
    pairs = [(a, e) for a, e in zip(x, errors, strict=True) if e is not None and e > 0]
    pairs = [(a, e) for a, e in pairs if np.isfinite(e) and a > 0]
    if len(pairs) < 2 or len({a for a, _ in pairs}) < 2:
        return math.nan
    lx, le = np.log([a for a, _ in pairs]), np.log([e for _, e in pairs])
    return float(np.polyfit(lx, le, 1)[0])


__all__ = ["columns", "converging", "fitted_slope", "measure", "observed_orders", "primary"]
