"""Typed readers of TOML values that raise SceneError naming the key (no DOLFINx)."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from fenics_rods.errors import SceneError

Vec3 = tuple[float, float, float]
SolverValue = str | int | float | bool

_POSITIVE = "a positive number"
_VECTOR = "a list of 3 finite numbers"
_DIRECTION = "a list of 3 finite numbers that is not the zero vector"


# --------------------------------------------------------------------------- helpers


def _pos(x: float) -> bool:
    return x > 0.0


def _show(value: object) -> str:
    """Show a value the way it would be written in TOML."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, Mapping):
        return "a table"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_show(v) for v in value) + "]"
    return repr(value)


def _listed(value: Vec3 | float | None) -> list[float] | float | None:
    return list(value) if isinstance(value, tuple) else value


def _join(prefix: str, name: object) -> str:
    return f"{prefix}.{name}" if prefix else str(name)


def _table(value: object, key: str) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise SceneError(key, f"must be a table, got {_show(value)}")
    return value


def _array_of_tables(value: object, key: str) -> Sequence[object]:
    if not isinstance(value, list | tuple):
        raise SceneError(key, f"must be an array of tables (written [[{key}]]), got {_show(value)}")
    return value


def _check_keys(
    table: Mapping[str, Any], key: str, allowed: Sequence[str], where: str | None = None
) -> None:
    for name in table:
        if name not in allowed:
            place = where or (f"[{key}]" if key else "the top level")
            raise SceneError(
                _join(key, name),
                f"unknown key; the allowed keys of {place} are: {', '.join(allowed)}",
            )


def _required(table: Mapping[str, Any], name: str, key: str, requirement: str) -> Any:
    if name not in table:
        raise SceneError(_join(key, name), f"required: must be {requirement}")
    return table[name]


def _real(
    value: object,
    key: str,
    requirement: str = "a finite number",
    ok: Callable[[float], bool] | None = None,
) -> float:
    """Check for a finite real number (not a bool) that satisfies ok."""
    if not isinstance(value, bool) and isinstance(value, int | float):
        try:
            x = float(value)
        except OverflowError:
            x = math.inf
        if math.isfinite(x) and (ok is None or ok(x)):
            return x
    raise SceneError(key, f"must be {requirement}, got {_show(value)}")


def _integer(value: object, key: str, requirement: str, ok: Callable[[int], bool]) -> int:
    """Check for an integer (not a bool) that satisfies ok."""
    if not isinstance(value, bool) and isinstance(value, int) and ok(value):
        return int(value)
    raise SceneError(key, f"must be {requirement}, got {_show(value)}")


def _bool(value: object, key: str) -> bool:
    if not isinstance(value, bool):
        raise SceneError(key, f"must be true or false, got {_show(value)}")
    return value


def _choice(value: object, key: str, allowed: Sequence[str]) -> str:
    if not isinstance(value, str) or value not in allowed:
        options = ", ".join(f'"{a}"' for a in allowed)
        raise SceneError(key, f"must be one of {options}, got {_show(value)}")
    return value


def _vector(value: object, key: str, requirement: str = _VECTOR) -> Vec3:
    if isinstance(value, list | tuple) and len(value) == 3:
        try:
            x, y, z = (_real(v, key) for v in value)
        except SceneError:
            pass
        else:
            return (x, y, z)
    raise SceneError(key, f"must be {requirement}, got {_show(value)}")


def _direction(value: object, key: str) -> Vec3:
    v = _vector(value, key, _DIRECTION)
    size = _norm(v)
    if not size > 0.0 or not math.isfinite(size):
        raise SceneError(key, f"must be {_DIRECTION}, got {_show(value)}")
    return _scaled(v, 1.0 / size)


def _dot(a: Sequence[float], b: Sequence[float]) -> float:
    return math.fsum(x * y for x, y in zip(a, b, strict=True))


def _norm(a: Sequence[float]) -> float:
    return math.hypot(*a)


def _cross(a: Sequence[float], b: Sequence[float]) -> Vec3:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _scaled(a: Sequence[float], s: float) -> Vec3:
    return (a[0] * s, a[1] * s, a[2] * s)
