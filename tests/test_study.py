"""fenics-rods study: observed orders against closed forms, report files, bad input, references."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import tomllib
from pathlib import Path

import numpy as np
import pytest
from mpi4py import MPI
from scenes import REPO, cli

from fenics_rods.errors import SceneError
from fenics_rods.references import extensible_elastica
from fenics_rods.runner import run
from fenics_rods.scene import load_scene, parse_scene

ELASTICA = REPO / "demos" / "elastica.toml"
RAYLEIGH = REPO / "demos" / "rayleigh.toml"


def rows(folder: Path) -> list[dict]:
    return list(csv.DictReader((folder / "study.csv").open()))


def orders(errors: list[float], elements: list[int]) -> np.ndarray:
    e, n = np.array(errors), np.array(elements, dtype=float)
    return np.log(e[:-1] / e[1:]) / np.log(n[1:] / n[:-1])


@pytest.fixture(scope="module")
def elastica_study(tmp_path_factory) -> tuple[subprocess.CompletedProcess[str], Path]:
    out = tmp_path_factory.mktemp("study") / "elastica"
    proc = cli("study", str(ELASTICA), "--vary", "elements=8,16,32", "--out", str(out))
    return proc, out


def test_elastica_study_is_fourth_order_against_the_shooting_reference(elastica_study):
    proc, out = elastica_study
    assert proc.returncode == 0, proc.stderr
    table = rows(out)
    assert [int(r["elements"]) for r in table] == [8, 16, 32]
    assert all(r["converged"] == "True" for r in table)
    assert float(table[0]["tip_error"]) > 1e-6  # far from round-off: the orders mean something
    for column in ("tip_error", "l2_error", "max_error", "energy_error"):
        observed = orders([float(r[column]) for r in table], [8, 16, 32])
        assert np.all(observed >= 3.0), (column, observed)
    # the max over points between the nodes is at least the error at the tip node
    assert all(float(r["max_error"]) >= float(r["tip_error"]) for r in table)
    # the study's tip error, recomputed by hand from a plain run and the shooting solution
    ref = extensible_elastica(5.0, 1e4)
    data = tomllib.loads(ELASTICA.read_text())
    data["rod"]["elements"] = 16
    tip = run(parse_scene(data), None, MPI.COMM_SELF).summary["tip"]["position"]
    by_hand = math.hypot(tip[0] - ref.x_tip, tip[1] - ref.y_tip)
    assert float(table[1]["tip_error"]) == pytest.approx(by_hand, rel=1e-9)
    md = (out / "study.md").read_text()
    assert "| elements | DOFs | tip error | order |" in md
    assert "3.74" in md  # the observed tip-error order 8 -> 16, as in the csv
    assert "run serially" in md and "not independent" not in md
    assert (out / "study.png").stat().st_size > 10_000
    assert not list(out.glob(".fenics-rods-partial-*"))


def test_times_add_up_and_memory_is_measured(elastica_study):
    _, out = elastica_study
    for r in rows(out):
        parts = [float(r[f"{p}_s"]) for p in ("jit", "assembly", "linear", "other")]
        assert all(p >= 0 for p in parts)
        assert math.isclose(sum(parts), float(r["total_s"]), rel_tol=1e-9)
        assert float(r["assembly_s"]) > 0 and float(r["linear_s"]) > 0
        assert int(r["newton_iterations"]) >= 1
        assert 10 < float(r["peak_memory_mb"]) < 10_000


@pytest.mark.parametrize(
    "vary, key",
    [
        ("elements=8,x", "rod.elements"),
        ("elemnts=8,16", "--vary elemnts"),
        ("dt=0.1", "analysis.dt"),
    ],
)
def test_bad_vary_exits_2_and_writes_nothing(tmp_path, vary, key):
    out = tmp_path / "out"
    proc = cli("study", str(ELASTICA), "--vary", vary, "--out", str(out))
    assert proc.returncode == 2
    assert key in proc.stderr and "Traceback" not in proc.stderr
    assert not out.exists()


def test_reference_table_is_checked_against_the_scene_and_ignored_by_run():
    scene = load_scene(ELASTICA)
    assert scene.reference is not None and scene.reference.kind == "elastica"
    data = {
        "rod": {"length": 1.0, "elements": 8, "stiffness": {"EA": 1e4, "EI": 1.0}},
        "bc": [{"end": "start", "type": "clamped"}],
        "load": [{"type": "force", "end": "end", "value": [0.0, 5.0, 0.0]}],
    }
    for table, key in (
        ({"kind": "rollup"}, "reference.kind"),  # the load is a force, not a moment
        ({"kind": "circle"}, "reference.kind"),
        ({"kind": "elastica", "frequencies": 4}, "reference.frequencies"),
        ({"kind": "tip"}, "reference.position"),
    ):
        with pytest.raises(SceneError) as err:
            parse_scene(data | {"reference": table})
        assert err.value.key == key
    tilted = data | {"load": [{"type": "force", "end": "end", "value": [1.0, 5.0, 0.0]}]}
    with pytest.raises(SceneError, match="normal to rod.direction"):
        parse_scene(tilted | {"reference": {"kind": "elastica"}})


def test_rayleigh_frequencies_converge_at_fourth_order(tmp_path):
    from fenics_rods.study import run_study

    result = run_study(RAYLEIGH, ["elements=8,16,32"], None, tmp_path / "ray")
    assert result.converged and result.independent and result.primary == "omega1_error"
    table = rows(tmp_path / "ray")
    for k in range(1, 5):
        observed = orders([float(r[f"omega{k}_error"]) for r in table], [8, 16, 32])
        assert np.all(observed >= 3.5), (k, observed)
    assert float(table[-1]["omega1_error"]) < 1e-7
    assert float(table[-1]["omega4_error"]) < 1e-4
    assert "ω4 error" in (tmp_path / "ray" / "study.md").read_text()


def test_finest_reference_warns_and_is_marked(elastica_study, tmp_path):
    out = tmp_path / "finest"
    proc = cli(
        "study",
        str(ELASTICA),
        "--vary",
        "elements=8,16,32",
        "--reference",
        "finest",
        "--out",
        str(out),
    )
    assert proc.returncode == 0, proc.stderr
    assert "not an independent solution" in proc.stderr
    md = (out / "study.md").read_text()
    assert "Warning: the reference is not independent" in md
    table = rows(out)
    assert [r["reference"] for r in table] == ["False", "False", "True"]
    assert table[-1]["tip_error"] == "nan"
    # against the finest run (32) the errors differ from the true ones (analytic reference)
    # by at most the finest run's own error (triangle inequality)
    analytic = rows(elastica_study[1])
    floor = float(analytic[-1]["tip_error"])
    for r, a in zip(table[:2], analytic[:2], strict=True):
        assert abs(float(r["tip_error"]) - float(a["tip_error"])) <= floor * (1 + 1e-9)


def test_saved_run_as_reference(elastica_study, tmp_path):
    run_dir = tmp_path / "run64"
    assert cli("run", str(ELASTICA), "--out", str(run_dir)).returncode == 0
    out = tmp_path / "saved"
    proc = cli(
        "study",
        str(ELASTICA),
        "--vary",
        "elements=8,16",
        "--reference",
        str(run_dir),
        "--out",
        str(out),
    )
    assert proc.returncode == 0, proc.stderr
    table = rows(out)
    assert "l2_error" not in table[0]  # a run's files have no centreline between vertices
    ref = extensible_elastica(5.0, 1e4)
    tip = json.loads((run_dir / "summary.json").read_text())["tip"]["position"]
    own = math.hypot(tip[0] - ref.x_tip, tip[1] - ref.y_tip)  # the saved run's own error
    assert own < 1e-8
    analytic = rows(elastica_study[1])
    for r, a in zip(table, analytic[:2], strict=True):
        assert r["elements"] == a["elements"]
        assert abs(float(r["tip_error"]) - float(a["tip_error"])) <= own * (1 + 1e-9)
    assert "the saved run" in (out / "study.md").read_text()


def test_a_failed_study_leaves_earlier_results(tmp_path, monkeypatch):
    from fenics_rods.study import driver

    out = tmp_path / "keep"
    out.mkdir()
    (out / "study.csv").write_text("earlier results\n")

    def crash(*args, **kwargs):
        raise RuntimeError("simulated crash")

    monkeypatch.setattr(driver, "run_point", crash)
    with pytest.raises(RuntimeError, match="simulated crash"):
        driver.run_study(ELASTICA, ["elements=8"], None, out)
    assert (out / "study.csv").read_text() == "earlier results\n"
    assert [p.name for p in out.iterdir()] == ["study.csv"]


@pytest.mark.mpi
def test_study_under_mpirun_matches_serial(elastica_study, tmp_path, run_mpi):
    _, serial = elastica_study
    out = tmp_path / "mpi"
    args = ["-m", "fenics_rods", "study", str(ELASTICA), "--vary", "elements=8,16,32"]
    proc = run_mpi([*args, "--out", str(out)], n=2)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    par, ser = rows(out), rows(serial)
    assert sorted({r["rank"] for r in par}) == ["0", "1"]  # the grid was split
    for a, b in zip(par, ser, strict=True):
        for column in ("elements", "dofs", "tip_error", "l2_error", "max_error", "energy_error"):
            assert a[column] == b[column], column
    assert "split over 2 MPI ranks" in (out / "study.md").read_text()


def test_repeat_keeps_the_fastest_solve_and_refuses_nonsense(tmp_path, capsys) -> None:
    from fenics_rods.cli import main

    out = tmp_path / "rep"
    assert (
        main(
            ["study", str(ELASTICA), "--vary", "elements=8,16", "--repeat", "3", "--out", str(out)]
        )
        == 0
    )
    assert "solved 3 times" in (out / "study.md").read_text()
    bad = tmp_path / "bad"
    assert (
        main(["study", str(ELASTICA), "--vary", "elements=8", "--repeat", "0", "--out", str(bad)])
        == 2
    )
    assert "--repeat" in capsys.readouterr().err
    assert not bad.exists()
