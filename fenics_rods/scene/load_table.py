"""The [[load]] tables (and [[initial.load]]): point, distributed, gravity and centrifugal
loads, with their factor over time (no DOLFINx)."""

from __future__ import annotations

import math

from fenics_rods.errors import SceneError
from fenics_rods.scene.schema import ENDS, LOAD_TYPES, POINT_LOADS, VECTOR_LOADS, Load
from fenics_rods.scene.values import (
    VECTOR,
    Vec3,
    check_keys,
    read_array_of_tables,
    read_choice,
    read_real,
    read_table,
    read_vector,
    require,
    show,
)

_LOAD_KEYS = ("type", "end", "value", "at", "follower", "time_factor", "omega", "center")


def parse_loads(value: object, prefix: str = "load") -> tuple[Load, ...]:
    entries = read_array_of_tables(value, prefix)
    loads = []
    types = ", ".join(f'"{t}"' for t in LOAD_TYPES)
    ends = ", ".join(f'"{e}"' for e in ENDS)
    for k, raw in enumerate(entries):
        key = f"{prefix}[{k}]"
        table = read_table(raw, key)
        check_keys(table, key, _LOAD_KEYS)
        kind = read_choice(
            require(table, "type", key, f"one of {types}"), f"{key}.type", LOAD_TYPES
        )
        end = at = None
        if "at" in table:
            if kind not in ("force", "moment"):
                raise SceneError(
                    f"{key}.at", f"is allowed only for a force or a moment, not for a {kind}"
                )
            if "end" in table:
                raise SceneError(f"{key}.at", "give either end or at (an arc length), not both")
            at = read_real(table["at"], f"{key}.at", "an arc length S >= 0", lambda x: x >= 0)
        elif kind in POINT_LOADS:
            end = read_choice(
                require(table, "end", key, f"one of {ends} for a {kind} (or at = S)"),
                f"{key}.end",
                ENDS,
            )
        elif "end" in table:
            raise SceneError(
                f"{key}.end",
                f"is allowed only for the point loads force, moment and torque, not for {kind}",
            )
        for name in ("omega", "center"):
            if name in table and kind != "centrifugal":
                raise SceneError(
                    f"{key}.{name}", f"is used only with a centrifugal load, not a {kind}"
                )
        load_value: Vec3 | float
        center = None
        if kind == "centrifugal":  # rho A omega x (omega x (r - c)), outward from the axis
            if "value" in table:
                raise SceneError(f"{key}.value", "a centrifugal load takes omega (and center)")
            load_value = read_vector(require(table, "omega", key, VECTOR), f"{key}.omega")
            center = read_vector(table.get("center", (0.0, 0.0, 0.0)), f"{key}.center")
        elif kind in VECTOR_LOADS:
            load_value = read_vector(require(table, "value", key, VECTOR), f"{key}.value")
        else:
            load_value = read_real(require(table, "value", key, "a finite number"), f"{key}.value")
        follower = table.get("follower", False)
        if not isinstance(follower, bool):
            raise SceneError(f"{key}.follower", f"must be true or false, got {show(follower)}")
        if "follower" in table and kind != "moment":
            raise SceneError(f"{key}.follower", f"is used only with a moment, not a {kind}")
        factor = None
        if "time_factor" in table:
            factor = _time_factor(table["time_factor"], f"{key}.time_factor")
        loads.append(
            Load(
                type=kind,
                end=end,
                value=load_value,
                follower=follower,
                at=at,
                time_factor=factor,
                center=center,
            )
        )
    return tuple(loads)


def _time_factor(value: object, key: str) -> tuple[tuple[float, float], ...]:
    """[[t0, f0], [t1, f1], ...]: finite pairs, times strictly increasing."""
    what = "a list of [t, f] pairs of finite numbers with increasing times"
    if not isinstance(value, list) or not value:
        raise SceneError(key, f"must be {what}, got {show(value)}")
    pairs = []
    for i, pair in enumerate(value):
        if not isinstance(pair, list) or len(pair) != 2:
            raise SceneError(f"{key}[{i}]", f"must be a pair [t, f], got {show(pair)}")
        t = read_real(pair[0], f"{key}[{i}][0]", "a finite time", math.isfinite)
        f = read_real(pair[1], f"{key}[{i}][1]", "a finite factor", math.isfinite)
        if pairs and t <= pairs[-1][0]:
            raise SceneError(f"{key}[{i}]", f"times must increase: {t} after {pairs[-1][0]}")
        pairs.append((t, f))
    return tuple(pairs)


__all__ = ["parse_loads"]
