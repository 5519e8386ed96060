"""The study grid: ``--vary KEY=V1,V2,...`` specs, scene overrides and their Cartesian product.

Every grid point is a scene file with some keys replaced, validated by the normal scene parser
(fenics_rods.scene.parse_scene), so a bad value is reported with its key before anything runs.
"""

from __future__ import annotations

import copy
import itertools
import os
import re
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from fenics_rods.errors import SceneError
from fenics_rods.scene import Scene, load_scene, parse_scene

#: short --vary keys and the scene paths they stand for
SHORT_KEYS: dict[str, str] = {
    "elements": "rod.elements",
    "dt": "analysis.dt",
    "integrator": "analysis.integrator",
    "load_steps": "analysis.load_steps",
    "quadrature_degree": "discretisation.quadrature_degree",
    "axial": "discretisation.axial",
    "grading": "rod.grading",
    "principle": "analysis.principle",
    "rho_inf": "analysis.rho_inf",
}
#: the parameters a study refines: the mesh (h ~ 1/elements) and the time step
ELEMENTS, DT = "rod.elements", "analysis.dt"

_SEGMENT = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+)\])?")


@dataclass(frozen=True)
class Vary:
    """One ``--vary``: the scene path, the label it is shown with, and its values."""

    path: str
    label: str
    values: tuple[Any, ...]


@dataclass(frozen=True)
class GridPoint:
    """One run of a study: its index, the varied values (by label) and the scene."""

    index: int
    params: dict[str, Any]
    scene: Scene

    @property
    def elements(self) -> int:
        return self.scene.rod.elements

    @property
    def dt(self) -> float | None:
        return self.scene.analysis.dt


@dataclass(frozen=True)
class Grid:
    """The varied parameters and the validated grid points, in Cartesian-product order."""

    varies: tuple[Vary, ...]
    points: tuple[GridPoint, ...]
    base: Scene

    @property
    def labels(self) -> list[str]:
        return [v.label for v in self.varies]

    def label_of(self, path: str) -> str | None:
        """The label of a varied scene path, or None if it is not varied."""
        return next((v.label for v in self.varies if v.path == path), None)


def parse_vary(spec: str) -> Vary:
    """``KEY=V1,V2,...`` -> Vary. Values are TOML values (a bare word is a string).

    Raises:
        SceneError: with key ``--vary`` (or ``--vary KEY``) for a malformed spec.
    """
    key, sep, raw = spec.partition("=")
    key = key.strip()
    if not sep or not key:
        raise SceneError("--vary", f"expected KEY=V1,V2,... (e.g. elements=8,16,32), got {spec!r}")
    if key in SHORT_KEYS:
        path = SHORT_KEYS[key]
    elif "." in key:
        for part in key.split("."):
            if _SEGMENT.fullmatch(part) is None:
                raise SceneError(f"--vary {key}", "is not a dotted scene path such as rod.elements")
        path = key
    else:
        raise SceneError(
            f"--vary {key}",
            f"unknown key; short keys are {', '.join(SHORT_KEYS)}, or give a dotted scene path "
            "such as rod.stiffness.EA",
        )
    label = next((short for short, p in SHORT_KEYS.items() if p == path), path)
    texts = _split(raw)
    if not texts or any(not t for t in texts):
        raise SceneError(f"--vary {key}", f"needs a comma-separated list of values, got {raw!r}")
    values = tuple(_value(t) for t in texts)
    if len(set(map(repr, values))) != len(values):
        raise SceneError(f"--vary {key}", f"a value is given twice in {raw!r}")
    return Vary(path, label, values)


def build_grid(source: str | os.PathLike[str], specs: Sequence[str]) -> Grid:
    """Read the scene file and validate every grid point of the Cartesian product of specs.

    Raises:
        SceneError: a malformed --vary, a key varied twice, or a grid point the scene parser
            refuses (its message names the scene key and the value).
    """
    base = load_scene(source)  # the file itself must be valid
    name = os.fspath(source)
    with open(name, "rb") as stream:
        data = tomllib.load(stream)
    if not specs:
        raise SceneError("--vary", "at least one --vary KEY=V1,V2,... is needed")
    varies = tuple(parse_vary(s) for s in specs)
    paths = [v.path for v in varies]
    for v in varies:
        if paths.count(v.path) > 1:
            raise SceneError(f"--vary {v.label}", "is given more than once")
    points = []
    for index, values in enumerate(itertools.product(*(v.values for v in varies))):
        variant = copy.deepcopy(data)
        for vary, value in zip(varies, values, strict=True):
            _set(variant, vary.path, value)
        try:
            scene = parse_scene(variant, source=name)
        except SceneError as err:
            where = ", ".join(
                f"{v.label} = {_show(x)}" for v, x in zip(varies, values, strict=True)
            )
            raise SceneError(err.key, f"{err.message} (grid point {where})") from None
        params = {v.label: x for v, x in zip(varies, values, strict=True)}
        points.append(GridPoint(index, params, scene))
    return Grid(varies, tuple(points), base)


def _split(raw: str) -> list[str]:
    """Split at the commas outside brackets and quotes."""
    parts, depth, quote, current = [], 0, "", []
    for ch in raw:
        if quote:
            quote = "" if ch == quote else quote
        elif ch in "\"'":
            quote = ch
        elif ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
        elif ch == "," and depth == 0:
            parts.append("".join(current).strip())
            current = []
            continue
        current.append(ch)
    parts.append("".join(current).strip())
    return parts


def _value(text: str) -> Any:
    """A TOML value (8 -> int, 1e-3 -> float, true, [1, 0, 0], "s"), else the bare string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def _show(value: Any) -> str:
    return repr(value) if isinstance(value, str) else str(value)


def _set(data: dict, path: str, value: Any) -> None:
    """Set a dotted path (``rod.stiffness.EA``, ``load[0].value``), creating missing tables."""
    node: Any = data
    parts = path.split(".")
    for depth, part in enumerate(parts):
        match = _SEGMENT.fullmatch(part)
        assert match is not None  # parse_vary checked the path
        name, index = match.group(1), match.group(2)
        last = depth == len(parts) - 1
        if not isinstance(node, Mapping):
            where = ".".join(parts[:depth])
            raise SceneError(f"--vary {path}", f"{where} is not a table in the scene")
        if index is None:
            if last:
                node[name] = value
            else:
                node = node.setdefault(name, {})
            continue
        items = node.get(name)
        if not isinstance(items, list) or int(index) >= len(items):
            count = len(items) if isinstance(items, list) else 0
            raise SceneError(f"--vary {path}", f"the scene has {count} [[{name}]] entries")
        if last:
            items[int(index)] = value
        else:
            node = items[int(index)]


__all__ = ["DT", "ELEMENTS", "SHORT_KEYS", "Grid", "GridPoint", "Vary", "build_grid", "parse_vary"]
