"""The benchmark suite: statics, dynamics, modes, JIT, MPI and a Newton profile, with floors.

Run: ``.venv/bin/python benchmarks/run_all.py [--quick] [--only statics,dynamics,...]`` (or
``make bench``). Sections: statics (elastica and roll-up, 16 .. 16384 elements), dynamics
(both integrators, 64 .. 4096), modal (10 modes, 16 .. 16384), jit (cold and warm, fresh
processes), mpi (``mpirun -n 1`` vs ``-n 2`` on the largest statics size, under
``flock /tmp/fenics_rods_mpi.lock``), profile (PETSc events of a Newton iteration at 1024 and
16384 elements). Each statics/dynamics time sits beside the least time this machine could
take for it (suite_floor).

A full run writes benchmarks/results/suite.json (date, machine, peak rates, every
measurement; sections not run this time are kept from the previous file with their own date)
and rewrites the README between ``<!-- bench:suite:start -->`` and ``<!-- bench:suite:end -->``.
``--quick`` (small sizes, a smoke test) writes benchmarks/results/suite_quick.json and prints
the section without touching the README; ``--report-only`` measures nothing and rewrites the
README section from suite.json. The machine's peak used by every floor is the best measured
so far (kept in suite.json: contention only lowers it), and each section records the load
average at its start and end. Nothing here is asserted; never run by the tests.
"""

from __future__ import annotations

import os

# The serial solves and the peak measurement run on one thread (the machine is shared, and the
# Makefile exports the same); set before NumPy/PETSc load their BLAS.
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import datetime  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import fenics_rods  # noqa: E402, F401  (loads MPI before dolfinx)

BENCH = Path(__file__).resolve().parent
sys.path.insert(0, str(BENCH))
import suite_child  # noqa: E402
import suite_measure  # noqa: E402
from common import machine, update_readme  # noqa: E402
from suite_floor import apply_peak, measure_peak  # noqa: E402
from suite_report import markdown  # noqa: E402

SECTIONS = ("statics", "dynamics", "modal", "jit", "mpi", "profile")

FULL = {
    "statics": [16, 64, 256, 1024, 4096, 16384],
    "dynamics": [64, 256, 1024, 4096],
    "dynamic_steps": 20,
    "modal": [16, 64, 256, 1024, 4096, 16384],
    "jit": list(suite_child.JIT_SCENES),
    "profile": [1024, 16384],
}
QUICK = {
    "statics": [16, 64, 256],
    "dynamics": [16, 64],
    "dynamic_steps": 5,
    "modal": [16, 64, 256],
    "jit": ["planar", "twist"],
    "profile": [64, 256],
}


def log(message: str) -> None:
    print(f"[{time.strftime('%H:%M:%S')}] {message}", file=sys.stderr, flush=True)


def mpi_sizes(sizes: dict, sections: dict) -> list[int]:
    """The largest statics size and, if the elastica did not converge there, the largest size
    at which it did (from the statics section of this run or of the previous results)."""
    largest = max(sizes["statics"])
    rows = sections.get("statics", {}).get("rows", [])
    ok = [r["elements"] for r in rows if r["case"] == "elastica" and r["converged"]]
    if ok and max(ok) < largest:
        return [largest, max(ok)]
    return [largest]


def run_section(name: str, sizes: dict, peak: dict, sections: dict) -> dict:
    """One section's measurements (a dict with its rows and settings); ``sections``: the
    results so far."""
    if name == "statics":
        return {"rows": suite_measure.statics(sizes["statics"], peak, log)}
    if name == "dynamics":
        steps = sizes["dynamic_steps"]
        rows = suite_measure.dynamics(sizes["dynamics"], steps, peak, log)
        return {"steps": steps, "rows": rows}
    if name == "modal":
        return {"rows": suite_measure.modal(sizes["modal"], log)}
    if name == "jit":
        return {"rows": suite_child.jit_times(sizes["jit"], log)}
    if name == "mpi":
        ns = mpi_sizes(sizes, sections)
        rows = [row for n in ns for row in suite_child.mpi_times("elastica", n, log)]
        return {"case": "elastica", "rows": rows}
    if name == "profile":
        rows = [
            suite_measure.profile("elastica", n, peak, 3 if n <= 4096 else 2)
            for n in sizes["profile"]
        ]
        for r in rows:
            log(f"profile {r['elements']}: events {100 * r['events_share_of_wall']:.0f} % of wall")
        return {"case": "elastica", "rows": rows}
    raise ValueError(f"unknown section {name!r}")


def best_peak(previous: dict, measured: dict | None = None) -> dict:
    """The highest rates seen on this machine (contention only ever lowers a measurement):
    over the previous results' peak, the peaks stored with their sections, and ``measured``."""
    seen = [previous.get("peak")] + [
        sec.get("peak") for sec in previous.get("sections", {}).values()
    ]
    seen = [p for p in seen + [measured] if p]
    best = dict(seen[-1])
    for key in ("dgemm_flops_per_s", "copy_bytes_per_s"):
        best[key] = max(p[key] for p in seen)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small sizes (a smoke test)")
    parser.add_argument(
        "--only", default=",".join(SECTIONS), help=f"comma-separated subset of {','.join(SECTIONS)}"
    )
    parser.add_argument("--no-readme", action="store_true", help="do not update README.md")
    parser.add_argument(
        "--report-only",
        action="store_true",
        help="measure nothing: rewrite the README section from the results file",
    )
    args = parser.parse_args()
    only = [s.strip() for s in args.only.split(",") if s.strip()]
    unknown = [s for s in only if s not in SECTIONS]
    if unknown:
        parser.error(f"unknown section(s) {', '.join(unknown)}; choose from {', '.join(SECTIONS)}")
    sizes = QUICK if args.quick else FULL
    out = BENCH / "results" / ("suite_quick.json" if args.quick else "suite.json")
    previous = json.loads(out.read_text()) if out.exists() else {}
    if args.report_only:
        if not previous:
            parser.error(f"{out} does not exist: run the suite first")
        previous["peak"] = best_peak(previous)
        publish(previous, args.quick or args.no_readme)
        return

    t_start = time.perf_counter()
    stamp = datetime.date.today().isoformat()
    started = datetime.datetime.now().isoformat(timespec="seconds")
    load_start = list(os.getloadavg())
    log(f"load average {load_start[0]:.2f}; measuring the machine's peak")
    measured = measure_peak(args.quick)
    peak = best_peak(previous, measured)
    log(
        f"DGEMM {measured['dgemm_flops_per_s'] / 1e9:.1f} GFlop/s, "
        f"copy {measured['copy_bytes_per_s'] / 1e9:.1f} GB/s (best seen: "
        f"{peak['dgemm_flops_per_s'] / 1e9:.1f}, {peak['copy_bytes_per_s'] / 1e9:.1f})"
    )
    sections = {name: sec for name, sec in previous.get("sections", {}).items() if name in SECTIONS}
    for name in SECTIONS:
        if name not in only:
            continue
        t0, load0 = time.perf_counter(), os.getloadavg()[0]
        log(f"section {name}")
        sec = run_section(name, sizes, peak, sections)
        sections[name] = {
            "date": stamp,
            "run": started,
            "wall_s": time.perf_counter() - t0,
            "load_average": [load0, os.getloadavg()[0]],
        } | sec
    run = {
        "started": started,
        "sections": [name for name in SECTIONS if name in only],
        "load_average": {"start": load_start, "end": list(os.getloadavg())},
        "peak_measured": measured,
        "wall_s": time.perf_counter() - t_start,
    }
    results = {
        "date": stamp,
        "machine": machine(),
        "quick": args.quick,
        "sizes": sizes,
        "threads": {k: os.environ.get(k) for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS")},
        "load_average": run["load_average"],
        "peak": peak,
        "runs": previous.get("runs", []) + [run],
        "sections": {name: sections[name] for name in SECTIONS if name in sections},
    }
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(results, indent=2) + "\n")
    publish(results, args.quick or args.no_readme)
    log(f"suite took {run['wall_s']:.0f} s; results in {out}")


def publish(results: dict, print_only: bool) -> None:
    """Floors at the best peak seen, then the markdown (printed; into the README unless
    ``print_only``)."""
    apply_peak(results["sections"], results["peak"])
    text = markdown(results)
    print(text)
    if not print_only:
        update_readme(text, "suite")


if __name__ == "__main__":
    main()
