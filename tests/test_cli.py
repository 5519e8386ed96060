"""The fenics-rods command: results files, exit codes, bad input, nothing overwritten."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest
from scenes import REPO, cli, run_cli_scene

from fenics_rods.references import extensible_elastica

DEMO = REPO / "demos" / "elastica.toml"


def test_run_writes_results(tmp_path):
    out = tmp_path / "demo"
    proc = cli("run", str(DEMO), "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["converged"] is True
    assert summary["model"] == summary["model"] | {"principle": "four-field", "dofs": 65 * 4}
    for key in ("newton_iterations", "load_steps", "wall_time_s", "mpi_size", "versions"):
        assert key in summary
    assert set(summary["wall_time_s"]) == {"total", "jit", "solve", "stability"}
    ref = extensible_elastica(5.0, 1e4)
    tip = summary["tip"]["position"]
    assert math.hypot(tip[0] - ref.x_tip, tip[1] - ref.y_tip) <= 1e-6
    rows = list(csv.DictReader((out / "history.csv").open()))
    assert len(rows) == len(summary["load_steps"]) >= 1
    assert float(rows[-1]["load_factor"]) == 1.0
    xdmf = (out / "rod.xdmf").read_text()
    for name in ("position", "displacement", "director", "twist"):
        assert f'Name="{name}"' in xdmf
    assert (out / "rod.h5").stat().st_size > 0
    assert not list(out.glob(".fenics-rods-partial-*"))


def test_picture_is_written_and_not_blank(tmp_path):
    pv = pytest.importorskip("pyvista")
    out = tmp_path / "pic"
    assert cli("run", str(DEMO), "--out", str(out)).returncode == 0
    image = pv.read(str(out / "rod.png"))
    pixels = np.asarray(image.point_data.active_scalars)[:, :3].astype(int)
    not_white = np.any(pixels < 250, axis=1).mean()
    assert image.dimensions[0] >= 400
    assert not_white > 0.02
    assert len(np.unique(pixels, axis=0)) > 50


def test_check_prints_the_model_and_writes_nothing(tmp_path):
    proc = cli("check", str(DEMO), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout)
    assert report["model"]["principle"] == "four-field"
    assert report["model"]["dofs"] == 65 * 4
    assert list(tmp_path.iterdir()) == []


BAD = {
    "unknown key": ("[rod]\nlength = 1.0\nelements = 4\ncolour = 'red'\n", "rod.colour"),
    "wrong type": ("[rod]\nlength = 'long'\nelements = 4\n", "rod.length"),
    "negative length": ("[rod]\nlength = -1.0\nelements = 4\n", "rod.length"),
    "zero elements": ("[rod]\nlength = 1.0\nelements = 0\n", "rod.elements"),
}
GOOD_ROD = "[rod]\nlength = 1.0\nelements = 4\n[rod.stiffness]\nEA = 1e4\nEI = 1.0\n"
BAD |= {
    "rigid-body mode": (GOOD_ROD + "[[bc]]\nend = 'start'\ntype = 'free'\n", "bc"),
    "moment out of plane": (
        GOOD_ROD
        + "[[bc]]\nend = 'start'\ntype = 'clamped'\n"
        + "[[load]]\ntype = 'moment'\nend = 'end'\nvalue = [2.0, 1.0, 4.0]\n",
        "load[0].value",
    ),
    "toml syntax": ("[rod\nlength = 1\n", "TOML"),
}


@pytest.mark.parametrize("case", list(BAD) + ["unreadable file"])
def test_bad_input_exits_2_and_touches_nothing(tmp_path, case):
    out = tmp_path / "results"
    out.mkdir()
    keep = out / "summary.json"
    keep.write_text("earlier results")
    if case == "unreadable file":
        scene, key = tmp_path / "missing.toml", "missing.toml"
    else:
        text, key = BAD[case]
        scene = tmp_path / "scene.toml"
        scene.write_text(text)
    proc = cli("run", str(scene), "--out", str(out))
    assert proc.returncode == 2
    assert key in proc.stderr
    assert "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) <= 3
    assert keep.read_text() == "earlier results"
    assert sorted(p.name for p in out.iterdir()) == ["summary.json"]


def test_not_converged_exits_1_and_says_so(tmp_path):
    scene = tmp_path / "hard.toml"
    text = DEMO.read_text().replace("value = [0.0, 5.0, 0.0]", "value = [0.0, 50.0, 0.0]")
    text = text.replace("load_steps = 1\n", "load_steps = 1\nmax_step_cuts = 0\n")
    scene.write_text(text + "[solver]\nsnes_max_it = 2\n")
    out = tmp_path / "hard"
    proc = cli("run", str(scene), "--out", str(out))
    assert proc.returncode == 1
    summary = json.loads((out / "summary.json").read_text())
    assert summary["converged"] is False
    assert "did not converge" in summary["message"]
    assert "NOT CONVERGED" in proc.stdout


def test_successful_run_keeps_unrelated_files(tmp_path):
    out = tmp_path / "mixed"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    assert cli("run", str(DEMO), "--out", str(out)).returncode == 0
    assert (out / "notes.txt").read_text() == "mine"


HELIX_SPRING = """
[rod]
shape = "helix"
radius = 0.3
pitch = 0.2
turns = 1.5
elements = 24

[rod.section]
shape = "rectangle"
width = 0.02
height = 0.05

[rod.material]
E = 1.0e4
nu = 0.3

[[bc]]
end = "start"
type = "clamped"

[[load]]
type = "moment"
end = "end"
value = [0.0, 0.0, 1.0e-4]
follower = true

[output]
png = false
"""


def test_check_and_run_report_the_mixed_principle(tmp_path):
    """A rectangular-section helical spring under a follower moment: `check` names the mixed
    principle and why; `run` writes the section frame and the contact moment to rod.xdmf."""
    scene = tmp_path / "spring.toml"
    scene.write_text(HELIX_SPRING)
    proc = cli("check", str(scene))
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout)["model"]
    assert report["principle"] == "mixed"
    assert "EI2" in report["principle_reason"] or "curved" in report["principle_reason"]
    assert report["dofs"] == 25 * 10  # r, r', the nodal axis carrier a and twist rate k
    out = tmp_path / "out"
    proc = cli("run", str(scene), "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["converged"] and summary["model"]["principle"] == "mixed"
    e1, e2, d = (np.array(summary["tip"][k]) for k in ("e1", "e2", "director"))
    assert np.allclose(np.cross(e1, e2), d, atol=1e-12)  # a right-handed section frame
    xdmf = (out / "rod.xdmf").read_text()
    for name in ("position", "director", "e1", "e2", "moment"):
        assert f'Name="{name}"' in xdmf


JIT_SCENES = {
    "static": '[[load]]\ntype = "force"\nend = "end"\nvalue = [0.0, 0.5, 0.0]\n',
    "modal": '[analysis]\ntype = "modal"\nmodes = 2\n',
    "dynamic": '[analysis]\ntype = "dynamic"\nt_end = 0.02\ndt = 0.01\n',
}


@pytest.mark.parametrize("kind", list(JIT_SCENES))
def test_jit_is_counted_as_jit_with_an_empty_cache(tmp_path, kind):
    """Every analysis type, run twice with an empty JIT cache of its own: the first run's
    compilation is reported as jit, not as solve (or modes) time -- cold, jit exceeds the
    rest by far -- and the second, warm run's jit is a fraction of the cold one."""
    import os

    text = (
        "[rod]\nlength = 1.0\nelements = 8\n[rod.stiffness]\nEA = 1e3\nEI = 1.0\n"
        "[rod.inertia]\nrhoA = 1.0\n" + '[[bc]]\nend = "start"\ntype = "clamped"\n'
        "[output]\npng = false\nxdmf = false\n" + JIT_SCENES[kind]
    )
    env = os.environ | {"XDG_CACHE_HOME": str(tmp_path / "cache")}
    times = [
        run_cli_scene(text, tmp_path, attempt, env)[1]["wall_time_s"]
        for attempt in ("cold", "warm")
    ]
    cold, warm = times
    spent = {k: v for k, v in cold.items() if k not in ("jit", "total")}
    print(f"{kind}: cold {cold}, warm {warm}")
    assert list((tmp_path / "cache" / "fenics").glob("*.so"))  # it did compile there
    assert cold["jit"] > 5 * sum(spent.values())
    assert warm["jit"] < 0.2 * cold["jit"]


@pytest.mark.parametrize(
    "command",
    [
        ["check", "demos/elastica.toml"],
        ["run", "demos/elastica.toml", "--out", "{tmp}/run"],
        ["batch", "demos/elastica.toml", "--out", "{tmp}/batch"],
    ],
)
def test_output_into_a_closed_pipe(command: list[str], tmp_path) -> None:
    """fenics-rods ... | head: the reader closes stdout early; the command still ends with
    its own status, without a traceback or PETSc's crash report."""
    import shlex
    import subprocess
    import sys as _sys

    args = " ".join(shlex.quote(a.format(tmp=tmp_path)) for a in command)
    proc = subprocess.run(
        f"{shlex.quote(_sys.executable)} -m fenics_rods {args} | head -c 1 > /dev/null; "
        "exit ${PIPESTATUS[0]}",
        shell=True,
        executable="/bin/bash",
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr and "PETSC ERROR" not in proc.stderr
