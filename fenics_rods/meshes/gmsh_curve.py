"""Centrelines from gmsh geometry files (.geo, .brep, .step, .stp), exact to round-off.

The file is read with the gmsh Python API (the optional extra ``fenics_rods[geometry]``,
imported only when a file is read). Its free curves (those that bound no surface) must form one
open path: a single curve, or curves joined end to end, which are ordered and oriented into one
chain. The chain is then sampled at the curves' own parametrisations (``gmsh.model.getValue``),
not through a mesh, into a :class:`~fenics_rods.meshes.parametric.ParametricCurve`: Chebyshev
series in the true arc length, exact to round-off on lines, circles, ellipses and between
spline knots.

Only positions are taken from gmsh: ``getDerivative`` and ``getSecondDerivative`` are finite
differences for the built-in (.geo) kernel (errors 1e-8 and 1 on a circle with gmsh 4.15), and
the second derivative is one for OpenCASCADE curves too.
"""

from __future__ import annotations

import itertools
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from types import ModuleType

import numpy as np
from numpy.typing import ArrayLike

from fenics_rods.meshes.parametric import ParametricCurve, Segment

__all__ = ["GEOMETRY_SUFFIXES", "ParametricCurve", "read_gmsh_curve"]

#: File suffixes read through gmsh (fenics_rods.meshes.files.read_curve reads others as points).
GEOMETRY_SUFFIXES = (".geo", ".brep", ".step", ".stp")

_counter = itertools.count()


def _import_gmsh() -> ModuleType:
    what = "reading gmsh geometry files (" + ", ".join(GEOMETRY_SUFFIXES) + ") needs"
    try:
        import gmsh
    except ImportError as err:
        raise ImportError(
            f"{what} the gmsh Python package: pip install fenics_rods[geometry] ({err})"
        ) from err
    except OSError as err:  # the wheel's library did not load
        raise ImportError(
            f"{what} gmsh's system libraries (libGLU, libXrender, libXcursor, libXft, "
            f"libXinerama; scripts/setup.sh installs them): {err}"
        ) from err
    return gmsh


@contextmanager
def _gmsh_model() -> Iterator[ModuleType]:
    """A fresh, silent gmsh model; gmsh's state before is restored after.

    gmsh is initialised here (without reading the user's gmshrc, without a SIGINT handler)
    and finalised after, unless the caller had initialised it: then a new model is added and
    removed, and the caller's current model and terminal option are restored.
    """
    gmsh = _import_gmsh()
    owner = not gmsh.isInitialized()
    if owner:
        gmsh.initialize(readConfigFiles=False, interruptible=False)
        previous, terminal = None, None
    else:
        previous = gmsh.model.getCurrent()
        terminal = gmsh.option.getNumber("General.Terminal")
    gmsh.option.setNumber("General.Terminal", 0)
    name = f"fenics_rods_curve_{os.getpid()}_{next(_counter)}"
    gmsh.model.add(name)
    try:
        yield gmsh
    finally:
        if owner:
            gmsh.finalize()
        else:
            gmsh.model.setCurrent(name)
            gmsh.model.remove()
            if previous in gmsh.model.list():
                gmsh.model.setCurrent(previous)
            gmsh.option.setNumber("General.Terminal", terminal)


def _free_curves(gmsh: ModuleType) -> list[int]:
    """Tags of the curves that bound no surface, ascending."""
    return sorted(
        t for _, t in gmsh.model.getEntities(1) if len(gmsh.model.getAdjacencies(1, t)[0]) == 0
    )


def _segment(gmsh: ModuleType, tag: int, reverse: bool) -> Segment:
    """r(t), t in [0, 1], of a gmsh curve along (or against) its parametrisation."""
    (lo,), (hi,) = gmsh.model.getParametrizationBounds(1, tag)
    if not (np.isfinite(lo) and np.isfinite(hi) and hi > lo):
        raise ValueError(f"curve {tag} has an unbounded parametrisation [{lo}, {hi}]")
    a, b = (hi, lo) if reverse else (lo, hi)

    def r(t: np.ndarray) -> np.ndarray:
        u = a + (b - a) * np.asarray(t, dtype=np.float64)
        return np.asarray(gmsh.model.getValue(1, tag, u.tolist())).reshape(-1, 3)

    return r


def _chain(gmsh: ModuleType, tags: list[int]) -> list[tuple[int, bool]]:
    """Order and orient the curves into one open path: [(tag, reversed), ...].

    Curve ends are the same vertex when they share a gmsh point or lie within 1e-9 of the
    geometry's size of each other. The path follows the direction of the curve with the
    smallest tag.
    """
    ends = np.array([_segment(gmsh, t, False)(np.array([0.0, 1.0])) for t in tags])  # (m, 2, 3)
    flat = ends.reshape(-1, 3)
    # round-off grows with the coordinates, so their size counts too
    gap = 1e-9 * (max(float(np.ptp(flat, axis=0).max()), float(np.abs(flat).max())) or 1.0)
    # each end's gmsh point, if any: the boundary point nearest to it
    labels: list[int | None] = [None] * flat.shape[0]
    for c, t in enumerate(tags):
        for _, p in gmsh.model.getBoundary([(1, t)], combined=False):
            x = np.asarray(gmsh.model.getValue(0, abs(p), []))
            labels[2 * c + int(np.argmin(np.linalg.norm(ends[c] - x, axis=1)))] = abs(p)
    # union-find over the 2m curve ends
    parent = list(range(2 * len(tags)))

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    distance = np.linalg.norm(flat[:, None] - flat[None], axis=2)
    tag = np.array([-1 if p is None else p for p in labels])
    meet = (distance <= gap) | ((tag[:, None] == tag[None]) & (tag[:, None] >= 0))
    for i, j in np.argwhere(np.triu(meet, 1)):
        parent[root(int(i))] = root(int(j))
    vertex = [root(i) for i in range(flat.shape[0])]
    degree: dict[int, list[int]] = {}
    for i, v in enumerate(vertex):
        degree.setdefault(v, []).append(tags[i // 2])
    for v, curves in degree.items():
        if len(curves) > 2:
            where = np.round(flat[v], 6).tolist()
            names = ", ".join(str(c) for c in sorted(curves))
            raise ValueError(
                f"curves {names} branch at {where}: a centreline must be one path, without branches"
            )
    # walk from a vertex with one curve end
    free = [v for v, curves in degree.items() if len(curves) == 1]
    if not free:
        where = np.round(flat[0], 6).tolist()
        raise ValueError(
            f"the curve is closed (it returns to {where}): a closed centreline cannot be read "
            'from a file yet (rod.shape = "ring" gives a closed circle)'
        )
    path: list[tuple[int, bool]] = []
    used = [False] * len(tags)
    v = free[0]
    while True:
        nxt = [
            i for i in range(len(tags)) if not used[i] and v in (vertex[2 * i], vertex[2 * i + 1])
        ]
        if not nxt:
            break
        i = nxt[0]
        used[i] = True
        reverse = vertex[2 * i] != v
        path.append((tags[i], reverse))
        v = vertex[2 * i] if reverse else vertex[2 * i + 1]
    if not all(used):
        apart = [tags[i] for i in range(len(tags)) if not used[i]]
        joined = [t for t, _ in path]
        inside = np.repeat(used, 2)
        d = distance[np.ix_(inside, ~inside)].min()
        raise ValueError(
            f"the curves do not join into one path: curves {joined} and {apart} are apart (their "
            f"nearest ends are {d:.3g} apart)"
        )
    if dict(path)[min(tags)]:  # the smallest tag runs backwards: turn the path round
        path = [(t, not r) for t, r in reversed(path)]
    return path


def read_gmsh_curve(
    path: str | os.PathLike[str],
    *,
    normal: ArrayLike | None = None,
    angle_tolerance: float = 1e-6,
) -> ParametricCurve:
    """The centreline of a gmsh geometry file (.geo, .brep, .step, .stp), exact to round-off.

    The file's free curves (curves that bound no surface; points, surfaces and volumes are
    ignored) must form one open path: one curve, or curves joined end to end (sharing a point,
    or with ends within 1e-9 of the geometry's size), with a continuous tangent (a turn below
    ``angle_tolerance`` where they meet). They are ordered and oriented into a chain that
    follows the direction of the curve with the smallest tag, and sampled at their own
    parametrisation into a :class:`ParametricCurve` (arc length, frame and curvature there).

    A .geo file is a gmsh script and runs as one. OpenCASCADE converts STEP coordinates to
    millimetres by default (gmsh's option Geometry.OCCTargetUnit).

    Args:
        path: the file.
        normal: the first section axis at the start (projected orthogonal to the tangent).
        angle_tolerance: the largest tangent turn [rad] taken as smooth.

    Raises:
        ImportError: gmsh is not installed (``pip install fenics_rods[geometry]``).
        FileNotFoundError: no such file.
        ValueError: gmsh cannot read the file, or it has no free curve, or its curves branch,
            leave a gap, meet at a corner or close into a loop.
    """
    name = os.fspath(path)
    suffix = Path(name).suffix.lower()
    if suffix not in GEOMETRY_SUFFIXES:
        raise ValueError(f"{name!r} is not a gmsh geometry file ({', '.join(GEOMETRY_SUFFIXES)})")
    if not Path(name).is_file():
        raise FileNotFoundError(f"no such file: {name!r}")
    with _gmsh_model() as gmsh:
        try:
            gmsh.merge(name)
        except Exception as err:  # gmsh raises a bare Exception with its last error
            raise ValueError(f"gmsh cannot read {name!r}: {err}") from None
        tags = _free_curves(gmsh)
        if not tags:
            raise ValueError(
                f"{name!r} holds no curve outside surfaces (the edges of surfaces and volumes "
                "are not taken as centrelines)"
            )
        try:
            chain = _chain(gmsh, tags)
            curve = ParametricCurve(
                [_segment(gmsh, t, r) for t, r in chain],
                normal=normal,
                angle_tolerance=angle_tolerance,
                labels=[f"curve {t}" for t, _ in chain],
            )
        except ValueError as err:
            raise ValueError(f"{name!r}: {err}") from None
    curve.source = name
    curve.chain = tuple(chain)
    return curve
