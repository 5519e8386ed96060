"""The DOLFINx this code base is written for, checked once, before it is used (modules that
use DOLFINx import this one first; fenics_rods itself imports no DOLFINx, so that
`fenics-rods check` runs without it)."""

from __future__ import annotations

from fenics_rods import REQUIRED_DOLFINX

try:
    import dolfinx
except ImportError as err:  # pragma: no cover - depends on the installation
    raise ImportError(
        "fenics_rods needs DOLFINx 0.11: install it with `pip install fenics_rods[dolfinx]` "
        "(the PyPI wheel dolfinx-solver-real) or bring your own DOLFINx 0.11."
    ) from err

_found = tuple(int(p) for p in dolfinx.__version__.split(".")[:2])
if _found != REQUIRED_DOLFINX:  # pragma: no cover - depends on the installation
    raise ImportError(
        f"fenics_rods needs DOLFINx 0.11.x, found {dolfinx.__version__} at {dolfinx.__file__}. "
        "Debian's python3-dolfinx (0.5 on Debian 12, 0.9 on Debian 13) is too old: run "
        "scripts/setup.sh, which installs the PyPI wheel dolfinx-solver-real into .venv."
    )

#: the DOLFINx version found
DOLFINX_VERSION: str = dolfinx.__version__

__all__ = ["DOLFINX_VERSION"]
