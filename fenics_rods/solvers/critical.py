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
import time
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
    #: the path parameter the root is sought in (None: the load factor; continuation: the
    #: arclength from the step's start)
    param: float | None = None

    @property
    def at(self) -> float:
        return self.load_factor if self.param is None else self.param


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
    #: wall time of the location [s]
    locate_time: float = 0.0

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
            "locate_time_s": self.locate_time,
        } | self.observed


#: move(param, start) -> (converged, reason): Newton to the path's state at ``param``
Move = Callable[[float, Bracket], tuple[bool, str]]


def locate(
    static: StaticSolver,
    check: StabilityCheck,
    below: Bracket,
    above: Bracket,
    observe: Callable[[], dict] | None = None,
    max_it: int = 40,
    move: Move | None = None,
    place: Callable[[Bracket], None] | None = None,
) -> CriticalPoint | None:
    """The critical point between ``below`` and ``above`` (module docstring); the model is
    left at the located state. None if a trial state or eigenvalue could not be found.

    ``move`` finds the state at a path parameter (default: the load factor, by Newton at
    that load factor from the nearer end of the bracket); ``place`` puts the model at a
    bracket's converged state (default: the same Newton, from the state itself). A path
    through a limit point is parametrised by its arclength instead (the continuation)."""

    def by_load(lam: float, start: Bracket) -> tuple[bool, str]:
        ok, _, reason = static.move_to(lam, start.state)
        return ok, reason

    move = by_load if move is None else move

    def signed(b: Bracket) -> float:
        """The crossing eigenvalue's distance from 0, signed by the side (the count of
        negative eigenvalues is exact; the eigenvalue nearest 0 is the one that crosses)."""
        return abs(b.lowest) if b.negative == below.negative else -abs(b.lowest)

    lo, hi = below, above
    side = 0  # Illinois: which end was kept last time (halve its value on a repeat)
    mu_lo, mu_hi = signed(lo), signed(hi)
    its = 0
    t0 = time.perf_counter()
    scale = max(abs(hi.at), abs(lo.at))
    while its < max_it and abs(hi.at - lo.at) > LOCATE_RTOL * scale:
        its += 1
        lam = (lo.at * mu_hi - hi.at * mu_lo) / (mu_hi - mu_lo)
        width = hi.at - lo.at
        # keep the trial inside the bracket, off its ends (round-off in mu)
        lam = min(max(lam, lo.at + 1e-3 * width), hi.at - 1e-3 * width)
        # a trial next to the root may not converge (K nearly singular): fall back on the
        # bracket's midpoint, then on the quarter point nearer the regular end below
        stability, proposal = None, lam
        for lam in (proposal, 0.5 * (lo.at + hi.at), 0.75 * lo.at + 0.25 * hi.at):
            start = lo if abs(lam - lo.at) <= abs(hi.at - lam) else hi
            ok, reason = move(lam, start)
            stability = check() if ok else None
            if stability is not None and stability.lowest_eigenvalues:
                break
            log.info("critical point: no state at path parameter %.10g (%s)", lam, reason)
        if stability is None or not stability.lowest_eigenvalues:
            log.warning("critical point: no state at path parameter %.10g (%s)", lam, reason)
            return None
        trial = Bracket(
            float(static.model.load_factor.value),
            static.model.u.x.array.copy(),
            stability.nearest,
            stability.negative_eigenvalues,
            None if below.param is None else lam,
        )
        mu = signed(trial)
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
    # the located state: the bracket end nearer the root (its state is converged); the load
    # factor: the root of the eigenvalue interpolated linearly across the final bracket (the
    # eigenvalues next to the root carry the eigensolver's and Newton's round-off, which
    # stalls the bracketing near 1e-9 of mu's scale: measured, 2 ranks then differed from
    # the serial run by 8e-10 in lambda with the nearer end, 1e-12 with the interpolation)
    best = lo if abs(lo.lowest) <= abs(hi.lowest) else hi
    f_lo, f_hi = signed(lo), signed(hi)
    share = f_lo / (f_lo - f_hi) if f_lo != f_hi else 0.5
    share = min(max(share, 0.0), 1.0)
    located = lo.load_factor + share * (hi.load_factor - lo.load_factor)
    if place is None:
        static.move_to(best.load_factor, best.state)
    else:
        place(best)
    check()  # the critical mode at the located state
    kind = classify(static, check.nearest_mode)
    mode = None if check.nearest_mode is None else check.nearest_mode.array.copy()
    point = CriticalPoint(
        kind,
        located,
        below.negative,
        above.negative,
        best.lowest,
        its,
        abs(hi.load_factor - lo.load_factor),
        observe() if observe is not None else {},
        mode,
        time.perf_counter() - t0,
    )
    log.info("critical point (%s) at load factor %.12g", kind, located)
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


__all__ = ["BIFURCATION", "Bracket", "Move", "CriticalPoint", "classify", "locate", "residual_rate"]
