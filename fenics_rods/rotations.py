"""Rotations of 3-vectors in NumPy: frames, Rodrigues' formula, great-circle turns."""

from __future__ import annotations

import numpy as np


def orthonormal_basis(a: np.ndarray, normal: np.ndarray | None = None) -> np.ndarray:
    """A rotation matrix whose first column is the unit vector a (and third ``normal``)."""
    a = a / np.linalg.norm(a)
    if normal is not None:
        return np.column_stack([a, np.cross(normal, a), normal])
    helper = np.eye(3)[np.argmin(np.abs(a))]
    b = np.cross(a, helper)
    b /= np.linalg.norm(b)
    return np.column_stack([a, b, np.cross(a, b)])


def rotation_matrix(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues: the rotation by ``angle`` about the unit vector ``axis``."""
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def great_circle_rotation(a: np.ndarray, b: np.ndarray, t: float) -> np.ndarray:
    """The rotation by fraction t of the smallest rotation taking unit vector a to b."""
    axis = np.cross(a, b)
    sin, cos = np.linalg.norm(axis), float(np.dot(a, b))
    if sin < 1e-14:
        if cos > 0:
            return np.eye(3)
        axis = orthonormal_basis(a)[:, 1]  # antiparallel: turn about any normal
    else:
        axis = axis / sin
    return rotation_matrix(axis, t * np.arctan2(sin, cos))
