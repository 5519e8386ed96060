"""Invariance sweep of prescribed end rotations (numbers for the README, never asserted).

A straight rod (EA = 1e4, EI = 1, GJ = 0.7, length 1) clamped at both ends and turned at one
end about its axis by Phi must reach the uniformly twisted straight state: tip twist Phi to
1e-6, every vertex on the axis. The grid is the external sweep's, and more: load steps
1 .. 40 x elements 16, 32, 50, 64 x Phi = 3, 6, 9, 12 rad, for three rods -- along e_x
(``twist``), along (2, -1, 2)/3 (``rotation`` vector), and along e_x on a graded mesh (last cell
a fifth of the first). A run that does not converge counts as a failure too (these are easy,
stable problems).

Run: ``.venv/bin/python benchmarks/bench_twist_sweep.py [--quick]``. Writes
benchmarks/results/twist_sweep.json and the README's ``bench:twist`` section.
"""

from __future__ import annotations

import argparse
import datetime
import json
import logging
import sys
import time
from pathlib import Path

import numpy as np

import fenics_rods  # noqa: F401  (loads MPI before dolfinx)
from fenics_rods.runner import run
from fenics_rods.scene import parse_scene

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))
from common import machine, update_readme  # noqa: E402

RODS = {
    "e_x, twist": ((1.0, 0.0, 0.0), 1.0, "twist"),
    "skew, rotation": ((2 / 3, -1 / 3, 2 / 3), 1.0, "rotation"),
    "graded 1:5, twist": ((1.0, 0.0, 0.0), 0.2, "twist"),
}


def scene(phi: float, elements: int, steps: int, rod: str) -> dict:
    direction, grading, key = RODS[rod]
    axis = np.array(direction)
    end = {"end": "end", "type": "clamped"}
    end |= {"twist": phi} if key == "twist" else {"rotation": (phi * axis).tolist()}
    return {
        "rod": {
            "length": 1.0,
            "elements": elements,
            "direction": list(direction),
            "grading": grading,
            "stiffness": {"EA": 1e4, "EI": 1.0, "GJ": 0.7},
        },
        "bc": [{"end": "start", "type": "clamped"}, end],
        "analysis": {"load_steps": steps, "stability": "off"},
    }


def check(phi: float, elements: int, steps: int, rod: str) -> dict:
    data = scene(phi, elements, steps, rod)
    result = run(parse_scene(data))
    nodes = result.model.nodal_arrays()
    axis = np.array(data["rod"]["direction"])
    twist = result.summary["tip"]["twist"]
    off = float(np.abs(nodes["r"] - np.outer(nodes["S"], axis)).max())
    ok = result.converged and abs(twist - phi) < 1e-6 and off < 1e-9
    return {
        "phi": phi,
        "elements": elements,
        "load_steps": steps,
        "rod": rod,
        "converged": result.converged,
        "twist_error": abs(twist - phi),
        "off_axis": off,
        "newton_iterations": result.summary["newton_iterations"],
        "ok": bool(ok),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="load steps 1, 7, 13 only")
    args = parser.parse_args()
    logging.disable(logging.WARNING)
    steps = [1, 7, 13] if args.quick else list(range(1, 41))
    t0 = time.perf_counter()
    rows = [
        check(phi, n, k, rod)
        for rod in RODS
        for phi in (3.0, 6.0, 9.0, 12.0)
        for n in (16, 32, 50, 64)
        for k in steps
    ]
    wall = time.perf_counter() - t0
    bad = [r for r in rows if not r["ok"]]
    stamp = datetime.date.today().isoformat()
    out = (
        ROOT
        / "benchmarks"
        / "results"
        / ("twist_sweep_quick.json" if args.quick else "twist_sweep.json")
    )
    out.write_text(json.dumps({"date": stamp, "machine": machine(), "rows": rows}, indent=1))
    worst_twist = max(r["twist_error"] for r in rows)
    worst_axis = max(r["off_axis"] for r in rows)
    its = [r["newton_iterations"] for r in rows]
    text = "\n".join(
        [
            f"Measured {stamp} on {machine()}; {len(rows)} runs in {wall / 60:.1f} min.",
            "",
            f"- load steps {steps[0]}..{steps[-1]} x elements 16, 32, 50, 64 x Phi = 3, 6, 9, "
            f"12 rad x rods {', '.join(RODS)}",
            f"- failures (not converged, or a tip twist off by more than 1e-6, or a vertex off "
            f"the axis by more than 1e-9): **{len(bad)}**",
            f"- largest tip-twist error {worst_twist:.1e}, largest distance from the axis "
            f"{worst_axis:.1e}; Newton iterations per run {min(its)} to {max(its)} "
            f"(median {int(np.median(its))})",
        ]
    )
    print(text)
    for r in bad:
        print("FAILED", r)
    if not args.quick:
        update_readme(text, "twist")


if __name__ == "__main__":
    main()
