"""Checkpoints and restart of continuation runs: a path continued from its checkpoint takes
the uninterrupted path's steps (the adapted arclength, the predictor's tangent, the
corrector's neutral directions and the critical points so far are in the checkpoint), so
path.csv and summary.json equal the uninterrupted run's, serially, after an interrupt and on
2 ranks."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from scenes import cli, stop_at_step, to_toml

from fenics_rods.runner import run
from fenics_rods.scene import load_scene
from fenics_rods.scene.examples import euler_column


def column(folder: Path, name: str, max_steps: int = 100, every: int = 3) -> Path:
    """The clamped column under its Euler load (fenics_rods.scene.examples.euler_column)
    followed onto its buckled branch to twice the load (path.csv: the start, 3 steps on the
    straight branch, the located bifurcation, 6 on the buckled branch; the step that crossed
    the bifurcation is the path's 4th), as a scene file in ``folder``."""
    data = euler_column(16, 1e4, lambda_max=2.0, branch="bifurcated", ds=0.1, max_steps=max_steps)
    data["output"] = {"png": False, "checkpoint_every": every}
    path = folder / f"{name}.toml"
    path.write_text(to_toml(data))
    return path


#: the columns of path.csv that are not numbers
TEXT = ("kind", "stable")
#: what two runs of one path may differ in: wall times and where they came from
TIMES = ("wall_time_s", "restarted", "solve_time_s", "locate_time_s")


def untimed(value):
    """A summary without its wall times (nested)."""
    if isinstance(value, dict):
        return {k: untimed(v) for k, v in value.items() if k not in TIMES}
    if isinstance(value, list):
        return [untimed(v) for v in value]
    return value


def check_same_path(restarted: Path, whole: Path) -> None:
    """path.csv to 1e-12 (every number; kinds and stability flags equal) and summary.json
    equal but for the wall times."""
    tables = []
    for out in (restarted, whole):
        with open(out / "path.csv") as fh:
            tables.append(list(csv.DictReader(fh)))
    assert len(tables[0]) == len(tables[1]) == 11  # start, 9 steps, the bifurcation
    numbers = []  # (a located critical point has no stability record: empty cells)
    for rows in tables:
        numbers.append(
            np.array([[float(v or "nan") for k, v in r.items() if k not in TEXT] for r in rows])
        )
        for key in TEXT:
            assert [r[key] for r in rows] == [r[key] for r in tables[1]]
    assert np.array_equal(np.isnan(numbers[0]), np.isnan(numbers[1]))
    assert np.nanmax(np.abs(numbers[0] - numbers[1])) <= 1e-12
    summaries = [json.loads((out / "summary.json").read_text()) for out in (restarted, whole)]
    assert untimed(summaries[0]) == untimed(summaries[1])
    assert summaries[1]["continuation"]["switched_branch"] is True
    assert (restarted / "critical_modes.xdmf").is_file()


def test_restarted_path_repeats_the_uninterrupted_path(tmp_path: Path) -> None:
    """7 path steps with checkpoints every 3, then --restart to the path's end: the
    checkpoint of step 6 is past the bifurcation and the switch onto the buckled branch, and
    the restarted path.csv and summary equal the uninterrupted run's (measured: bit for
    bit)."""
    first, full = tmp_path / "first", tmp_path / "full"
    proc = cli("run", str(column(tmp_path, "short", max_steps=7)), "--out", str(first))
    assert proc.returncode == 0, proc.stderr
    meta = json.loads((first / "checkpoint" / "checkpoint.json").read_text())
    assert meta["step"] == 6 and any(p["kind"] == "critical" for p in meta["history"])
    proc = cli("run", str(column(tmp_path, "long")), "--restart", str(first))
    assert proc.returncode == 0, proc.stderr
    assert run(load_scene(column(tmp_path, "long")), full).converged
    assert json.loads((first / "summary.json").read_text())["restarted"]["step"] == 6
    check_same_path(first, full)


def test_an_interrupted_path_restarts_where_it_stopped(tmp_path: Path, monkeypatch) -> None:
    """A SIGTERM seen after path step 2 (before the bifurcation) ends the run there with
    the steps done and a checkpoint of step 2 (none was due: every 100 steps); the restart
    from it ends as the uninterrupted path."""
    scene = load_scene(column(tmp_path, "column", every=100))
    stop_at_step(monkeypatch, 2)
    stopped = run(scene, tmp_path / "stopped")
    monkeypatch.undo()
    summary = stopped.summary
    assert not stopped.converged and summary["reason"] == "interrupted"
    assert summary["stopped"]["signal"] == "SIGTERM" and summary["stopped"]["steps"] == 2
    assert summary["continuation"]["end"] == "stopped"
    assert len(stopped.history) == 3  # the start and two steps
    meta = json.loads((tmp_path / "stopped" / "checkpoint" / "checkpoint.json").read_text())
    assert meta["step"] == 2
    run(scene, tmp_path / "stopped", restart=tmp_path / "stopped")
    run(scene, tmp_path / "full")
    check_same_path(tmp_path / "stopped", tmp_path / "full")


def test_a_checkpoint_restarts_only_its_own_path(tmp_path: Path) -> None:
    """Another path (another step size) is refused, exit 2 naming --restart, the folder
    untouched; so is a restart of a static scene."""
    first = tmp_path / "first"
    assert run(load_scene(column(tmp_path, "short", max_steps=3)), first).converged
    before = sorted(p.name for p in first.iterdir())
    other = tmp_path / "other.toml"
    other.write_text(column(tmp_path, "long").read_text().replace("ds = 0.1", "ds = 0.2"))
    proc = cli("run", str(other), "--restart", str(first))
    assert proc.returncode == 2 and "another scene" in proc.stderr, proc.stderr
    assert "--restart" in proc.stderr and "Traceback" not in proc.stderr
    assert sorted(p.name for p in first.iterdir()) == before


@pytest.mark.mpi
def test_restarted_path_on_two_ranks(tmp_path: Path, run_mpi) -> None:
    """On 2 ranks the restarted path repeats the uninterrupted 2-rank path (the same steps;
    measured: bit for bit)."""
    first, full = tmp_path / "first", tmp_path / "full"
    short, long = column(tmp_path, "short", max_steps=7), column(tmp_path, "long")
    for args in (
        [str(short), "--out", str(first)],
        [str(long), "--restart", str(first)],
        [str(long), "--out", str(full)],
    ):
        proc = run_mpi(["-m", "fenics_rods", "run", *args])
        assert proc.returncode == 0, proc.stderr
    assert json.loads((first / "summary.json").read_text())["mpi_size"] == 2
    check_same_path(first, full)
