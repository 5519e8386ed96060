"""Frame and array helpers shared by the reference centrelines (NumPy only).

Arc lengths S come in as 1D arrays of n values; frames are arrays (n, 3, 3) whose columns are
e1, e2, e3 (:mod:`fenics_rods.meshes.curves` states the contract of a centreline and its frame).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def arc_lengths(s: ArrayLike) -> np.ndarray:
    """S as a 1D float array (a scalar gives one value)."""
    return np.atleast_1d(np.asarray(s, dtype=np.float64)).reshape(-1)


def finite_vector(name: str, v: ArrayLike) -> np.ndarray:
    """v as a float 3-vector; ValueError naming it if it is not a finite one."""
    v = np.asarray(v, dtype=np.float64).reshape(-1)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{name} must be a finite 3-vector, got {v!r}")
    return v


def unit_vector(name: str, v: ArrayLike) -> np.ndarray:
    """v / |v| of a finite, non-zero 3-vector v (ValueError naming it otherwise)."""
    v = finite_vector(name, v)
    norm = np.linalg.norm(v)
    if norm == 0.0:
        raise ValueError(f"{name} must be non-zero")
    return v / norm


def perpendicular(name: str, t: np.ndarray, hint: ArrayLike | None) -> np.ndarray:
    """The unit vector along the part of hint orthogonal to the unit vector t.

    Without a hint, the coordinate axis least aligned with t is used (for t = E1: E2).
    """
    if hint is None:
        h = np.eye(3)[np.argmin(np.abs(t))]
    else:
        h = finite_vector(name, hint)
    w = h - np.dot(h, t) * t
    norm = np.linalg.norm(w)
    if norm <= 1e-8 * np.linalg.norm(h):
        raise ValueError(f"{name} {h!r} is parallel to the tangent {t!r}")
    return w / norm


def columns(e1: np.ndarray, e2: np.ndarray, e3: np.ndarray) -> np.ndarray:
    """Frames (n, 3, 3) with columns e1, e2, e3."""
    return np.stack([e1, e2, e3], axis=-1)


def row_dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The dot products of the rows of a and b (n, 3): shape (n,)."""
    return np.einsum("ni,ni->n", a, b)


def carried_frame(
    t: np.ndarray, dt: np.ndarray, g: np.ndarray, dg: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The frame [e1 | e2 | t] with e1 = the part of a carrier g normal to the tangent t,
    normalised, and its S-derivative from t' and g' (shapes (n, 3, 3))."""
    tg = row_dot(t, g)[:, None]
    w = g - tg * t
    dw = dg - (row_dot(dt, g) + row_dot(t, dg))[:, None] * t - tg * dt
    norm = np.linalg.norm(w, axis=1)[:, None]
    e1 = w / norm
    de1 = (dw - row_dot(e1, dw)[:, None] * e1) / norm
    e2 = np.cross(t, e1)
    de2 = np.cross(dt, e1) + np.cross(t, de1)
    return columns(e1, e2, t), columns(de1, de2, dt)


def frame_curvature(f: np.ndarray, df: np.ndarray) -> np.ndarray:
    """K = axial(F^T F'), shape (n, 3): the curvature vector in the frame F."""
    w = np.einsum("nji,njk->nik", f, df)  # F^T F'
    return 0.5 * np.column_stack(
        [w[:, 2, 1] - w[:, 1, 2], w[:, 0, 2] - w[:, 2, 0], w[:, 1, 0] - w[:, 0, 1]]
    )


def double_reflection(points: np.ndarray, tangents: np.ndarray, r0: np.ndarray) -> np.ndarray:
    """Rotation-minimising (Bishop) transport of the normal r0 along sampled points and unit
    tangents (W. Wang, B. Juettler, D. Zheng, Y. Liu, ACM TOG 27 (2008): the double-reflection
    method, fourth-order accurate in the spacing). Returns the (n, 3) transported normals."""
    x, t = np.asarray(points, dtype=float), np.asarray(tangents, dtype=float)
    r = np.empty_like(x)
    r[0] = r0
    for i in range(x.shape[0] - 1):
        v1 = x[i + 1] - x[i]
        c1 = v1 @ v1
        if c1 <= 1e-300:  # coincident points: nothing to reflect
            r_l, t_l = r[i], t[i]
        else:
            r_l = r[i] - (2.0 / c1) * (v1 @ r[i]) * v1
            t_l = t[i] - (2.0 / c1) * (v1 @ t[i]) * v1
        v2 = t[i + 1] - t_l
        c2 = v2 @ v2
        r_next = r_l if c2 <= 1e-300 else r_l - (2.0 / c2) * (v2 @ r_l) * v2
        r_next = r_next - (r_next @ t[i + 1]) * t[i + 1]  # remove round-off drift
        r[i + 1] = r_next / np.linalg.norm(r_next)
    return r
