"""A full disk: a run whose results cannot fit is refused before the solve, and one whose
disk fills up on the way ends with a short message and exit status 2 (no traceback, DIR's
earlier results as they were, no staging folder, no lock), serially and on 2 ranks.

The full disk is real: a tmpfs of a few hundred KiB mounted in a user and mount namespace
(``unshare --user --map-root-user --mount``, no privileges needed where the kernel allows
unprivileged user namespaces; skipped where it does not). A run fills it up only through the
pre-solve estimate's margin, so the disk is filled on the way as another job would: once the
run is stepping, zeros are written until the tmpfs is full (tests/full_disk.py). The
refusal and the rank-0 and checkpoint writes are also tested in-process, os.statvfs and the
writes patched.
"""

from __future__ import annotations

import errno
import json
import os
import shutil
import subprocess
import sys
from functools import cache
from pathlib import Path

import pytest
from full_disk import EARLIER
from scenes import REPO, SWING_TOML

#: a 400-step swing writing every 20th step: 2-3 s of stepping, 480 KiB estimated
SWING = SWING_TOML.format(t_end=4.0, EA=1.0e4, extra="output_every = 20", output="")
HELPER = Path(__file__).with_name("full_disk.py")
LOCK = "/tmp/fenics_rods_mpi.lock"  # as conftest.run_mpi: one MPI job at a time
#: the CLI without the writer's room check before each step: HDF5 itself meets the full
#: disk, and what it does (or does not) report is what the writer must see
NO_ROOM_CHECK = (
    "import sys; from fenics_rods import io; io.SeriesWriter.ROOM = 0; "
    "from fenics_rods.cli import main; sys.exit(main(['run', *sys.argv[1:]]))"
)


def environment() -> dict:
    env = os.environ.copy()
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPO), env.get("PYTHONPATH")]))
    env["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), env.get("PATH", "")])
    env.setdefault("OMP_NUM_THREADS", "1")
    return env


@cache
def namespace_refusal() -> str | None:
    """Why a tmpfs cannot be mounted in a user namespace here (tried once), or None."""
    unshare = shutil.which("unshare")
    if unshare is None:
        return "unshare (util-linux) is not installed"
    probe = "d=$(mktemp -d) && mount -t tmpfs -o size=64k tmpfs $d && umount $d && rmdir $d"
    try:
        proc = subprocess.run(
            [unshare, "--user", "--map-root-user", "--mount", "sh", "-c", probe],
            capture_output=True,
            text=True,
            timeout=30,
            check=False,
        )
    except (OSError, subprocess.TimeoutExpired) as err:
        return f"unshare failed: {err}"
    if proc.returncode != 0:
        return f"no tmpfs in a user namespace here: {proc.stderr.strip() or proc.returncode}"
    return None


def on_a_tiny_disk(
    tmp_path: Path, size: str, fill: bool, launcher: list[str], room_check: bool = True
) -> dict:
    """Run the swing into a tmpfs of ``size`` (through ``launcher``, e.g. mpirun); what
    tests/full_disk.py reports of it."""
    reason = namespace_refusal()
    if reason is not None:
        pytest.skip(reason)
    scene = tmp_path / "swing.toml"
    scene.write_text(SWING)
    disk = tmp_path / "disk"
    disk.mkdir()
    cli = ["-m", "fenics_rods", "run"] if room_check else ["-c", NO_ROOM_CHECK]
    run = [*launcher, sys.executable, *cli, str(scene), "--out", "{out}"]
    cmd = ["unshare", "--user", "--map-root-user", "--mount", sys.executable, str(HELPER)]
    cmd += [str(disk), size, "fill" if fill else "nofill", *run]
    if launcher and shutil.which("flock"):
        cmd = ["flock", LOCK, *cmd]
    proc = subprocess.run(
        cmd, capture_output=True, text=True, timeout=300, env=environment(), check=False
    )
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def assert_refused_cleanly(report: dict) -> None:
    """Exit 2, one short message, DIR as it was: the earlier summary, nothing else."""
    err = report["stderr"]
    assert report["status"] == 2, err
    assert "Traceback" not in err and "HDF5-DIAG" not in err and "PETSC ERROR" not in err, err
    assert report["files"] == ["summary.json"], report["files"]  # no stage, no lock
    assert report["summary"] == EARLIER


@pytest.mark.parametrize("room_check", [True, False], ids=["room-check", "hdf5-fails"])
def test_a_disk_that_fills_up_during_the_run_ends_it_with_exit_2(
    tmp_path: Path, room_check: bool
) -> None:
    """Filled between two output steps, the writer's room check stops the run before HDF5
    writes; without that check HDF5's failure itself, which DOLFINx does not report
    serially (fenics_rods.h5errors), is seen after the step."""
    report = on_a_tiny_disk(tmp_path, "768k", fill=True, launcher=[], room_check=room_check)
    assert_refused_cleanly(report)
    assert report["filled"] > 0
    lines = report["stderr"].strip().splitlines()
    assert len(lines) == 1, lines
    assert "cannot write the results into" in lines[0] and "/out'" in lines[0]
    assert "No space left on device" in lines[0] and "free space and run again" in lines[0]


def test_results_that_cannot_fit_are_refused_before_the_solve(tmp_path: Path) -> None:
    report = on_a_tiny_disk(tmp_path, "128k", fill=False, launcher=[])
    assert_refused_cleanly(report)
    err = report["stderr"]
    assert "output.dir" in err and "KiB free" in err and "writes about" in err, err
    assert "Newton" not in report["stdout"]  # nothing solved


@pytest.mark.mpi
def test_a_disk_that_fills_up_under_mpi_ends_both_ranks_with_exit_2(
    tmp_path: Path, mpirun: str
) -> None:
    """On 2 ranks the writer's room check (rank 0's statvfs, agreed by every rank before each
    output step) stops the run before HDF5 writes into the full disk; the ranks clean up and
    end with exit 2: no hang, no abort.

    Not tested under MPI: HDF5 itself meeting the full disk (the room check off). It passed
    where it was written, but in a fresh clone's suite both ranks spun for minutes (a rank
    left in a collective: HDF5's MPI-IO write need not fail on every rank at once). Only a disk
    that fills between the room check and the write itself reaches that path (README)."""
    launcher = [mpirun, "-n", "2"]
    report = on_a_tiny_disk(tmp_path, "768k", fill=True, launcher=launcher, room_check=True)
    assert_refused_cleanly(report)
    err = report["stderr"]
    assert "No space left on device" in err and "BAD TERMINATION" not in err, err
    assert err.count("cannot write the results") == 1  # rank 0 says it


# ------------------------------------------------------------------ in-process, simulated


def cantilever(steps: int = 2) -> dict:
    return {
        "rod": {"length": 1.0, "elements": 4, "stiffness": {"EA": 1e4, "EI": 1.0}},
        "bc": [{"end": "start", "type": "clamped"}],
        "load": [{"type": "force", "end": "end", "value": [0.0, 1.0, 0.0]}],
        "analysis": {"load_steps": steps},
        "output": {"png": False},
    }


def earlier_results(out: Path) -> None:
    out.mkdir()
    (out / "summary.json").write_text(EARLIER)


def untouched(out: Path) -> bool:
    return sorted(p.name for p in out.iterdir()) == ["summary.json"] and (
        (out / "summary.json").read_text() == EARLIER
    )


def test_the_estimate_refuses_a_run_when_statvfs_reports_too_little(
    tmp_path: Path, monkeypatch
) -> None:
    """os.statvfs says 20 blocks are free: refused naming output.dir, before the solve,
    nothing written (no lock, no staging folder)."""
    import fenics_rods.outdir as outdir
    from fenics_rods.errors import SceneError
    from fenics_rods.runner import run
    from fenics_rods.scene import parse_scene

    real = os.statvfs

    class Full:
        def __init__(self, path) -> None:
            st = real(path)
            self.f_frsize, self.f_blocks, self.f_bavail = st.f_frsize, st.f_blocks, 20

    monkeypatch.setattr(outdir.os, "statvfs", Full)
    out = tmp_path / "out"
    earlier_results(out)
    with pytest.raises(SceneError, match="writes about") as err:
        run(parse_scene(cantilever()), out)
    assert err.value.key == "output.dir" and "free" in err.value.message
    assert untouched(out)


def test_a_failed_summary_write_on_rank_0_is_a_clean_output_error(
    tmp_path: Path, monkeypatch
) -> None:
    """summary.json (written by rank 0 alone) cannot be written: OutputError at the commit,
    nothing moved into DIR, the staging folder and the lock removed."""
    import fenics_rods.io as io
    from fenics_rods.errors import OutputError
    from fenics_rods.runner import run
    from fenics_rods.scene import parse_scene

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(io.json, "dump", full)
    out = tmp_path / "out"
    earlier_results(out)
    with pytest.raises(OutputError, match="No space left on device") as err:
        run(parse_scene(cantilever()), out)
    assert err.value.folder == str(out)
    assert untouched(out)


def test_a_checkpoint_that_cannot_be_written_keeps_the_last_one(
    tmp_path: Path, monkeypatch
) -> None:
    """The second checkpoint's state file does not fit: OutputError, the first checkpoint
    whole and no temporary file beside it, the run's stage and lock removed."""
    import fenics_rods.checkpoint as checkpoint
    from fenics_rods.errors import OutputError
    from fenics_rods.runner import run
    from fenics_rods.scene import load_scene

    scene = tmp_path / "swing.toml"
    text = SWING_TOML.format(t_end=0.06, EA=1.0e4, extra="", output="checkpoint_every = 2")
    scene.write_text(text)
    real, calls = checkpoint.np.savez, []

    def savez(fh, **arrays):
        calls.append(1)
        if len(calls) == 2:
            fh.write(b"part of a state")
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        real(fh, **arrays)

    monkeypatch.setattr(checkpoint.np, "savez", savez)
    out = tmp_path / "out"
    earlier_results(out)
    with pytest.raises(OutputError, match="No space left on device"):
        run(load_scene(scene), out)
    assert sorted(p.name for p in out.iterdir()) == ["checkpoint", "summary.json"]
    assert (out / "summary.json").read_text() == EARLIER
    kept = sorted(p.name for p in (out / "checkpoint").iterdir())
    assert kept == ["checkpoint.json", "state-000000002.r0.npz"], kept
    assert json.loads((out / "checkpoint" / "checkpoint.json").read_text())["step"] == 2
