"""The slopes' polar tangent (fenics_rods.solvers.polar): H + C is the Hessian of the energy in
polar coordinates of each slope, checked against finite differences of E(rho_q(dq)) with rho_q
written out here (length |q| + d.dq, direction turned by the rotation vector d x dq/|q|)."""

from __future__ import annotations

import numpy as np
import pytest

from fenics_rods.solvers.polar import polar_blocks


def rotate(v: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Rodrigues: v turned by the rotation vector w."""
    angle = np.linalg.norm(w)
    if angle == 0.0:
        return v
    k = w / angle
    return v * np.cos(angle) + np.cross(k, v) * np.sin(angle) + k * (k @ v) * (1 - np.cos(angle))


def polar_update(q: np.ndarray, dq: np.ndarray) -> np.ndarray:
    length = np.linalg.norm(q)
    d = q / length
    return (length + d @ dq) * rotate(d, np.cross(d, dq) / length)


def energy(q: np.ndarray) -> float:
    """A smooth energy of a 3-vector: a stretch, a turn (the angle to a fixed axis, as a moment's
    potential) and a coupling that is neither."""
    length = np.linalg.norm(q)
    angle = np.arctan2(np.linalg.norm(np.cross(q, [1.0, 0.2, -0.1])), q @ [1.0, 0.2, -0.1])
    return 3.0 * (length - 1.0) ** 2 - 1.7 * angle + 0.4 * q[1] * q[2] ** 2 + 0.2 * q[0] ** 3


def derivatives(f, x: np.ndarray, h: float = 1e-4) -> tuple[np.ndarray, np.ndarray]:
    """Gradient and Hessian of f at x by central differences."""
    n = x.size
    grad = np.array([(f(x + h * e) - f(x - h * e)) / (2 * h) for e in np.eye(n)])
    hess = np.empty((n, n))
    for i, ei in enumerate(np.eye(n)):
        for j, ej in enumerate(np.eye(n)):
            hess[i, j] = (
                f(x + h * ei + h * ej)
                - f(x + h * ei - h * ej)
                - f(x - h * ei + h * ej)
                + f(x - h * ei - h * ej)
            ) / (4 * h * h)
    return grad, hess


@pytest.mark.parametrize("q", [[1.1, 0.3, -0.2], [0.2, -0.9, 0.5]])
def test_correction_is_the_hessian_in_polar_coordinates(q):
    q = np.array(q)
    g, hess = derivatives(energy, q)
    _, pulled = derivatives(lambda dq: energy(polar_update(q, dq)), np.zeros(3))
    corrected = hess + polar_blocks(q[None], g[None])[0]
    print(f"|H + C - D2(E o rho)| = {np.abs(corrected - pulled).max():.2e}")
    assert np.abs(corrected - pulled).max() < 1e-5 * np.abs(pulled).max()
    assert np.abs(hess - pulled).max() > 1e-2  # the correction is not nothing


def test_cancels_the_load_stiffness_of_an_end_moment():
    """-M theta at a straight end: the Cartesian load stiffness [[0, M], [M, 0]] and C sum to 0
    (in the plane), so Newton's first step turns the end slope without changing its length."""
    m = 0.7
    q = np.array([1.0, 0.0])
    g = np.array([0.0, -m])  # d(-M theta)/dq at theta = 0
    load_stiffness = np.array([[0.0, m], [m, 0.0]])  # -M d2 theta/dq2 at q = (1, 0)
    assert np.abs(load_stiffness + polar_blocks(q[None], g[None])[0]).max() < 1e-15
