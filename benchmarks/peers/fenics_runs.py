"""fenics_rods on the compared cases: the fewest elements and load steps reaching a target.

Scenes are built as dictionaries and solved in-process with fenics_rods.runner.run, as a
user's TOML scene would be (default discretisation, solver options and planar detection).
"""

from __future__ import annotations

import math

import numpy as np
from cases import Case, References
from continuum import Rod

from fenics_rods.runner import run
from fenics_rods.scene import parse_scene

ELEMENTS = [1, 2, 3, 4, 5, 6, 8, 10, 12, 16, 24, 32, 48, 64]
LOAD_STEPS = [1, 2, 4, 8, 16]


def scene(case: Case, n: int, steps: int, rod: Rod) -> dict:
    """The case as a scene: clamped at s = 0 along e1, free end."""
    data = {
        "rod": {
            "length": rod.length,
            "elements": n,
            "stiffness": {"EA": rod.EA, "EI": rod.EI},
            "inertia": {"rhoA": rod.mass_per_length},
        },
        "bc": [{"end": "start", "type": "clamped"}],
        "load": [],
        "analysis": {"load_steps": steps},
    }
    if case.kind == "force":
        P = case.alpha * rod.EI / rod.length**2
        data["load"] = [{"type": "force", "end": "end", "value": [0.0, P, 0.0]}]
    elif case.kind == "moment":
        M = case.alpha * rod.EI / rod.length
        data["load"] = [{"type": "moment", "end": "end", "value": [0.0, 0.0, M]}]
    else:
        data["rod"]["inertia"]["i_perp"] = rod.i_perp
        data["effects"] = {"inertia": "rotary"}
        data["analysis"] = {"type": "modal", "modes": 1}
    return data


def solve(case: Case, n: int, steps: int, rod: Rod, refs: References) -> dict:
    """One solve: the error and the wall times (solve: SNES, + SLEPc for modes; no JIT)."""
    row = {"elements": n, "load_steps": steps if case.kind != "modal" else None}
    try:
        result = run(parse_scene(scene(case, n, steps, rod)))
    except Exception as err:  # a failing setting is a result of the search, not a crash
        return row | {"converged": False, "error": math.inf, "message": str(err)}
    summary = result.summary
    wall = summary["wall_time_s"]
    solve_s = wall["solve"] + wall.get("modes", 0.0)
    row |= {
        "dofs": summary["model"]["dofs"],
        "converged": result.converged,
        "newton_iterations": summary["newton_iterations"],
        "solve_s": solve_s,
        "jit_s": wall["jit"],
        "setup_s": wall["total"] - solve_s - wall["jit"],
    }
    if not result.converged:
        return row | {"error": math.inf, "message": summary["message"]}
    if case.kind == "modal":
        omega = summary["modes"]["omega"][0]
        return row | {"omega1": omega, "error": refs.frequency_error(omega)}
    tip = np.array(summary["tip"]["position"])
    nodal = result.model.nodal_arrays()
    order = np.argsort(nodal["S"])
    return row | {
        "tip": tip.tolist(),
        "error": refs.error(case, tip, nodal["r"][order], nodal["S"][order]),
    }


def search(
    case: Case, rod: Rod, refs: References, targets, elements: list[int], repeats: int
) -> dict:
    """Fewest elements, then fewest load steps, reaching each target; each then timed.

    The time is the best (and median) of ``repeats`` solves of the chosen setting.
    """
    runs, chosen = [], {}
    for n in elements:
        for steps in LOAD_STEPS if case.kind != "modal" else [1]:
            row = solve(case, n, steps, rod, refs)
            runs.append(row)
            for t in targets:
                if t not in chosen and row["error"] <= t:
                    chosen[t] = row
            if all(t in chosen for t in targets):
                break
        if all(t in chosen for t in targets):
            break
    timed: dict[tuple, dict] = {}
    for row in chosen.values():
        key = (row["elements"], row["load_steps"])
        if key in timed:
            continue
        reps = [solve(case, key[0], key[1] or 1, rod, refs) for _ in range(repeats)]
        times = sorted(r["solve_s"] for r in reps)
        timed[key] = {
            "solve_best_s": times[0],
            "solve_median_s": times[len(times) // 2],
            "setup_median_s": sorted(r["setup_s"] for r in reps)[len(reps) // 2],
            "repeats": repeats,
        }
    return {
        "runs": runs,
        "chosen": {
            f"{t:g}": row | timed[(row["elements"], row["load_steps"])] for t, row in chosen.items()
        },
    }
