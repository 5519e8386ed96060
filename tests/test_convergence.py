"""The round-off-floor stopping test accepts only a stagnating, tiny-step, much-reduced residual."""

from __future__ import annotations

import math

from fenics_rods.solvers.convergence import FloorAwareTest, Reason


class FakeSNES:
    def getTolerances(self):  # noqa: N802 - PETSc's name
        return 1e-15, 1e-30, 1e-15, 30  # rtol, atol, stol, max_it: only the floor test can stop


def run(history: list[tuple[float, float]], x: float = 1.0) -> list[int]:
    """Reasons for a sequence of (step norm, residual norm)."""
    test, snes = FloorAwareTest(), FakeSNES()
    return [test(snes, k, (x, g, f)) for k, (g, f) in enumerate(history)]


def test_accepts_a_stagnating_floor_after_a_large_drop():
    reasons = run([(0.0, 1.0), (0.1, 1e-3), (1e-5, 2e-5), (1e-11, 1.9e-5)])
    assert reasons[:3] == [Reason.ITERATING] * 3
    assert reasons[3] > 0


def test_rejects_stagnation_with_large_steps_or_small_drop():
    assert run([(0.0, 1.0), (0.1, 0.5), (1e-11, 0.45)])[-1] == Reason.ITERATING  # small drop
    assert run([(0.0, 1.0), (0.1, 1e-6), (1e-3, 0.9e-6)])[-1] == Reason.ITERATING  # big step


def test_accepts_a_floor_that_persists_for_three_iterations():
    history = [
        (0.0, 1.0),
        (0.1, 1e-3),
        (1e-3, 3e-5),
        (1e-6, 2.9e-5),
        (1e-6, 2.8e-5),
        (1e-6, 2.7e-5),
    ]
    reasons = run(history)
    assert reasons[-2] == Reason.ITERATING  # two stagnating iterations: not yet
    assert reasons[-1] > 0


def test_never_accepts_nan_and_stops_at_max_it():
    assert run([(0.0, 1.0), (0.1, math.nan)])[-1] == Reason.DIVERGED_FUNCTION_NANORINF
    history = [(0.0, 1.0)] + [(0.1, 0.9**k) for k in range(1, 31)]
    assert run(history)[-1] == Reason.DIVERGED_MAX_IT
