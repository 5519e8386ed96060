"""Checkpoints and restart of dynamic runs, with either integrator: a run continued from its
checkpoint repeats the uninterrupted run exactly (the state, the energy step's predictor
history or generalised-alpha's acceleration and start-up, and the record), serially and on 2
ranks; what does not fit is refused before anything is written (continuation runs:
tests/test_checkpoint_paths.py)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from scenes import SWING_TOML, cli, stop_at_step

from fenics_rods.runner import run
from fenics_rods.scene import load_scene

SWING = SWING_TOML.replace("{output}", "checkpoint_every = 5\n")
#: the [analysis] keys of each integrator (generalised-alpha with numerical dissipation)
INTEGRATORS = {"energy": "", "alpha": 'integrator = "alpha"\nrho_inf = 0.8'}


def scene(folder: Path, name: str, t_end: float, ea: float = 1e4, extra: str = "") -> Path:
    path = folder / f"{name}.toml"
    path.write_text(SWING.format(t_end=t_end, EA=ea, extra=extra))
    return path


def records(out: Path) -> tuple[dict, np.ndarray]:
    summary = json.loads((out / "summary.json").read_text())
    with open(out / "history.csv") as fh:
        rows = [[float(r[k]) for k in ("t", "total", "tip_x", "tip_y")] for r in csv.DictReader(fh)]
    return summary, np.array(rows)


def check_restart_repeats_the_run(first: Path, full: Path, step: int = 20) -> None:
    restarted, whole = records(first), records(full)
    assert restarted[0]["restarted"]["step"] == step
    assert restarted[0]["time"]["steps"] == whole[0]["time"]["steps"] == 40
    assert restarted[1].shape == whole[1].shape == (41, 4)
    assert np.abs(restarted[1] - whole[1]).max() <= 1e-12
    tips = [np.array(s["tip"]["position"]) for s in (restarted[0], whole[0])]
    assert np.abs(tips[0] - tips[1]).max() <= 1e-12


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_restart_repeats_the_uninterrupted_run(tmp_path: Path, integrator: str) -> None:
    """20 steps with checkpoints every 5, then --restart to 40 steps: the history and the
    final state equal the uninterrupted 40-step run to 1e-12 (measured: bit for bit, with
    either integrator)."""
    first, full = tmp_path / "first", tmp_path / "full"
    extra = INTEGRATORS[integrator]
    proc = cli("run", str(scene(tmp_path, "short", 0.2, extra=extra)), "--out", str(first))
    assert proc.returncode == 0, proc.stderr
    assert sorted(p.name for p in (first / "checkpoint").iterdir()) == [
        "checkpoint.json",
        "state-000000020.r0.npz",
    ]
    long = scene(tmp_path, "long", 0.4, extra=extra)
    proc = cli("run", str(long), "--restart", str(first))
    assert proc.returncode == 0, proc.stderr
    assert run(load_scene(long), full).converged
    check_restart_repeats_the_run(first, full)


def test_an_interrupted_alpha_run_restarts_where_it_stopped(tmp_path: Path, monkeypatch) -> None:
    """A SIGTERM seen after step 12 (checkpoints every 5: none due there) ends the
    generalised-alpha run with the steps done and a checkpoint of step 12; the restart from
    it repeats the uninterrupted 40 steps."""
    scene_ = load_scene(scene(tmp_path, "long", 0.4, extra=INTEGRATORS["alpha"]))
    stop_at_step(monkeypatch, 12)
    stopped = run(scene_, tmp_path / "stopped")
    monkeypatch.undo()
    assert not stopped.converged and stopped.summary["reason"] == "interrupted"
    assert stopped.summary["stopped"] == {"signal": "SIGTERM", "t": 0.12, "steps": 12}
    meta = json.loads((tmp_path / "stopped" / "checkpoint" / "checkpoint.json").read_text())
    assert meta["step"] == 12
    run(scene_, tmp_path / "stopped", restart=tmp_path / "stopped")
    run(scene_, tmp_path / "full")
    check_restart_repeats_the_run(tmp_path / "stopped", tmp_path / "full", step=12)


def test_what_does_not_fit_is_refused(tmp_path: Path) -> None:
    """Another scene (also a continuation given a dynamic run's checkpoint), no checkpoint,
    an incomplete one, a restart or checkpoints of a static scene: exit 2, the key named,
    the folder untouched."""
    first = tmp_path / "first"
    assert cli("run", str(scene(tmp_path, "short", 0.1)), "--out", str(first)).returncode == 0
    before = sorted(p.name for p in first.iterdir())
    other = scene(tmp_path, "stiffer", 0.4, ea=2e4)
    proc = cli("run", str(other), "--restart", str(first))
    assert proc.returncode == 2 and "another scene" in proc.stderr, proc.stderr
    assert sorted(p.name for p in first.iterdir()) == before
    proc = cli("run", str(scene(tmp_path, "long", 0.4)), "--restart", str(tmp_path))
    assert proc.returncode == 2 and "no checkpoint" in proc.stderr
    state = next((first / "checkpoint").glob("state-*.npz"))
    state.rename(state.with_suffix(".moved"))
    proc = cli("run", str(scene(tmp_path, "long", 0.4)), "--restart", str(first))
    assert proc.returncode == 2 and "incomplete" in proc.stderr, proc.stderr
    state.with_suffix(".moved").rename(state)
    static = tmp_path / "static.toml"
    rod = (
        "[rod]\nlength = 1.0\nelements = 4\n[rod.stiffness]\nEA = 1e4\nEI = 1.0\n"
        '[[bc]]\nend = "start"\ntype = "clamped"\n'
    )
    path = tmp_path / "path.toml"
    path.write_text(
        rod + '[[load]]\ntype = "force"\nend = "end"\nvalue = [0.0, 1.0, 0.0]\n'
        '[analysis]\ntype = "continuation"\n[output]\ncheckpoint_every = 2\n'
    )
    proc = cli("run", str(path), "--restart", str(first))
    assert proc.returncode == 2 and "another scene" in proc.stderr, proc.stderr
    static.write_text(rod)
    proc = cli("run", str(static), "--restart", str(first))
    assert proc.returncode == 2 and "--restart" in proc.stderr, proc.stderr
    assert sorted(p.name for p in first.iterdir()) == before
    static.write_text(rod + "[output]\ncheckpoint_every = 2\n")
    proc = cli("check", str(static))
    assert proc.returncode == 2 and "output.checkpoint_every" in proc.stderr
    assert "Traceback" not in proc.stderr


@pytest.mark.mpi
@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_restart_on_two_ranks(tmp_path: Path, run_mpi, integrator: str) -> None:
    """On 2 ranks the restart repeats the uninterrupted 2-rank run to 1e-12 (measured: bit
    for bit); a serial checkpoint restarted on 2 ranks is refused (each rank's state is its
    partition's; asked of one integrator, the check is the checkpoint's)."""
    first, full, serial = tmp_path / "first", tmp_path / "full", tmp_path / "serial"
    extra = INTEGRATORS[integrator]
    short = scene(tmp_path, "short", 0.2, extra=extra)
    long = scene(tmp_path, "long", 0.4, extra=extra)

    def fenics_rods(*args: str) -> None:
        proc = run_mpi(["-m", "fenics_rods", "run", *args])
        assert proc.returncode == 0, proc.stderr
        return proc

    fenics_rods(str(short), "--out", str(first))
    fenics_rods(str(long), "--restart", str(first))
    fenics_rods(str(long), "--out", str(full))
    check_restart_repeats_the_run(first, full)
    if integrator == "energy":
        assert cli("run", str(short), "--out", str(serial)).returncode == 0
        proc = run_mpi(["-m", "fenics_rods", "run", str(long), "--restart", str(serial)])
        assert proc.returncode == 2 and "1 rank(s)" in proc.stdout + proc.stderr
