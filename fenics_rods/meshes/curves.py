"""Reference centrelines as NumPy functions of the true arc length S (no DOLFINx)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def graded_parameters(length: float, elements: int, grading: float = 1.0) -> np.ndarray:
    """Vertex arc lengths 0 = S_0 < ... < S_N = L with geometric grading.

    The cell lengths are h_i = h_0 q^i with q = grading^(1/(N-1)), so that grading is the ratio
    of the last to the first cell length (1: uniform).
    """
    if elements == 1 or grading == 1.0:
        return np.linspace(0.0, length, elements + 1)
    q = grading ** (1.0 / (elements - 1))
    h = q ** np.arange(elements)
    s = np.concatenate([[0.0], np.cumsum(h)])
    s *= length / s[-1]
    s[-1] = length
    return s


@dataclass(frozen=True)
class StraightCentreline:
    """The straight reference r0(S) = origin + S direction, S in [0, length]."""

    origin: np.ndarray
    direction: np.ndarray
    length: float

    def position(self, s: np.ndarray) -> np.ndarray:
        """r0(S), shape (n, 3)."""
        return self.origin[None, :] + np.asarray(s)[:, None] * self.direction[None, :]

    def tangent(self, s: np.ndarray) -> np.ndarray:
        """r0'(S) (unit), shape (n, 3)."""
        return np.tile(self.direction, (np.asarray(s).size, 1))
