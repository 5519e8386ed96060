"""Shared pytest fixtures for fenics_rods.

* VTK/pyvista render off-screen through EGL (no X display on CI).
* ``mpirun``: path of the MPI launcher that belongs to this interpreter's venv
  (the ``mpich`` wheel installs it next to ``python``).
* ``run_mpi``: run ``python <args>`` under ``mpirun -n N`` from the repo root.
  Tests using it should be marked ``@pytest.mark.mpi``; they run one at a time
  inside the single pytest process, so no pytest plugin for MPI is needed.
"""

from __future__ import annotations

import gc
import os
import shutil
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

import fenics_rods  # noqa: F401  (the DOLFINx wheel must load its MPI before dolfinx)

os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

REPO_ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return REPO_ROOT


@pytest.fixture(scope="session")
def mpirun() -> str:
    """Path of mpirun: the venv's own (next to sys.executable), else PATH's."""
    candidate = Path(sys.executable).parent / "mpirun"
    if candidate.is_file() and os.access(candidate, os.X_OK):
        return str(candidate)
    found = shutil.which("mpirun")
    if found is None:
        pytest.skip("mpirun not found (neither in the venv's bin/ nor on PATH)")
    return found


@pytest.fixture(scope="session")
def run_mpi(
    mpirun: str, tmp_path_factory: pytest.TempPathFactory
) -> Callable[..., subprocess.CompletedProcess[str]]:
    """Return ``run(args, n=2, timeout=600)`` running ``mpirun -n n python *args``.

    The child runs in the repo root with the repo on PYTHONPATH and the venv's
    bin/ first on PATH (so MPICH's hydra finds its proxy). Output is captured as
    text; the result is returned without checking the exit code. A scratch folder is
    exported as ``FENICS_RODS_TMP`` for scripts that need one.
    """
    env = os.environ.copy()
    pythonpath = env.get("PYTHONPATH")
    env["PYTHONPATH"] = (
        str(REPO_ROOT) if not pythonpath else os.pathsep.join([str(REPO_ROOT), pythonpath])
    )
    bindir = str(Path(sys.executable).parent)
    env["PATH"] = os.pathsep.join([bindir, env.get("PATH", "")])
    env.setdefault("OMP_NUM_THREADS", "1")
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    env["FENICS_RODS_TMP"] = str(tmp_path_factory.mktemp("mpi-scratch"))

    def run(args: list[str], n: int = 2, timeout: float = 600) -> subprocess.CompletedProcess[str]:
        cmd = [mpirun, "-n", str(n), sys.executable, *map(str, args)]
        # two MPI jobs at once on 2 cores slow each other ~10x: queue behind any other
        flock = shutil.which("flock")
        if flock is not None:
            cmd = [flock, "/tmp/fenics_rods_mpi.lock", *cmd]
        return subprocess.run(
            cmd,
            cwd=REPO_ROOT,
            env=env,
            capture_output=True,
            text=True,
            timeout=timeout,
            check=False,
        )

    return run


@pytest.fixture(autouse=True)
def _collect_garbage():
    """Free PETSc/DOLFINx objects between tests (collective destruction)."""
    yield
    gc.collect()
