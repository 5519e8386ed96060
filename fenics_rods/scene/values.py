"""Typed readers of TOML values that raise SceneError naming the key (no DOLFINx)."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from fenics_rods.errors import SceneError

Vec3 = tuple[float, float, float]
SolverValue = str | int | float | bool

POSITIVE = "a positive number"
VECTOR = "a list of 3 finite numbers"
_DIRECTION = "a list of 3 finite numbers that is not the zero vector"


# --------------------------------------------------------------------------- helpers


def is_positive(x: float) -> bool:
    """The test of POSITIVE: x > 0."""
    return x > 0.0


def show(value: object) -> str:
    """Show a value the way it would be written in TOML."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, Mapping):
        return "a table"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(show(v) for v in value) + "]"
    return repr(value)


def listed(value: Vec3 | float | None) -> list[float] | float | None:
    """A vector as a list (for JSON), a number or None as it is."""
    return list(value) if isinstance(value, tuple) else value


def _join(prefix: str, name: object) -> str:
    return f"{prefix}.{name}" if prefix else str(name)


def read_table(value: object, key: str) -> Mapping[str, Any]:
    """Check for a TOML table."""
    if not isinstance(value, Mapping):
        raise SceneError(key, f"must be a table, got {show(value)}")
    return value


def read_array_of_tables(value: object, key: str) -> Sequence[object]:
    """Check for an array of tables, [[key]]."""
    if not isinstance(value, list | tuple):
        raise SceneError(key, f"must be an array of tables (written [[{key}]]), got {show(value)}")
    return value


def check_keys(
    table: Mapping[str, Any], key: str, allowed: Sequence[str], where: str | None = None
) -> None:
    """Refuse a key of table that is not allowed (where: how the table is named)."""
    for name in table:
        if name not in allowed:
            place = where or (f"[{key}]" if key else "the top level")
            raise SceneError(
                _join(key, name),
                f"unknown key; the allowed keys of {place} are: {', '.join(allowed)}",
            )


def require(table: Mapping[str, Any], name: str, key: str, requirement: str) -> Any:
    """table[name], or SceneError naming key.name and what it must be."""
    if name not in table:
        raise SceneError(_join(key, name), f"required: must be {requirement}")
    return table[name]


def read_real(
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
    raise SceneError(key, f"must be {requirement}, got {show(value)}")


def read_integer(value: object, key: str, requirement: str, ok: Callable[[int], bool]) -> int:
    """Check for an integer (not a bool) that satisfies ok."""
    if not isinstance(value, bool) and isinstance(value, int) and ok(value):
        return int(value)
    raise SceneError(key, f"must be {requirement}, got {show(value)}")


def read_bool(value: object, key: str) -> bool:
    """Check for true or false."""
    if not isinstance(value, bool):
        raise SceneError(key, f"must be true or false, got {show(value)}")
    return value


def read_choice(value: object, key: str, allowed: Sequence[str]) -> str:
    """Check for one of the allowed strings."""
    if not isinstance(value, str) or value not in allowed:
        options = ", ".join(f'"{a}"' for a in allowed)
        raise SceneError(key, f"must be one of {options}, got {show(value)}")
    return value


def read_vector(value: object, key: str, requirement: str = VECTOR) -> Vec3:
    """Check for a list of 3 finite numbers."""
    if isinstance(value, list | tuple) and len(value) == 3:
        try:
            x, y, z = (read_real(v, key) for v in value)
        except SceneError:
            pass
        else:
            return (x, y, z)
    raise SceneError(key, f"must be {requirement}, got {show(value)}")


def read_direction(value: object, key: str) -> Vec3:
    """Check for a nonzero 3-vector; return it normalised."""
    v = read_vector(value, key, _DIRECTION)
    size = norm(v)
    if not size > 0.0 or not math.isfinite(size):
        raise SceneError(key, f"must be {_DIRECTION}, got {show(value)}")
    return scaled(v, 1.0 / size)


def dot(a: Sequence[float], b: Sequence[float]) -> float:
    """a . b (compensated sum)."""
    return math.fsum(x * y for x, y in zip(a, b, strict=True))


def norm(a: Sequence[float]) -> float:
    """|a|."""
    return math.hypot(*a)


def cross(a: Sequence[float], b: Sequence[float]) -> Vec3:
    """a x b."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def scaled(a: Sequence[float], s: float) -> Vec3:
    """s a."""
    return (a[0] * s, a[1] * s, a[2] * s)
