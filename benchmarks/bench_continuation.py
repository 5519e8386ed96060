"""Cost of stability and path following: the stability check against the static solve it
follows, and continuation steps, Newton iterations and time for the column and the deep arch,
with the time to locate their critical points.

Run: ``.venv/bin/python benchmarks/bench_continuation.py [--quick]``. Writes
benchmarks/results/continuation.json and the tables between the README's
``bench:continuation`` markers. Times are wall-clock on whatever machine runs it (recorded with
the results); they are not asserted anywhere.
"""

from __future__ import annotations

import argparse
import datetime
import json
import sys
from pathlib import Path

import fenics_rods  # noqa: F401  (loads MPI before dolfinx)
from fenics_rods.references.arch import arch_limit_load
from fenics_rods.runner import run
from fenics_rods.scene import parse_scene
from fenics_rods.scene.examples import cantilever, deep_arch, euler_column

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import ROOT, machine, update_readme  # noqa: E402

TIP_LOAD = [{"type": "force", "end": "end", "value": [0.0, 5.0, 0.0]}]


def stability_cost(n: int, repeats: int) -> dict:
    """The elastica (P L^2/EI = 5, 2D, 4 load steps) with the final state's stability: its
    check's time against the static solve's (the best of ``repeats`` runs each)."""
    best: dict[str, float] = {}
    for _ in range(repeats):
        data = cantilever(n, loads=TIP_LOAD, analysis={"load_steps": 4, "stability": "final"})
        data["output"] = {"xdmf": False, "png": False}
        times = run(parse_scene(data)).summary["wall_time_s"]
        for key in ("solve", "stability"):
            best[key] = min(best.get(key, float("inf")), times[key])
    return {
        "elements": n,
        "solve_s": best["solve"],
        "stability_s": best["stability"],
        "fraction": best["stability"] / best["solve"],
    }


def path_cost(name: str, data: dict, reference: float | None) -> dict:
    """A continuation's steps, iterations and times, and its first critical point."""
    data["output"] = {"xdmf": False, "png": False}
    summary = run(parse_scene(data)).summary
    path = summary["continuation"]
    point = summary["critical_points"][0]
    row = {
        "case": name,
        "elements": data["rod"]["elements"],
        "steps": path["steps"],
        "newton_iterations": summary["newton_iterations"],
        "rejected_steps": summary["rejected_steps"],
        "solve_s": summary["wall_time_s"]["solve"],
        "critical": point["kind"],
        "load_factor": point["load_factor"],
        "locate_s": point["locate_time_s"],
        "locate_iterations": point["iterations"],
    }
    if reference is not None:
        row["error"] = abs(point["load_factor"] / reference - 1)
    return row


def table(results: dict) -> str:
    lines = [
        f"Measured {results['date']} on {results['machine']}.",
        "",
        "| elements | static solve [s] | stability check [s] | fraction |",
        "|---:|---:|---:|---:|",
    ]
    for r in results["stability"]:
        lines.append(
            f"| {r['elements']} | {r['solve_s']:.3f} | {r['stability_s']:.3f} | "
            f"{100 * r['fraction']:.0f} % |"
        )
    lines += [
        "",
        "| path | el. | steps | Newton its | rejected | solve [s] | critical point | λ_c "
        "(error) | locate [s] (trials) |",
        "|---|---:|---:|---:|---:|---:|---|---|---:|",
    ]
    for r in results["paths"]:
        err = f" ({r['error']:.1e})" if "error" in r else ""
        lines.append(
            f"| {r['case']} | {r['elements']} | {r['steps']} | {r['newton_iterations']} | "
            f"{r['rejected_steps']} | {r['solve_s']:.2f} | {r['critical']} | "
            f"{r['load_factor']:.9f}{err} | {r['locate_s']:.2f} ({r['locate_iterations']}) |"
        )
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small sizes (a smoke test)")
    args = parser.parse_args()
    sizes = (64, 256) if args.quick else (64, 256, 1024, 4096)
    repeats = 1 if args.quick else 3
    results = {
        "date": datetime.date.today().isoformat(),
        "machine": machine(),
        "stability": [stability_cost(n, repeats) for n in sizes],
    }
    ea = 1e8
    column_exact = ea * (1 - (1 - 4 * (3.141592653589793**2 / 4) / ea) ** 0.5) / 2
    column_exact /= 3.141592653589793**2 / 4
    arch = arch_limit_load(EA=1e8) if not args.quick else None
    arch_n = 32 if args.quick else 64
    results["paths"] = [
        path_cost(
            "column onto its buckled branch to λ = 6 (170°)",
            euler_column(64, ea, lambda_max=6.0, branch="bifurcated", ds=0.03, ds_max=0.1),
            column_exact,
        ),
        path_cost(
            "deep arch through its limit point",
            deep_arch(arch_n, lambda_max=1.5, max_steps=20 if args.quick else 120),
            None if arch is None else arch.P_lim / 1000.0,
        ),
    ]
    out = ROOT / "benchmarks" / "results" / "continuation.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(results, indent=2))
    text = table(results)
    print(text)
    if not args.quick:
        update_readme(text, "continuation")


if __name__ == "__main__":
    main()
