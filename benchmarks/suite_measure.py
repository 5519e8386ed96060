"""The in-process measurements of the suite: statics, dynamics, modes and the Newton profile.

Statics and dynamics reuse bench_statics.measure and bench_dynamics.released/summary; each row
gains the structure of the model's assembled Jacobian and the floor of one Newton iteration
(suite_floor).
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import fenics_rods  # noqa: F401  (loads MPI before dolfinx)
from fenics_rods.references.beams import euler_bernoulli_clamped_free_beta
from fenics_rods.runner import build_model, run
from fenics_rods.scene import parse_scene
from fenics_rods.scene.examples import cantilever
from fenics_rods.solvers.events import EventClock
from fenics_rods.solvers.statics import StaticSolver

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))
from bench_dynamics import T1, released  # noqa: E402
from bench_dynamics import summary as dynamic_summary  # noqa: E402
from bench_statics import CASES, measure  # noqa: E402
from suite_floor import gauss_points, jacobian_structure, newton_floor  # noqa: E402

STATIC_CASES = ("elastica", "roll-up")


def _floor_of(data: dict, peak: dict) -> tuple[dict, dict]:
    """Structure of the Jacobian of a scene's model and the floor of one Newton iteration."""
    scene = parse_scene(data)
    model = build_model(scene)
    structure = jacobian_structure(model, gauss_points(scene.discretisation.quadrature_degree))
    return structure, newton_floor(structure, peak)


def statics(sizes: list[int], peak: dict, log=print) -> list[dict]:
    """Newton iteration time, solve time and tip error versus elements, with the floor.

    Best of 3 solves up to 1024 elements, one solve above (the roll-up's 16384 takes minutes).
    """
    rows = []
    for case in STATIC_CASES:
        for n in sizes:
            repeats = 3 if n <= 1024 else 1
            row = measure(case, n, repeats=repeats)
            structure, floor = _floor_of(CASES[case](n), peak)
            ms_floor = 1e3 * floor["floor_s"]
            row |= {
                "repeats": repeats,
                "structure": structure,
                "floor": floor,
                "floor_ms_per_iteration": ms_floor,
                "floor_ratio": row["ms_per_iteration"] / ms_floor,
            }
            rows.append(row)
            log(
                f"statics {case} {n}: {row['newton_iterations']} its, "
                f"{row['ms_per_iteration']:.2f} ms/it ({row['floor_ratio']:.0f} x floor)"
            )
    return rows


def dynamics(sizes: list[int], steps: int, peak: dict, log=print) -> list[dict]:
    """Time per step versus elements for both integrators (bench_dynamics' release, T1/20).

    The floor of a step is its Newton iterations times the floor of one iteration of the
    step's system, which has the sparsity of the static Jacobian of the same model.
    """
    rows = []
    for n in sizes:
        for integrator in ("energy", "alpha"):
            data = released(n, steps, T1 / 20, integrator=integrator, inertia="translational")
            row = {"elements": n, "integrator": integrator, "inertia": "translational"}
            row |= dynamic_summary(data)
            structure, floor = _floor_of(data, peak)
            ms_floor = 1e3 * floor["floor_s"] * max(row["its_per_step"], 1.0)
            row |= {
                "requested_steps": steps,
                "dofs": structure["n"],
                "structure": structure,
                "floor": floor,
                "floor_ms_per_step": ms_floor,
                "floor_ratio": row["ms_per_step"] / ms_floor if row["converged"] else None,
            }
            rows.append(row)
            log(
                f"dynamics {integrator} {n}: {row['ms_per_step']:.1f} ms/step, "
                f"{row['its_per_step']:.1f} its/step, converged {row['converged']}"
            )
    return rows


def modal_scene(n: int, modes: int = 10) -> dict:
    """A clamped-free rod (EA L^2/EI = 1e4, rhoA = 1: translational inertia), 3D modes."""
    return cantilever(n, rod={"inertia": {"rhoA": 1.0}}, analysis={"type": "modal", "modes": modes})


def modal(sizes: list[int], log=print) -> list[dict]:
    """Time for 10 modes (assembly of K and M, SLEPc shift-and-invert) versus elements."""
    beta = euler_bernoulli_clamped_free_beta(1)[0]
    omega1 = beta**2  # EI = rhoA = L = 1
    run(parse_scene(modal_scene(sizes[0])))  # compile the forms once
    rows = []
    for n in sizes:
        best = None
        for _ in range(2 if n <= 1024 else 1):
            s = run(parse_scene(modal_scene(n))).summary
            seconds = s["wall_time_s"].get("modes", s["wall_time_s"]["total"])
            if best is None or seconds < best["wall_time_s"].get("modes", math.inf):
                best = s
        modes = best.get("modes", {})
        omega = modes.get("omega", [None])
        row = {
            "elements": n,
            "dofs": best["model"]["dofs"],
            "modes": len(omega),
            "converged": best["converged"],
            "message": best["message"],
            "modes_s": best["wall_time_s"].get("modes"),
            "total_s": best["wall_time_s"]["total"],
            "omega1_error": abs(omega[0] - omega1) / omega1 if best["converged"] else None,
            "round_off": (modes.get("round_off") or [None])[0],
            "kinds": modes.get("kind"),
        }
        rows.append(row)
        log(f"modal {n}: {row['total_s']:.3f} s, converged {row['converged']}")
    return rows


EVENTS = (
    "SNESSolve",
    "SNESFunctionEval",
    "SNESJacobianEval",
    "SNESLineSearch",
    "KSPSolve",
    "PCSetUp",
    "MatGetOrdering",
    "MatLUFactorSym",
    "MatLUFactorNum",
    "MatSolve",
)


def _bare_assembly(problem, bcs, calls: int) -> tuple[float, float]:
    """Seconds of the fastest of ``calls`` calls of the assembly loops alone (residual vector,
    Jacobian matrix)."""
    b, A = problem.b, problem.A

    def vector() -> None:
        with b.localForm() as local:
            local.set(0.0)
        problem.F.vector(b)

    def matrix() -> None:
        A.zeroEntries()
        problem.J.matrix(A, bcs, diag=1.0)
        A.assemble()

    out = []
    for fn in (vector, matrix):
        best = float("inf")
        for _ in range(calls):  # the fastest call: the machine is shared
            t0 = time.perf_counter()
            fn()
            best = min(best, time.perf_counter() - t0)
        out.append(best)
    return out[0], out[1]


def _profiled_solve(data: dict, events: EventClock) -> tuple:
    """One static solve with the logged events' increments and the bare assembly times."""
    scene = parse_scene(data)
    model = build_model(scene)
    solver = StaticSolver(model, scene.petsc_options)
    before = events.counters()
    t0 = time.perf_counter()
    result = solver.solve(scene.analysis.load_steps, scene.analysis.max_step_cuts)
    wall = time.perf_counter() - t0
    after = events.counters()
    delta = {
        name: {key: after[name][key] - before[name][key] for key in ("count", "time", "flops")}
        for name in after
    }
    its = max(result.newton_iterations, 1)
    bare = _bare_assembly(solver.problem, model.bcs, max(3, min(its, 10)))
    solver.destroy()
    return result, wall, delta, bare


def profile(case: str, n: int, peak: dict, repeats: int = 3) -> dict:
    """Where the time of a static solve goes, from PETSc's logged events (per Newton iteration).

    Parts: the residual callback (SNESFunctionEval, also the solver's own residual checks),
    the Jacobian callback (SNESJacobianEval), the LU factorisation (PCSetUp: ordering,
    symbolic and numeric factorisation), the triangular solves (KSPSolve) and the rest of the
    wall time of ``StaticSolver.solve`` (Python load stepping, SNES norms and glue). The
    assembly loops alone are timed apart, so that the callbacks' overhead (lifting, boundary
    conditions, ghost updates, Python) shows. The fastest of ``repeats`` solves is kept (the
    machine is shared).
    """
    events = EventClock({name: (name,) for name in EVENTS})
    data = CASES[case](n)
    runs = [_profiled_solve(data, events) for _ in range(repeats)]
    result, wall, delta, (vec_s, mat_s) = min(runs, key=lambda r: r[1])
    its = max(result.newton_iterations, 1)
    structure, floor = _floor_of(data, peak)
    parts = {
        "residual": delta["SNESFunctionEval"]["time"],
        "jacobian": delta["SNESJacobianEval"]["time"],
        "factorisation": delta["PCSetUp"]["time"],
        "solves": delta["KSPSolve"]["time"],
    }
    accounted = sum(parts.values())
    parts["other"] = wall - accounted
    lu_calls = max(delta["MatLUFactorNum"]["count"], 1)
    return {
        "case": case,
        "elements": n,
        "dofs": structure["n"],
        "converged": result.converged,
        "newton_iterations": result.newton_iterations,
        "wall_s": wall,
        "events": delta,
        "parts_s": parts,
        "events_share_of_wall": accounted / wall,
        "residual_calls": delta["SNESFunctionEval"]["count"],
        "jacobian_calls": delta["SNESJacobianEval"]["count"],
        "bare_residual_assembly_s": vec_s * delta["SNESFunctionEval"]["count"],
        "bare_jacobian_assembly_s": mat_s * delta["SNESJacobianEval"]["count"],
        "lu_flops_logged_per_factorisation": delta["MatLUFactorNum"]["flops"] / lu_calls,
        "lu_flops_estimate": 2.0 * structure["n"] * structure["b"] ** 2,
        "lu_rate_flops_per_s": delta["MatLUFactorNum"]["flops"]
        / max(delta["MatLUFactorNum"]["time"], 1e-12),
        "structure": structure,
        "floor": floor,
        "ms_per_iteration": 1e3 * wall / its,
    }


__all__ = ["dynamics", "modal", "modal_scene", "profile", "statics"]
