"""Start-up cost of the ``fenics-rods`` command (numbers for the README, never asserted).

Each command runs in a fresh process (best of N wall times): ``check`` of a 20-element
cantilever, ``run`` of it without and with the picture, and the import times of the main
packages (``python -X importtime``, self plus children, of one import of each in a fresh
process). ``--tree DIR`` measures another checkout of fenics_rods (e.g. a worktree of an
older commit) with this venv, for before/after comparisons.

Run: ``.venv/bin/python benchmarks/bench_startup.py [--tree DIR] [--repeat N]``; writes
benchmarks/results/startup.json (with ``--tree``: startup_<name>.json) and, without
``--tree``, the README's ``bench:startup`` section with the previous file's numbers as
"before" when asked (``--before FILE``).
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))
from common import machine, update_readme  # noqa: E402

SCENE = """[rod]
length = 1.0
elements = 20
[rod.stiffness]
EA = 1e4
EI = 1.0
[[bc]]
end = "start"
type = "clamped"
[[load]]
type = "force"
end = "end"
value = [0.0, 2.0, 0.0]
[output]
png = {png}
"""

IMPORTS = ("fenics_rods", "fenics_rods.scene", "fenics_rods.runner", "pyvista")


def wall(cmd: list[str], env: dict, repeat: int, cwd: Path) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True, check=False)
        best = min(best, time.perf_counter() - t0)
        if proc.returncode != 0:
            raise RuntimeError(proc.stderr)
    return best


def import_time(module: str, env: dict) -> float:
    proc = subprocess.run(
        [sys.executable, "-X", "importtime", "-c", f"import {module}"],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    for line in reversed(proc.stderr.splitlines()):
        parts = [p.strip() for p in line.split("|")]
        if len(parts) == 3 and parts[2] == module:
            return int(parts[1]) * 1e-6
    return float("nan")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tree", help="another checkout of fenics_rods to measure")
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--before", help="a startup_*.json to show as 'before' in the README")
    args = parser.parse_args()
    tree = Path(args.tree).resolve() if args.tree else ROOT
    env = os.environ | {"PYTHONPATH": str(tree), "OMP_NUM_THREADS": "1"}
    env["VTK_DEFAULT_OPENGL_WINDOW"] = "vtkEGLRenderWindow"
    results: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for png in ("false", "true"):
            (folder / f"{png}.toml").write_text(SCENE.format(png=png))
        base = [sys.executable, "-m", "fenics_rods"]
        # warm the JIT cache and the OS file cache first
        wall([*base, "run", "true.toml", "--out", "out"], env, 1, folder)
        results["check"] = wall([*base, "check", "false.toml"], env, args.repeat, folder)
        results["run, no picture"] = wall(
            [*base, "run", "false.toml", "--out", "out"], env, args.repeat, folder
        )
        results["run, with picture"] = wall(
            [*base, "run", "true.toml", "--out", "out"], env, args.repeat, folder
        )
    results |= {f"import {m}": import_time(m, env) for m in IMPORTS}
    name = "startup" if args.tree is None else f"startup_{tree.name}"
    stamp = datetime.date.today().isoformat()
    record = {"date": stamp, "machine": machine(), "tree": str(tree), "seconds": results}
    (ROOT / "benchmarks" / "results" / f"{name}.json").write_text(json.dumps(record, indent=1))
    before = json.loads(Path(args.before).read_text())["seconds"] if args.before else None
    lines = [
        f"Measured {stamp} on {machine()}; wall time of a fresh process, best of "
        f"{args.repeat}, warm JIT cache; a 20-element cantilever under a tip force.",
        "",
        "| | before [s] | now [s] |" if before else "| | [s] |",
        "|---|---:|---:|" if before else "|---|---:|",
    ]
    for key, value in results.items():
        lines.append(
            f"| {key} | {before[key]:.2f} | {value:.2f} |" if before else f"| {key} | {value:.2f} |"
        )
    text = "\n".join(lines)
    print(text)
    if args.tree is None:
        update_readme(text, "startup")


if __name__ == "__main__":
    main()
