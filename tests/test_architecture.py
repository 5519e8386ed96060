"""The layout of ../shared/ARCHITECTURE.md, checked on the package's source (ast): the import
direction (direct and transitive), no import cycles, PETSc only in models/solvers/runner, and
`fenics-rods check` without DOLFINx."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "fenics_rods"

#: module (or subpackage) -> what it must not import directly
FORBIDDEN = {
    "scene": {"dolfinx", "petsc4py", "ufl", "fenics_rods.runner", "fenics_rods.models"},
    "meshes.curves": {"dolfinx", "petsc4py", "ufl"},
    "meshes.frames": {"dolfinx", "petsc4py", "ufl"},
    "meshes.spline": {"dolfinx", "petsc4py", "ufl"},
    "meshes.files": {"dolfinx", "petsc4py", "ufl"},
    "meshes.parametric": {"dolfinx", "petsc4py", "ufl", "gmsh"},
    "meshes.gmsh_curve": {"dolfinx", "petsc4py", "ufl"},  # gmsh only inside a function
    "layout": {"dolfinx", "petsc4py", "ufl"},
    "kinematics": {"dolfinx", "petsc4py"},
    "materials": {"dolfinx", "petsc4py"},
    "forms": {
        "dolfinx",
        "petsc4py",
        "fenics_rods.scene",
        "fenics_rods.runner",
        "fenics_rods.models",
    },
    "models": {"fenics_rods.scene", "fenics_rods.runner", "petsc4py"},
    "models.description": {"dolfinx", "ufl", "petsc4py"},
    "solvers": {
        "fenics_rods.scene",
        "fenics_rods.forms.four_field",
        "fenics_rods.forms.mixed",
        "fenics_rods.models.four_field",
        "fenics_rods.models.mixed",
        "fenics_rods.runner",
    },
    "recovery": {"dolfinx", "petsc4py", "ufl"},
    "rotations": {"dolfinx", "petsc4py", "ufl"},
    "sections": {"dolfinx", "petsc4py", "ufl"},
    "io": {"fenics_rods.scene", "fenics_rods.runner", "petsc4py"},
    "render": {"dolfinx", "fenics_rods.scene", "fenics_rods.runner", "petsc4py"},
    "render_geometry": {"dolfinx", "petsc4py", "ufl", "pyvista"},
    "references": {"dolfinx", "ufl", "petsc4py"},
    "runner": {"fenics_rods.cli"},
    "resultants": {"fenics_rods.scene", "fenics_rods.runner", "petsc4py"},
    "sampling": {"fenics_rods.scene", "fenics_rods.runner", "petsc4py"},
    # the study drives runner.run and samples solved models through fenics_rods.sampling;
    # only study.measure (the solvers' PETSc event log) touches the solvers
    "study": {"dolfinx", "petsc4py", "ufl"},
}

#: module (or subpackage) -> what it must not reach through any chain of imports
FORBIDDEN_TRANSITIVELY = {
    "scene": {"dolfinx", "petsc4py", "ufl", "basix", "pyvista", "gmsh"},
    "models.description": {"dolfinx", "petsc4py", "ufl", "basix"},
    "meshes.curves": {"dolfinx", "petsc4py", "ufl"},
    "meshes.spline": {"dolfinx", "petsc4py", "ufl"},
    "forms": {"petsc4py", "slepc4py"},
    "render_geometry": {"dolfinx", "petsc4py", "ufl", "pyvista"},
    "cli": {"dolfinx", "petsc4py", "pyvista"},  # at import: run/check import what they need
}

#: the only parts of the package that may import PETSc (or SLEPc) themselves
PETSC_HOMES = ("models", "solvers", "runner")


def imports(path: Path, top_level_only: bool = False) -> set[str]:
    """Modules a file imports (all of them, or only those at module level)."""
    tree = ast.parse(path.read_text())
    nodes = tree.body if top_level_only else ast.walk(tree)
    names: set[str] = set()
    for node in nodes:
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
            names |= {f"{node.module}.{a.name}" for a in node.names}
        elif top_level_only and isinstance(node, ast.If | ast.Try):
            for sub in ast.walk(node):  # guarded module-level imports
                if isinstance(sub, ast.Import):
                    names |= {a.name for a in sub.names}
                elif isinstance(sub, ast.ImportFrom) and sub.module:
                    names.add(sub.module)
    return names


def module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE).with_suffix("")
    parts = [p for p in rel.parts if p != "__init__"]
    return ".".join(parts)


MODULES = {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def owned(name: str, owner: str) -> bool:
    return name == owner or name.startswith(owner + ".")


def internal(imported: str) -> str | None:
    """The package module an import names (a module or a name in one), or None."""
    if not imported.startswith("fenics_rods"):
        return None
    name = imported.removeprefix("fenics_rods").removeprefix(".")
    while name and name not in MODULES:
        name = name.rpartition(".")[0]
    return name


def graph(top_level_only: bool) -> dict[str, set[str]]:
    """module -> the package modules it imports (the package itself: "")."""
    out: dict[str, set[str]] = {}
    for name, path in MODULES.items():
        deps = {internal(i) for i in imports(path, top_level_only)} - {None, name}
        # importing fenics_rods.a.b runs fenics_rods/__init__ and fenics_rods/a/__init__
        out[name] = {d for d in deps if d is not None}
    return out


def test_import_direction():
    broken = []
    for name, path in MODULES.items():
        for owner, banned in FORBIDDEN.items():
            if owned(name, owner):
                for imp in imports(path):
                    if any(imp == b or imp.startswith(b + ".") for b in banned):
                        broken.append(f"{name} imports {imp}")
    assert not broken, broken


def test_petsc_only_in_models_solvers_and_the_runner():
    broken = [
        f"{name} imports {imp}"
        for name, path in MODULES.items()
        if not any(owned(name, home) for home in PETSC_HOMES)
        for imp in imports(path)
        if imp.split(".")[0] in ("petsc4py", "slepc4py")
    ]
    assert not broken, broken


def reach(start: str, edges: dict[str, set[str]]) -> set[str]:
    """Package modules reachable from start (the parents of each, which Python runs first,
    included)."""
    seen, todo = set(), [start]
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        parts = name.split(".")
        todo += [".".join(parts[:k]) for k in range(len(parts))] + list(edges.get(name, ()))
    return seen


def test_import_direction_holds_transitively():
    """What a module reaches through any chain of module-level imports."""
    edges = graph(top_level_only=True)
    broken = []
    for owner, banned in FORBIDDEN_TRANSITIVELY.items():
        for name in MODULES:
            if not owned(name, owner):
                continue
            for module in reach(name, edges):
                for imp in imports(MODULES[module], top_level_only=True):
                    if imp.split(".")[0] in banned:
                        broken.append(f"{name} reaches {imp} through {module}")
    assert not broken, sorted(set(broken))


def test_no_import_cycles():
    """No cycle between the package's modules, counting imports inside functions too (a
    function-local import both ways is a cycle all the same)."""
    edges = graph(top_level_only=False)
    cycles = []
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(name: str) -> None:
        state[name] = 1
        stack.append(name)
        for dep in sorted(edges.get(name, ())):
            if dep == "" or owned(name, dep):  # a package's own __init__ and parents
                continue
            if state.get(dep) == 1:
                cycles.append(stack[stack.index(dep) :] + [dep])
            elif dep not in state:
                visit(dep)
        stack.pop()
        state[name] = 2

    for name in sorted(edges):
        if name not in state:
            visit(name)
    assert not cycles, [" -> ".join(c) for c in cycles]


def test_check_runs_without_dolfinx(tmp_path):
    """`fenics-rods check` validates and describes a scene without importing DOLFINx."""
    scene = tmp_path / "scene.toml"
    scene.write_text(
        "[rod]\nlength = 1.0\nelements = 8\n[rod.stiffness]\nEA = 1e4\nEI = 1.0\nGJ = 0.7\n"
        '[[bc]]\nend = "start"\ntype = "clamped"\n'
        '[[load]]\ntype = "moment"\nend = "end"\nvalue = [1.0, 0.5, 2.0]\n'
    )
    code = (
        "import sys\nfrom fenics_rods.cli import main\n"
        f"status = main(['check', {str(scene)!r}])\n"
        "heavy = ('dolfinx', 'petsc4py', 'ufl', 'pyvista')\n"
        "loaded = sorted(m for m in heavy if m in sys.modules)\n"
        "print('LOADED', loaded, status)\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=False
    )
    assert proc.returncode == 0, proc.stderr
    assert "LOADED [] 0" in proc.stdout, proc.stdout
    assert '"principle": "mixed"' in proc.stdout


def test_only_the_cli_reads_argv_or_configures_logging():
    for name, path in MODULES.items():
        if name in ("cli", "__main__"):
            continue
        text = path.read_text()
        assert "sys.argv" not in text, path
        assert "basicConfig" not in text and "StreamHandler" not in text, path
        assert "print(" not in text, path
