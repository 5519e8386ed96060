"""Centreline geometry (NumPy only: curves, frames, spline, files, parametric, gmsh_curve) and
the DOLFINx interval mesh embedded in 3D (interval). This package module imports nothing, so
that the scene layer can read curves without DOLFINx: import the modules themselves."""
