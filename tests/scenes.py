"""Scene dictionaries shared by the physics tests (parsed with fenics_rods.scene.parse_scene)."""

from __future__ import annotations

import json
import math
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np

from fenics_rods.runner import RunResult, run
from fenics_rods.scene import parse_scene
from fenics_rods.scene.examples import cantilever

REPO = Path(__file__).resolve().parent.parent

#: a heavy rod pinned at the top swinging under gravity (demos/swing.toml), as a template
SWING_TOML = """[rod]
length = 1.0
elements = 16
[rod.stiffness]
EA = {EA}
EI = 1.0
[rod.inertia]
rhoA = 1.0
[[bc]]
end = "start"
type = "pinned"
[[load]]
type = "gravity"
value = [0.0, -10.0, 0.0]
[analysis]
type = "dynamic"
t_end = {t_end}
dt = 0.01
{extra}
[output]
png = false
{output}"""


def strip_stiffness(ratio: float) -> dict:
    """The strip of the lateral-torsional tests: EI1 = ratio about e1 = e_z (bending in the
    x-y plane is the stiff one), EI2 = GJ = 1, EA = 1e4 ratio."""
    return {
        "EA": 1e4 * ratio,
        "EI1": ratio,
        "EI2": 1.0,
        "GJ": 1.0,
        "orientation": [0.0, 0.0, 1.0],
    }


def cli(*args: str, cwd: Path = REPO) -> subprocess.CompletedProcess[str]:
    """``python -m fenics_rods ARGS`` in ``cwd`` (default: the repo root), output captured."""
    return subprocess.run(
        [sys.executable, "-m", "fenics_rods", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )


def spaghetti(elements: int, dt: float, t_end: float, **analysis) -> dict:
    """Simo and Vu-Quoc's 3D flying spaghetti (1988): a free rod L = 10, EA = GA = 1e4,
    EI = GJ = 500, rho A = 1, rho J = (20, 10, 10), under F = (20, 0, 0) f(t) and a dead
    M = (0, 200, 100) f(t) at one end, f the hat 0 -> 1 -> 0 on [0, 5]; the canonical kinetic
    energy; ``analysis`` entries added to the dynamic analysis."""
    hat = [[0.0, 0.0], [2.5, 1.0], [5.0, 0.0]]
    return {
        "rod": {
            "length": 10.0,
            "elements": elements,
            "origin": [6.0, 0.0, 0.0],
            "direction": [-0.6, 0.0, 0.8],
            "stiffness": {"EA": 1e4, "EI": 500.0, "GJ": 500.0},
            "inertia": {"rhoA": 1.0, "i_perp": 10.0, "i3": 20.0},
        },
        "bc": [],
        "load": [
            {"type": "force", "end": "start", "value": [20.0, 0.0, 0.0], "time_factor": hat},
            {"type": "moment", "end": "start", "value": [0.0, 200.0, 100.0], "time_factor": hat},
        ],
        "effects": {"inertia": "full"},
        "analysis": {"type": "dynamic", "t_end": t_end, "dt": dt} | analysis,
        "output": {"png": False, "xdmf": False},
    }


def run_cli_scene(
    text: str, folder: Path, out_name: str = "out", env: dict | None = None
) -> tuple[subprocess.CompletedProcess[str], dict]:
    """Write a scene file, run ``fenics-rods run`` on it into folder/out_name (in the
    environment ``env``, default this one's), read summary.json."""
    scene = folder / "scene.toml"
    scene.write_text(text)
    out = folder / out_name
    proc = subprocess.run(
        [sys.executable, "-m", "fenics_rods", "run", str(scene), "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
        env=env,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    return proc, json.loads((out / "summary.json").read_text())


def solve(data: dict, orientation: str = "forward", **kw) -> RunResult:
    """Parse and solve in-process; fail loudly if the solve did not converge."""
    result = run(parse_scene(data), orientation=orientation, **kw)
    assert result.converged, result.static.message
    return result


def tip(result: RunResult) -> np.ndarray:
    """Tip position (global)."""
    return np.array(result.summary["tip"]["position"])


def vertex_fields(result: RunResult) -> dict[str, np.ndarray]:
    """Owned vertex values of the resultant fields and S (serial tests: all vertices),
    ordered by S."""
    from fenics_rods.resultants import Resultants

    fields = Resultants(result.model)
    fields.update()
    nloc = result.model.space.dofmap.index_map.size_local
    out = {"S": result.model.rod.arclength.x.array[:nloc]}
    for name, f in fields.functions.items():
        bs = f.function_space.dofmap.index_map_bs
        out[name] = f.x.array.reshape(-1, bs)[:nloc] if bs > 1 else f.x.array[:nloc]
    order = np.argsort(out["S"])
    return {k: v[order] for k, v in out.items()}


def to_toml(data: dict) -> str:
    """The TOML of a scene dictionary (tables, arrays of tables, numbers, strings, lists)."""

    def value(v) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, list | tuple):
            return "[" + ", ".join(value(x) for x in v) + "]"
        return repr(float(v)) if isinstance(v, float) else str(v)

    def table(name: str, entries: dict) -> list[str]:
        lines = [f"[{name}]"] + [
            f"{k} = {value(v)}" for k, v in entries.items() if not isinstance(v, dict)
        ]
        for k, v in entries.items():
            if isinstance(v, dict):
                lines += table(f"{name}.{k}", v)
        return lines

    lines: list[str] = []
    for key, entry in data.items():
        if isinstance(entry, dict):
            lines += table(key, entry)
        else:
            for item in entry:
                lines += [f"[[{key}]]"] + [f"{k} = {value(v)}" for k, v in item.items()]
    return "\n".join(lines) + "\n"


def stop_at_step(monkeypatch, step: int, signum: int = int(signal.SIGTERM)) -> None:
    """Make the runners' collective stop query (fenics_rods.stop.requested, asked once per
    time, load or path step) report ``signum`` at the ``step``-th call: an interrupt at a
    known step, in-process (monkeypatch.undo() ends it)."""
    from fenics_rods import stop

    calls = []

    def requested(comm) -> int:
        calls.append(1)
        return signum if len(calls) == step else 0

    monkeypatch.setattr(stop, "requested", requested)


def observed_order(n: list[int], err: list[float]) -> float:
    """Least-squares slope of log(err) against log(1/n)."""
    return -float(np.polyfit(np.log(n), np.log(err), 1)[0])


__all__ = [
    "REPO",
    "SWING_TOML",
    "cantilever",
    "cli",
    "math",
    "observed_order",
    "solve",
    "stop_at_step",
    "tip",
    "to_toml",
    "vertex_fields",
]
