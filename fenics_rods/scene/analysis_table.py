"""The [analysis] table: what is solved (static, modal, dynamic, buckling) and how (no
DOLFINx)."""

from __future__ import annotations

from fenics_rods.errors import SceneError
from fenics_rods.scene.schema import ANALYSES, INTEGRATORS, PRINCIPLES, STABILITY, Analysis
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


def parse_analysis(value: object) -> Analysis:
    table = read_table(value, "analysis")
    check_keys(table, "analysis", ANALYSIS_KEYS)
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
    principle = read_choice(table.get("principle", "auto"), "analysis.principle", PRINCIPLES)
    stability = read_choice(
        table.get("stability", "final" if kind == "static" else "off"),
        "analysis.stability",
        STABILITY,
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
        **dynamic,
    )


__all__ = ["ANALYSIS_KEYS", "parse_analysis"]
