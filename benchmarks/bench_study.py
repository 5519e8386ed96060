"""Accuracy against time with ``fenics-rods study``: the elastica and the Rayleigh frequencies.

Run: ``.venv/bin/python benchmarks/bench_study.py [--no-readme]``. It runs, in this process,

    fenics-rods study demos/elastica.toml --vary elements=8,...,256 --out out/study-elastica
    fenics-rods study demos/rayleigh.toml --vary elements=8,...,256 --out out/study-rayleigh

(elements 8, 16, 32, 64, 128, 256), copies both study.png to benchmarks/results/, writes
their rows to benchmarks/results/study.json and rewrites the README between
``<!-- bench:study:start -->`` and ``<!-- bench:study:end -->``. It measures, asserts
nothing and is never run by the tests.
"""

from __future__ import annotations

import argparse
import datetime
import json
import shutil
import sys
from pathlib import Path

from mpi4py import MPI

import fenics_rods  # noqa: F401  (loads MPI before dolfinx)
from fenics_rods.study import run_study

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))
from common import machine, update_readme  # noqa: E402

ELEMENTS = "elements=8,16,32,64,128,256"
REPEAT = 5  # best of 5 solves per point: single solves of a few ms are timer noise
STUDIES = {"elastica": "demos/elastica.toml", "rayleigh": "demos/rayleigh.toml"}


def run(name: str) -> dict:
    scene = STUDIES[name]
    out = ROOT / "out" / f"study-{name}"
    command = (
        f"fenics-rods study {scene} --vary {ELEMENTS} --repeat {REPEAT} --out out/study-{name}"
    )
    result = run_study(ROOT / scene, [ELEMENTS], None, out, command=command, repeat=REPEAT)
    results = ROOT / "benchmarks" / "results"
    picture = results / f"study-{name}.png"
    if MPI.COMM_WORLD.rank == 0:
        results.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(out / "study.png", picture)
    return {"result": result, "picture": picture.relative_to(ROOT)}


def section(studies: dict[str, dict], stamp: str) -> str:
    el, ray = studies["elastica"], studies["rayleigh"]
    lines = [
        f"Measured {stamp} on {machine()} (serial, best of {REPEAT} solves per point; "
        "`benchmarks/bench_study.py`).",
        "",
        "`fenics-rods study SCENE.toml --vary elements=8,16,32 [--vary dt=...] "
        "[--vary integrator=energy,alpha] [--reference analytic|finest|PATH] --out DIR` solves "
        "the scene afresh at every point of the grid (the Cartesian product of the `--vary` "
        "lists: `elements`, `dt`, `integrator`, `load_steps`, `quadrature_degree`, `axial` or "
        "any dotted scene path such as `rod.stiffness.EA`) and writes `DIR/study.csv` (a row "
        "per run: errors, DOFs, wall time split into jit / assembly / linear solve / other by "
        "PETSc's event log, Newton iterations, peak memory), `DIR/study.md` (the tables below, "
        "with the observed orders between successive runs) and `DIR/study.png`. The reference "
        "is the closed form named by the scene's `[reference]` table (`analytic`, the default "
        "when there is one), the finest run of the grid (`finest`, flagged as not "
        "independent) or a saved run's folder. Under `mpirun` the grid is split over the "
        "ranks (each run serial on one rank; the same errors as a serial study).",
        "",
        f"The elastica (`demos/elastica.toml`, P L²/EI = 5, EA L²/EI = 1e4) against the "
        f"shooting solution; the study took {el['result'].wall_time:.1f} s:",
        "",
        el["result"].accuracy,
        "",
        *(f"Fitted order {line[2:]}." for line in el["result"].fitted),
        "",
        f"![elastica: error versus wall time and DOFs]({el['picture']})",
        "",
        f"Bending frequencies of the clamped-free Rayleigh beam (`demos/rayleigh.toml`, "
        f"L/r_g = 20, 3D: each a pair of modes) against the roots of its frequency equation; "
        f"the study took {ray['result'].wall_time:.1f} s:",
        "",
        ray["result"].accuracy,
        "",
        *(f"Fitted order {line[2:]}." for line in ray["result"].fitted),
        "",
        _floor(ray["result"]),
        "",
        f"![rayleigh: error versus wall time and DOFs]({ray['picture']})",
    ]
    return "\n".join(lines)


def _floor(result) -> str:
    """Where the first frequency stops converging (measured on this run)."""
    errors = [(int(r["elements"]), r["omega1_error"]) for r in result.rows]
    best = min(range(len(errors)), key=lambda k: errors[k][1])
    if best == len(errors) - 1:
        return "ω1 converges over the whole range."
    n, e = errors[best]
    last_n, last_e = errors[-1]
    return (
        f"ω1 reaches its smallest error, {e:.1e}, at {n} elements and grows beyond it "
        f"({last_e:.1e} at {last_n}) while ω2-ω4 keep converging: a round-off floor of the "
        "eigenproblem that grows with the element count (measured once at 512 elements: "
        "7.1e-7, unchanged with eps_tol = 1e-14, and 2.0e-7 for modes about the exact "
        "reference state without the static pre-solve)."
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-readme", action="store_true", help="do not update README.md")
    args = parser.parse_args()
    studies = {name: run(name) for name in STUDIES}
    if MPI.COMM_WORLD.rank == 0:
        stamp = datetime.date.today().isoformat()
        data = {"date": stamp, "machine": machine()} | {
            name: {"rows": s["result"].rows, "wall_time_s": s["result"].wall_time}
            for name, s in studies.items()
        }
        (ROOT / "benchmarks" / "results" / "study.json").write_text(json.dumps(data, indent=2))
        text = section(studies, stamp)
        sys.stdout.write(text + "\n")
        if not args.no_readme:
            update_readme(text, "study")


if __name__ == "__main__":
    main()
