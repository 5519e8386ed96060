"""Cost and long-run behaviour of time integration (numbers for the README, never asserted).

Run: ``.venv/bin/python benchmarks/bench_dynamics.py``. Writes benchmarks/results/dynamics.json
and the table between the README's ``bench:dynamics`` markers:
- the energy-conserving scheme over 10,000 steps at dt = T1/20 on a cantilever released from a
  bent 3D static state (EA L^2/EI = 1e4): max |E - E0|/E0;
- generalised-alpha (rho_inf = 0.8) on the same motion: energy error versus dt;
- time and Newton iterations per step versus elements (64 .. 4096), per integrator;
- the same versus dt (T1/10 .. T1/80) at 256 elements;
- the cost of each effect (translational, rotary, rotary+spin, full, Rayleigh damping) at 256
  elements ("energy" takes the rotary inertia by the slope's rate; "full", the canonical kinetic
  energy, is the director model's with "energy" and the mixed model's with "alpha").
"""

from __future__ import annotations

import datetime
import json
import math
import sys
from pathlib import Path

import fenics_rods  # noqa: F401  (loads MPI before dolfinx)
from fenics_rods.references.beams import euler_bernoulli_clamped_free_beta
from fenics_rods.runner import run
from fenics_rods.scene import parse_scene
from fenics_rods.scene.examples import cantilever

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))
from common import machine, update_readme  # noqa: E402

T1 = 2 * math.pi / euler_bernoulli_clamped_free_beta(1)[0] ** 2


def released(elements: int, steps: int, dt: float, **analysis) -> dict:
    inertia = analysis.pop("inertia", None)
    damping = analysis.pop("damping", None)
    data = cantilever(
        elements,
        GJ=0.8,
        rod={"inertia": {"rhoA": 1.0, "i_perp": 1e-4, "i_par": 2e-4}},
        analysis={"type": "dynamic", "t_end": steps * dt, "dt": dt} | analysis,
        initial={
            "state": "static",
            "load": [{"type": "force", "end": "end", "value": [0, 1, 1.5]}],
        },
    )
    effects = {"inertia": inertia or "translational"}  # i_perp, i_par only when asked for
    if inertia == "rotary+spin":
        effects["torsion"] = True
    if damping:
        effects["damping"] = damping
    data["effects"] = effects
    return data


def summary(data: dict) -> dict:
    result = run(parse_scene(data))
    s = result.summary
    steps = max(s["time"]["steps"], 1)
    return {
        "converged": s["converged"],
        "steps": s["time"]["steps"],
        "drift": s["energy"]["max_relative_drift"],
        "final_ratio": s["energy"]["final"] / s["energy"]["initial"],
        "ms_per_step": 1e3 * s["wall_time_s"]["solve"] / steps,
        "its_per_step": s["newton_iterations"] / steps,
    }


def _cost(r: dict) -> str:
    if not r["converged"]:
        return f"did not converge (stopped after {r['steps']} steps) |"
    return f"{r['ms_per_step']:.1f} | {r['its_per_step']:.1f}"


def main() -> None:
    long_run = summary(released(16, 10_000, T1 / 20))
    alpha = {
        n: summary(released(16, 20 * n, T1 / n, integrator="alpha", rho_inf=0.8))
        for n in (20, 40, 80)
    }
    cost, steps = [], 20
    for elements in (64, 256, 1024, 4096):
        for integrator, inertia in (
            ("energy", "translational"),
            ("energy", "rotary"),
            ("alpha", "translational"),
            ("alpha", "rotary"),
            ("energy", "full"),
            ("alpha", "full"),
        ):
            if inertia == "full" and elements > 1024:
                continue  # the mixed model at 4096 elements: minutes per run
            scene = released(elements, steps, T1 / 20, integrator=integrator, inertia=inertia)
            row = summary(scene)
            cost.append({"elements": elements, "integrator": integrator, "inertia": inertia} | row)
    by_dt = []
    for n in (10, 20, 40, 80):
        for integrator in ("energy", "alpha"):
            scene = released(256, steps, T1 / n, integrator=integrator, inertia="translational")
            row = summary(scene)
            by_dt.append({"per_period": n, "integrator": integrator} | row)
    effects = []
    rayleigh = {"mass": 0.1, "stiffness": 1e-4}
    for integrator, inertia, damping in (
        ("energy", "translational", None),
        ("energy", "translational", rayleigh),
        ("energy", "rotary", None),
        ("energy", "rotary+spin", None),
        ("alpha", "translational", None),
        ("alpha", "translational", rayleigh),
        ("alpha", "rotary", None),
        ("alpha", "rotary+spin", None),
        ("alpha", "rotary+spin", rayleigh),
        ("energy", "full", None),
        ("alpha", "full", None),
    ):
        row = summary(
            released(256, steps, T1 / 20, integrator=integrator, inertia=inertia, damping=damping)
        )
        label = inertia + (" + damping" if damping else "")
        effects.append({"integrator": integrator, "effects": label} | row)
    stamp = datetime.date.today().isoformat()
    out = ROOT / "benchmarks" / "results"
    out.mkdir(parents=True, exist_ok=True)
    data = {
        "date": stamp,
        "machine": machine(),
        "long_run": long_run,
        "alpha": alpha,
        "cost": cost,
        "by_dt": by_dt,
        "effects": effects,
    }
    (out / "dynamics.json").write_text(json.dumps(data, indent=2) + "\n")
    lines = [
        f"Measured {stamp} on {machine()}: a cantilever (EA L²/EI = 1e4, 16 elements) released "
        "at rest from its static 3D deflection under a tip force (0, 1, 1.5), dt = T1/20.",
        "",
        f"- energy-conserving scheme, {long_run['steps']} steps: max |E - E0|/E0 = "
        f"{long_run['drift']:.1e}, {long_run['its_per_step']:.1f} Newton iterations per step",
        "- generalised-alpha, rho_inf = 0.8, 20 periods: "
        + ", ".join(
            f"dt = T1/{n}: max |E - E0|/E0 = {a['drift']:.2f}, E_end/E0 = {a['final_ratio']:.3f}"
            for n, a in alpha.items()
        ),
        "",
        f"Cost per step ({steps} steps from the same release, dt = T1/20):",
        "",
        "| elements | integrator | kinetic energy | ms / step | Newton its / step |",
        "|---:|---|---|---:|---:|",
    ]
    lines += [
        f"| {r['elements']} | {r['integrator']} | {r['inertia']} | {_cost(r)} |" for r in cost
    ]
    lines += [
        "",
        "Versus the time step (256 elements, translational inertia):",
        "",
        "| dt | integrator | ms / step | Newton its / step |",
        "|---|---|---:|---:|",
    ]
    lines += [f"| T1/{r['per_period']} | {r['integrator']} | {_cost(r)} |" for r in by_dt]
    lines += [
        "",
        f"Cost of each effect (256 elements, dt = T1/20; damping a_M = {rayleigh['mass']}, "
        f"a_K = {rayleigh['stiffness']}; rotary+spin switches torsion on: a twist field; full "
        "is the canonical kinetic energy, by the energy step on the director model and by "
        "alpha on the mixed model; the energy step takes the rotary inertia by the slope's "
        "rate):",
        "",
        "| integrator | effects | ms / step | Newton its / step |",
        "|---|---|---:|---:|",
    ]
    lines += [f"| {r['integrator']} | {r['effects']} | {_cost(r)} |" for r in effects]
    text = "\n".join(lines)
    print(text)
    if "--no-readme" not in sys.argv:
        update_readme(text, "dynamics")


if __name__ == "__main__":
    main()
