"""fenics_rods: geometrically exact Kirchhoff rods with FEniCSx (Romero & Gebhardt's principles).

Importing the package imports no DOLFINx (``fenics-rods check`` needs none):
:mod:`fenics_rods.compat` checks the DOLFINx version where it is first used. It does load the
PyPI wheel's MPI (``dolfinx_solver``), which must come before dolfinx, petsc4py or slepc4py
are imported by any module of the package or of its user.
"""

from __future__ import annotations

__version__ = "0.1.0"

#: The DOLFINx minor version this code base is written for.
REQUIRED_DOLFINX = (0, 11)

try:  # the PyPI wheel must load its MPI before dolfinx/petsc4py are imported
    import dolfinx_solver  # noqa: F401
except ImportError:  # a user-provided DOLFINx (conda, FEniCS docker image)
    pass

__all__ = ["REQUIRED_DOLFINX", "__version__"]
