"""The [analysis] table: what is solved (static, modal, dynamic, buckling) and how (no
DOLFINx)."""

from __future__ import annotations

from fenics_rods.errors import SceneError
from fenics_rods.scene.schema import (
    ANALYSES,
    BRANCHES,
    INTEGRATORS,
    PRINCIPLES,
    STABILITY,
    Analysis,
    Continuation,
)
from fenics_rods.scene.values import (
    POSITIVE,
    check_keys,
    is_positive,
    read_choice,
    read_integer,
    read_real,
    read_table,
    require,
    show,
)

ANALYSIS_KEYS = (
    "type",
    "load_steps",
    "max_step_cuts",
    "modes",
    "t_end",
    "dt",
    "integrator",
    "rho_inf",
    "output_every",
    "principle",
    "stability",
)
#: the keys of analysis.type = "continuation"
PATH_KEYS = (
    "lambda_max",
    "lambda_min",
    "max_steps",
    "ds",
    "ds_min",
    "ds_max",
    "branch",
    "branch_direction",
)


def parse_analysis(value: object) -> Analysis:
    table = read_table(value, "analysis")
    check_keys(table, "analysis", ANALYSIS_KEYS + PATH_KEYS)
    kind = table.get("type", "static")
    if not isinstance(kind, str) or kind not in ANALYSES:
        allowed = ", ".join(f'"{a}"' for a in ANALYSES)
        raise SceneError("analysis.type", f"must be {allowed}, got {show(kind)}")
    steps = read_integer(
        table.get("load_steps", 1), "analysis.load_steps", "an integer >= 1", lambda n: n >= 1
    )
    cuts = read_integer(
        table.get("max_step_cuts", 10),
        "analysis.max_step_cuts",
        "an integer >= 0",
        lambda n: n >= 0,
    )
    modes = read_integer(
        table.get("modes", 4 if kind == "buckling" else 6),
        "analysis.modes",
        "an integer >= 1",
        lambda n: n >= 1,
    )
    if "modes" in table and kind not in ("modal", "buckling"):
        raise SceneError(
            "analysis.modes", 'is used only with analysis.type = "modal" or "buckling"'
        )
    dynamic = {}
    if kind == "dynamic":
        for name in ("t_end", "dt"):
            dynamic[name] = read_real(
                require(table, name, "analysis", POSITIVE),
                f"analysis.{name}",
                POSITIVE,
                is_positive,
            )
        dynamic["integrator"] = read_choice(
            table.get("integrator", "energy"), "analysis.integrator", INTEGRATORS
        )
        dynamic["rho_inf"] = read_real(
            table.get("rho_inf", 0.8),
            "analysis.rho_inf",
            "a number in [0, 1]",
            lambda x: 0.0 <= x <= 1.0,
        )
        dynamic["output_every"] = read_integer(
            table.get("output_every", 1),
            "analysis.output_every",
            "an integer >= 1",
            lambda n: n >= 1,
        )
        if dynamic["dt"] > dynamic["t_end"]:
            raise SceneError("analysis.dt", f"must not exceed t_end = {show(dynamic['t_end'])}")
    else:
        for name in ("t_end", "dt", "integrator", "rho_inf", "output_every"):
            if name in table:
                raise SceneError(f"analysis.{name}", 'is used only with analysis.type = "dynamic"')
    path = parse_path(table) if kind == "continuation" else None
    if kind != "continuation":
        for name in PATH_KEYS:
            if name in table:
                raise SceneError(
                    f"analysis.{name}", 'is used only with analysis.type = "continuation"'
                )
    elif "load_steps" in table:
        raise SceneError(
            "analysis.load_steps",
            "is for load control; a continuation takes arclength steps: use analysis.ds",
        )
    principle = read_choice(table.get("principle", "auto"), "analysis.principle", PRINCIPLES)
    default_stability = {"static": "final", "continuation": "steps"}.get(kind, "off")
    stability = read_choice(
        table.get("stability", default_stability),
        "analysis.stability",
        STABILITY,
    )
    if path is not None and path.branch == "bifurcated" and stability != "steps":
        raise SceneError(
            "analysis.stability",
            'must be "steps" with branch = "bifurcated": a bifurcation is found where the '
            "count of negative eigenvalues changes between steps",
        )
    if kind == "buckling" and stability != "off":
        raise SceneError(
            "analysis.stability",
            "is for static and modal scenes; a buckling analysis reports the critical load "
            'factors of the reference state itself: use "off" or leave it out',
        )
    if kind == "dynamic" and stability != "off":
        raise SceneError(
            "analysis.stability",
            'is for static and modal scenes (the stability of their equilibria); use "off" or '
            "leave it out for a dynamic scene",
        )
    return Analysis(
        type=kind,
        load_steps=steps,
        max_step_cuts=cuts,
        modes=modes,
        principle=principle,
        stability=stability,
        path=path,
        **dynamic,
    )


def parse_path(table: dict) -> Continuation:
    """The continuation keys of [analysis] (defaults: the path to lambda = 1)."""

    def real(name: str, default: float, requirement: str = POSITIVE, ok=is_positive) -> float:
        return read_real(table.get(name, default), f"analysis.{name}", requirement, ok)

    lambda_max = real("lambda_max", 1.0)
    lambda_min = real(
        "lambda_min",
        -lambda_max,
        f"a number below lambda_max = {show(lambda_max)}",
        lambda x: x < lambda_max,
    )
    if lambda_min >= 0.0:
        raise SceneError(
            "analysis.lambda_min",
            f"must be below 0, the start of the path, got {show(lambda_min)}",
        )
    ds = real("ds", 0.05)
    ds_max = real("ds_max", max(0.5, ds))
    ds_min = real("ds_min", min(1e-6, ds))
    if not ds_min <= ds <= ds_max:
        raise SceneError(
            "analysis.ds",
            f"must lie in [ds_min, ds_max] = [{show(ds_min)}, {show(ds_max)}], got {show(ds)}",
        )
    max_steps = read_integer(
        table.get("max_steps", 100), "analysis.max_steps", "an integer >= 1", lambda n: n >= 1
    )
    branch = read_choice(table.get("branch", "primary"), "analysis.branch", BRANCHES)
    direction = read_integer(
        table.get("branch_direction", 1),
        "analysis.branch_direction",
        "1 or -1",
        lambda n: n in (1, -1),
    )
    if "branch_direction" in table and branch != "bifurcated":
        raise SceneError("analysis.branch_direction", 'is used only with branch = "bifurcated"')
    return Continuation(lambda_max, lambda_min, max_steps, ds, ds_min, ds_max, branch, direction)


__all__ = ["ANALYSIS_KEYS", "parse_analysis"]
