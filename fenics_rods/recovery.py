"""The section frame on the decoupled path: Lambda from (r, psi) after a four-field solve.

For a transversely isotropic rod the joint principle decouples (paper, end of Section 6):
(r, psi) solve alone and the section rotation follows. psi is the twist relative to the
parallel-transported (Bishop) frame of the centreline, so e1 is the rotation-minimising
transport of the start's section axis along the solved centreline, turned about d by psi.
The transport is the double-reflection method on the vertices (fourth order in the spacing);
NumPy only, on arrays gathered along the whole rod.
"""

from __future__ import annotations

import numpy as np

from fenics_rods.meshes.frames import double_reflection
from fenics_rods.rotations import great_circle_rotation, rotation_matrix


def section_axis(
    r: np.ndarray, d: np.ndarray, psi: np.ndarray, d0_ref: np.ndarray, e1_ref: np.ndarray
) -> np.ndarray:
    """e1 at the vertices, ordered by arc length.

    Args:
        r, d: (n, 3) positions and unit tangents of the solved centreline.
        psi: (n,) twist angles.
        d0_ref, e1_ref: the reference tangent and section axis at s = 0; the start's axis is
            turned with its tangent by the smallest rotation from d0_ref to d[0].
    """
    start = great_circle_rotation(d0_ref, d[0], 1.0) @ e1_ref
    bishop = double_reflection(r, d, start - np.dot(start, d[0]) * d[0])
    return np.array([rotation_matrix(d[i], psi[i]) @ bishop[i] for i in range(len(psi))])


def recovered_axis(curve, nodal: dict[str, np.ndarray]) -> np.ndarray:
    """e1 at the vertices of a gathered four-field solution (``nodal``: S-ordered r, d, psi),
    starting from the reference curve's section frame at S = 0."""
    frame0 = curve.frame(np.array([0.0]))[0]
    return section_axis(nodal["r"], nodal["d"], nodal["psi"], frame0[:, 2], frame0[:, 0])
