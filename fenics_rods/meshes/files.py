"""Reading a reference centreline from a file: gmsh geometry or a text file of points."""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from fenics_rods.meshes.curves import Curve
from fenics_rods.meshes.gmsh_curve import GEOMETRY_SUFFIXES, read_gmsh_curve
from fenics_rods.meshes.spline import SplineCurve


def read_curve(path: str | os.PathLike[str], **kwargs: Any) -> Curve:
    """The centreline of a file, dispatched on its suffix (case-insensitive).

    A gmsh geometry (.geo, .brep, .step, .stp; :data:`GEOMETRY_SUFFIXES`) is read by
    :func:`fenics_rods.meshes.gmsh_curve.read_gmsh_curve` (exact, not a spline); any other file
    is a text file of points (``numpy.loadtxt``, 3 columns), interpolated by
    :meth:`fenics_rods.meshes.spline.SplineCurve.from_points`.

    Args:
        path: the file.
        kwargs: passed on to the reader (``normal`` for both; ``angle_tolerance`` for gmsh
            files; ``bc_type`` and ``frame_resolution`` for points).

    Raises:
        ImportError: a gmsh file without the gmsh package.
        OSError, ValueError: the file cannot be read, or is not a centreline.
    """
    if os.fspath(path).lower().endswith(GEOMETRY_SUFFIXES):
        return read_gmsh_curve(path, **kwargs)
    return SplineCurve.from_points(np.loadtxt(path, ndmin=2), **kwargs)
