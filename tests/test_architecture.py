"""The import direction of ../shared/ARCHITECTURE.md, checked on the package's source (ast)."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "fenics_rods"

#: module (or subpackage) -> what it must not import
FORBIDDEN = {
    "scene": {"dolfinx", "petsc4py", "ufl", "fenics_rods.runner", "fenics_rods.model"},
    "meshes.curves": {"dolfinx", "petsc4py", "ufl"},
    "meshes.parametric": {"dolfinx", "petsc4py", "ufl", "gmsh"},
    "meshes.gmsh_curve": {"dolfinx", "petsc4py", "ufl"},  # gmsh only inside a function
    "kinematics": {"dolfinx", "petsc4py"},
    "materials": {"dolfinx", "petsc4py"},
    "forms": {"petsc4py", "fenics_rods.scene", "fenics_rods.runner", "fenics_rods.model"},
    "forms.four_field": {"dolfinx"},  # pure UFL (the contract names DOLFINx types only)
    "forms.loads": {"dolfinx"},
    "solvers": {
        "fenics_rods.scene",
        "fenics_rods.forms.four_field",
        "fenics_rods.forms.mixed",
        "fenics_rods.model",
        "fenics_rods.model_mixed",
    },
    "model": {"fenics_rods.scene", "fenics_rods.runner", "petsc4py"},
    "model_mixed": {"fenics_rods.scene", "fenics_rods.runner", "petsc4py"},
    "forms.mixed": {"dolfinx"},  # pure UFL
    "recovery": {"dolfinx", "petsc4py", "ufl"},
    "rotations": {"dolfinx", "petsc4py", "ufl"},
    "sections": {"dolfinx", "petsc4py", "ufl"},
    "io": {"fenics_rods.scene", "fenics_rods.runner"},
    "render": {"dolfinx", "fenics_rods.scene", "fenics_rods.runner"},
    "references": {"dolfinx", "ufl", "petsc4py"},
    "runner": {"fenics_rods.cli"},
    "resultants": {"fenics_rods.scene", "fenics_rods.runner", "petsc4py"},
    # the study drives runner.run and samples solved models through fenics_rods.sampling;
    # only study.measure (PETSc's event log) touches PETSc, none of it DOLFINx
    "study.solution": {"dolfinx", "petsc4py", "ufl"},
    "sampling": {"fenics_rods.scene", "fenics_rods.runner", "petsc4py"},
    "study.grid": {"dolfinx", "petsc4py", "ufl"},
    "study.reference": {"dolfinx", "petsc4py", "ufl"},
    "study.errors": {"dolfinx", "petsc4py", "ufl"},
    "study.report": {"dolfinx", "petsc4py", "ufl"},
    "study.plot": {"dolfinx", "petsc4py", "ufl"},
    "study.measure": {"dolfinx", "ufl", "fenics_rods.scene"},
}


def imports(path: Path) -> set[str]:
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


def module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE).with_suffix("")
    parts = [p for p in rel.parts if p != "__init__"]
    return ".".join(parts)


def test_import_direction():
    broken = []
    for path in sorted(PACKAGE.rglob("*.py")):
        name = module_name(path)
        for owner, banned in FORBIDDEN.items():
            if name == owner or name.startswith(owner + "."):
                for imp in imports(path):
                    if any(imp == b or imp.startswith(b + ".") for b in banned):
                        broken.append(f"{name} imports {imp}")
    assert not broken, broken


def test_only_the_cli_reads_argv_or_configures_logging():
    for path in sorted(PACKAGE.rglob("*.py")):
        if module_name(path) in ("cli", "__main__"):
            continue
        text = path.read_text()
        assert "sys.argv" not in text, path
        assert "basicConfig" not in text and "StreamHandler" not in text, path
        assert "print(" not in text, path
