"""Centreline geometry (NumPy) and the DOLFINx interval meshes embedded in 3D."""

from fenics_rods.meshes.curves import StraightCentreline, graded_parameters
from fenics_rods.meshes.interval import RodMesh, create_rod_mesh

__all__ = ["RodMesh", "StraightCentreline", "create_rod_mesh", "graded_parameters"]
