"""Side by side with PyElastica, dynamics: what a tip-trajectory error target costs.

Run (PyElastica is the optional extra ``peers``, never a dependency of fenics_rods)::

    .venv/bin/pip install -e '.[peers]'
    .venv/bin/python benchmarks/peers/bench_pyelastica_dynamics.py            # full, ~10 min
    .venv/bin/python benchmarks/peers/bench_pyelastica_dynamics.py --quick    # smoke, ~2 min

The full run writes benchmarks/results/peers_dynamics.json and the table between the README's
``bench:peers-dynamics`` markers; ``--quick`` writes nothing unless ``--json PATH`` is given.
See benchmarks/peers/README.md (section "Dynamics") for the case, the reference, the settings
of both codes and the search.
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

import fenics_rods  # noqa: F401  (loads MPI before dolfinx)

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
sys.path[:0] = [str(HERE), str(ROOT / "benchmarks")]
import dynamics_runs as dr  # noqa: E402
import pyelastica_runs as pe  # noqa: E402
import search  # noqa: E402
from common import machine, publish, update_readme  # noqa: E402
from continuum import Rod  # noqa: E402
from dynamics_runs import T1, Pluck, Trajectory, trajectory_error  # noqa: E402

TARGETS = (1e-2, 1e-3, 1e-4)
MARGIN = 0.8  # aim PyElastica's extrapolated resolution at this fraction of the target
CFL = 0.6  # PyElastica: dt = CFL x Verlet's limit (as the statics comparison)
#: fenics_rods' grid: elements, and time steps per period T1 (a sqrt(2) progression)
ELEMENTS = [2, 3, 4, 5, 6]
PER_PERIOD = [10, 14, 20, 28, 40, 57, 80, 113, 160, 226, 320, 453, 640, 905, 1280]
INTEGRATORS = (dr.ENERGY, dr.ALPHA)  # the energy-momentum step (default) and generalised-alpha
#: the reference and its checks: (elements, steps per period, integrator); the last is the
#: reference, the others are compared with it
REFERENCE = [
    (16, 1600, dr.ALPHA),
    (16, 1600, dr.Integrator("alpha", 0.5)),
    (16, 1600, dr.ENERGY),
    (24, 3200, dr.ALPHA),
]
REFERENCE_QUICK = [(8, 400, dr.ENERGY), (12, 800, dr.ALPHA)]


def _strip(rec: dict) -> dict:
    return {k: v for k, v in rec.items() if k != "trajectory"}


def load_average() -> list[float]:
    return [round(x, 2) for x in os.getloadavg()]


# --------------------------------------------------------------------------------------------
# The reference
# --------------------------------------------------------------------------------------------


def reference(case: Pluck, rod: Rod, levels, log) -> tuple[Trajectory, dict]:
    """fenics_rods at the finest level; the coarser levels (another integrator, another
    rho_inf) measure how far it is converged."""
    runs = []
    for n, per, integrator in levels:
        log(f"reference: fenics_rods {n} elements, dt = T1/{per}, {integrator.label()}")
        rec = dr.fenics_run(case, rod, n, per, integrator)
        if not rec["converged"]:
            raise SystemExit(f"the reference run did not converge: {rec['message']}")
        runs.append(rec)
    ref = runs[-1]["trajectory"]
    checks = []
    for rec in runs[:-1]:
        err = trajectory_error(rec["trajectory"], ref, case.t_end, rod.length)
        checks.append(_strip(rec) | err)
    tip = ref.tip
    record = {
        "reference": _strip(runs[-1]),
        "checks": checks,
        "amplitude_y": float(np.abs(tip[:, 1]).max()) / rod.length,
        "tip_x_min": float(tip[:, 0].min()) / rod.length,
        # the reference itself, every ~T1/400 (for plots of the results file)
        "samples": {
            "t": ref.t[:: max(1, len(ref.t) // (400 * int(case.window) + 1))].tolist(),
            "tip": ref.tip[:: max(1, len(ref.t) // (400 * int(case.window) + 1))].tolist(),
        },
    }
    return ref, record


def release_check(rod: Rod, log) -> dict:
    """Why the case is not a release from a static deflection: fenics_rods' own convergence
    on the cantilever released at rest from its static state under the tip force e2 (P L^2/EI
    = 1), the same rod and rotary inertia, generalised-alpha (window 2 T1)."""
    levels = [(8, 160), (8, 320), (8, 640), (16, 1600), (32, 3200)]
    runs = {}
    for n, per in levels:
        log(f"release check: {n} elements, dt = T1/{per}")
        data = dr.fenics_scene(Pluck(window=2.0), rod, n, per, dr.ALPHA)
        data["load"] = []
        data["initial"] = {
            "state": "static",
            "load": [{"type": "force", "end": "end", "value": [0.0, 1.0, 0.0]}],
        }
        result = dr.run(dr.parse_scene(data))
        h = result.history
        runs[(n, per)] = Trajectory(
            np.array([r["t"] for r in h]),
            np.array([[r["tip_x"], r["tip_y"], r["tip_z"]] for r in h]),
        )
    ref = runs[levels[-1]]
    return {
        "levels": [
            {"elements": n, "per_period": per}
            | trajectory_error(runs[(n, per)], ref, 2.0 * T1, rod.length)
            for n, per in levels[:-1]
        ],
        "reference": {"elements": levels[-1][0], "per_period": levels[-1][1]},
    }


# --------------------------------------------------------------------------------------------
# fenics_rods
# --------------------------------------------------------------------------------------------


def fenics_search(
    case: Pluck,
    rod: Rod,
    ref: Trajectory,
    integrator: dr.Integrator,
    elements,
    pers,
    targets,
    repeats: int,
    log,
) -> dict:
    """For each element count, dt = T1/per down the grid until the finest target is reached
    or the error stops falling (two steps without a 1.3-fold gain). Each target then takes
    the fewest steps, then the fewest elements, that reach it (the cost of a step hardly
    depends on the element count at these sizes, and the wall time of a single run is too
    noisy here to choose by), timed again (best of ``repeats``) and once in 3D
    (effects.planar = false)."""
    runs = []
    for n in elements:
        best, stale = math.inf, 0
        for per in pers:
            rec = dr.fenics_run(case, rod, n, per, integrator)
            err = (
                trajectory_error(rec["trajectory"], ref, case.t_end, rod.length)
                if rec["converged"]
                else {"error": math.inf}
            )
            row = _strip(rec) | err
            runs.append(row)
            log(
                f"fenics_rods ({integrator.name}): {n} el., T1/{per}: error "
                f"{row['error']:.2e}, {row['solve_s']:.2f} s"
            )
            if row["error"] <= min(targets):
                break
            stale = 0 if row["error"] < best / 1.3 else stale + 1
            best = min(best, row["error"])
            if stale >= 2 or row["solve_s"] > 30.0:
                break
    chosen = {}
    for t in targets:
        ok = [r for r in runs if r["error"] <= t]
        if ok:
            chosen[f"{t:g}"] = min(ok, key=lambda r: (r["steps"], r["elements"]))
    timed: dict[tuple, dict] = {}
    for row in chosen.values():
        key = (row["elements"], row["per_period"])
        if key in timed:
            continue
        reps = [dr.fenics_run(case, rod, *key, integrator) for _ in range(repeats)]
        times = sorted(r["solve_s"] for r in reps)
        three_d = dr.fenics_run(case, rod, *key, integrator, planar=False)
        timed[key] = {
            "solve_best_s": min(times[0], row["solve_s"]),
            "solve_median_s": times[len(times) // 2],
            "setup_median_s": sorted(r["setup_s"] for r in reps)[len(reps) // 2],
            "repeats": repeats,
            "solve_3d_s": three_d["solve_s"],
            "error_3d": trajectory_error(three_d["trajectory"], ref, case.t_end, rod.length)[
                "error"
            ],
        }
        best = timed[key]["solve_best_s"]
        log(f"fenics_rods ({integrator.name}) timed: {key[0]} el., T1/{key[1]}: {best:.3f} s")
    return {
        "integrator": asdict(integrator),
        "runs": runs,
        "chosen": {
            k: row | timed[(row["elements"], row["per_period"])] for k, row in chosen.items()
        },
    }


def fenics_jit(case: Pluck, rod: Rod, cold: bool) -> dict:
    """JIT of the dynamic forms: warm (this process, after a first run) and, if asked, cold
    (a fresh process with an empty XDG_CACHE_HOME, DOLFINx's form cache)."""
    warm = {}
    for i in INTEGRATORS:
        for d in ("planar", "3d"):
            for _ in range(2):  # the first may compile (a form not in the cache yet)
                rec = dr.fenics_run(case, rod, 4, 10, i, planar=d == "planar")
            warm[f"{i.name}_{d}_s"] = rec["jit_s"]
    out = {"warm": warm}
    if cold:
        with tempfile.TemporaryDirectory() as cache:
            env = os.environ | {"XDG_CACHE_HOME": cache}
            cmd = [sys.executable, __file__, "--probe-jit"]
            proc = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
        if proc.returncode == 0:
            out["cold"] = json.loads(proc.stdout.strip().splitlines()[-1])
    return out


# --------------------------------------------------------------------------------------------
# PyElastica
# --------------------------------------------------------------------------------------------


class Peer:
    """PyElastica's runs of the case, charged to the budget."""

    def __init__(self, case, rod, GA_s, ref, budget: search.Budget, log):
        self.case, self.rod, self.GA_s, self.ref, self.budget = case, rod, GA_s, ref, budget
        self.log = log
        self.cost = search.CostModel()
        self.runs: dict[int, dict] = {}
        self.trajectories: dict[int, Trajectory] = {}

    def run(self, n: int) -> dict:
        rec = dr.pyelastica_run(self.case, n, self.rod, self.GA_s, CFL, wall_limit=self.budget.left)
        self.budget.used += rec["wall_s"] + rec["setup_s"]
        self.cost.add(n, rec["us_per_step"])
        row = _strip(rec)
        if rec["status"] == "ok":
            self.trajectories[n] = rec["trajectory"]
            row |= trajectory_error(rec["trajectory"], self.ref, self.case.t_end, self.rod.length)
        else:
            row["error"] = math.inf
        self.runs[n] = row
        self.log(
            f"PyElastica: {n} el., dt {rec['dt']:.2e}: {rec['status']}, error {row['error']:.2e},"
            f" {rec['wall_s']:.1f} s ({self.budget.left:.0f} s of the budget left)"
        )
        return row

    def estimate(self, n: int) -> float:
        """Seconds of a run with n elements: steps x the cost model."""
        steps = math.ceil(self.case.t_end / pe.stable_dt(n, self.rod, self.GA_s, CFL))
        return steps * self.cost.us_per_step(n) * 1e-6

    def fit(self) -> dr.TrajectoryFit | None:
        if len(self.trajectories) < 3:
            return None
        return dr.TrajectoryFit(self.trajectories, self.ref, self.case.t_end, self.rod.length)

    def reached(self, target: float) -> dict | None:
        ok = [r for r in self.runs.values() if r["error"] <= target]
        return min(ok, key=lambda r: r["elements"]) if ok else None


def pyelastica_search(peer: Peer, grid, targets, gap_linear: float, repeats: int) -> dict:
    """A doubling grid, then for each open target the resolution extrapolated from it
    (TrajectoryFit, aimed at MARGIN x target), once more after a miss, and one try with fewer
    elements after a hit; a target is floored when both gap estimates exceed MARGIN x it."""
    log = peer.log
    for n in grid:
        if peer.budget.left > 0:
            peer.run(n)
    notes: dict[str, str] = {}
    for t in sorted(targets, reverse=True):
        key = f"{t:g}"
        if peer.reached(t) is not None:
            continue
        fit = peer.fit()
        if fit is None:
            notes[key] = "not reached on the grid (too few runs to extrapolate)"
            continue
        if min(fit.gap, gap_linear) > MARGIN * t:
            notes[key] = (
                f"floored by the model gap: PyElastica's n → ∞ limit is {fit.gap:.1e} from the "
                f"reference (linear estimate {gap_linear:.1e})"
            )
            continue
        tried, hit = 0, None
        for _attempt in range(2):
            fit = peer.fit()
            n_star = fit.predict(t, MARGIN)
            if n_star is None:
                notes[key] = "no extrapolation to a resolution below 1e5 elements"
                break
            n_star = max(n_star, math.ceil(1.25 * tried))
            tried = n_star
            est = peer.estimate(n_star)
            if est > peer.budget.left:
                notes[key] = (
                    f"not run: ~{n_star} elements needed (extrapolated), estimated {est:.0f} s "
                    f"> {max(peer.budget.left, 0.0):.0f} s left of the budget"
                )
                break
            log(f"PyElastica: target {t:g}: {n_star} elements (~{est:.0f} s)")
            if peer.run(n_star)["error"] <= t:
                hit = n_star
                notes.pop(key, None)
                break
            notes[key] = f"{n_star} elements (extrapolated) did not reach it"
        if hit is not None:  # fewer elements, if the fit through the hit says they suffice
            n_ref = _fewer(peer.fit(), t, hit)
            if n_ref is not None and peer.estimate(n_ref) <= peer.budget.left:
                log(f"PyElastica refinement: target {t:g}: {n_ref} elements")
                peer.run(n_ref)
    chosen = {}
    for t in targets:
        row = peer.reached(t)
        if row is None:
            continue
        rec = dict(row)
        if row["wall_s"] < 10.0:  # best of a few for the fast ones
            walls = [row["wall_s"]]
            for _ in range(repeats - 1):
                again = dr.pyelastica_run(peer.case, row["elements"], peer.rod, peer.GA_s, CFL)
                peer.budget.used += again["wall_s"] + again["setup_s"]
                walls.append(again["wall_s"])
            rec |= {"wall_best_s": min(walls), "repeats": len(walls)}
        else:
            rec |= {"wall_best_s": row["wall_s"], "repeats": 1}
        chosen[f"{t:g}"] = rec
    fit = peer.fit()
    return {
        "runs": sorted(peer.runs.values(), key=lambda r: r["elements"]),
        "chosen": chosen,
        "notes": notes,
        "fit": None if fit is None else {"from_elements": fit.ns, "gap": fit.gap},
        "observed": dr.observed_order(peer.trajectories, peer.case.t_end),
    }


def _fewer(fit: dr.TrajectoryFit, target: float, hit: int) -> int | None:
    """The fewest n (below 0.95 x hit) whose fitted error is at most 0.95 x target, if any."""
    lo = max(fit.ns[:-1]) if len(fit.ns) > 1 else 1
    best = None
    for n in range(hit - 1, lo, -max(1, hit // 100)):
        if fit.error(n) <= 0.95 * target:
            best = n
        else:
            break
    return best if best is not None and best < 0.95 * hit else None


# --------------------------------------------------------------------------------------------
# The report
# --------------------------------------------------------------------------------------------


def _pe_row(res: dict, key: str) -> tuple[str, str, str]:
    p = res["chosen"].get(key)
    if p is None:
        return res["notes"].get(key, "not reached"), "—", "—"
    setting = f"{p['elements']} el., dt {p['dt']:.2g}, {p['steps']} steps"
    best = f"{p['wall_best_s']:.3g}" + (f" (best of {p['repeats']})" if p["repeats"] > 1 else "")
    return setting, f"{p['error']:.1e}", best


def _ratio(p: dict | None, seconds: float | None) -> str:
    return f"{p['wall_best_s'] / seconds:.0f}" if p and seconds else "—"


def markdown(results: dict) -> str:
    case, rod, ver = results["case"], results["rod"], results["versions"]
    ref = results["reference"]
    r0 = ref["reference"]
    gaps, pe_res = results["gaps"], results["pyelastica"]
    load = results["load_average"]

    def label(rec: dict) -> str:
        return "energy" if rec["integrator"] == "energy" else f"α, ρ∞ = {rec['rho_inf']:g}"

    checks = "; ".join(
        f"{c['elements']} el., T₁/{c['per_period']}, {label(c)}: {c['error']:.1e}"
        for c in ref["checks"]
    )
    obs, fit = pe_res.get("observed"), pe_res.get("fit")
    comp, jit = results["compile"], results["compile"]["fenics_rods"]
    cold = comp["pyelastica"].get("cold")
    cold_text = (
        f"cold (fresh process, empty NUMBA_CACHE_DIR) import {cold['import_s']:.1f} s + first "
        f"steps {cold['first_steps_s']:.1f} s, "
        if cold
        else ""
    )
    jit_cold = jit.get("cold")
    jit_text = f"cold cache {jit_cold['energy_planar_s']:.1f} s, " if jit_cold else ""
    grid = results["fenics_grid"]
    lines = [
        f"Measured {results['date']} on {results['machine']}: both codes in one run of "
        f"`benchmarks/peers/bench_pyelastica_dynamics.py`, serial (PyElastica "
        f"{ver['pyelastica']} with numba {ver['numba']}; fenics_rods {ver['fenics_rods']}, "
        f"DOLFINx {ver['dolfinx']}). Load average (1 min; 2 cores, shared with other work) "
        f"{load['start'][0]:.2f} at the start of the timed runs, {load['end'][0]:.2f} at the "
        "end: the timings are noisy (tens of per cent).",
        "",
        f"The case: {case['description']}, then free vibration. The rod: L = EI = ρA = 1, "
        f"circular section, EA L²/EI = {rod['slenderness']:g} (L/r_g = "
        f"{math.sqrt(rod['slenderness']):g}), rotary inertia ρI = {rod['i_perp']:.3g} in both "
        f"codes; PyElastica's G = {rod['shear_ratio']:g} E (GA_s L²/EI = "
        f"{rod['GA_s_L2_over_EI']:.3g}). The tip swings to |y| = {ref['amplitude_y']:.2f} L "
        f"(x down to {ref['tip_x_min']:.3f} L). Error: max over [0, {case['window']:g} T₁] "
        f"(T₁ = 2π/1.8751² = {T1:.3f}) of |tip(t) − tip_ref(t)|/L at the run's samples "
        "(fenics_rods: its steps; PyElastica: every ~T₁/400). Reference: fenics_rods "
        f"(Kirchhoff rod, rotary inertia) with {r0['elements']} elements, dt = "
        f"T₁/{r0['per_period']}, {label(r0)}; its distance to coarser runs with other "
        f"integrators: {checks}.",
        "",
        "PyElastica: `CosseratRod.straight_rod`, `OneEndFixedBC`, the tip force a `NoForces` "
        f"subclass interpolating the same table, `PositionVerlet` undamped, dt = {CFL:g} × "
        "Verlet's limit (as in the statics comparison); elements: a doubling grid "
        f"{results['pyelastica_grid']}, then runs at the resolution extrapolated from it "
        "(pointwise in t, X_n = X_∞ + D/n + E/n² through the three finest); time: the "
        'stepping loop. fenics_rods: `inertia = "rotary"`, `effects.planar = true`, '
        "cubic Hermite (defaults otherwise), each integrator: the energy-momentum step "
        '(`integrator = "energy"`, the default) and generalised-α (`"alpha"`, ρ∞ = 0.8, its '
        f"default); the fewest steps, then elements, on the grid {grid['elements']} elements "
        f"× dt = T₁/{grid['per_period'][0]} … T₁/{grid['per_period'][-1]} (√2 apart); time: "
        f"its stepping loop, best of {results['fenics_repeats']}, and once in 3D "
        "(`effects.planar = false`; PyElastica is always 3D). Set-up and compilation are "
        "apart (below). Ratio: PyElastica's time over this row's (planar).",
        "",
        "| target | code | setting | error | time [s] | 3D [s] | ratio |",
        "|---:|---|---|---:|---:|---:|---:|",
    ]
    for t in results["targets"]:
        key = f"{t:g}"
        pset, perr, ptime = _pe_row(pe_res, key)
        p = pe_res["chosen"].get(key)
        lines.append(f"| {t:g} | PyElastica | {pset} | {perr} | {ptime} | {ptime} | |")
        for name, res in results["fenics_rods"].items():
            f = res["chosen"].get(key)
            code = f"fenics_rods, {label(res['integrator'] | {'integrator': name})}"
            if f is None:
                lines.append(f"| {t:g} | {code} | not reached on the grid | — | — | — | — |")
                continue
            lines.append(
                f"| {t:g} | {code} | {f['elements']} el., dt = T₁/{f['per_period']}, "
                f"{f['steps']} steps | {f['error']:.1e} | {f['solve_best_s']:.3g} | "
                f"{f['solve_3d_s']:.3g} | {_ratio(p, f['solve_best_s'])} |"
            )
    gap_text = (
        f"PyElastica's n → ∞ limit (fitted through {'/'.join(map(str, fit['from_elements']))} "
        f"elements) is {fit['gap']:.1e} L from the reference"
        if fit
        else "no fit"
    )
    trans = results.get("translational")
    lines += [
        "",
        f"Where PyElastica's error floors, the model gap (shear, dilatation): {gap_text}; a mode-1 "
        f"estimate (Timoshenko ω₁ = {gaps['omega_timoshenko']:.5f} against Rayleigh "
        f"{gaps['omega_rayleigh']:.5f}) gives {gaps['shear']:.1e} L. Its discretisation error "
        "falls as 1/n"
        + (
            f" (observed order {obs['order']:.2f} from {'/'.join(map(str, obs['from_elements']))}"
            " elements)"
            if obs
            else ""
        )
        + ". With translational inertia in fenics_rods the gap would grow by "
        f"~{gaps['rotary']:.1e} L (mode-1 estimate"
        + (
            f"; measured: {trans['error']:.1e} L between the energy scheme with translational "
            "inertia and the reference"
            if trans
            else ""
        )
        + ").",
        "",
        f"Compilation, excluded above: PyElastica/numba {cold_text}warm import "
        f"{comp['pyelastica']['warm']['import_s']:.1f} s + first steps "
        f"{comp['pyelastica']['warm']['first_steps_s']:.1f} s (a warm-up before the timed "
        f"runs). fenics_rods' JIT of the dynamic forms (energy step, planar): {jit_text}warm "
        f"{jit['warm']['energy_planar_s'] * 1e3:.0f} ms; its set-up (mesh, forms) "
        f"{_setup(results['fenics_rods']):.2f} s per run. PyElastica's time budget "
        f"{results['budget']['total_s']:.0f} s, used {results['budget']['used_s']:.0f} s; the "
        f"whole benchmark took {results['benchmark_wall_s'] / 60:.0f} min.",
    ]
    return "\n".join(lines)


def _setup(fenics: dict) -> float:
    rows = [r["setup_median_s"] for res in fenics.values() for r in res["chosen"].values()]
    return float(np.median(rows)) if rows else math.nan


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small grids and budget; no files")
    parser.add_argument("--budget", type=float, help="seconds of PyElastica runs (360; quick 30)")
    parser.add_argument("--slenderness", type=float, default=1e4, help="EA L^2/EI (1e4)")
    parser.add_argument("--shear-ratio", type=float, default=1.0, help="PyElastica's G/E (1)")
    parser.add_argument("--force", type=float, default=1.0, help="P0 L^2/EI (1)")
    parser.add_argument("--pulse", type=float, default=0.5, help="tau / T1 (0.5)")
    parser.add_argument("--window", type=float, default=3.0, help="t_end / T1 (3)")
    parser.add_argument(
        "--release-check",
        action="store_true",
        help="also measure fenics_rods' convergence on a release from a static deflection",
    )
    parser.add_argument("--json", type=Path, help="results file (default: benchmarks/results)")
    parser.add_argument("--no-readme", action="store_true", help="do not update README.md")
    parser.add_argument(
        "--report-only", type=Path, metavar="JSON", help="rewrite the table from saved results"
    )
    parser.add_argument("--probe-numba", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--probe-jit", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.report_only is not None:
        text = markdown(json.loads(args.report_only.read_text()))
        print(text)
        if not args.no_readme:
            update_readme(text, "peers-dynamics")
        return
    rod = Rod(args.slenderness, args.shear_ratio)
    case = Pluck(args.force, args.pulse, args.window)
    if args.probe_numba:  # the child process of the cold-compile measurement
        print(json.dumps(dr.pyelastica_warm_up(case, rod)))
        return
    if args.probe_jit:  # the child process of the cold JIT measurement
        print(json.dumps({"energy_planar_s": dr.fenics_run(case, rod, 4, 10)["jit_s"]}))
        return
    t_start = time.perf_counter()
    quick = args.quick
    budget = search.Budget(args.budget if args.budget is not None else (30.0 if quick else 360.0))
    grid = [16, 32, 64] if quick else [16, 32, 64, 128, 256]
    elements = [3, 4, 5] if quick else ELEMENTS
    pers = [p for p in PER_PERIOD if p <= (320 if quick else 1280)]
    repeats = 3

    def log(msg: str) -> None:
        print(f"[{time.perf_counter() - t_start:6.0f} s] {msg}", file=sys.stderr, flush=True)

    compile_info: dict = {"pyelastica": {}}
    if not quick:
        log("PyElastica: cold compile in a fresh process (empty numba cache)")
        compile_info["pyelastica"]["cold"] = pe.cold_warm_up(__file__, rod)
    compile_info["pyelastica"]["warm"] = dr.pyelastica_warm_up(case, rod)
    GA_s = pe.shear_stiffness(rod)
    log("fenics_rods: JIT" + (", cold cache in a fresh process" if not quick else ""))
    compile_info["fenics_rods"] = fenics_jit(case, rod, cold=not quick)

    load_start = load_average()
    ref, ref_record = reference(case, rod, REFERENCE_QUICK if quick else REFERENCE, log)
    gaps = dr.linear_gaps(case, rod, GA_s)
    translational = None
    if not quick:
        n, per, _ = REFERENCE[0]
        log(f"fenics_rods: translational inertia, energy scheme, {n} el., T1/{per}")
        rec = dr.fenics_run(case, rod, n, per, dr.ENERGY, inertia="translational")
        translational = _strip(rec) | trajectory_error(
            rec["trajectory"], ref, case.t_end, rod.length
        )
    fr = {
        i.name: fenics_search(case, rod, ref, i, elements, pers, TARGETS, repeats, log)
        for i in INTEGRATORS
    }
    peer = Peer(case, rod, GA_s, ref, budget, log)
    pe_res = pyelastica_search(peer, grid, TARGETS, gaps["shear"], repeats)
    load_end = load_average()
    release = release_check(rod, log) if args.release_check else None

    results = {
        "date": datetime.date.today().isoformat(),
        "machine": machine(),
        "python": platform.python_version(),
        "versions": pe.versions(),
        "quick": quick,
        "load_average": {"start": load_start, "end": load_end},
        "case": asdict(case) | {"description": case.describe(), "T1": T1},
        "rod": {
            "slenderness": rod.slenderness,
            "shear_ratio": rod.shear_ratio,
            "radius": rod.radius,
            "E": rod.E,
            "density": rod.density,
            "i_perp": rod.i_perp,
            "GA_s": GA_s,
            "GA_s_L2_over_EI": GA_s * rod.length**2 / rod.EI,
        },
        "targets": list(TARGETS),
        "reference": ref_record,
        "gaps": gaps,
        "translational": translational,
        "fenics_grid": {"elements": elements, "per_period": pers},
        "fenics_repeats": repeats,
        "fenics_rods": fr,
        "pyelastica_grid": grid,
        "pyelastica_settings": {"cfl": CFL, "margin": MARGIN, "samples_per_period": 400},
        "pyelastica": pe_res,
        "budget": {"total_s": budget.total, "used_s": budget.used},
        "compile": compile_info,
        "release_check": release,
    }
    results["benchmark_wall_s"] = time.perf_counter() - t_start
    text = markdown(results)
    print(text)
    if release is not None:
        print("\nrelease from a static deflection (fenics_rods):", json.dumps(release, indent=1))
    default = ROOT / "benchmarks/results/peers_dynamics.json"
    publish(results, text, args.json, default, "peers-dynamics", quick, not args.no_readme)


if __name__ == "__main__":
    main()
