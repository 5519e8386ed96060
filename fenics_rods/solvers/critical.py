"""Critical points on a solved load path: where the tangent stiffness turns singular.

Between two accepted load steps whose counts of negative eigenvalues differ, the lowest
eigenvalue mu(lambda) of K x = mu M x (fenics_rods.solvers.stability) changes sign. Its root
is found by the Illinois variant of regula falsi on the bracket, each mu from the state that
Newton finds at the trial load factor (starting from the nearer end of the bracket): the
bracket shrinks superlinearly and never loses the root. The point is then classified by the
critical mode phi and the load vector f = dR/dlambda (the residual's rate): a limit point
when phi.f != 0 (the mode does work with the loads: the load factor turns back), a
bifurcation when phi.f = 0 (to round-off: |phi.f| <= BIFURCATION |phi||f|), the path then
continuing through it (a symmetric rod keeps its straight branch).
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from petsc4py import PETSc

from fenics_rods.solvers.stability import StabilityCheck
from fenics_rods.solvers.statics import StaticSolver

log = logging.getLogger(__name__)

#: |phi.f| / (|phi| |f|) below this: a bifurcation (the mode is orthogonal to the loads)
BIFURCATION = 1e-6
#: the bracket is closed to this relative width in the load factor
LOCATE_RTOL = 1e-10
#: the residual's rate is a central difference with this step (exact for dead loads)
RATE_STEP = 1e-4


@dataclass
class Bracket:
    """One side of a critical point: a converged state and its lowest eigenvalue."""

    load_factor: float
    state: np.ndarray
    lowest: float
    negative: int


@dataclass
class CriticalPoint:
    """A located critical point (summary.json ``critical_points``)."""

    kind: str
    load_factor: float
    negative_eigenvalues_before: int
    negative_eigenvalues_after: int
    lowest_eigenvalue: float
    iterations: int
    bracket_width: float
    observed: dict = field(default_factory=dict)
    #: the critical mode's owned entries (a vector of the model's space), or None
    mode: np.ndarray | None = None

    def as_dict(self) -> dict:
        return {
            "kind": self.kind,
            "load_factor": self.load_factor,
            "negative_eigenvalues": {
                "before": self.negative_eigenvalues_before,
                "after": self.negative_eigenvalues_after,
            },
            "lowest_eigenvalue": self.lowest_eigenvalue,
            "bracket_width": self.bracket_width,
            "iterations": self.iterations,
        } | self.observed


def locate(
    static: StaticSolver,
    check: StabilityCheck,
    below: Bracket,
    above: Bracket,
    observe: Callable[[], dict] | None = None,
    max_it: int = 40,
) -> CriticalPoint | None:
    """The critical point between ``below`` and ``above`` (module docstring); the model is
    left at the located state. None if a trial state or eigenvalue could not be found."""
    lo, hi = below, above
    side = 0  # Illinois: which end was kept last time (halve its value on a repeat)
    mu_lo, mu_hi = lo.lowest, hi.lowest
    its = 0
    while its < max_it and abs(hi.load_factor - lo.load_factor) > LOCATE_RTOL * abs(hi.load_factor):
        its += 1
        lam = (lo.load_factor * mu_hi - hi.load_factor * mu_lo) / (mu_hi - mu_lo)
        width = hi.load_factor - lo.load_factor
        # keep the trial inside the bracket, off its ends (round-off in mu)
        lam = min(max(lam, lo.load_factor + 1e-3 * width), hi.load_factor - 1e-3 * width)
        start = lo if abs(lam - lo.load_factor) <= abs(hi.load_factor - lam) else hi
        ok, _, reason = static.move_to(lam, start.state)
        stability = check() if ok else None
        if stability is None or not stability.lowest_eigenvalues:
            log.warning("critical point: no state at load factor %.10g (%s)", lam, reason)
            return None
        mu = stability.lowest_eigenvalues[0]
        trial = Bracket(lam, static.model.u.x.array.copy(), mu, stability.negative_eigenvalues)
        if (mu > 0) == (mu_lo > 0):
            lo, mu_lo = trial, mu
            mu_hi = mu_hi / 2 if side == -1 else mu_hi
            side = -1
        else:
            hi, mu_hi = trial, mu
            mu_lo = mu_lo / 2 if side == 1 else mu_lo
            side = 1
        if mu == 0.0:
            break
    # the located point: the bracket end nearer the root (its state is converged)
    best = lo if abs(lo.lowest) <= abs(hi.lowest) else hi
    static.move_to(best.load_factor, best.state)
    check()  # the critical mode at the located state
    kind = classify(static, check.lowest_mode)
    mode = None if check.lowest_mode is None else check.lowest_mode.array.copy()
    point = CriticalPoint(
        kind,
        best.load_factor,
        below.negative,
        above.negative,
        best.lowest,
        its,
        abs(hi.load_factor - lo.load_factor),
        observe() if observe is not None else {},
        mode,
    )
    log.info("critical point (%s) at load factor %.12g", kind, best.load_factor)
    return point


def classify(static: StaticSolver, mode: PETSc.Vec | None) -> str:
    """ "limit point" or "bifurcation" by the critical mode and the residual's rate."""
    if mode is None:
        return "unknown"
    rate = residual_rate(static)
    work = abs(rate.dot(mode)) / max(rate.norm() * mode.norm(), 1e-300)
    rate.destroy()
    return "limit point" if work > BIFURCATION else "bifurcation"


def residual_rate(static: StaticSolver) -> PETSc.Vec:
    """dR/dlambda at the model's state and load factor, R the static solver's residual (with
    its lifting: the supports' rates -g' in their rows), by a central difference: exact for
    dead loads. The caller destroys the vector."""
    model, snes = static.model, static.snes
    x = model.u.x.petsc_vec
    lam = float(model.load_factor.value)
    plus, minus = x.duplicate(), x.duplicate()
    model.set_load_factor(lam + RATE_STEP)
    snes.computeFunction(x, plus)
    model.set_load_factor(lam - RATE_STEP)
    snes.computeFunction(x, minus)
    model.set_load_factor(lam)
    plus.axpy(-1.0, minus)
    plus.scale(1.0 / (2 * RATE_STEP))
    minus.destroy()
    return plus


__all__ = ["BIFURCATION", "Bracket", "CriticalPoint", "classify", "locate", "residual_rate"]
