"""The ``fenics-rods`` command (run, check, study, batch, schema): argv, logging, exceptions ->
exit codes."""

from __future__ import annotations

import argparse
import json
import logging
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from fenics_rods import schemas  # data and the standard library only

EXIT_OK, EXIT_NOT_CONVERGED, EXIT_BAD_INPUT = 0, 1, 2


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="fenics-rods",
        description="Geometrically exact Kirchhoff rods with FEniCSx (Romero & Gebhardt).",
        epilog="Exit status: 0 converged, 1 not converged or interrupted (SIGTERM, Ctrl-C: "
        "stopped between steps, the steps done written), 2 bad input or an output folder that "
        "cannot take the results (in use, unwritable, full: nothing written).",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="solve a scene and write results")
    run.add_argument("scene", help="scene file (TOML)")
    run.add_argument("--out", help="output folder (overrides [output] dir)")
    run.add_argument("-v", "--verbose", action="store_true", help="log every load step")
    run.add_argument(
        "--restart",
        metavar="DIR",
        help="continue a dynamic or continuation run from the last checkpoint in DIR "
        "(output.checkpoint_every; the same scene up to analysis.t_end or analysis.max_steps, "
        "on as many ranks); results go to DIR unless --out is given",
    )
    check = sub.add_parser("check", help="validate a scene and print the model it would solve")
    check.add_argument("scene", help="scene file (TOML)")
    study = sub.add_parser(
        "study",
        help="solve a scene over a grid (elements, dt, ...): errors against a reference, "
        "observed orders, wall time and memory",
    )
    study.add_argument("scene", help="scene file (TOML)")
    study.add_argument(
        "--vary",
        action="append",
        required=True,
        metavar="KEY=V1,V2,...",
        help="values of a scene key (repeatable: the grid is the Cartesian product); KEY is "
        "elements, dt, integrator, load_steps, quadrature_degree, axial, grading, principle, "
        "rho_inf or a dotted scene path such as rod.stiffness.EA",
    )
    study.add_argument(
        "--reference",
        help='"analytic" (the scene\'s [reference] table), "finest" (the finest run, not '
        "independent) or a saved run's folder or summary.json; default: analytic if the "
        "scene has [reference], else finest",
    )
    study.add_argument(
        "--repeat",
        type=int,
        default=1,
        metavar="N",
        help="solve every grid point N times and keep the fastest (solves of a few ms are "
        "otherwise timer and scheduler noise); default 1",
    )
    study.add_argument("--out", help="output folder (default out/study-<scene name>)")
    study.add_argument("-v", "--verbose", action="store_true", help="log every run")
    batch = sub.add_parser(
        "batch",
        help="solve many scene files into one folder with one summary table (under mpirun "
        "the scenes are dealt over the ranks, each solved whole on one)",
    )
    batch.add_argument("scenes", nargs="+", help="scene files (TOML)")
    batch.add_argument("--out", default="out/batch", help="output folder (default out/batch)")
    batch.add_argument("-v", "--verbose", action="store_true", help="log every scene")
    schema = sub.add_parser(
        "schema",
        help="print the JSON Schema of the scene format or of summary.json (for editors: "
        "Taplo / Even Better TOML validate and complete scene files from it)",
    )
    schema.add_argument("which", choices=schemas.NAMES, help="which schema")
    return parser


class _RankZero(logging.Filter):
    def __init__(self, rank: int) -> None:
        super().__init__()
        self.rank = rank

    def filter(self, record: logging.LogRecord) -> bool:
        return self.rank == 0


def _setup_logging(rank: int, verbose: bool) -> None:
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("fenics-rods: %(message)s"))
    handler.addFilter(_RankZero(rank))
    root = logging.getLogger("fenics_rods")
    root.handlers[:] = [handler]
    root.setLevel(logging.INFO if verbose else logging.WARNING)


def _out_dir(scene, override: str | None) -> Path:
    from fenics_rods.errors import SceneError

    raw = override if override is not None else scene.output.dir
    key = "--out" if override is not None else "output.dir"
    out = Path(raw) if raw is not None else Path("out") / Path(scene.source).stem
    if out.exists() and not out.is_dir():
        raise SceneError(key, f"must be a folder, but {str(out)!r} is a file")
    return out


def _terminal_bar(rank: int, describe: Callable[[int, int, object], str]):
    """A one-line progress bar on rank 0's terminal (none off a TTY or under CI); ``describe``
    gives the text after the bar for (done, total, what)."""
    if rank != 0 or not sys.stderr.isatty() or os.environ.get("CI"):
        return None

    def draw(done: int, total: int, what: object) -> None:
        bar = int(30 * done / total)
        end = "\n" if done == total else ""
        text = describe(done, total, what)
        sys.stderr.write(f"\r  [{'#' * bar}{'.' * (30 - bar)}] {text}{end}")
        sys.stderr.flush()

    return draw


def _progress_bar(rank: int):
    """Load or time steps of one run."""
    return _terminal_bar(rank, lambda step, steps, t: f"step {step}/{steps}, t = {t:.4g}")


def _grid_progress(rank: int):
    """The runs of a study (rank 0's share of the grid)."""
    return _terminal_bar(rank, lambda done, total, what: f"run {done}/{total}: {what:40.40}")


def _study(args: argparse.Namespace, comm, say) -> int:
    """fenics-rods study: the grid, its report, and the exit status."""
    import shlex

    _no_petsc_signal_handler()  # before PETSc starts: a closed stdout is not a crash

    from fenics_rods.errors import OutputError, SceneError
    from fenics_rods.study import run_study

    words = ["fenics-rods", "study", args.scene]
    words += [w for v in args.vary for w in ("--vary", v)]
    words += ["--reference", args.reference] if args.reference else []
    words += ["--repeat", str(args.repeat)] if args.repeat != 1 else []
    words += ["--out", args.out] if args.out else []
    command = " ".join(shlex.quote(w) for w in words)
    try:
        result = run_study(
            args.scene,
            args.vary,
            args.reference,
            args.out,
            comm,
            progress=_grid_progress(comm.rank),
            command=command,
            repeat=args.repeat,
        )
    except SceneError as err:
        say(f"fenics-rods: bad input in {args.scene}: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OutputError as err:
        return _output_failed(err, comm, say)
    failed = sum(not row["converged"] for row in result.rows)
    say(result.accuracy)
    for line in result.fitted:
        say(f"fitted order {line[2:]}")
    say(
        f"study: {len(result.rows)} runs in {result.wall_time:.1f} s"
        + (f", {failed} NOT converged" if failed else "")
        + f"; reference: {result.reference}; results in {result.out_dir}/"
    )
    return EXIT_OK if result.converged else EXIT_NOT_CONVERGED


def _batch(args: argparse.Namespace, comm, say) -> int:
    """fenics-rods batch: every scene, one table, and the exit status."""
    _no_petsc_signal_handler()  # before PETSc starts (the imports below start it)
    from fenics_rods.errors import OutputError, SceneError
    from fenics_rods.study.batch import run_batch

    try:
        result = run_batch(args.scenes, args.out, comm)
    except SceneError as err:
        say(f"fenics-rods: bad input: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OutputError as err:
        return _output_failed(err, comm, say)
    failed = [r["scene"] for r in result.rows if not r["converged"]]
    say(
        f"batch: {len(result.rows)} scenes in {result.wall_time:.1f} s"
        + (f", NOT converged: {', '.join(failed)}" if failed else ", all converged")
        + f"; results in {result.out_dir}/ (batch.md, batch.csv)"
    )
    return EXIT_OK if result.converged else EXIT_NOT_CONVERGED


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``fenics-rods``; returns the exit status."""
    args = _parser().parse_args(argv)
    if args.command == "schema":  # data only: nothing solved, no DOLFINx
        _print(schemas.text(args.which), end="")
        return EXIT_OK
    from mpi4py import MPI

    from fenics_rods.errors import SceneError
    from fenics_rods.scene import load_scene

    comm = MPI.COMM_WORLD
    _setup_logging(comm.rank, getattr(args, "verbose", False))
    say = _print if comm.rank == 0 else (lambda *a, **k: None)
    if args.command == "study":
        return _study(args, comm, say)
    if args.command == "batch":
        return _batch(args, comm, say)
    try:
        scene = load_scene(args.scene)
        if args.command == "check":
            from fenics_rods.models.description import describe_scene

            say(json.dumps({"scene": scene.describe(), "model": describe_scene(scene)}, indent=2))
            return EXIT_OK
        restart = getattr(args, "restart", None)
        if restart is not None and scene.analysis.type not in ("dynamic", "continuation"):
            raise SceneError(
                "--restart", 'continues a run of analysis.type = "dynamic" or "continuation"'
            )
        out = args.out if args.out is not None or restart is None else restart
        out = _out_dir(scene, out)
    except SceneError as err:
        say(f"fenics-rods: bad input in {args.scene}: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT

    # a scheduler's SIGTERM (or Ctrl-C) ends the run between steps with what is done, instead
    # of PETSc's handler aborting the MPI job and losing every step (fenics_rods.stop)
    _no_petsc_signal_handler()
    from fenics_rods import stop

    stop.install()
    from fenics_rods.errors import ConvergenceError, OutputError
    from fenics_rods.runner import run

    try:
        result = run(scene, out, comm, progress=_progress_bar(comm.rank), restart=restart)
    except SceneError as err:  # a checkpoint or a folder that does not fit (before writing)
        say(f"fenics-rods: bad input in {args.scene}: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OutputError as err:  # a full disk on the way: cleaned up, DIR as it was
        return _output_failed(err, comm, say)
    except ConvergenceError as err:  # a failure the runner could not report in files
        say(f"fenics-rods: NOT CONVERGED: {err}", file=sys.stderr)
        return EXIT_NOT_CONVERGED
    s = result.summary
    tip = s["tip"]["position"]
    if "buckling" in s:
        found = f"critical load factor {s['buckling']['critical_load_factor']:.10g}"
    elif "newton_iterations" in s:
        found = (
            f"{s['newton_iterations']} Newton iterations, "
            f"tip at ({tip[0]:.9g}, {tip[1]:.9g}, {tip[2]:.9g})"
        )
    else:
        found = "no result"
    say(
        f"{'converged' if result.converged else 'NOT CONVERGED'}: {s['model']['principle']} "
        f"principle, {s['model']['dofs']} DOFs, {found}; results in {out}/"
    )
    if not result.converged:
        say(f"fenics-rods: {s['message']}", file=sys.stderr)
    return EXIT_OK if result.converged else EXIT_NOT_CONVERGED


def _output_failed(err: Exception, comm, say) -> int:
    """A write that failed (OutputError): the message, and exit status 2 as for a folder that
    cannot be written; the same status as bad input, for a scheduler's script that does not
    tell them apart: nothing was written, the run must be started again once the folder
    can take it. A process holding an HDF5 file that failed cannot end normally (closing
    it aborts: fenics_rods.h5errors): it ends here, on every rank, its clean-up done."""
    from fenics_rods import h5errors

    say(f"fenics-rods: {err}", file=sys.stderr)
    if h5errors.unclosable():
        comm.barrier()
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(EXIT_BAD_INPUT)
    return EXIT_BAD_INPUT


def _print(*args, **kwargs) -> None:
    """print, quiet once the reader of stdout has gone (``fenics-rods check ... | head``): the
    run's status and files stand, and neither a traceback nor an abort follows."""
    try:
        print(*args, **kwargs)
        (kwargs.get("file") or sys.stdout).flush()
    except BrokenPipeError:
        devnull = os.open(os.devnull, os.O_WRONLY)  # also for the flush at exit
        os.dup2(devnull, (kwargs.get("file") or sys.stdout).fileno())


def _no_petsc_signal_handler() -> None:
    """Ask PETSc (before it starts) to leave SIGTERM and SIGINT to Python."""
    options = os.environ.get("PETSC_OPTIONS", "")
    if "-no_signal_handler" not in options.split():
        os.environ["PETSC_OPTIONS"] = f"{options} -no_signal_handler".strip()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
