"""The suite's measurements that need a process of their own: JIT with a fresh cache, mpirun.

Parent side: :func:`jit_times` runs a child per scene twice with ``XDG_CACHE_HOME`` at a new
temporary directory (cold: an empty FFCx/DOLFINx cache; warm: the cache the first child
filled); :func:`mpi_times` runs the largest statics case under ``mpirun -n 1`` and ``-n 2``,
always as ``flock /tmp/fenics_rods_mpi.lock mpirun ...`` (other people's MPI jobs share the
machine's two cores). Child side: ``python suite_child.py jit NAME`` or
``python suite_child.py mpi CASE ELEMENTS SOLVER`` prints one JSON line (rank 0).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BENCH = ROOT / "benchmarks"
MPI_LOCK = "/tmp/fenics_rods_mpi.lock"

FORCE_TORQUE = [
    {"type": "force", "end": "end", "value": [0.0, 1.0, 1.5]},
    {"type": "torque", "end": "end", "value": 0.8},
]
#: representative scenes for the JIT: (what they compile, scene factory at 16 elements)
JIT_SCENES = {
    "planar": "four-field, planar unknowns (elastica)",
    "3D": "four-field, 3D, no twist field (elastica, planar = false)",
    "twist": "four-field, 3D with the twist field psi (tip force + torque)",
    "mixed": "mixed principle, section rotation (tip force + torque)",
}


def jit_scene(name: str) -> dict:
    """The scene dictionary of a representative JIT case."""
    from bench_statics import CASES

    from fenics_rods.scene.examples import cantilever

    if name == "planar":
        return CASES["elastica"](16)
    if name == "3D":
        return CASES["elastica 3D"](16)
    data = cantilever(16, GJ=0.7, loads=FORCE_TORQUE, effects={"planar": False})
    if name == "mixed":
        data["analysis"] = {"principle": "mixed"}
    return data


def _last_json(text: str) -> dict:
    for line in reversed(text.strip().splitlines()):
        if line.startswith("{"):
            return json.loads(line)
    raise RuntimeError(f"no JSON result in the child's output:\n{text[-2000:]}")


def _child(args: list[str], env: dict, launcher: list[str] | None = None) -> dict:
    cmd = (launcher or []) + [sys.executable, str(Path(__file__).resolve()), *args]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env, check=False, cwd=ROOT)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stderr[-3000:]}")
    return _last_json(proc.stdout)


def jit_times(names: list[str], log=print) -> list[dict]:
    """Cold and warm JIT of each representative scene, each in a fresh process."""
    rows = []
    for name in names:
        with tempfile.TemporaryDirectory(prefix="fenics_rods_jit_") as cache:
            env = os.environ | {"XDG_CACHE_HOME": cache}
            cold = _child(["jit", name], env)
            modules = len(list(Path(cache).rglob("*.so")))
            warm = _child(["jit", name], env)
        row = {"scene": name, "what": JIT_SCENES[name], "compiled_modules": modules}
        row |= {"cold": cold, "warm": warm}
        rows.append(row)
        log(
            f"jit {name}: residual + Jacobian cold {cold['jit_s']:.2f} s, "
            f"warm {1e3 * warm['jit_s']:.0f} ms; first run {cold['run_s']:.2f} / "
            f"{warm['run_s']:.2f} s"
        )
    return rows


def mpi_times(case: str, n: int, log=print) -> list[dict]:
    """The statics case at n elements under mpirun -n 1 (PETSc LU, then MUMPS) and -n 2."""
    mpirun = str(Path(sys.executable).parent / "mpirun")
    env = os.environ | {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
    rows = []
    for ranks, solver in ((1, "petsc"), (1, "mumps"), (2, "mumps")):
        launcher = ["flock", MPI_LOCK, mpirun, "-n", str(ranks)]
        t0 = time.perf_counter()
        row = _child(["mpi", case, str(n), solver], env, launcher)
        row |= {"ranks": ranks, "lu": solver, "process_s": time.perf_counter() - t0}
        row["load_average"] = os.getloadavg()[0]
        rows.append(row)
        log(
            f"mpi -n {ranks} ({solver}): {row['newton_iterations']} its, "
            f"{row['solve_s']:.3f} s solve"
        )
    return rows


def _run_jit(name: str) -> dict:
    import fenics_rods  # noqa: F401  (loads MPI before dolfinx)
    from fenics_rods.runner import run
    from fenics_rods.scene import parse_scene

    scene = parse_scene(jit_scene(name))
    t0 = time.perf_counter()
    result = run(scene)
    total = time.perf_counter() - t0
    s = result.summary
    return {
        "jit_s": s["wall_time_s"]["jit"],
        "run_s": total,
        "solve_s": s["wall_time_s"]["solve"],
        "principle": s["model"]["principle"],
        "dofs": s["model"]["dofs"],
        "converged": s["converged"],
    }


def _run_mpi(case: str, n: int, solver: str) -> dict | None:
    from bench_statics import measure  # imports fenics_rods before dolfinx
    from mpi4py import MPI

    petsc = {"pc_factor_mat_solver_type": solver}
    row = measure(case, n, repeats=2, petsc=petsc)
    return row if MPI.COMM_WORLD.rank == 0 else None


def main(argv: list[str]) -> None:
    sys.path.insert(0, str(BENCH))
    if argv[0] == "jit":
        out = _run_jit(argv[1])
    elif argv[0] == "mpi":
        out = _run_mpi(argv[1], int(argv[2]), argv[3])
    else:
        raise SystemExit(f"unknown child task {argv[0]!r}")
    if out is not None:
        print(json.dumps(out), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
