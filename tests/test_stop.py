"""A run stopped from outside (SIGTERM, what a scheduler sends at a job's time limit; Ctrl-C)
ends between steps with the steps done written: exit status 1, summary.json says
"converged": false, "reason": "interrupted" and where it stopped, no staging folder is left,
and nothing else in the output folder is touched.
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
from scenes import REPO, SWING_TOML, cli

SWING = SWING_TOML.format(t_end=100.0, EA=1.0e4, extra="output_every = 5", output="")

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
    assert status == 1
    summary = finished_files(out)
    assert summary["reason"] == "interrupted"
    stopped = summary["stopped"]
    assert stopped["signal"] == "SIGTERM" and 1 <= stopped["steps"] < 10000
    assert not summary["converged"] and "stopped by SIGTERM" in summary["message"]
    rows = (out / "history.csv").read_text().splitlines()
    assert len(rows) == stopped["steps"] + 2  # header, t = 0 and every step done
    assert (out / "rod.xdmf").exists() and (out / "rod.h5").exists()


def test_ctrl_c_stops_a_static_run_between_load_steps(tmp_path: Path) -> None:
    status, out = stopped_run(tmp_path, ROLLUP, signal.SIGINT, [])
    assert status == 1
    summary = finished_files(out)
    assert summary["stopped"]["signal"] == "SIGINT"
    assert 0 < summary["stopped"]["load_factor"] < 1
    assert not summary["converged"] and "stopped on request" in summary["message"]


@pytest.mark.mpi
def test_sigterm_to_mpirun_stops_both_ranks_at_the_same_step(tmp_path: Path, mpirun) -> None:
    """mpirun forwards SIGTERM to its ranks; they agree on the step (an allreduce between
    steps), so the job ends cleanly with the steps done."""
    status, out = stopped_run(tmp_path, SWING, signal.SIGTERM, [mpirun, "-n", "2"])
    assert status == 1
    summary = finished_files(out)
    assert summary["stopped"]["signal"] == "SIGTERM"
    rows = (out / "history.csv").read_text().splitlines()
    assert len(rows) == summary["stopped"]["steps"] + 2


def test_sigkill_loses_nothing_and_the_next_run_cleans_up(tmp_path: Path) -> None:
    """A run killed by SIGKILL (no handler can run) leaves the earlier results in DIR as they
    were, and its staging folder and lock; the next run into DIR takes the stale lock over,
    removes the staging folder and writes its results."""
    out = tmp_path / "out"
    short = tmp_path / "short.toml"
    short.write_text(SWING.replace("t_end = 100.0", "t_end = 0.05"))
    proc = cli("run", str(short), "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    earlier = (out / "summary.json").read_text()
    long = tmp_path / "long.toml"
    long.write_text(SWING)
    cmd = [sys.executable, "-m", "fenics_rods", "run", str(long), "--out", str(out)]
    killed = subprocess.Popen(cmd, env=environment(), stderr=subprocess.PIPE)
    while not list(out.glob(".fenics-rods-partial-*")):
        assert killed.poll() is None
        time.sleep(0.2)
    time.sleep(2.0)
    # meanwhile a second run into the same folder is refused before it writes anything
    second = subprocess.run(cmd, env=environment(), capture_output=True, text=True, check=False)
    assert second.returncode == 2 and "in use by another run" in second.stderr
    killed.send_signal(signal.SIGKILL)
    killed.wait(timeout=60)
    assert (out / "summary.json").read_text() == earlier  # nothing lost
    assert list(out.glob(".fenics-rods-partial-*")) and (out / ".fenics-rods.lock").exists()
    proc = cli("run", str(short), "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    assert not list(out.glob(".fenics-rods-partial-*"))
    assert not (out / ".fenics-rods.lock").exists()


def test_an_unwritable_folder_is_refused_before_the_solve(tmp_path: Path, monkeypatch) -> None:
    """A folder the run cannot write into (read-only: the lock cannot be created) is bad
    input naming output.dir, raised before any solve (as root, permission bits do not stop
    writes, so the refusal of the file system is simulated)."""
    import fenics_rods.outdir as outdir
    from fenics_rods.errors import SceneError
    from fenics_rods.runner import run
    from fenics_rods.scene import parse_scene

    real_open = os.open

    def read_only(path, flags, *args):
        if str(path).endswith(outdir.LOCK):
            raise PermissionError(13, "Permission denied")
        return real_open(path, flags, *args)

    monkeypatch.setattr(outdir.os, "open", read_only)
    data = {
        "rod": {"length": 1.0, "elements": 4, "stiffness": {"EA": 1e4, "EI": 1.0}},
        "bc": [{"end": "start", "type": "clamped"}],
        "load": [{"type": "force", "end": "end", "value": [0.0, 1.0, 0.0]}],
    }
    with pytest.raises(SceneError, match="cannot write into") as err:
        run(parse_scene(data), tmp_path / "ro")
    assert err.value.key == "output.dir"
    assert not list((tmp_path / "ro").iterdir())
