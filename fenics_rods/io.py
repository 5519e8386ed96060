"""Result files: the XDMF load series for ParaView, history.csv and summary.json, written
into a staging folder and committed at the end.

A write that fails (a full disk, a quota, a file-size limit) raises
:class:`fenics_rods.errors.OutputError` on every rank at the same point, so that no rank
waits for another in a collective call: the XDMF writer checks after every output step (all
ranks write it), and what rank 0 writes alone (CSV, JSON, pictures) fails into its stage and
is raised at the stage's next collective step (:meth:`StagedOutput.commit`).
"""

from __future__ import annotations

import contextlib
import csv
import errno
import json
import os
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from typing import Protocol

import numpy as np
import ufl
from dolfinx import fem
from dolfinx.io import XDMFFile
from mpi4py import MPI

from fenics_rods import elements, h5errors, outdir
from fenics_rods.errors import OutputError

#: the last tag of a complete XDMF file (DOLFINx does not report a failed save of the XML)
XDMF_END = b"</Xdmf>\n"


class Observable(Protocol):
    """What the writers need of a model: its mesh and P1-exact output expressions."""

    def output_expressions(self) -> Mapping[str, ufl.core.expr.Expr]: ...

    def nodal_arrays(self) -> dict[str, np.ndarray]: ...


class SeriesWriter:
    """Writes the model's output fields per load step (or time) into one XDMF file.

    XDMF in DOLFINx 0.11 takes P1 functions only; the fields are the vertex values, which are
    exact nodal values of the Hermite centreline.

    Before it creates the file and before each step, rank 0 asks for :attr:`ROOM` times the
    write's size plus :attr:`MARGIN` free: a disk that filled up since (another job) stops
    the run before HDF5 meets it, as HDF5 cannot always survive that (a file it fails to
    create ends the process in an assertion, measured). A disk that fills during a write is
    seen afterwards (fenics_rods.h5errors). Either way the file is then held, never closed.
    """

    #: free space asked for before a write, in multiples of its size (0: no check) and bytes
    ROOM, MARGIN = 2.0, 64 * 1024
    #: bytes of HDF5's and the XDMF's bookkeeping of one dataset (fenics_rods.runner.budget)
    DATASET, HEAD = 1024, 8192

    def __init__(
        self,
        model: Observable,
        domain,
        path: Path,
        extra: Mapping[str, fem.Function] | None = None,
    ) -> None:
        """``extra``: P1 fields kept up to date by the caller, written as they are (they
        replace model fields of the same name)."""
        self._functions: list[tuple[fem.Function, fem.Expression | None]] = []
        extra = dict(extra or {})
        for f in extra.values():
            self._functions.append((f, None))
        for name, expr in model.output_expressions().items():
            if name in extra:
                continue
            space = (
                elements.vector_space(domain)
                if expr.ufl_shape == (3,)
                else (elements.scalar_space(domain))
            )
            f = fem.Function(space, name=name)
            pts = space.element.interpolation_points
            jit = getattr(model, "jit_options", None)
            self._functions.append((f, fem.Expression(expr, pts, jit_options=jit)))
        self.path, self.comm, self.failed = Path(path), domain.comm, False
        vertices = domain.topology.index_map(0).size_global
        self._step = sum(
            8 * vertices * f.function_space.dofmap.index_map_bs + self.DATASET
            for f, _ in self._functions
        )
        mesh = 8 * (3 * vertices + 2 * domain.topology.index_map(1).size_global)
        h5errors.install()
        self._file = None
        with self._checked(self.HEAD + mesh):
            self._file = XDMFFile(domain.comm, str(path), "w")
            self._file.write_mesh(domain)

    def write(self, t: float) -> None:
        """Evaluate every field and append it at time ``t``; raises OutputError on every
        rank if the step could not be written on any."""
        for f, expr in self._functions:
            if expr is not None:
                f.interpolate(expr)
        with self._checked(self._step):
            for f, _ in self._functions:
                self._file.write_function(f, t)
            # HDF5's metadata to the disk now: a full disk shows at this step, not at close
            self._file.flush()

    def close(self) -> None:
        """Close the file (collective). A file that failed is never closed: it is held for
        good (fenics_rods.h5errors), as closing it, or its destructor, can end the process
        (measured: HDF5 assertions serially and under MPI)."""
        if self._file is None:  # closed, or failed and held
            return
        with self._checked(final=True):
            self._file.close()
        self._file = None

    @contextlib.contextmanager
    def _checked(self, size: int = 0, final: bool = False) -> Iterator[None]:
        """Around collective writes of about ``size`` bytes: too little room for them on
        rank 0, or whatever failed on any rank (a RuntimeError of DOLFINx, an error HDF5
        recorded but DOLFINx did not raise, an XDMF file cut short on rank 0), is raised as
        OutputError on every rank."""
        folder = str(outdir.folder_of(self.path))
        if size:
            problem = self._no_room(size) if self.comm.rank == 0 else None
            problem = self.comm.bcast(problem, root=0)
            if problem is not None:  # HDF5 has not seen it; the file is held all the same
                self._fail()
                raise OutputError(folder, problem)
        problem = None
        h5errors.take()  # nothing before this write counts
        with h5errors.watching():
            try:
                yield
            except RuntimeError as err:
                problem = str(err)
            problem = h5errors.take() or problem
        if problem is None and self.comm.rank == 0 and not final:
            problem = _xdmf_cut(self.path)
        problems = [p for p in self.comm.allgather(problem) if p is not None]
        if problems:
            self._fail()
            raise OutputError(folder, _worded(problems[0], self.path))

    def _fail(self) -> None:
        """Hold the file for good at once (not only in :meth:`close`: a caller that does not
        close the writer would otherwise leave it to the destructor)."""
        self.failed = True
        if self._file is not None:
            h5errors.keep(self._file)
        self._file = None

    def _no_room(self, size: int) -> str | None:
        """The system's "No space left on device" if the file system lacks room for a
        write of ``size`` bytes (and the margin), else None."""
        free = outdir.free_space(self.path.parent)
        if free is None or free >= self.ROOM * size + self.MARGIN or not self.ROOM:
            return None
        return f"{os.strerror(errno.ENOSPC)} ({outdir.size_text(free)} free)"


def gather_centreline(model: Observable, comm: MPI.Comm) -> dict[str, np.ndarray] | None:
    """Owned nodal arrays of every rank, on rank 0, sorted by arc length (None elsewhere)."""
    local = model.nodal_arrays()
    parts = comm.gather(local, root=0)
    if comm.rank != 0:
        return None
    merged = {k: np.concatenate([p[k] for p in parts]) for k in local}
    order = np.argsort(merged["S"])
    return {k: v[order] for k, v in merged.items()}


def _xdmf_cut(path: Path) -> str | None:
    """What is wrong with an XDMF file that does not end in its last tag, else None."""
    if not path.is_file():
        return f"{path.name} was not written"
    with open(path, "rb") as fh:
        fh.seek(max(0, os.fstat(fh.fileno()).st_size - len(XDMF_END)))
        if fh.read() == XDMF_END:
            return None
    return f"{path.name} was cut short"


def _worded(problem: str, path: Path) -> str:
    """A failure in the system's words where they are known: an XDMF file cut short or a
    RuntimeError of DOLFINx on a file system without space is "No space left on device"."""
    known = h5errors.reason(problem)
    if known is not None:
        return known
    if outdir.free_space(path.parent) == 0:
        return os.strerror(errno.ENOSPC)
    return problem


def write_history(path: Path, rows: Iterable[Mapping[str, object]]) -> None:
    """One CSV row per load step; the columns are the keys of the first row. Into a stage,
    a failed write is the stage's (see :meth:`StagedOutput.failing`)."""
    rows = list(rows)
    with StagedOutput.failing(path), open(path, "w", newline="") as fh:
        if not rows:
            return
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def write_json(path: Path, data: Mapping) -> None:
    """Pretty JSON (into a stage, a failed write is the stage's)."""
    with StagedOutput.failing(path), open(path, "w") as fh:
        json.dump(data, fh, indent=2, sort_keys=False)
        fh.write("\n")


class StagedOutput:
    """Results are written into a staging folder and moved into DIR only at the end.

    A run that fails before it finishes leaves DIR as it was; files of a finished run replace
    those of the same name in DIR, nothing else there is touched.
    """

    #: the stages of this process by folder (what :meth:`failing` charges a failure to)
    _open: dict[Path, StagedOutput] = {}

    def __init__(self, out_dir: Path, comm: MPI.Comm) -> None:
        self.out_dir = Path(out_dir)
        self.comm = comm
        self.problem: str | None = None  # a write on this rank that failed
        outdir.claim(self.out_dir, comm)  # one run at a time; what dead runs left is removed
        self.stage = self.out_dir / f"{outdir.PARTIAL}{os.getpid() if comm.rank == 0 else 0}"
        name = comm.bcast(self.stage.name if comm.rank == 0 else None, root=0)
        self.stage = self.out_dir / name
        problem = None
        if comm.rank == 0:
            try:
                self.stage.mkdir(parents=True, exist_ok=True)
            except OSError as err:
                problem = err.strerror
        problem = comm.bcast(problem, root=0)
        if problem is not None:
            outdir.release(self.out_dir, comm)
            raise OutputError(str(self.out_dir), problem)
        StagedOutput._open[self.stage] = self

    def path(self, name: str) -> Path:
        return self.stage / name

    @staticmethod
    def record(path: Path, err: OSError) -> bool:
        """Charge a failed write of ``path`` by one rank to the open stage holding it, to be
        raised on every rank at its :meth:`commit` (raised at once on one rank it would leave
        the others waiting in the next collective call); False if no stage holds it."""
        stage = StagedOutput._open.get(Path(path).parent)
        if stage is None:
            return False
        stage.problem = stage.problem or err.strerror or str(err)
        return True

    @staticmethod
    @contextlib.contextmanager
    def failing(path: Path) -> Iterator[None]:
        """Around a write by one rank: an OSError is :meth:`record`-ed (outside a stage it
        is raised as it is)."""
        try:
            yield
        except OSError as err:
            if not StagedOutput.record(path, err):
                raise

    def check(self) -> None:
        """Raise OutputError on every rank if a write failed on any (collective)."""
        problems = [p for p in self.comm.allgather(self.problem) if p is not None]
        if problems:
            raise OutputError(str(self.out_dir), problems[0])

    def commit(self) -> None:
        """Move the staged files into DIR (collective); if a file could not be written on
        any rank, nothing is moved and OutputError is raised on every rank."""
        self.check()
        problem = None
        if self.comm.rank == 0:
            try:
                for item in sorted(self.stage.iterdir()):
                    os.replace(item, self.out_dir / item.name)
                self.stage.rmdir()
            except OSError as err:  # a rename needs no space, but a folder may have to grow
                problem = err.strerror
        problem = self.comm.bcast(problem, root=0)
        if problem is not None:
            raise OutputError(str(self.out_dir), problem)
        StagedOutput._open.pop(self.stage, None)
        outdir.release(self.out_dir, self.comm)
        self.comm.barrier()

    def discard(self) -> None:
        """Remove the staging folder (collective)."""
        self.comm.barrier()
        StagedOutput._open.pop(self.stage, None)
        if self.comm.rank == 0:
            outdir.remove_stage(self.stage)
        outdir.release(self.out_dir, self.comm)
        self.comm.barrier()
