"""The composition root: scene -> mesh -> model -> solver -> result files (the only package
that knows both scenes and DOLFINx).

build (scene -> curve, mesh, model), static (static and the static part of modal runs),
modal (the modes), dynamic (time integration), picture (rod.png), result (the result object
and the summary's shared parts), dispatch (run).
"""

from fenics_rods.runner.build import build_curve, build_mesh, build_model, section_inertia
from fenics_rods.runner.dispatch import run
from fenics_rods.runner.result import RunResult

__all__ = ["RunResult", "build_curve", "build_mesh", "build_model", "run", "section_inertia"]
