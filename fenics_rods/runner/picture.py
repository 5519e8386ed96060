"""rod.png: the solved rod as a tube (fenics_rods.render), drawn on rank 0 from the gathered
vertices, with its supports, normal to the plane of a planar scene, gravity pointing down."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
from mpi4py import MPI

from fenics_rods import io, outdir
from fenics_rods.models.base import RodModel
from fenics_rods.scene import Scene

log = logging.getLogger(__name__)


def support_symbols(
    scene: Scene, nodal: dict, reference: np.ndarray
) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """(kind, point, direction into the rod) of each supported end for the picture: a clamp
    along the rod's tangent there, a sliding support along the axis it slides on (the
    reference's), a pin's cone along the reference too (a pin does not turn with the rod)."""
    out = []
    for bc, k, sign in ((scene.bcs[0], 0, 1.0), (scene.bcs[1], -1, -1.0)):
        if bc.type == "free":
            continue
        kind = {("clamped", True): "sliding", ("pinned", True): "sliding pin"}.get(
            (bc.type, bc.slide), bc.type
        )
        if bc.type == "clamped" and not bc.slide:
            direction = sign * nodal["d"][k]
        else:
            direction = reference[1 if k == 0 else -2] - reference[k]  # into the rod
        out.append((kind, nodal["r"][k], direction))
    return out


def render(model: RodModel, comm: MPI.Comm, path: Path, scene: Scene) -> bool:
    """PNG of the deformed rod (rank 0); a failed picture is a warning, not a failed run."""
    nodal = io.gather_centreline(model, comm)
    ok = False
    if comm.rank == 0:
        reference = model.rod.curve.position(nodal["S"])
        twist, axis = model.picture_fields(nodal)
        supports = support_symbols(scene, nodal, reference)
        if model.rod.closed:  # close the loop: the seam vertex again at S = L
            nodal = {k: np.concatenate([v, v[:1]]) for k, v in nodal.items()}
            reference = np.concatenate([reference, reference[:1]])
            twist = None if twist is None else np.concatenate([twist, twist[:1]])
            axis = None if axis is None else np.concatenate([axis, axis[:1]])
        try:
            from fenics_rods.render import render_rod
            from fenics_rods.render_geometry import planar_normal

            # a scene that stays in a plane is drawn normal to it (also the mixed principle's,
            # solved in 3D: a deep arch seen obliquely hides its shape)
            view = scene.plane_normal
            if view is None:
                view = planar_normal(np.vstack([nodal["r"], reference]))
            gravity = [ld.value for ld in scene.loads if ld.type == "gravity"]
            render_rod(
                nodal["r"],
                path,
                reference=reference,
                radius=scene.rod.radius,
                twist=twist,
                axis=axis,
                title=f"{Path(scene.source).stem}: {model.principle} principle, "
                f"{scene.analysis.type}",
                view_normal=view,
                supports=supports,
                up=-np.asarray(gravity[0]) if gravity else None,
            )
            ok = True
        except OSError as err:  # a full disk: the stage raises it on every rank at commit
            _failed(path, err)
        except Exception as err:  # the results stand without the picture
            log.warning("rod.png was not written: %s", err)
    return bool(comm.bcast(ok, root=0))


def plot_history_file(history: list[dict], scene: Scene, stage, comm: MPI.Comm) -> bool:
    """history.png of a dynamic run on rank 0 (fenics_rods.render_history); False, with a
    warning, where it cannot be drawn (the results stand without it)."""
    ok = False
    if comm.rank == 0 and history:
        try:
            from fenics_rods.render_history import plot_history

            plot_history(history, stage.path("history.png"), title=Path(scene.source).stem)
            ok = True
        except OSError as err:
            _failed(stage.path("history.png"), err)
        except Exception as err:
            log.warning("history.png was not written: %s", err)
    return bool(comm.bcast(ok, root=0))


def animate(frames: list, scene: Scene, stage, comm: MPI.Comm) -> bool:
    """rod.gif of a dynamic run's output steps on rank 0 (fenics_rods.render_animation);
    False, with a warning, where it cannot be drawn."""
    ok = False
    if comm.rank == 0 and frames:
        try:
            from fenics_rods.render_animation import write_animation
            from fenics_rods.render_geometry import planar_normal

            # a motion that stays in a plane is drawn in it (dynamics is solved in 3D)
            view = scene.plane_normal
            if view is None:
                view = planar_normal(np.vstack([r for _, r in frames]))
            write_animation(
                frames,
                stage.path("rod.gif"),
                title=Path(scene.source).stem,
                view_normal=None if view is None else np.asarray(view),
            )
            ok = True
        except OSError as err:
            _failed(stage.path("rod.gif"), err)
        except Exception as err:
            log.warning("rod.gif was not written: %s", err)
    return bool(comm.bcast(ok, root=0))


def _failed(path: Path, err: OSError) -> None:
    """A picture that could not be written for want of space (or a quota, a size limit, an
    I/O error) is a failed run, not a warning: its stage raises it on every rank at commit.
    Other OSErrors (a graphics library that does not load) leave the results without it."""
    if err.errno not in outdir.WRITE_FAILURES or not io.StagedOutput.record(path, err):
        log.warning("%s was not written: %s", path.name, err)


__all__ = ["animate", "plot_history_file", "render", "support_symbols"]
