"""Accuracy of four-field statics against independent references, per discretisation.

Run: ``.venv/bin/python benchmarks/bench_accuracy.py``. Writes benchmarks/results/accuracy.json
and the tables between the README's ``bench:accuracy`` markers: the extensible elastica's tip
error (shooting reference) for full and reduced integration of the axial energy at
EA L^2/EI = 1e4 and 1e8, with the observed orders, and the roll-up closure gaps.
"""

from __future__ import annotations

import datetime
import json
import math
import sys
from pathlib import Path

import numpy as np

import fenics_rods  # noqa: F401  (loads MPI before dolfinx)
from fenics_rods.references import extensible_elastica
from fenics_rods.runner import run
from fenics_rods.scene import parse_scene
from fenics_rods.scene.examples import cantilever

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))
from common import update_readme  # noqa: E402

SIZES = [8, 16, 32, 64, 128, 256]


def elastica_error(alpha: float, slenderness: float, n: int, axial: str) -> float:
    ref = extensible_elastica(alpha, slenderness)
    data = cantilever(
        n,
        EA=slenderness,
        loads=[{"type": "force", "end": "end", "value": [0.0, alpha, 0.0]}],
        discretisation={"axial": axial},
    )
    result = run(parse_scene(data))
    if not result.converged:
        return math.nan
    tip = result.summary["tip"]["position"]
    return math.hypot(tip[0] - ref.x_tip, tip[1] - ref.y_tip) / math.hypot(ref.x_tip - 1, ref.y_tip)


def rollup_gap(t: float, n: int, axial: str, steps: int) -> float:
    data = cantilever(
        n,
        loads=[{"type": "moment", "end": "end", "value": [0.0, 0.0, t]}],
        analysis={"load_steps": steps},
        discretisation={"axial": axial},
    )
    result = run(parse_scene(data))
    return (
        float(np.linalg.norm(result.summary["tip"]["position"])) if result.converged else math.nan
    )


def order(errors: list[float]) -> float:
    """Least-squares order over the points above the round-off floor (error > 1e-11)."""
    pts = [(n, e) for n, e in zip(SIZES, errors, strict=True) if e > 1e-11]
    n, e = np.array(pts).T
    return -float(np.polyfit(np.log(n), np.log(e), 1)[0])


def main() -> None:
    rows = []
    for slenderness in (1e4, 1e8):
        for alpha in (2.0, 10.0):
            for axial in ("full", "reduced"):
                errs = [elastica_error(alpha, slenderness, n, axial) for n in SIZES]
                rows.append(
                    {"slenderness": slenderness, "alpha": alpha, "axial": axial, "errors": errs}
                )
    gaps = []
    for t, steps in ((2 * math.pi, 16), (4 * math.pi, 32)):
        for axial in ("full", "reduced"):
            g = [rollup_gap(t, n, axial, steps) for n in SIZES[2:]]
            gaps.append({"t": t, "axial": axial, "gaps": g})
    stamp = datetime.date.today().isoformat()
    out = ROOT / "benchmarks" / "results"
    out.mkdir(parents=True, exist_ok=True)
    data = {"date": stamp, "sizes": SIZES, "elastica": rows, "rollup": gaps}
    (out / "accuracy.json").write_text(json.dumps(data, indent=2) + "\n")

    head = " | ".join(str(n) for n in SIZES)
    lines = [
        f"Computed {stamp}. Extensible elastica, tip error relative to the tip displacement "
        "against the shooting reference, by elements:",
        "",
        f"| EA L²/EI | P L²/EI | axial energy | {head} | order |",
        "|---|---|---|" + "---:|" * (len(SIZES) + 1),
    ]
    for r in rows:
        cells = " | ".join(f"{e:.1e}" for e in r["errors"])
        lines.append(
            f"| {r['slenderness']:.0e} | {r['alpha']:g} | {r['axial']} | {cells} | "
            f"{order(r['errors']):.1f} |"
        )
    head2 = " | ".join(str(n) for n in SIZES[2:])
    lines += [
        "",
        "Roll-up by an end moment (EA L²/EI = 1e4), closure gap |r(L) - r(0)|/L:",
        "",
        f"| M L/EI | axial energy | {head2} |",
        "|---|---|" + "---:|" * len(SIZES[2:]),
    ]
    for g in gaps:
        cells = " | ".join(f"{e:.1e}" for e in g["gaps"])
        lines.append(f"| {g['t'] / math.pi:.0f} π | {g['axial']} | {cells} |")
    text = "\n".join(lines)
    print(text)
    if "--no-readme" not in sys.argv:
        update_readme(text, "accuracy")


if __name__ == "__main__":
    main()
