"""Run ``fenics-rods run`` into a tiny real tmpfs, inside a user and mount namespace (started
by tests/test_disk.py as ``unshare --user --map-root-user --mount python full_disk.py ...``):
mount the tmpfs, put an earlier run's summary.json into DIR, run the CLI (optionally filling
the disk once the run is stepping, as another job would: after its rod.xdmf is created, for a
disk that is full when HDF5 creates a file ends the process in an assertion of HDF5's, which
the writer's room check prevents but which a test of what comes after it must not meet), and
print what DIR holds as JSON on the last line (the tmpfs vanishes with the namespace).

argv: mount point, tmpfs size ("128k"), "fill" or "nofill", then the command to run, in which
"{out}" stands for DIR.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

EARLIER = "results of an earlier run"


def fill(disk: Path) -> int:
    """Write zeros into disk/filler until the file system is full; bytes written."""
    written = 0
    with open(disk / "filler", "wb", buffering=0) as fh:
        chunk = b"\0" * 4096
        try:
            while True:
                written += fh.write(chunk)
        except OSError:
            pass
    return written


def main() -> None:
    disk, size, mode, *command = sys.argv[1:]
    disk = Path(disk)
    subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(disk)], check=True)
    out = disk / "out"
    out.mkdir()
    (out / "summary.json").write_text(EARLIER)
    command = [c.replace("{out}", str(out)) for c in command]
    t0 = time.monotonic()
    # a session of its own, so that a hang is ended with every process of it (mpirun's ranks)
    proc = subprocess.Popen(
        command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True
    )
    filled = 0
    if mode == "fill":  # once the run is stepping (its staged rod.xdmf exists)
        while not list(out.glob(".fenics-rods-partial-*/rod.xdmf")) and proc.poll() is None:
            time.sleep(0.01)
        time.sleep(0.2)
        filled = fill(disk)
    try:
        stdout, stderr = proc.communicate(timeout=240)
        status = proc.returncode
    except subprocess.TimeoutExpired:
        # a hang (measured once under MPI: the disk filled during an HDF5 flush, one rank left
        # waiting in a barrier, the other in a broadcast); ended here, not left to spin on
        os.killpg(proc.pid, signal.SIGKILL)
        stdout, stderr = proc.communicate()
        status, stderr = "hung", f"hung for 240 s and was killed\n{stderr}"
    report = {
        "status": status,
        "stdout": stdout,
        "stderr": stderr,
        "seconds": time.monotonic() - t0,
        "filled": filled,
        "files": sorted(p.name for p in out.iterdir()),
        "summary": (out / "summary.json").read_text(),
    }
    print(json.dumps(report))


if __name__ == "__main__":
    main()
