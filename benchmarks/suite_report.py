"""The suite's README section: what was run, tables, and a few lines read off the numbers."""

from __future__ import annotations

import math

PROFILE_PARTS = (
    ("residual", "residual callback (`SNESFunctionEval`)"),
    ("jacobian", "Jacobian callback (`SNESJacobianEval`)"),
    ("factorisation", "LU factorisation (`PCSetUp`: ordering, symbolic, `MatLUFactorNum`)"),
    ("solves", "triangular solves (`KSPSolve` = `MatSolve`)"),
    ("other", "the rest: Python load stepping, SNES norms, glue"),
)


def _ratio(x: float | None) -> str:
    if x is None or not math.isfinite(x):
        return ""
    return f"{x:.0f}" if x >= 10 else f"{x:.1f}"


def _ms(x: float) -> str:
    return f"{x:.3f}" if x < 1 else f"{x:.2f}" if x < 100 else f"{x:.0f}"


def _dated(title: str, section: dict, latest: str | None) -> str:
    """The title with the section's load average, and its run if not the latest."""
    notes = []
    if "load_average" in section:
        notes.append("load average {:.1f} → {:.1f}".format(*section["load_average"]))
    else:
        notes.append("load not recorded")
    if section.get("run") != latest:
        notes.append(f"from an earlier run on {section['date']}")
    if not notes:
        return title
    return f"{title.rstrip(':')} ({'; '.join(notes)}):"


def _statics(sec: dict) -> list[str]:
    lines = [
        "| case | elements | DOFs | b | Newton its | ms / it | floor ms / it | x floor "
        "| solve [s] | tip error |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in sec["rows"]:
        ok = r["converged"]
        lines.append(
            f"| {r['case']} | {r['elements']} | {r['dofs']} | {r['structure']['b']} | "
            f"{r['newton_iterations']}{'' if ok else ' (not converged)'} | "
            f"{_ms(r['ms_per_iteration'])} | {r['floor_ms_per_iteration']:.4f} | "
            f"{_ratio(r['floor_ratio'])} | {r['solve_s']:.3f}{'' if ok else ' (gave up)'} | "
            f"{f'{r["tip_error"]:.1e}' if ok else '–'} |"
        )
    return lines


def _dynamics(sec: dict) -> list[str]:
    lines = [
        "| elements | DOFs | integrator | ms / step | Newton its / step | floor ms / step "
        "| x floor |",
        "|---:|---:|---|---:|---:|---:|---:|",
    ]
    for r in sec["rows"]:
        if r["converged"]:
            cost = f"{_ms(r['ms_per_step'])} | {r['its_per_step']:.1f}"
            floor = f"{r['floor_ms_per_step']:.4f} | {_ratio(r['floor_ratio'])}"
        else:
            cost = f"did not converge (after {r['steps']} of {r['requested_steps']} steps) |"
            floor = " |"
        lines.append(f"| {r['elements']} | {r['dofs']} | {r['integrator']} | {cost} | {floor} |")
    return lines


def _modal(sec: dict) -> list[str]:
    lines = [
        "| elements | DOFs | 10 modes [s] | whole run [s] | ω1 error (Euler–Bernoulli) | "
        "ω1² round-off bound |",
        "|---:|---:|---:|---:|---:|---:|",
    ]
    for r in sec["rows"]:
        bound = "" if r.get("round_off") is None else f"{r['round_off']:.1e}"
        if not r["converged"]:
            lines.append(
                f"| {r['elements']} | {r['dofs']} | – | {r['total_s']:.3f} | refused: not "
                f"resolved in double precision | {bound} |"
            )
            continue
        lines.append(
            f"| {r['elements']} | {r['dofs']} | {r['modes_s']:.3f} | {r['total_s']:.3f} | "
            f"{r['omega1_error']:.1e} | {bound} |"
        )
    return lines


def _jit(sec: dict) -> list[str]:
    lines = [
        "| scene | compiled modules | residual + Jacobian cold [s] | warm [ms] "
        "| first run cold [s] | warm [s] |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for r in sec["rows"]:
        lines.append(
            f"| {r['what']} | {r['compiled_modules']} | {r['cold']['jit_s']:.2f} | "
            f"{1e3 * r['warm']['jit_s']:.0f} | {r['cold']['run_s']:.2f} | "
            f"{r['warm']['run_s']:.2f} |"
        )
    return lines


def _mpi(sec: dict) -> list[str]:
    rows = sec["rows"]
    lines = [
        "| elements | ranks | LU | Newton its | solve [s] | ms / it | speed-up per it "
        "| speed-up per solve |",
        "|---:|---:|---|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        base = next(b for b in rows if b["elements"] == r["elements"])  # -n 1, PETSc LU
        ok = r["converged"] and base["converged"]
        per_solve = f"{base['solve_s'] / r['solve_s']:.2f}" if ok else "–"
        lines.append(
            f"| {r['elements']} | {r['ranks']} | {r['lu']} | {r['newton_iterations']}"
            f"{'' if r['converged'] else ' (not converged)'} | {r['solve_s']:.3f} | "
            f"{_ms(r['ms_per_iteration'])} | "
            f"{base['ms_per_iteration'] / r['ms_per_iteration']:.2f} | {per_solve} |"
        )
    return lines


def _profile(sec: dict) -> list[str]:
    rows = sec["rows"]
    head = " | ".join(
        f"{r['elements']} el.{'' if r['converged'] else ' (not converged)'}: ms / it | %"
        for r in rows
    )
    lines = [f"| part | {head} |", "|---|" + "---:|---:|" * len(rows)]
    for key, label in PROFILE_PARTS:
        cells = []
        for r in rows:
            its = max(r["newton_iterations"], 1)
            t = r["parts_s"][key]
            cells.append(f"{1e3 * t / its:.2f} | {100 * t / r['wall_s']:.0f}")
        lines.append(f"| {label} | {' | '.join(cells)} |")
        if key in ("residual", "jacobian"):
            bare = [r[f"bare_{key}_assembly_s"] for r in rows]
            cells = [
                f"{1e3 * b / max(r['newton_iterations'], 1):.2f} | {100 * b / r['wall_s']:.0f}"
                for b, r in zip(bare, rows, strict=True)
            ]
            label = "&nbsp;&nbsp;of which the assembly loop alone (its fastest call)"
            lines.append(f"| {label} | {' | '.join(cells)} |")
    cells = [f"{1e3 * r['wall_s'] / max(r['newton_iterations'], 1):.2f} | 100" for r in rows]
    lines.append(f"| wall time of the solve | {' | '.join(cells)} |")
    return lines


def _share(r: dict, *keys: str) -> float:
    return sum(r["parts_s"][k] for k in keys) / r["wall_s"]


def _profile_vs_statics(prof: list[dict], statics: list[dict]) -> str:
    """A note when the profiled iterations ran at another speed than the statics table's."""
    same = {r["elements"]: r for r in statics if r["case"] == "elastica"}
    ratios = [
        (p["ms_per_iteration"] / same[p["elements"]]["ms_per_iteration"], p["elements"])
        for p in prof
        if p["elements"] in same
    ]
    off = [(q, n) for q, n in ratios if not 0.75 < q < 1.33]
    if not off:
        return ""
    text = ", ".join(f"{q:.1f} x at {n}" for q, n in off)
    return (
        f" (its iterations took {text} elements those of the statics table: the machine's "
        "load differed; the shares are what to read)"
    )


def interpretation(res: dict) -> list[str]:
    """3-6 lines read off the measured numbers (nothing here is a fixed claim)."""
    sec = res["sections"]
    out = []
    prof = sec.get("profile", {}).get("rows", [])
    if prof:
        big = prof[-1]
        asm = _share(big, "residual", "jacobian")
        lu = _share(big, "factorisation", "solves")
        jac_kernel = big["bare_jacobian_assembly_s"] / max(big["parts_s"]["jacobian"], 1e-300)
        out.append(
            f"- Where the time goes: at {big['elements']} elements assembly takes "
            f"{100 * asm:.0f} % of a Newton iteration (the Jacobian's assembly loop alone "
            f"{100 * jac_kernel:.0f} % of its callback), the banded LU {100 * lu:.0f} %, the "
            f"rest {100 * _share(big, 'other'):.0f} %; the events add up to "
            f"{100 * big['events_share_of_wall']:.0f} % of the wall time"
            + _profile_vs_statics(prof, sec.get("statics", {}).get("rows", []))
            + "."
        )
        rate = big["lu_rate_flops_per_s"] / res["peak"]["dgemm_flops_per_s"]
        out.append(
            f"- The banded LU: PETSc logs {big['lu_flops_logged_per_factorisation']:.2e} flops "
            f"per factorisation (estimate 2 n b² = {big['lu_flops_estimate']:.2e}, b = "
            f"{big['structure']['b']}) at {big['lu_rate_flops_per_s'] / 1e9:.1f} GFlop/s, "
            f"{100 * rate:.0f} % of DGEMM"
            + (": a band this narrow gives BLAS-3 nothing to block." if rate < 0.1 else ".")
        )
    st = sec.get("statics", {}).get("rows", [])
    if st:
        ratios = [r["floor_ratio"] for r in st]
        largest = max(st, key=lambda r: r["elements"])
        per_element = 1e3 * largest["ms_per_iteration"] / largest["elements"]
        line = (
            f"- Distance from the hardware: a statics Newton iteration takes "
            f"{min(ratios):.0f}–{max(ratios):.0f} x its floor ({largest['floor_ratio']:.0f} x "
            f"at {largest['elements']} elements, {per_element:.1f} µs per element; the floor "
            f"is {largest['floor']['bound']}-bound)"
        )
        if prof and _share(prof[-1], "residual", "jacobian") > 0.5:
            line += (
                "; the gap is mostly the assembly kernels, which do far more than the floor's "
                "one multiply-add per quadrature point and entry"
            )
        out.append(line + ".")
        failed = [f"{r['case']} at {r['elements']}" for r in st if not r["converged"]]
        if failed:
            out.append(
                f"- Not converged: {', '.join(failed)} elements (the solver's message is in "
                "suite.json); their ms / it are real Newton iterations, their solve times "
                "those of giving up."
            )
    dy = [r for r in sec.get("dynamics", {}).get("rows", []) if r["converged"]]
    if dy:
        out.append(
            f"- Dynamics steps take {min(r['floor_ratio'] for r in dy):.0f}–"
            f"{max(r['floor_ratio'] for r in dy):.0f} x their floor (Newton iterations per "
            "step times the floor of one iteration)."
        )
    mpi = sec.get("mpi", {}).get("rows", [])
    if mpi:
        parts = []
        for n in dict.fromkeys(r["elements"] for r in mpi):
            group = {(r["ranks"], r["lu"]): r for r in mpi if r["elements"] == n}
            one, two = group.get((1, "petsc")), group.get((2, "mumps"))
            mumps = group.get((1, "mumps"))
            if one is None or two is None:
                continue
            gain = one["ms_per_iteration"] / two["ms_per_iteration"]
            text = (
                f"at {n} elements 2 ranks take {_ms(two['ms_per_iteration'])} ms per Newton "
                f"iteration against {_ms(one['ms_per_iteration'])} on one rank with PETSc's "
                f"LU ({gain:.2f} x, {'faster' if gain > 1 else 'slower'})"
            )
            if mumps is not None:
                text += (
                    f", {mumps['ms_per_iteration'] / two['ms_per_iteration']:.2f} x against "
                    "MUMPS on one rank"
                )
            parts.append(text)
        if parts:
            out.append("- MPI: " + "; ".join(parts) + ".")
    return out


def markdown(res: dict) -> str:
    """The README section between the ``bench:suite`` markers."""
    sec, date = res["sections"], res["date"]
    peak = res["peak"]
    runs = res.get("runs", [])
    latest = runs[-1]["started"] if runs else None
    lines = [
        f"Run {date} on {res['machine']} by `benchmarks/run_all.py`"
        + (" --quick" if res.get("quick") else "")
        + f" (sections: {', '.join(sec)}). Serial unless stated, PETSc LU with RCM ordering, "
        "JIT excluded from solve times. Each table gives the load average (2 cores) at its "
        "start and end: about 1 is the benchmark alone; times measured under a higher load "
        "(other jobs) are longer than on a quiet machine.",
        "",
        f"Floor: this machine's peak (NumPy, one thread, the best measurement of the runs: "
        f"contention only lowers it) is DGEMM {peak['dgemm_flops_per_s'] / 1e9:.0f} GFlop/s "
        f"and a copy bandwidth of {peak['copy_bytes_per_s'] / 1e9:.1f} GB/s; the floor of a "
        "Newton iteration is max(flops / DGEMM rate, bytes / bandwidth) of a banded LU "
        "(2 n b² flops, n and the half-bandwidth b read from the assembled Jacobian, the "
        "smaller of its DOF and RCM orderings), the element matrices and the matrix entries "
        "(`benchmarks/suite_floor.py`); x floor = measured / floor.",
        "",
    ]
    titles = {
        "statics": (
            "Statics (elastica P L²/EI = 5, one load step; roll-up M L/EI = 2π, 16 load "
            "steps; planar unknowns; tip error as in `bench_statics`):",
            _statics,
        ),
        "dynamics": (
            "Dynamics: the cantilever of `bench_dynamics` released from its 3D static "
            "deflection, translational inertia, dt = T1/20:",
            _dynamics,
        ),
        "modal": ("Modes: clamped-free rod, 10 modes (3D, translational inertia):", _modal),
        "jit": (
            "JIT of a 16-element scene in a fresh process, cold = empty `XDG_CACHE_HOME`:",
            _jit,
        ),
        "mpi": ("`mpirun` on the largest elastica:", _mpi),
        "profile": (
            "Profile of an elastica solve (PETSc.Log events, per Newton iteration):",
            _profile,
        ),
    }
    for name, (title, render) in titles.items():
        if name not in sec:
            continue
        if name == "mpi":
            ns = list(dict.fromkeys(r["elements"] for r in sec[name]["rows"]))
            which = f"{ns[0]} elements (the largest statics size"
            if len(ns) > 1:
                which += f") and {ns[1]} (the largest where it converged"
            title = (
                f"`mpirun -n 1` vs `-n 2` on the elastica at {which}; best of 2 solves; every "
                "run under `flock`):"
            )
        lines += [_dated(title, sec[name], latest), ""] + render(sec[name]) + [""]
    lines += interpretation(res)
    return "\n".join(lines).rstrip()


__all__ = ["interpretation", "markdown"]
