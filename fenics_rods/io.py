"""Result files: the XDMF load series for ParaView, history.csv and summary.json."""

from __future__ import annotations

import csv
import json
import os
import shutil
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Protocol

import numpy as np
import ufl
from dolfinx import fem
from dolfinx.io import XDMFFile
from mpi4py import MPI

from fenics_rods import elements, outdir


class Observable(Protocol):
    """What the writers need of a model: its mesh and P1-exact output expressions."""

    def output_expressions(self) -> Mapping[str, ufl.core.expr.Expr]: ...

    def nodal_arrays(self) -> dict[str, np.ndarray]: ...


class SeriesWriter:
    """Writes the model's output fields per load step (or time) into one XDMF file.

    XDMF in DOLFINx 0.11 takes P1 functions only; the fields are the vertex values, which are
    exact nodal values of the Hermite centreline.
    """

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
        self._file = XDMFFile(domain.comm, str(path), "w")
        self._file.write_mesh(domain)

    def write(self, t: float) -> None:
        """Evaluate every field and append it at time ``t``."""
        for f, expr in self._functions:
            if expr is not None:
                f.interpolate(expr)
            self._file.write_function(f, t)

    def close(self) -> None:
        self._file.close()


def gather_centreline(model: Observable, comm: MPI.Comm) -> dict[str, np.ndarray] | None:
    """Owned nodal arrays of every rank, on rank 0, sorted by arc length (None elsewhere)."""
    local = model.nodal_arrays()
    parts = comm.gather(local, root=0)
    if comm.rank != 0:
        return None
    merged = {k: np.concatenate([p[k] for p in parts]) for k in local}
    order = np.argsort(merged["S"])
    return {k: v[order] for k, v in merged.items()}


def write_history(path: Path, rows: Iterable[Mapping[str, object]]) -> None:
    """One CSV row per load step; the columns are the keys of the first row."""
    rows = list(rows)
    with open(path, "w", newline="") as fh:
        if not rows:
            return
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def write_json(path: Path, data: Mapping) -> None:
    """Pretty JSON."""
    with open(path, "w") as fh:
        json.dump(data, fh, indent=2, sort_keys=False)
        fh.write("\n")


class StagedOutput:
    """Results are written into a staging folder and moved into DIR only at the end.

    A run that fails before it finishes leaves DIR as it was; files of a finished run replace
    those of the same name in DIR, nothing else there is touched.
    """

    def __init__(self, out_dir: Path, comm: MPI.Comm) -> None:
        self.out_dir = Path(out_dir)
        self.comm = comm
        outdir.claim(self.out_dir, comm)  # one run at a time; what dead runs left is removed
        self.stage = self.out_dir / f"{outdir.PARTIAL}{os.getpid() if comm.rank == 0 else 0}"
        name = comm.bcast(self.stage.name if comm.rank == 0 else None, root=0)
        self.stage = self.out_dir / name
        if comm.rank == 0:
            self.stage.mkdir(parents=True, exist_ok=True)
        comm.barrier()

    def path(self, name: str) -> Path:
        return self.stage / name

    def commit(self) -> None:
        """Move the staged files into DIR (collective)."""
        self.comm.barrier()
        if self.comm.rank == 0:
            for item in sorted(self.stage.iterdir()):
                os.replace(item, self.out_dir / item.name)
            self.stage.rmdir()
        outdir.release(self.out_dir, self.comm)
        self.comm.barrier()

    def discard(self) -> None:
        """Remove the staging folder (collective)."""
        self.comm.barrier()
        if self.comm.rank == 0:
            shutil.rmtree(self.stage, ignore_errors=True)
        outdir.release(self.out_dir, self.comm)
        self.comm.barrier()
