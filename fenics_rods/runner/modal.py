"""The modal part of a modal run: vibration modes about the solved (or reference) state, their
classification, modes.csv and modes.xdmf."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
from dolfinx import fem
from mpi4py import MPI

from fenics_rods import io
from fenics_rods.errors import ConvergenceError
from fenics_rods.models.base import RodModel
from fenics_rods.models.description import describe_kinetic_energy
from fenics_rods.runner.build import section_inertia
from fenics_rods.scene import Scene
from fenics_rods.solvers.modal import ModalResult, classify, mode_fractions, solve_modes

log = logging.getLogger(__name__)

#: a rigid-body mode: |omega^2| below this fraction of EI/(rho A L^4) (measured round-off:
#: 5e-6; the lowest flexible mode of a free-free beam is ~500, of a ring ~1e4)
RIGID = 1e-3
#: above this many elements the modal round-off floor exceeds ~1e-7 (see modes)
#: omega^2's round-off bound (relative, solvers.modal.round_off_bounds) above which a modal
#: run says so (a clamped-free rod, EA L^2/EI = 1e4: 1.5e-8 at 64 elements, 3.7e-6 at 256,
#: 9.5e-4 at 1024, 0.24 at 4096, 45 at 16384; the actual error of omega_1^2 was 30-50 times
#: smaller: 6.9e-8, 3.1e-5 and 5.4e-3 at 256, 1024 and 4096, and omega_1 = 0 at 16384)
ROUND_OFF_NOTE = 1e-6
#: ... and at which it is refused as not converged: omega^2 is then not even sure of its sign
UNRESOLVED = 1.0


def modes(scene: Scene, model: RodModel, options: dict, summary: dict) -> ModalResult:
    """Vibration modes about the solved state; adds ``modes`` and the inertia to the summary."""
    inertia = section_inertia(scene, model.rod.mesh)
    # the natural scale of the bending eigenvalues, EI/(rho A L^4)
    stiffness = scene.rod.stiffness
    bending = min(stiffness.EI, stiffness.EI2 or stiffness.EI)
    scale = bending / (scene.rod.rhoA * model.rod.curve.length**4)
    # an unloaded rod that may move rigidly (no supports, or one pin): K is singular (rigid
    # modes at omega^2 = 0); shift-and-invert about a negative target keeps K - sigma M
    # regular and still finds the lowest modes first
    free = not scene.prestressed and (not model.bcs or scene.free_rotation)
    modal = solve_modes(
        model.jacobian_forms,
        model.mass_form(inertia),
        model.bcs,
        model.space,
        scene.analysis.modes,
        {"st_" + k: v for k, v in model.solver_defaults.items() if k.startswith("mat_mumps")}
        | options,
        target=-scale if free else 0.0,
        jit_options=model.jit_options,
    )
    placeholder = fem.Function(model.space)
    measures = {
        name: fem.form(m, jit_options=model.jit_options)
        for name, m in model.motion_measures(placeholder, inertia).items()
    }
    shares = mode_fractions(modal.modes, placeholder, measures)
    omega = modal.omega
    rigid = np.abs(modal.omega_squared) < RIGID * scale if free else np.zeros(omega.size, bool)
    omega = np.where(rigid, 0.0, omega)  # rigid-body modes: omega^2 is round-off, omega is 0
    summary["model"]["inertia"] = scene.inertia
    summary["model"]["kinetic_energy"] = describe_kinetic_energy(scene.inertia, scene.principle)
    summary["modes"] = {
        "about": "static state" if scene.prestressed else "reference state",
        "omega": [None if np.isnan(w) else float(w) for w in omega],
        "omega_squared": modal.omega_squared.tolist(),
        "frequency_hz": [None if np.isnan(w) else float(w / (2 * np.pi)) for w in omega],
        "kind": [
            "rigid" if is_rigid else classify(share)
            for is_rigid, share in zip(rigid, shares, strict=True)
        ],
        "motion_fractions": shares,
        "symmetric_stiffness": modal.symmetric,
    }
    if free:
        summary["modes"]["free"] = (
            f"{'no supports' if not model.bcs else 'one pinned end'}: {int(rigid.sum())} of the "
            f"{len(omega)} modes are rigid-body motions (omega ~ 0)"
        )
    elastic = modal.round_off[~rigid]
    summary["modes"]["round_off"] = [float(b) if np.isfinite(b) else None for b in modal.round_off]
    worst = float(elastic.max()) if elastic.size else 0.0
    if worst >= UNRESOLVED:
        raise ConvergenceError(
            f"the modes are not resolved in double precision: the round-off of the stiffness "
            f"can change omega^2 by {worst:.2g} times itself (solvers.modal.round_off_bounds; "
            "it grows like the fourth power of the element count for this fourth-order "
            f"problem). Use fewer rod.elements ({scene.rod.elements} now; cubic Hermite "
            "elements reach 1e-9 at 64), or, about a static state, keep away from its "
            "critical load (omega^2 there is within round-off of 0)"
        )
    if worst > ROUND_OFF_NOTE:
        note = (
            f"{scene.rod.elements} elements: the round-off of the fourth-order stiffness, "
            f"which grows like N^4, bounds omega^2's error by {worst:.1e} of itself (summary "
            "modes.round_off; measured on a clamped-free rod, the error was 30-50 times below "
            "the bound); above the discretisation error from about 128 elements, so fewer "
            "elements are more accurate"
        )
        log.warning("modes: %s", note)
        summary["modes"]["note"] = note
    return modal


class _Shapes:
    """The output fields of a mode shape held in ``shape`` (for io.SeriesWriter)."""

    def __init__(self, model: RodModel, shape: fem.Function) -> None:
        self.model, self.shape = model, shape
        self.jit_options = model.jit_options

    def output_expressions(self) -> dict:
        return self.model.mode_expressions(self.shape)


def write_modes(
    model: RodModel, modal: ModalResult, stage: io.StagedOutput, summary: dict, xdmf: bool
) -> None:
    """modes.csv (rank 0) and modes.xdmf: mode k at "time" k, scaled to unit displacement."""
    comm = model.rod.comm
    table = summary["modes"]
    if comm.rank == 0:
        rows = [
            {"mode": i + 1, "omega": w, "frequency_hz": f, "kind": k}
            | {f"motion_{n}": v for n, v in share.items()}
            for i, (w, f, k, share) in enumerate(
                zip(
                    table["omega"],
                    table["frequency_hz"],
                    table["kind"],
                    table["motion_fractions"],
                    strict=True,
                )
            )
        ]
        io.write_history(stage.path("modes.csv"), rows)
    if xdmf:
        write_shapes(model, modal.modes, stage.path("modes.xdmf"))


def write_shapes(model: RodModel, shapes: list[fem.Function], path: Path) -> None:
    """An XDMF series of mode shapes: shape k at "time" k, scaled to a largest nodal value
    of 1 (vibration or buckling modes)."""
    comm = model.rod.comm
    shape = fem.Function(model.space, name="mode")
    writer = io.SeriesWriter(_Shapes(model, shape), model.rod.mesh, path)
    for i, mode in enumerate(shapes, start=1):
        scale = comm.allreduce(np.max(np.abs(mode.x.array), initial=0.0), op=MPI.MAX) or 1.0
        shape.x.array[:] = mode.x.array / scale
        writer.write(float(i))
    writer.close()


__all__ = ["RIGID", "ROUND_OFF_NOTE", "UNRESOLVED", "modes", "write_modes", "write_shapes"]
