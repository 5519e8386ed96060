"""Cost of four-field statics: Newton iterations, time per iteration, solve and JIT time.

Run: ``.venv/bin/python benchmarks/bench_statics.py [--quick]``. Writes
benchmarks/results/statics.json and the table between the README's ``bench:statics`` markers.
Times are wall-clock on whatever machine runs it (recorded with the results); they are not
asserted anywhere.
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from mpi4py import MPI

import fenics_rods  # noqa: F401  (loads MPI before dolfinx)
from fenics_rods.references import extensible_elastica
from fenics_rods.runner import build_model
from fenics_rods.scene import parse_scene
from fenics_rods.scene.examples import cantilever
from fenics_rods.solvers.statics import StaticSolver

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import ROOT, machine, update_readme  # noqa: E402

TIP_LOAD = [{"type": "force", "end": "end", "value": [0.0, 5.0, 0.0]}]
CASES = {
    "elastica": lambda n: cantilever(n, loads=TIP_LOAD),
    "elastica 3D": lambda n: cantilever(n, loads=TIP_LOAD, effects={"planar": False}),
    "roll-up": lambda n: cantilever(
        n,
        loads=[{"type": "moment", "end": "end", "value": [0.0, 0.0, 2 * math.pi]}],
        analysis={"load_steps": 16},
    ),
}


def error(case: str, tip: np.ndarray) -> float:
    """Tip error relative to the tip displacement (shooting reference / exact circle)."""
    if case.startswith("elastica"):
        ref = extensible_elastica(5.0, 1e4)
        return math.hypot(tip[0] - ref.x_tip, tip[1] - ref.y_tip) / math.hypot(
            ref.x_tip - 1, ref.y_tip
        )
    return float(np.linalg.norm(tip)) / 1.0


def measure(
    case: str,
    n: int,
    jit_options: dict | None = None,
    repeats: int = 3,
    petsc: dict | None = None,
) -> dict:
    """Best of ``repeats`` solves of a case at n elements (``petsc``: its [solver] table)."""
    data = CASES[case](n)
    if petsc:
        data["solver"] = dict(petsc)
    scene = parse_scene(data)
    best = None
    for _ in range(repeats):
        model = build_model(scene)
        if jit_options:
            model.jit_options = jit_options
        solver = StaticSolver(model, scene.petsc_options)
        res = solver.solve(scene.analysis.load_steps, scene.analysis.max_step_cuts)
        tip = np.array(model.end_state()["position"])
        solver.destroy()
        row = {
            "case": case,
            "elements": n,
            "dofs": model.dofs,
            "converged": res.converged,
            "message": res.message,
            "newton_iterations": res.newton_iterations,
            "solve_s": res.solve_time,
            "ms_per_iteration": 1e3 * res.solve_time / max(res.newton_iterations, 1),
            "jit_s": res.jit_time,
            "tip_error": error(case, tip),
        }
        if best is None or row["solve_s"] < best["solve_s"]:
            best = row
    return best


def jit_times() -> dict:
    """Cold (empty cache) and warm compile time of the residual/Jacobian pair."""
    with tempfile.TemporaryDirectory() as cache:
        opts = {"cache_dir": cache}
        cold = measure("elastica", 16, opts, repeats=1)["jit_s"]
        warm = measure("elastica", 16, opts, repeats=1)["jit_s"]
    return {"cold_s": cold, "warm_s": warm}


def table(rows: list[dict], jit: dict, stamp: str) -> str:
    lines = [
        f"Measured {stamp} on {machine()} (serial, PETSc LU with RCM ordering, "
        "3 Gauss points (degree 4), reduced axial rule; best of 3).",
        "",
        "| case | elements | DOFs | Newton its | ms / iteration | solve [s] | tip error |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        lines.append(
            f"| {r['case']} | {r['elements']} | {r['dofs']} | {r['newton_iterations']} | "
            f"{r['ms_per_iteration']:.2f} | {r['solve_s']:.3f} | {r['tip_error']:.1e} |"
        )
    lines += [
        "",
        f"JIT of the residual and Jacobian: cold cache {jit['cold_s']:.2f} s, "
        f"warm cache {jit['warm_s'] * 1e3:.0f} ms.",
    ]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="16..1024 elements only")
    parser.add_argument("--no-readme", action="store_true", help="do not update README.md")
    args = parser.parse_args()
    sizes = [16, 64, 256, 1024] if args.quick else [16, 64, 256, 1024, 4096]
    rows = [measure(case, n) for case in CASES for n in sizes]
    jit = jit_times()
    stamp = datetime.date.today().isoformat()
    if MPI.COMM_WORLD.rank == 0:
        out = ROOT / "benchmarks" / "results"
        out.mkdir(parents=True, exist_ok=True)
        data = {"date": stamp, "machine": machine(), "rows": rows, "jit": jit}
        (out / "statics.json").write_text(json.dumps(data, indent=2) + "\n")
        text = table(rows, jit, stamp)
        print(text)
        if not args.no_readme:
            update_readme(text, "statics")


if __name__ == "__main__":
    t0 = time.perf_counter()
    main()
    print(f"benchmark took {time.perf_counter() - t0:.0f} s", file=sys.stderr)
