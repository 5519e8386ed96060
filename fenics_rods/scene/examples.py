"""Scene dictionaries of the rods the tests, demos and benchmarks share (parse them with
:func:`fenics_rods.scene.parse_scene`): one definition of each, so that a benchmark measures
the scene a test verifies."""

from __future__ import annotations

import copy

from fenics_rods.sections import rectangle_torsion_constant


def cantilever(
    elements: int = 64,
    EA: float = 1e4,
    EI: float = 1.0,
    GJ: float | None = None,
    loads: list[dict] | None = None,
    direction: tuple[float, float, float] = (1.0, 0.0, 0.0),
    **extra: dict,
) -> dict:
    """A rod of length 1 clamped at s = 0 (its end free unless ``extra`` says otherwise);
    ``extra`` tables are merged into the scene's (a dict into a dict, anything else
    replaces)."""
    stiffness = {"EA": EA, "EI": EI} | ({"GJ": GJ} if GJ is not None else {})
    data = {
        "rod": {"length": 1.0, "elements": elements, "direction": list(direction)}
        | {"stiffness": stiffness},
        "bc": [{"end": "start", "type": "clamped"}],
        "load": loads or [],
    }
    for key, value in extra.items():
        if isinstance(value, dict) and isinstance(data.get(key), dict):
            data[key] = data[key] | copy.deepcopy(value)
        else:
            data[key] = copy.deepcopy(value)
    return data


def bathe_bolourchi(elements: int, force: float) -> dict:
    """The Bathe-Bolourchi bend: an arc R = 100 of 45 degrees, unit square section,
    E = 1e7, G = E/2 (Saint-Venant J), clamped, a tip force P e3 in 6 load steps
    (reference: :func:`fenics_rods.references.kirchhoff.bathe_bolourchi_bend`)."""
    j = rectangle_torsion_constant(1.0, 1.0)
    return {
        "rod": {
            "shape": "arc",
            "radius": 100.0,
            "angle": 45.0,
            "elements": elements,
            "stiffness": {"EA": 1e7, "EI": 1e7 / 12, "GJ": 0.5e7 * j},
        },
        "bc": [{"end": "start", "type": "clamped"}],
        "load": [{"type": "force", "end": "end", "value": [0.0, 0.0, force]}],
        "analysis": {"load_steps": 6},
    }


__all__ = ["bathe_bolourchi", "cantilever"]
