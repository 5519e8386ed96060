"""The plane a scene is solved in: found from its loads and targets, or given (no DOLFINx)."""

from __future__ import annotations

from collections.abc import Sequence

from fenics_rods.errors import SceneError
from fenics_rods.scene.schema import BC, PLANAR_TOL, VECTOR_LOADS, Load, Rod
from fenics_rods.scene.values import Vec3, cross, dot, norm, scaled, show


def scene_plane(rod: Rod, bcs: Sequence[BC], loads: Sequence[Load]) -> Vec3 | None:
    """The plane normal determined by the scene's moments, or else by its in-plane vectors."""
    spun = [ld for ld in loads if ld.type == "centrifugal" and norm(ld.value) > 0]
    for load in spun:  # planar only about a spin normal to the plane of the rod and its centre
        n = scaled(load.value, 1.0 / norm(load.value))
        arm = tuple(o - c for o, c in zip(rod.origin, load.center, strict=True))
        if abs(dot(rod.direction, n)) > PLANAR_TOL or abs(dot(arm, n)) > PLANAR_TOL * max(
            norm(arm), rod.length
        ):
            return None
    for load in loads:
        if load.type == "moment" and norm(load.value) > 0:
            n = norm(load.value)
            return (load.value[0] / n, load.value[1] / n, load.value[2] / n)
    vectors = [ld.value for ld in loads if ld.type in VECTOR_LOADS and ld.type != "moment"]
    for bc in bcs:
        if bc.position is not None:
            vectors.append(tuple(p - o for p, o in zip(bc.position, rod.origin, strict=True)))
        if bc.direction is not None:
            vectors.append(bc.direction)
    normal = None
    for v in vectors:
        c = cross(rod.direction, v)
        if norm(c) > 1e-9 * max(norm(v), 1e-300):
            normal = tuple(x / norm(c) for x in c)
            break
    if normal is None and spun:
        normal = scaled(spun[0].value, 1.0 / norm(spun[0].value))
    if normal is None:
        return None
    if any(norm(cross(ld.value, normal)) > PLANAR_TOL * norm(ld.value) for ld in spun):
        return None
    for v in vectors:
        if abs(dot(v, normal)) > PLANAR_TOL * max(norm(v), rod.length):
            return None
    return normal


def given_plane(rod: Rod, bcs: Sequence[BC], loads: Sequence[Load], normal: Vec3) -> Vec3:
    """effects.planar given as a plane normal: the rod, its forces and support targets must
    lie in the plane, its moments normal to it (else SceneError)."""
    vectors = [("rod.direction", rod.direction)]
    for k, ld in enumerate(loads):
        if ld.type in VECTOR_LOADS and ld.type != "moment":
            vectors.append((f"load[{k}].value", ld.value))
        if ld.type == "moment" and norm(cross(ld.value, normal)) > PLANAR_TOL * norm(ld.value):
            raise SceneError(f"load[{k}].value", "a moment must be normal to effects.planar")
    for k, bc in enumerate(bcs):
        if bc.position is not None:
            offset = tuple(p - o for p, o in zip(bc.position, rod.origin, strict=True))
            vectors.append((f"bc[{k}].position", offset))
        if bc.direction is not None:
            vectors.append((f"bc[{k}].direction", bc.direction))
    if rod.shape.kind != "straight":
        raise SceneError("effects.planar", "a plane normal is for straight rods so far")
    for key, v in vectors:
        if abs(dot(v, normal)) > PLANAR_TOL * max(norm(v), rod.length):
            raise SceneError(
                key, f"does not lie in the plane normal to effects.planar = {show(normal)}"
            )
    return normal


__all__ = ["given_plane", "scene_plane"]
