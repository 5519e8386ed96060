"""Every demos/demo_*.py runs to its closing check, serially and under mpirun -n 2."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

DEMOS = sorted((Path(__file__).resolve().parent.parent / "demos").glob("demo_*.py"))


@pytest.mark.parametrize("demo", DEMOS, ids=lambda p: p.stem)
def test_demo_serial(demo, tmp_path):
    proc = subprocess.run(
        [sys.executable, str(demo), "--out", str(tmp_path / demo.stem)],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert (tmp_path / demo.stem / "summary.json").is_file()


@pytest.mark.mpi
@pytest.mark.parametrize("demo", DEMOS, ids=lambda p: p.stem)
def test_demo_mpi(demo, tmp_path, run_mpi):
    proc = run_mpi([str(demo), "--out", str(tmp_path / demo.stem)], n=2)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_demos_exist():
    assert len(DEMOS) >= 2
