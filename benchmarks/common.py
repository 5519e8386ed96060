"""What every benchmark script shares: the machine it ran on and the README table it
rewrites (between ``<!-- bench:NAME:start -->`` and ``<!-- bench:NAME:end -->``)."""

from __future__ import annotations

import importlib.metadata
import json
import math
import os
import platform
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def machine() -> str:
    """CPU model, core count and OS of this machine (for the record of a measurement)."""
    cpu = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}"


def update_readme(text: str, marker: str, readme: Path = ROOT / "README.md") -> None:
    """Replace the README's ``bench:marker`` section by ``text`` (a warning, no change, when
    the README has no such markers)."""
    content = readme.read_text()
    start, end = f"<!-- bench:{marker}:start -->", f"<!-- bench:{marker}:end -->"
    if start not in content or end not in content:
        print(f"warning: {readme} has no {start} ... {end} section", file=sys.stderr)
        return
    head, rest = content.split(start, 1)
    _, tail = rest.split(end, 1)
    readme.write_text(f"{head}{start}\n{text}\n{end}{tail}")


__all__ = ["ROOT", "machine", "update_readme"]


def publish(
    results: dict,
    text: str,
    json_path: Path | None,
    default: Path,
    marker: str,
    quick: bool,
    readme: bool = True,
) -> None:
    """Write a benchmark's results: JSON to ``json_path`` (else ``default``, but not for a
    quick run) and, for a full run, the table ``text`` between the README's ``marker``s."""
    out = json_path if json_path is not None or quick else default
    if out is not None:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(jsonable(results), indent=2) + "\n")
    if not quick and readme:
        update_readme(text, marker)


def jsonable(obj):
    """obj with NumPy values as plain Python ones and non-finite floats as None (for JSON)."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, float | np.floating):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def dist_version(dist: str) -> str:
    """The installed version of a distribution, or "not installed"."""
    try:
        return importlib.metadata.version(dist)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"
