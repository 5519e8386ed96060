"""A run stopped from outside (SIGTERM, what a scheduler sends at a job's time limit; Ctrl-C)
ends between steps with the steps done written: exit status 128 + N, summary.json says where
it stopped, no staging folder is left, and nothing else in the output folder is touched.
(Before: PETSc's handler printed an error block, called MPI_Abort and every step was lost.)"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from scenes import REPO

SWING = """[rod]
length = 1.0
elements = 16
[rod.stiffness]
EA = 1.0e4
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
t_end = 100.0
dt = 0.01
output_every = 5
[output]
png = false
"""

ROLLUP = """[rod]
length = 1.0
elements = 128
[rod.stiffness]
EA = 1.0e4
EI = 1.0
[[bc]]
end = "start"
type = "clamped"
[[load]]
type = "moment"
end = "end"
value = [0.0, 0.0, 6.283185307179586]
[analysis]
load_steps = 20000
[output]
png = false
"""


def environment() -> dict:
    env = os.environ.copy()
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPO), env.get("PYTHONPATH")]))
    env["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), env.get("PATH", "")])
    return env


def stopped_run(tmp_path: Path, text: str, sig: int, launcher: list[str]) -> tuple[int, Path]:
    """Start ``fenics-rods run`` on a long scene, signal it once it is stepping (its staging
    folder exists, and a few seconds more), wait for it; returns (status, output folder)."""
    scene = tmp_path / "scene.toml"
    scene.write_text(text)
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("an earlier file")
    cmd = [*launcher, sys.executable, "-m", "fenics_rods", "run", str(scene), "--out", str(out)]
    proc = subprocess.Popen(cmd, env=environment(), stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 300
    while not list(out.glob(".fenics-rods-partial-*")) and time.monotonic() < deadline:
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.2)
    time.sleep(3.0)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=300)
    assert "PETSC ERROR" not in err.decode() and "Traceback" not in err.decode()
    return proc.returncode, out


def finished_files(out: Path) -> dict:
    assert not list(out.glob(".fenics-rods-partial-*"))  # no staging folder left
    assert (out / "keep.txt").read_text() == "an earlier file"
    return json.loads((out / "summary.json").read_text())


def test_sigterm_stops_a_dynamic_run_between_steps(tmp_path: Path) -> None:
    status, out = stopped_run(tmp_path, SWING, signal.SIGTERM, [])
    assert status == 128 + signal.SIGTERM
    summary = finished_files(out)
    stopped = summary["stopped"]
    assert stopped["signal"] == "SIGTERM" and 1 <= stopped["steps"] < 10000
    assert not summary["converged"] and "stopped by SIGTERM" in summary["message"]
    rows = (out / "history.csv").read_text().splitlines()
    assert len(rows) == stopped["steps"] + 2  # header, t = 0 and every step done
    assert (out / "rod.xdmf").exists() and (out / "rod.h5").exists()


def test_ctrl_c_stops_a_static_run_between_load_steps(tmp_path: Path) -> None:
    status, out = stopped_run(tmp_path, ROLLUP, signal.SIGINT, [])
    assert status == 128 + signal.SIGINT
    summary = finished_files(out)
    assert summary["stopped"]["signal"] == "SIGINT"
    assert 0 < summary["stopped"]["load_factor"] < 1
    assert not summary["converged"] and "stopped on request" in summary["message"]


@pytest.mark.mpi
def test_sigterm_to_mpirun_stops_both_ranks_at_the_same_step(tmp_path: Path, mpirun) -> None:
    """mpirun forwards SIGTERM to its ranks; they agree on the step (an allreduce between
    steps), so the job ends cleanly with the steps done."""
    status, out = stopped_run(tmp_path, SWING, signal.SIGTERM, [mpirun, "-n", "2"])
    assert status == 128 + signal.SIGTERM
    summary = finished_files(out)
    assert summary["stopped"]["signal"] == "SIGTERM"
    rows = (out / "history.csv").read_text().splitlines()
    assert len(rows) == summary["stopped"]["steps"] + 2
