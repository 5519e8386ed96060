"""How much a run writes into its output folder, estimated before the solve from the scene and
the mesh (an upper estimate, so that a run that cannot fit is refused before it starts; the
writers still catch a disk that fills up on the way: fenics_rods.io).

The estimate is the sum over the files a run writes:

* rod.xdmf/rod.h5 (and modes, buckling, critical_modes): per output step and field, its
  vertex values (8 bytes a component, vectors 3) and HDF5's and the XDMF's bookkeeping of one
  dataset; per field an HDF5 group; per file the mesh and a fixed head. Measured on DOLFINx
  0.11: 420 bytes of HDF5 and 430 of XML a dataset, ~1.5 KiB a field's group, ~4 KiB a file
  (a 16-element swing, 102 writes of 5 fields: 593 KiB, estimated 707 KiB; a modal run's
  two files 53 KiB, estimated 124 KiB; with more vertices the values dominate, exactly),
  and the room the writer asks for before its last step (io.SeriesWriter.ROOM, MARGIN);
* CSV and JSON: a row of history.csv (or path.csv, modes.csv) measured 150-210 bytes,
  summary.json 3-5 KB plus ~150 bytes a load step;
* pictures (1200x800 rod.png measured 33-64 KB, history.png 57 KB, path.png ~50 KB,
  rod.gif 3.8 KB a frame);
* checkpoints: the state arrays of every rank and the history so far, twice (a new
  checkpoint is written beside the last one before that is removed);
* every file rounded up to a whole block of the file system.

The number of output steps is the scene's: load_steps (twice that for the cuts and
regrowth a hard static path takes), the time steps over output_every, or up to twice the
continuation's max_steps (a located critical point is a point of the path too).
"""

from __future__ import annotations

from mpi4py import MPI

from fenics_rods.io import SeriesWriter
from fenics_rods.models.base import RodModel
from fenics_rods.scene import Scene

#: bytes of HDF5 (object header, link, B-tree entry: 512) and of XDMF (a Grid element: 512)
#: a dataset, and of a file's head (superblock, root group, XML head): the writer's own
DATASET, HEAD = SeriesWriter.DATASET, SeriesWriter.HEAD
#: bytes of an HDF5 group (one a field)
GROUP = 2048
#: bytes of a CSV row (a dynamic run's 16 columns of up to 24 characters; 207 measured), of
#: a JSON summary's fixed part and of its entry a load step
ROW, SUMMARY, SUMMARY_STEP = 384, 16384, 512
#: pictures (about twice the largest measured, see the module docstring)
ROD_PNG, PLOT_PNG, GIF_FRAME = 160 * 1024, 96 * 1024, 8 * 1024
#: rod.gif's frames at most (fenics_rods.render_animation.MAX_FRAMES, not imported here:
#: it would load matplotlib for every run)
GIF_FRAMES = 120
#: arrays of a checkpoint's state (u, velocity and the integrator's own) and a JSON row
STATE_ARRAYS, CHECKPOINT_ROW = 4, 1024
#: files a run writes at most, each rounded up to a block (4 KiB: ext4's, xfs's and tmpfs's
#: page; a larger block adds at most this many blocks more)
FILES, BLOCK = 16, 4096


def _components(model: RodModel, scene: Scene, dynamic: bool) -> list[int]:
    """Components of each field of rod.xdmf (XDMF pads vectors to 3)."""
    fields = {n: e.ufl_shape for n, e in model.output_expressions().items()}
    if dynamic:
        fields["velocity"] = (3,)
    if scene.output.resultants and not dynamic:
        fields |= {n: e.ufl_shape for n, e in model.resultant_fields().items()}
        fields["contact_force"] = (3,)
        if model.recovers_frame:
            fields |= {"e1": (3,), "e2": (3,), "eta": (3,)}
    return [3 if shape else 1 for shape in fields.values()]


def _series(steps: int, components: list[int], vertices: int, cells: int) -> int:
    """An XDMF/HDF5 pair of ``steps`` writes of the fields, and the room its writer asks for
    before the last of them (io.SeriesWriter.ROOM: a run that fits is not stopped there)."""
    per_step = sum(8 * vertices * c + DATASET for c in components)
    mesh = 8 * 3 * vertices + 8 * 2 * cells + 2 * DATASET
    room = int(SeriesWriter.ROOM * per_step) + SeriesWriter.MARGIN
    return HEAD + GROUP * len(components) + mesh + steps * per_step + room


def _steps(scene: Scene) -> tuple[int, int]:
    """(output steps of rod.xdmf, rows of history.csv and friends)."""
    an = scene.analysis
    if an.type == "dynamic":
        steps = max(1, round(an.t_end / an.dt))
        return steps // an.output_every + 2, steps + 1  # t = 0, and a stop's last state
    if an.type == "continuation":
        points = 2 * an.path.max_steps + 2
        return points, points
    if an.type == "buckling":
        return 0, an.modes
    return 2 * an.load_steps + 1, 2 * an.load_steps


def estimate(scene: Scene, model: RodModel, comm: MPI.Comm) -> tuple[int, str]:
    """(bytes the run writes at most, what they are); the same on every rank (the mesh's
    global sizes), no communication."""
    an, out = scene.analysis, scene.output
    mesh = model.rod.mesh
    vertices = mesh.topology.index_map(0).size_global
    cells = mesh.topology.index_map(1).size_global
    dynamic = an.type == "dynamic"
    components = _components(model, scene, dynamic)
    steps, rows = _steps(scene)
    parts: dict[str, int] = {}
    if out.xdmf:
        series = _series(steps, components, vertices, cells) if steps else 0
        shapes = an.modes if an.type in ("modal", "buckling") else 0
        shapes += 1 if an.type == "static" and an.stability == "steps" else 0
        shapes += 8 if an.type == "continuation" else 0  # critical_modes: a few at most
        series += _series(shapes, components, vertices, cells) if shapes else 0
        writes = f"{steps + shapes} writes of {len(components)} fields on {vertices} vertices"
        parts[f"XDMF: {writes}"] = series
    tables = 2 if an.type == "continuation" else 1  # path.csv beside history.csv
    parts[f"CSV and JSON: {rows} rows"] = (
        tables * ROW * (rows + 1) + SUMMARY + SUMMARY_STEP * (rows if an.type == "static" else 0)
    )
    if out.png:
        pictures = ROD_PNG + (PLOT_PNG if an.type in ("dynamic", "continuation") else 0)
        parts["pictures"] = pictures
    if dynamic and out.animation:
        parts["rod.gif"] = GIF_FRAME * min(steps, GIF_FRAMES) + PLOT_PNG
    if dynamic and out.checkpoint_every is not None:
        dofs = model.space.dofmap.index_map.size_global * model.space.dofmap.index_map_bs
        ghosts = 2 * comm.size * model.space.dofmap.index_map_bs  # each rank's few ghosts
        state = 8 * STATE_ARRAYS * (dofs + ghosts) + 4096 * comm.size
        parts["checkpoints"] = 2 * (state + CHECKPOINT_ROW * rows)
    total = sum(parts.values()) + FILES * BLOCK
    what = ", ".join(f"{name} {_kib(size)}" for name, size in parts.items())
    return total, what


def _kib(n: int) -> str:
    return f"{n / 1024:.0f} KiB" if n < 10 * 1024**2 else f"{n / 1024**2:.0f} MiB"


__all__ = ["estimate"]
