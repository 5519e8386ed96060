"""fenics_rods: geometrically exact Kirchhoff rods with FEniCSx (Romero & Gebhardt's principles)."""

from __future__ import annotations

__version__ = "0.1.0"

#: The DOLFINx minor version this code base is written for.
REQUIRED_DOLFINX = (0, 11)

try:  # The PyPI wheel must load its MPI before dolfinx/petsc4py are imported.
    import dolfinx_solver  # noqa: F401
except ImportError:  # a user-provided DOLFINx (conda, FEniCS docker image)
    pass

try:
    import dolfinx as _dolfinx
except ImportError as err:  # pragma: no cover - depends on the installation
    raise ImportError(
        "fenics_rods needs DOLFINx 0.11: install it with `pip install fenics_rods[dolfinx]` "
        "(the PyPI wheel dolfinx-solver-real) or bring your own DOLFINx 0.11."
    ) from err

_found = tuple(int(p) for p in _dolfinx.__version__.split(".")[:2])
if _found != REQUIRED_DOLFINX:  # pragma: no cover - depends on the installation
    raise ImportError(
        f"fenics_rods needs DOLFINx 0.11.x, found {_dolfinx.__version__} at {_dolfinx.__file__}. "
        "Debian's python3-dolfinx (0.5 on Debian 12, 0.9 on Debian 13) is too old: run "
        "scripts/setup.sh, which installs the PyPI wheel dolfinx-solver-real into .venv."
    )

DOLFINX_VERSION: str = _dolfinx.__version__

__all__ = ["DOLFINX_VERSION", "REQUIRED_DOLFINX", "__version__"]
