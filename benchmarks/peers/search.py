"""Finding the fewest elements that reach a target: convergence fits, cost model, budget.

An error e(n) of a first-order discretisation with a known n -> infinity limit g (PyElastica's
model gap, computed independently) is fitted as e(n) = g + a/n + b/n^2 over the finest runs;
the prediction is the smallest n with |e(n)| <= margin x target. The observed order and the
free (three-point Richardson) limit are reported beside it as a check.
"""

from __future__ import annotations

import math

import numpy as np


def observed(ns: list[int], errs: list[np.ndarray]) -> dict | None:
    """Observed order and free limit from the three finest runs of a doubling sequence."""
    pts = sorted(zip(ns, errs, strict=True), key=lambda z: z[0])
    pts = [p for i, p in enumerate(pts) if i == 0 or p[0] != pts[i - 1][0]]
    for k in range(len(pts) - 1, 1, -1):
        (n1, e1), (n2, e2), (n3, e3) = pts[k - 2], pts[k - 1], pts[k]
        if n2 == 2 * n1 and n3 == 2 * n2:
            d1, d2 = float(np.linalg.norm(e1 - e2)), float(np.linalg.norm(e2 - e3))
            if d2 <= 1e-14 or d1 <= d2:
                return None
            ratio = d1 / d2
            g = e3 - (e2 - e3) / (ratio - 1.0)
            return {
                "order": math.log2(ratio),
                "free_limit": float(np.linalg.norm(g)),
                "from_elements": [n1, n2, n3],
            }
    return None


def fit(ns: list[int], errs: list[np.ndarray], g: np.ndarray) -> dict | None:
    """e(n) = g + a/n + b/n^2 (g given) by least squares over the three finest runs."""
    pts = {}
    for n, e in zip(ns, errs, strict=True):
        pts[n] = e
    finest = sorted(pts)[-3:]
    if len(finest) < 2:
        return None
    basis = np.array([[1.0 / n, 1.0 / n**2] for n in finest])
    rhs = np.array([pts[n] - g for n in finest])
    coef = np.linalg.lstsq(basis, rhs, rcond=None)[0]
    return {"g": np.asarray(g, dtype=float), "a": coef[0], "b": coef[1], "n_last": finest[-1]}


def predicted_error(f: dict, n: float) -> float:
    return float(np.linalg.norm(f["g"] + f["a"] / n + f["b"] / n**2))


def predict_elements(f: dict, target: float, margin: float = 0.8) -> int | None:
    """Fewest n above the finest run's whose fitted error is at most margin x target."""
    n = float(f["n_last"])
    while n < 1e6:
        n *= 1.02
        if predicted_error(f, n) <= margin * target:
            return math.ceil(n)
    return None


class CostModel:
    """Microseconds per PyElastica step ~ a + b n, fitted to every run so far."""

    def __init__(self) -> None:
        self.points: list[tuple[int, float]] = []

    def add(self, n: int, us: float) -> None:
        self.points.append((n, us))

    def us_per_step(self, n: int) -> float:
        ns = np.array([p[0] for p in self.points], dtype=float)
        us = np.array([p[1] for p in self.points])
        if len(set(ns.tolist())) < 2:
            return float(us.mean())
        a, b = np.linalg.lstsq(np.column_stack([np.ones_like(ns), ns]), us, rcond=None)[0]
        return max(float(a + b * n), float(us.min()))


class Budget:
    """Seconds of PyElastica runs this benchmark may spend."""

    def __init__(self, seconds: float) -> None:
        self.total = seconds
        self.used = 0.0

    @property
    def left(self) -> float:
        return self.total - self.used


def stop_point(record: dict, name: str, target: float, ramp: float, factor: float):
    """Where a run stopping at max|v|/omega_1 < factor x target would have stopped.

    The trajectory does not depend on the stopping rule, so one run to the finest tolerance
    gives every coarser target's stopping time, step count and error exactly.
    """
    if "checks" not in record:  # a free vibration: one result
        if record["status"] != "ok":
            return None
        keys = ("wall_s", "steps", "simulated_time")
        return {k: record[k] for k in keys} | {"error": record["errors"][name]}
    for chk in record["checks"]:
        if chk["t"] > ramp and chk["criterion"] < factor * target:
            return {
                "wall_s": chk["wall_s"],
                "steps": chk["steps"],
                "simulated_time": chk["t"],
                "error": chk["errors"][name],
            }
    return None


def select(runs: list[dict], name: str, target: float, ramp: float, factor: float):
    """(run, stop) of the fewest elements reaching the target at its own stopping point."""
    best = None
    for r in runs:
        stop = stop_point(r, name, target, ramp, factor)
        if stop is not None and stop["error"] <= target:
            if best is None or r["elements"] < best[0]["elements"]:
                best = (r, stop)
    return best
