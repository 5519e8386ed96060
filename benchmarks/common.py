"""What every benchmark script shares: the machine it ran on and the README table it
rewrites (between ``<!-- bench:NAME:start -->`` and ``<!-- bench:NAME:end -->``)."""

from __future__ import annotations

import os
import platform
import sys
from pathlib import Path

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
