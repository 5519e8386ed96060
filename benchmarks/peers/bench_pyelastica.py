"""Side by side with PyElastica: what a tip-error target costs, on the same physical rods.

Run (PyElastica is the optional extra ``peers``, never a dependency of fenics_rods)::

    .venv/bin/pip install -e '.[peers]'
    .venv/bin/python benchmarks/peers/bench_pyelastica.py            # full run, ~15-20 min
    .venv/bin/python benchmarks/peers/bench_pyelastica.py --quick    # smoke run, ~2 min

The full run writes benchmarks/results/peers.json and the table between the README's
``bench:peers`` markers; ``--quick`` writes nothing unless ``--json PATH`` is given. See
benchmarks/peers/README.md for the cases, the settings of both codes and the search.
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import platform
import sys
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

import fenics_rods  # noqa: F401  (loads MPI before dolfinx)

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
sys.path[:0] = [str(HERE), str(ROOT / "benchmarks")]
import fenics_runs  # noqa: E402
import pyelastica_runs as pe  # noqa: E402
import search  # noqa: E402
from bench_statics import jit_times  # noqa: E402
from cases import CASES, TARGETS, Case, References  # noqa: E402
from common import machine, publish, update_readme  # noqa: E402
from continuum import Rod  # noqa: E402

MARGIN = 0.8  # aim the extrapolated resolution at this fraction of the target


class Peer:
    """PyElastica's runs of every case, shared by the cases measured on the same runs."""

    def __init__(self, rod: Rod, refs: References, cfg: pe.Settings, budget: search.Budget):
        self.rod, self.refs, self.cfg, self.budget = rod, refs, cfg, budget
        self.cost = search.CostModel()
        self.runs: dict[str, list[dict]] = {}
        self.blown_up: list[dict] = []
        self.unstable: dict[str, list[dict]] = {}

    def _observer(self, case: Case):
        related = [c for c in CASES if c.runs_key == case.runs_key]

        def observe(tip: np.ndarray, nodes: np.ndarray, s: np.ndarray) -> dict:
            return {c.name: self.refs.error(c, tip, nodes, s) for c in related}

        return observe

    def run(self, case: Case, n: int, stop_tol: float) -> dict | None:
        """One run (dt halved after a blow-up, twice at most); charged to the budget."""
        cfg, rod, GA_s = self.cfg, self.rod, self.refs.GA_s
        for cfl in (cfg.cfl, cfg.cfl / 2, cfg.cfl / 4):
            if case.kind == "modal":
                rec = pe.free_vibration(n, rod, GA_s, cfg, cfl)
                if rec["status"] == "ok":
                    err = self.refs.frequency_error(rec["omega1"])
                    rec["errors"] = {case.name: err}
            else:
                load = (
                    ("force", case.alpha * rod.EI / rod.length**2)
                    if case.kind == "force"
                    else ("moment", case.alpha * rod.EI / rod.length)
                )
                rec = pe.static(
                    n, rod, GA_s, cfg, load, self._observer(case), stop_tol, self.budget.left, cfl
                )
            self.budget.used += rec["wall_s"] + rec["setup_s"]
            self.cost.add(n, rec["us_per_step"])
            if rec["status"] != "blew up":
                self.runs.setdefault(case.runs_key, []).append(rec)
                return rec
            self.blown_up.append({k: v for k, v in rec.items() if k != "checks"})
            if case.kind != "modal" and rec["simulated_time"] > cfg.ramp:
                # A time-step instability shows at once; one growing after the load is on
                # is an instability of the damped dynamics itself: a smaller dt does not
                # help (measured: 1181 elements of the roll-up blew up at t = 2.77 with
                # cfl 0.6 and at t = 2.86 with cfl 0.3), so it is not retried.
                self.unstable.setdefault(case.runs_key, []).append(
                    {"elements": n, "t": rec["simulated_time"]}
                )
                return None
        return None

    def has(self, case: Case, n: int, stop_tol: float) -> bool:
        return any(
            r["elements"] == n and r.get("stop_tolerance", 0.0) <= stop_tol
            for r in self.runs.get(case.runs_key, [])
        )

    def converged_runs(self, case: Case) -> list[dict]:
        ok = ("statics tolerance reached", "ok")
        return [r for r in self.runs.get(case.runs_key, []) if r["status"] in ok]

    def selected(self, case: Case, target: float):
        return search.select(
            self.runs.get(case.runs_key, []),
            case.name,
            target,
            self.cfg.ramp,
            self.cfg.stop_factor,
        )

    def final(self, case: Case, rec: dict) -> tuple[float, np.ndarray]:
        """Error and signed error vector of a run's last state."""
        if case.kind == "modal":
            err = rec["errors"][case.name]
            return err, self.refs.signed(case, None, err, rec["omega1"])
        last = rec["checks"][-1]
        err = last["errors"][case.name]
        return err, self.refs.signed(case, last["tip"], err, None)

    def fit(self, case: Case) -> tuple[dict | None, dict | None]:
        runs = self.converged_runs(case)
        ns = [r["elements"] for r in runs]
        vecs = [self.final(case, r)[1] for r in runs]
        gap = np.array(self.refs.model_gap(case)["vector"])
        return search.fit(ns, vecs, gap), search.observed(ns, vecs)

    def estimate(self, case: Case, n: int, target: float) -> float:
        """Estimated seconds of a run with n elements: steps x the cost model."""
        dt = pe.stable_dt(n, self.rod, self.refs.GA_s, self.cfg.cfl)
        runs = self.converged_runs(case)
        if case.kind == "modal":
            sim_time = self.cfg.periods * pe.T1
        elif not runs:
            return math.inf
        else:
            finest = max(runs, key=lambda r: r["elements"])
            stop = search.stop_point(finest, case.name, target, self.cfg.ramp, self.cfg.stop_factor)
            sim_time = stop["simulated_time"] if stop else finest["simulated_time"]
        return sim_time / dt * self.cost.us_per_step(n) * 1e-6


def pyelastica_search(peer: Peer, grid: list[int], targets, log) -> dict:
    """A doubling grid for every case, then the extrapolated resolution of each target.

    The targets left after the grid are run in the order of their estimated cost, so that
    the budget buys as many table entries as it can; one refinement round then tries fewer
    elements where the updated fit says they suffice.
    """
    cfg = peer.cfg
    finest = cfg.stop_factor * min(targets)
    for case in CASES:
        log(f"PyElastica grid: {case.name}")
        for n in grid:
            if not peer.has(case, n, finest) and peer.budget.left > 0:
                peer.run(case, n, finest)
    notes: dict[tuple[str, float], str] = {}
    pending = []
    for case in CASES:
        gap = peer.refs.model_gap(case)["gap"]
        for t in targets:
            if peer.selected(case, t) is not None:
                continue
            if gap > MARGIN * t:
                notes[case.name, t] = (
                    f"floored by the model gap {gap:.1e} (PyElastica's n → ∞ limit)"
                )
                continue
            f, _ = peer.fit(case)
            n_star = search.predict_elements(f, t, MARGIN) if f else None
            if n_star is None:
                notes[case.name, t] = "no extrapolation to a resolution below 1e6 elements"
                continue
            pending.append((peer.estimate(case, n_star, t), case, t))
    pending.sort(key=lambda p: p[0])
    predicted: list[tuple[Case, float]] = []
    for _, case, t in pending:
        tried = 0
        for _attempt in range(2):
            if peer.selected(case, t) is not None:
                break
            f, _ = peer.fit(case)
            n_star = search.predict_elements(f, t, MARGIN) if f else None
            if n_star is None:
                notes[case.name, t] = "no extrapolation to a resolution below 1e6 elements"
                break
            n_star = max(n_star, math.ceil(1.25 * tried))  # after a miss, at least 25 % more
            tried = n_star
            bad = [u for u in peer.unstable.get(case.runs_key, []) if u["elements"] <= n_star]
            if bad:
                notes[case.name, t] = (
                    f"not reached: ~{n_star} elements needed (extrapolated), but the damped "
                    f"dynamics with {bad[0]['elements']} elements became unstable once the "
                    f"load was on (blew up at t = {bad[0]['t']:.2f})"
                )
                break
            est = peer.estimate(case, n_star, t)
            if est > peer.budget.left:
                notes[case.name, t] = (
                    f"not run: ~{n_star} elements needed (extrapolated), estimated {est:.0f} s "
                    f"> {max(peer.budget.left, 0.0):.0f} s left of the budget"
                )
                break
            log(f"PyElastica: {case.name}, target {t:g}: {n_star} elements (~{est:.0f} s)")
            if peer.run(case, n_star, cfg.stop_factor * t) is None:
                u = peer.unstable.get(case.runs_key, [{"t": math.nan}])[-1]
                notes[case.name, t] = (
                    f"not reached: with {n_star} elements (extrapolated) the damped dynamics "
                    f"blew up at t = {u['t']:.2f}, after the load was on"
                )
                break
            notes[case.name, t] = f"{n_star} elements (extrapolated) did not reach it"
            if (case, t) not in predicted:
                predicted.append((case, t))
        if peer.selected(case, t) is not None:
            notes.pop((case.name, t), None)
    for case, t in predicted:  # refinement: the fit now includes the run that reached t
        sel = peer.selected(case, t)
        if sel is None:
            continue
        f, _ = peer.fit(case)
        if f is None:
            continue
        n_ref = search.predict_elements(dict(f, n_last=grid[-1]), t, MARGIN + 0.5 * (1 - MARGIN))
        if n_ref is None or n_ref >= 0.9 * sel[0]["elements"]:
            continue
        est = peer.estimate(case, n_ref, t)
        if est <= peer.budget.left:
            log(f"PyElastica refinement: {case.name}, target {t:g}: {n_ref} elements")
            peer.run(case, n_ref, cfg.stop_factor * t)
    out = {}
    for case in CASES:
        chosen = {}
        for t in targets:
            sel = peer.selected(case, t)
            if sel is not None:
                r, stop = sel
                chosen[f"{t:g}"] = {
                    "elements": r["elements"],
                    "dt": r["dt"],
                    "cfl": r["cfl"],
                    "setup_s": r["setup_s"],
                } | stop
        f, obs = peer.fit(case)
        runs = []
        for r in peer.runs.get(case.runs_key, []):
            row = {k: v for k, v in r.items() if k not in ("checks", "errors")}
            if r["status"] in ("statics tolerance reached", "ok"):
                row["final_error"] = peer.final(case, r)[0]
            runs.append(row)
        out[case.name] = {
            "chosen": chosen,
            "notes": {f"{t:g}": v for (name, t), v in notes.items() if name == case.name},
            "observed": obs,
            "fit": None if f is None else {k: np.asarray(v).tolist() for k, v in f.items()},
            "runs": runs,
        }
    return out


# --------------------------------------------------------------------------------------------
# The report
# --------------------------------------------------------------------------------------------


def table_rows(results: dict, targets) -> list[dict]:
    rows = []
    for case in CASES:
        res = results["cases"][case.name]
        for t in targets:
            key = f"{t:g}"
            p = res["pyelastica"]["chosen"].get(key)
            f = res["fenics_rods"]["chosen"].get(key)
            row = {"case": case.name, "target": t, "pyelastica": p, "fenics_rods": f}
            if p is None:
                row["pyelastica_note"] = res["pyelastica"]["notes"].get(key, "not reached")
            row["ratio"] = p["wall_s"] / f["solve_best_s"] if p and f else None
            rows.append(row)
    return rows


def _pe_cell(row: dict) -> tuple[str, str, str]:
    p = row["pyelastica"]
    if p is None:
        return row["pyelastica_note"], "—", "—"
    setting = f"{p['elements']} el., dt {p['dt']:.2g}, {p['steps']} steps to t = "
    setting += f"{p['simulated_time']:.2g}"
    return setting, f"{p['error']:.1e}", f"{p['wall_s']:.3g}"


def _fr_cell(row: dict) -> tuple[str, str, str]:
    f = row["fenics_rods"]
    if f is None:
        return "not reached on the grid", "—", "—"
    setting = f"{f['elements']} el."
    if f["load_steps"] is not None:
        setting += f", {f['load_steps']} load step" + ("s" if f["load_steps"] > 1 else "")
    return setting, f"{f['error']:.1e}", f"{f['solve_best_s']:.2g}"


def _thumb(results: dict) -> str:
    """What the documentation's dt = 0.01 dx did on this rod."""
    rows = results.get("pyelastica_rule_of_thumb_dt") or []
    bad = [r for r in rows if r["blew_up_at"] is not None]
    if not rows:
        return "PyElastica's rule of thumb dt = 0.01 dx was not tried"
    text = "PyElastica's rule of thumb dt = 0.01 dx "
    if bad:
        text += "blew up with " + ", ".join(
            f"{r['elements']} elements at t = {r['blew_up_at']:.2g}" for r in bad
        )
    ok = [r for r in rows if r["blew_up_at"] is None]
    if ok:
        text += ("; " if bad else "") + "ran with " + ", ".join(str(r["elements"]) for r in ok)
        text += f" elements to t = {ok[0]['t_end']:.2g}"
    return text


def markdown(results: dict) -> str:
    cfg, rod, ver = results["pyelastica_settings"], results["rod"], results["versions"]
    numba, jit = results["compile"]["pyelastica"], results["compile"]["fenics_rods"]
    lines = [
        f"Measured {results['date']} on {results['machine']}: both codes in one run of "
        f"`benchmarks/peers/bench_pyelastica.py`, serial (PyElastica {ver['pyelastica']} with "
        f"numba {ver['numba']}; fenics_rods {ver['fenics_rods']}, DOLFINx {ver['dolfinx']}). "
        "Timings on a shared 2-core machine are noisy (a few tens of per cent).",
        "",
        f"The rod: L = EI = ρA = 1, circular section, EA L²/EI = {rod['slenderness']:g} "
        f"(L/r_g = {math.sqrt(rod['slenderness']):g}) in both codes; PyElastica's G = "
        f"{rod['shear_ratio']:g} E, so GA_s L²/EI = {rod['GA_s_L2_over_EI']:.3g} (its shear "
        "factor 27/28). Error: tip distance to the reference / L (elastica: the extensible "
        "Kirchhoff elastica at the same EA, shooting; roll-up tip: the clamp; roll-up "
        "centreline: largest nodal distance to the exact circle at the same arc length); "
        "frequency: relative error of ω₁ against the Rayleigh beam at the same L/r_g "
        '(fenics_rods with `inertia = "rotary"`, modal analysis).',
        "",
        "PyElastica: `CosseratRod.straight_rod`, `OneEndFixedBC`, `EndpointForces` (the "
        "roll-up: a `NoForces` subclass putting the dead moment Q M on the last element) ramped "
        f"up over T₁ = {cfg['ramp']:.3g}, `AnalyticalLinearDamper(uniform_damping_constant="
        f"{cfg['damping']:.3g})` (2ω₁), `PositionVerlet` with dt = {cfg['cfl']:g} × Verlet's "
        f"limit 2/ω_max, ω_max² = (2c/dx)² + GA_s/ρI ({_thumb(results)}); statics when "
        f"max|v|/ω₁ < {cfg['stop_factor']:g} × target. Frequency: released with the "
        "Euler–Bernoulli mode-1 "
        f"velocity (amplitude {cfg['amplitude']:g} L), undamped, {cfg['periods']:g} periods, "
        "ω₁ by a least-squares fit of the tip signal. Elements: the fewest found by a doubling "
        f"grid {cfg['grid']} and runs at the resolution extrapolated from it; time: the "
        "stepping loop up to the stopping point. fenics_rods: the fewest elements, then load "
        f"steps, reaching the target; time: its solve (SNES; modal: + SLEPc), best of "
        f"{results['fenics_rods_repeats']}. Model set-up and compilation are apart (below). "
        "Ratio = PyElastica time / fenics_rods time.",
        "",
        "| case | target | PyElastica setting | error | time [s] | fenics_rods setting | error "
        "| time [s] | ratio |",
        "|---|---:|---|---:|---:|---|---:|---:|---:|",
    ]
    for row in results["table"]:
        pset, perr, ptime = _pe_cell(row)
        fset, ferr, ftime = _fr_cell(row)
        ratio = f"{row['ratio']:.0f}" if row["ratio"] else "—"
        lines.append(
            f"| {row['case']} | {row['target']:g} | {pset} | {perr} | {ptime} | {fset} | {ferr} "
            f"| {ftime} | {ratio} |"
        )
    lines += ["", "Where PyElastica's error floors:", ""]
    for case in CASES:
        res = results["cases"][case.name]
        obs, gap = res["pyelastica"]["observed"], res["model_gap"]
        text = f"- {case.name}: model gap {gap['gap']:.1e}, {gap['how']}"
        if obs:
            text += (
                f"; observed order {obs['order']:.2f} in the elements "
                f"({'/'.join(map(str, obs['from_elements']))}), free Richardson limit "
                f"{obs['free_limit']:.1e}"
            )
        lines.append(text + ".")
    for key, items in (results.get("pyelastica_unstable") or {}).items():
        names = [c.name for c in CASES if c.runs_key == key]
        runs = ", ".join(f"{u['elements']} elements at t = {u['t']:.2f}" for u in items)
        lines.append(
            f"- {' / '.join(names)}: PyElastica's damped dynamics became unstable after the load "
            f"was fully applied ({runs}; T₁ = {cfg['ramp']:.3g}): strains grow in the plane "
            "until the run blows up (see benchmarks/peers/README.md)."
        )
    cold = numba.get("cold")
    cold_text = (
        f"cold (fresh process, empty NUMBA_CACHE_DIR): import {cold['import_s']:.1f} s + first "
        f"steps {cold['first_steps_s']:.1f} s; "
        if cold
        else ""
    )
    lines += [
        "",
        f"Compilation, excluded above: PyElastica/numba {cold_text}warm cache: import "
        f"{numba['warm']['import_s']:.1f} s + first steps {numba['warm']['first_steps_s']:.1f} s "
        "(a warm-up of each simulator before the timed runs). fenics_rods' JIT of the "
        f"residual and Jacobian: cold cache {jit['cold_s']:.2f} s, warm {jit['warm_s'] * 1e3:.0f}"
        " ms (a warm-up solve of each case before the timed ones). PyElastica's time budget: "
        f"{results['budget']['total_s']:.0f} s, used {results['budget']['used_s']:.0f} s; the "
        f"whole benchmark took {results['benchmark_wall_s'] / 60:.0f} min.",
    ]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small grids and budget; no files")
    parser.add_argument("--budget", type=float, help="seconds of PyElastica runs (900; quick 60)")
    parser.add_argument("--slenderness", type=float, default=1e4, help="EA L^2/EI (1e4)")
    parser.add_argument("--shear-ratio", type=float, default=1.0, help="PyElastica's G/E (1)")
    parser.add_argument("--json", type=Path, help="results file (default: benchmarks/results)")
    parser.add_argument("--no-readme", action="store_true", help="do not update README.md")
    parser.add_argument(
        "--report-only", type=Path, metavar="JSON", help="rewrite the table from saved results"
    )
    parser.add_argument("--probe-numba", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.report_only is not None:
        text = markdown(json.loads(args.report_only.read_text()))
        print(text)
        if not args.no_readme:
            update_readme(text, "peers")
        return
    rod, cfg = Rod(args.slenderness, args.shear_ratio), pe.Settings()
    if args.probe_numba:  # the child process of the cold-compile measurement
        print(json.dumps(pe.warm_up(rod, cfg)))
        return
    t_start = time.perf_counter()
    quick = args.quick
    budget = search.Budget(args.budget if args.budget is not None else (60.0 if quick else 900.0))
    grid = [4, 8, 16, 32] if quick else [4, 8, 16, 32, 64]
    repeats = 3 if quick else 5

    def log(msg: str) -> None:
        print(f"[{time.perf_counter() - t_start:6.0f} s] {msg}", file=sys.stderr, flush=True)

    compile_info: dict = {"pyelastica": {}}
    if not quick:
        log("PyElastica: cold compile in a fresh process (empty numba cache)")
        compile_info["pyelastica"]["cold"] = pe.cold_warm_up(__file__, rod)
    compile_info["pyelastica"]["warm"] = pe.warm_up(rod, cfg)
    refs = References(rod, pe.shear_stiffness(rod))
    log("PyElastica: the documentation's dt = 0.01 dx")
    thumb = pe.rule_of_thumb([16, 64] if quick else [16, 32, 64, 128], rod, cfg, 1.5 * pe.T1)
    log("fenics_rods: JIT, cold and warm cache")
    compile_info["fenics_rods"] = jit_times()
    for case in CASES[:4]:  # warm-up solves (forms of each kind), excluded
        fenics_runs.solve(case, 4, 1, rod, refs)

    results: dict = {
        "date": datetime.date.today().isoformat(),
        "machine": machine(),
        "python": platform.python_version(),
        "versions": pe.versions(),
        "rod": {
            "slenderness": rod.slenderness,
            "shear_ratio": rod.shear_ratio,
            "radius": rod.radius,
            "E": rod.E,
            "density": rod.density,
            "GA_s": refs.GA_s,
            "GA_s_L2_over_EI": refs.GA_s * rod.length**2 / rod.EI,
            "i_perp": rod.i_perp,
        },
        "pyelastica_settings": asdict(cfg) | {"grid": grid, "margin": MARGIN},
        "pyelastica_rule_of_thumb_dt": thumb,
        "fenics_rods_grid": {
            "elements": fenics_runs.ELEMENTS,
            "load_steps": fenics_runs.LOAD_STEPS,
        },
        "fenics_rods_repeats": repeats,
        "targets": list(TARGETS),
        "quick": quick,
        "compile": compile_info,
        "cases": {},
    }
    peer = Peer(rod, refs, cfg, budget)
    pe_results = pyelastica_search(peer, grid, TARGETS, log)
    elements = fenics_runs.ELEMENTS[:9] if quick else fenics_runs.ELEMENTS
    for case in CASES:
        log(f"fenics_rods: {case.name}")
        results["cases"][case.name] = {
            "pyelastica": pe_results[case.name],
            "fenics_rods": fenics_runs.search(case, rod, refs, TARGETS, elements, repeats),
            "model_gap": refs.model_gap(case),
        }
    results["pyelastica_blown_up"] = peer.blown_up
    results["pyelastica_unstable"] = peer.unstable
    results["budget"] = {"total_s": budget.total, "used_s": budget.used}
    results["table"] = table_rows(results, TARGETS)
    results["benchmark_wall_s"] = time.perf_counter() - t_start
    text = markdown(results)
    print(text)
    default = ROOT / "benchmarks/results/peers.json"
    publish(results, text, args.json, default, "peers", quick, not args.no_readme)


if __name__ == "__main__":
    main()
