"""The composition root: scene -> mesh -> model -> solver -> result files."""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from dolfinx import default_scalar_type, fem
from mpi4py import MPI

from fenics_rods import DOLFINX_VERSION, __version__, elements, io, recovery
from fenics_rods.errors import ConvergenceError
from fenics_rods.forms import kinetic
from fenics_rods.forms.four_field import Quadrature
from fenics_rods.jitclock import JitClock, Stopwatch
from fenics_rods.meshes import StraightCentreline, create_rod_mesh, graded_parameters
from fenics_rods.meshes.curves import Arc, Helix, PolylineCurve, Ring
from fenics_rods.meshes.interval import Orientation, RodMesh
from fenics_rods.model import FourFieldStatics
from fenics_rods.model_mixed import MixedStatics
from fenics_rods.resultants import Resultants
from fenics_rods.scene import Scene
from fenics_rods.solvers.modal import ModalResult, classify, mode_fractions, solve_modes
from fenics_rods.solvers.stability import StabilityCheck
from fenics_rods.solvers.statics import StaticResult, StaticSolver, StepRecord

log = logging.getLogger(__name__)


def model_report(scene: Scene) -> dict:
    """The model a scene asks for: principle, fields and DOF count (no DOLFINx objects)."""
    if scene.principle == "mixed":
        return _mixed_report(scene)
    with_twist = scene.torsion_active
    fields = ["r (cubic Hermite in arc length: nodal r and r' in P1)"]
    notes = []
    if with_twist:
        fields.append("psi (cubic Hermite in arc length: nodal psi and psi' in P1)")
    else:
        notes.append("no torque, twist or torsion effect: psi is not a field (twist = 0)")
    normal = scene.plane_normal
    if normal is not None:
        why = (
            "a dead moment is represented by the four-field principle only in its plane"
            if any(ld.type == "moment" for ld in scene.loads)
            else "out-of-plane motion is not called for (effects.planar = false solves in 3D)"
        )
        notes.append(
            f"planar scene: solved in the plane normal to {np.round(normal, 12).tolist()} "
            f"with planar unknowns; {why}"
        )
    bs = elements.Layout(3 if normal is None else 2, with_twist).block_size
    n_vertices = scene.rod.elements + 1
    return {
        "principle": "four-field",
        "principle_reason": scene.principle_reason,
        "fields": fields,
        "dofs": n_vertices * bs,
        "planar": normal is not None,
        "elements": scene.rod.elements,
        "axial_strain": scene.discretisation.axial,
        "quadrature_degree": scene.discretisation.quadrature_degree,
        "stability": _stability_report(scene),
        "notes": notes,
    }


def _stability_report(scene: Scene) -> str:
    """Whether and when the stability of the equilibrium is computed (for `check`)."""
    when = scene.analysis.stability
    if when == "off" or (scene.analysis.type == "modal" and not scene.prestressed):
        return (
            'not computed (analysis.stability = "off")'
            if when == "off"
            else ("not computed: the modes are about the reference state")
        )
    what = "the final state" if when == "final" else "every accepted load step"
    return f"computed for {what}: negative eigenvalues of the tangent stiffness (inertia)"


#: what summary.json reports of the tip (e1, e2: the section axes, mixed principle)
_TIP_KEYS = ("position", "director", "twist", "e1", "e2")


def _mixed_report(scene: Scene) -> dict:
    layout = elements.Layout(3, with_twist=False, with_frame=True)
    return {
        "principle": "mixed",
        "principle_reason": scene.principle_reason,
        "fields": [
            "r (cubic Hermite in arc length: nodal r and r' in P1)",
            "nodal section frames: e3 = d, e1 = the axis carrier a projected normal to d "
            "(P1, its length and its part along d fixed by a gauge energy that vanishes at "
            "the solution), e2 = d x e1",
            "nodal twist rate k (P1); in a cell the frame is the no-drill rotation from its "
            "first vertex turned by a cubic drill angle (Kirchhoff's constraint and "
            "psi' = Omega.E3 hold by construction: eta and mu are not fields)",
        ],
        "dofs": (scene.rod.elements + 1) * layout.block_size,
        "planar": False,
        "elements": scene.rod.elements,
        "axial_strain": scene.discretisation.axial,
        "quadrature_degree": scene.discretisation.quadrature_degree,
        "stability": _stability_report(scene),
        "notes": [],
    }


def build_curve(scene: Scene):
    """The stress-free centreline of a scene (with its section frame and natural curvature)."""
    rod, shape = scene.rod, scene.rod.shape
    origin = np.array(rod.origin)
    if shape.kind == "arc":
        return Arc(shape.radius, shape.angle, origin, np.array(rod.direction), shape.normal)
    if shape.kind == "ring":  # the closed arc from rod.origin along rod.direction
        normal = np.array(shape.normal)
        inward = np.cross(normal, np.array(rod.direction))
        inward /= np.linalg.norm(inward)
        return Ring(shape.radius, origin + shape.radius * inward, normal, -inward)
    if shape.kind == "curve":
        return PolylineCurve.from_file(shape.file)
    if shape.kind == "helix":
        # rod.origin is the start point; curves.Helix takes the point on its axis
        probe = Helix(shape.radius, shape.pitch, shape.turns, shape.handedness, shape.axis)
        start = probe.basis[:, 0]
        return Helix(
            shape.radius,
            shape.pitch,
            shape.turns,
            shape.handedness,
            shape.axis,
            origin - shape.radius * start,
            start,
        )
    orientation = rod.stiffness.orientation
    return StraightCentreline(
        origin,
        np.array(rod.direction),
        rod.length,
        None if orientation is None else np.array(orientation),
        rod.pretwist,
    )


def build_mesh(scene: Scene, comm: MPI.Comm, orientation: Orientation = "forward") -> RodMesh:
    """The interval mesh of a scene's reference rod (cells of equal arc length, or graded)."""
    rod = scene.rod
    curve = build_curve(scene)
    s = graded_parameters(curve.length, rod.elements, rod.grading)
    return create_rod_mesh(comm, curve, s, orientation, closed=rod.shape.kind == "ring")


def build_model(
    scene: Scene,
    comm: MPI.Comm = MPI.COMM_WORLD,
    orientation: Orientation = "forward",
    loads: tuple | None = None,
    mesh: RodMesh | None = None,
) -> FourFieldStatics:
    """Mesh and discretised model of a scene (with other loads, on a given mesh, if asked)."""
    rod = scene.rod
    mesh = mesh if mesh is not None else build_mesh(scene, comm, orientation)
    stiff = rod.stiffness
    quad = Quadrature(scene.discretisation.quadrature_degree, scene.discretisation.axial)
    load_list = list(scene.loads if loads is None else loads)
    if scene.principle == "mixed":
        assert stiff.GJ is not None  # the scene checks
        return MixedStatics(
            mesh,
            stiff.EA,
            stiff.EI,
            stiff.EI if stiff.EI2 is None else stiff.EI2,
            stiff.GJ,
            list(scene.bcs),
            load_list,
            quad,
            mass_per_length=rod.rhoA,
            # a straight curve carries the orientation itself; a shaped one is turned to it
            axis=None
            if stiff.orientation is None or rod.shape.kind == "straight"
            else np.array(stiff.orientation),
        )
    return FourFieldStatics(
        mesh,
        stiff.EA,
        stiff.EI,
        stiff.GJ,
        list(scene.bcs),
        load_list,
        scene.torsion_active,
        quad,
        mass_per_length=rod.rhoA,
        plane_normal=None if scene.plane_normal is None else np.array(scene.plane_normal),
    )


@dataclass
class RunResult:
    """Everything a run produced, also for in-process use (tests, demos)."""

    converged: bool
    model: FourFieldStatics
    static: StaticResult
    summary: dict
    history: list[dict] = field(default_factory=list)
    files: dict[str, Path] = field(default_factory=dict)
    #: wall time of building the mesh and model (before the solver compiles its forms) [s]
    build_time: float = 0.0


def _tip_row(rec: StepRecord) -> dict:
    tip = rec.observed["tip"]
    return {
        "step": 0,
        "load_factor": rec.load_factor,
        "newton_iterations": rec.iterations,
        "residual_norm": rec.residual_norm,
        "tip_x": tip["position"][0],
        "tip_y": tip["position"][1],
        "tip_z": tip["position"][2],
        "tip_twist": tip["twist"],
    }


def run(
    scene: Scene,
    out_dir: str | Path | None = None,
    comm: MPI.Comm = MPI.COMM_WORLD,
    orientation: Orientation = "forward",
    progress: Callable[[int, int, float], None] | None = None,
) -> RunResult:
    """Solve a scene; write summary.json, history.csv, rod.xdmf and rod.png to out_dir.

    Files are staged and moved into ``out_dir`` only when the run ends (converged or not), so
    a run that fails on the way leaves ``out_dir`` untouched. ``summary.json["wall_time_s"]``
    splits the wall time: ``jit`` is every form compilation (or cache load) wherever it
    happens (:class:`fenics_rods.jitclock.JitClock`); ``solve``, ``modes`` and ``stability``
    exclude it.
    """
    with JitClock() as clock:
        result = _run(scene, out_dir, comm, orientation, progress, clock)
    return result


def _run(
    scene: Scene,
    out_dir: str | Path | None,
    comm: MPI.Comm,
    orientation: Orientation,
    progress: Callable[[int, int, float], None] | None,
    clock: JitClock,
) -> RunResult:
    t_start = time.perf_counter()
    model = build_model(scene, comm, orientation)
    build_time = time.perf_counter() - t_start
    if scene.analysis.type == "dynamic":
        outcome = _run_dynamic(scene, model, out_dir, comm, t_start, progress, clock)
        outcome.build_time = build_time
        return outcome
    static_options, modal_options = _split_options(scene.petsc_options)
    # modes about the reference state: nothing to solve statically (and an unsupported rod's
    # singular stiffness must never be factorised)
    solver = (
        static_solver(scene, model, static_options)
        if scene.analysis.type == "static" or scene.prestressed
        else None
    )
    check_stability = solver is not None and scene.analysis.stability != "off"
    stability = (
        StabilityCheck(model.jacobian, model.metric_form(), model.bcs, 3, model.jit_options)
        if check_stability
        else None
    )
    step_stability: list[dict] = []
    stage = io.StagedOutput(Path(out_dir), comm) if out_dir is not None else None
    resultants = Resultants(model) if scene.output.resultants else None
    writer = None
    if stage is not None and scene.output.xdmf:
        extra = resultants.functions if resultants is not None else None
        writer = io.SeriesWriter(model, model.rod.mesh, stage.path("rod.xdmf"), extra)
        writer.write(0.0)

    def observe() -> dict:
        return {"tip": model.end_state("end")}

    def on_step(rec: StepRecord) -> None:
        if resultants is not None:
            resultants.update()
        if writer is not None:
            writer.write(rec.load_factor)
        if stability is not None and scene.analysis.stability == "steps":
            step_stability.append(stability().as_dict())

    solve_clock = Stopwatch(clock)
    try:
        if solver is None:
            log.info("no loads and no moving supports: the modes are about the reference state")
            result = StaticResult(True, [], 0, 0, 0.0, 0.0, "nothing to solve statically")
        else:
            result = solver.solve(
                scene.analysis.load_steps, scene.analysis.max_step_cuts, observe, on_step
            )
        solve_time = solve_clock.read()
    except BaseException:
        if writer is not None:
            writer.close()
        if stage is not None:
            stage.discard()
        raise
    finally:
        if solver is not None:
            solver.destroy()
    if writer is not None:
        writer.close()
    final_stability = None
    stability_clock = Stopwatch(clock)
    if stability is not None:
        if result.converged:
            final_stability = step_stability[-1] if step_stability else stability().as_dict()
        stability.destroy()
    stability_time = stability_clock.read()

    history = []
    for i, rec in enumerate(result.steps, start=1):
        row = _tip_row(rec)
        row["step"] = i
        if step_stability:
            row["stable"] = step_stability[i - 1]["stable"]
            row["negative_eigenvalues"] = step_stability[i - 1]["negative_eigenvalues"]
            lowest = step_stability[i - 1]["lowest_eigenvalues"]
            row["lowest_eigenvalue"] = lowest[0] if lowest else None
        history.append(row)
    tip = model.end_state("end")
    summary = {
        "converged": result.converged,
        "message": result.message,
        "model": model_report(scene) | {"dofs": model.dofs},
        "tip": {k: tip[k] for k in _TIP_KEYS if k in tip},
        "newton_iterations": result.newton_iterations,
        "rejected_steps": result.rejected_steps,
        "load_stepping": result.note or "as asked for",
        "load_steps": [
            {
                "load_factor": r.load_factor,
                "iterations": r.iterations,
                "tip_position": r.observed["tip"]["position"],
            }
            for r in result.steps
        ],
        "wall_time_s": {
            "total": time.perf_counter() - t_start,
            "jit": clock.seconds,
            "solve": solve_time,
        },
        "mpi_size": comm.size,
        "versions": {"fenics_rods": __version__, "dolfinx": DOLFINX_VERSION},
        "scene": scene.describe(),
    }
    if final_stability is not None:
        summary["stability"] = final_stability
        if not final_stability["stable"]:
            n_neg = final_stability["negative_eigenvalues"]
            what = f"{n_neg} unstable mode(s)" if n_neg else "a neutral direction"
            log.warning(
                "the final state is an UNSTABLE equilibrium: the tangent stiffness has %s "
                "(summary.json: stability)",
                what,
            )
    if resultants is not None:
        resultants.update()
        summary["resultants"] = resultants.at_ends()
    modal = None
    converged = result.converged
    if scene.analysis.type == "modal" and converged:
        try:
            modal = _modes(scene, model, modal_options, summary)
        except ConvergenceError as err:  # reported as not converged, results still written
            converged = False
            summary["converged"], summary["message"] = False, str(err)
        else:
            summary["wall_time_s"]["modes"] = modal.solve_time
    if stability is not None:
        summary["wall_time_s"]["stability"] = stability_time
    files: dict[str, Path] = {}
    if stage is not None:
        if modal is not None:
            _write_modes(model, modal, stage, summary, scene.output.xdmf)
        rendered = scene.output.png and _render(model, comm, stage.path("rod.png"), scene)
        _finish_times(summary, t_start, clock)
        if comm.rank == 0:
            io.write_history(stage.path("history.csv"), history)
            io.write_json(stage.path("summary.json"), summary)
        stage.commit()
        out = Path(out_dir)
        names = ["summary.json", "history.csv"]
        names += ["rod.xdmf", "rod.h5"] if scene.output.xdmf else []
        names += ["rod.png"] if rendered else []
        names += (
            ["modes.csv"] + (["modes.xdmf", "modes.h5"] if scene.output.xdmf else [])
            if (modal is not None)
            else []
        )
        files = {n: out / n for n in names}
    _finish_times(summary, t_start, clock)
    return RunResult(converged, model, result, summary, history, files, build_time)


def _finish_times(summary: dict, t_start: float, clock: JitClock) -> None:
    """The run's total wall time and all of its JIT time so far."""
    summary["wall_time_s"]["total"] = time.perf_counter() - t_start
    summary["wall_time_s"]["jit"] = clock.seconds


#: pseudo-transient continuation of a rod that may rotate about a pin: the regularisation
#: c = PTC_FACTOR ||F|| / L^2 per unit of the metric int |dr|^2 dS (a first pseudo time step
#: that turns the free rotation by ~0.1 rad; fenics_rods.solvers.statics)
PTC_FACTOR = 10.0


def static_solver(scene: Scene, model: FourFieldStatics, options: dict) -> StaticSolver:
    """The static solver of a scene: regularised by pseudo-transient continuation when its
    supports leave a rigid rotation free (Scene.free_rotation)."""
    regularisation = None
    if scene.free_rotation:
        regularisation = (model.metric_form(), PTC_FACTOR / model.rod.curve.length**2)
    return StaticSolver(model, options, regularisation)


def _run_dynamic(
    scene: Scene,
    model: FourFieldStatics,
    out_dir: str | Path | None,
    comm: MPI.Comm,
    t_start: float,
    progress: Callable[[int, int, float], None] | None,
    clock: JitClock,
) -> RunResult:
    """A dynamic run (fenics_rods.runner_dynamics) with the common summary and files."""
    from fenics_rods.runner_dynamics import run_dynamic

    ok, parts, history, staged = run_dynamic(scene, model, out_dir, comm, progress, clock)
    tip = model.end_state("end")
    summary = {
        "converged": ok,
        "message": parts.pop("message"),
        "model": model_report(scene) | {"dofs": model.dofs, "inertia": scene.inertia},
        "tip": {k: tip[k] for k in _TIP_KEYS if k in tip},
    } | parts
    summary["scene"] = scene.describe()
    files: dict[str, Path] = {}
    stage = staged.get("stage")
    _finish_times(summary, t_start, clock)
    if stage is not None:
        rendered = scene.output.png and _render(model, comm, stage.path("rod.png"), scene)
        _finish_times(summary, t_start, clock)
        if comm.rank == 0:
            io.write_json(stage.path("summary.json"), summary)
        stage.commit()
        out = Path(out_dir)
        names = ["summary.json", "history.csv"] + (
            ["rod.xdmf", "rod.h5"] if scene.output.xdmf else []
        )
        names += ["rod.png"] if rendered else []
        files = {n: out / n for n in names}
    empty = StaticResult(ok, [], summary["newton_iterations"], 0, 0.0, 0.0)
    return RunResult(ok, model, empty, summary, history, files)


def _split_options(options: dict) -> tuple[dict, dict]:
    """[solver] options: eps_* and st_* go to the modal solver, the rest to the static one."""
    modal = {k: v for k, v in options.items() if k.startswith(("eps_", "st_"))}
    return {k: v for k, v in options.items() if k not in modal}, modal


def section_inertia(scene: Scene, domain) -> kinetic.Inertia:
    """The kinetic-energy data of a scene (effects.inertia resolved) as mesh constants."""
    rod = scene.rod

    def const(value: float | None) -> fem.Constant | None:
        return None if value is None else fem.Constant(domain, default_scalar_type(value))

    axes = None if rod.i1 is None else (const(rod.i1), const(rod.i2))
    return kinetic.Inertia(
        scene.inertia, const(rod.rhoA), const(rod.i_perp), const(rod.i_par), axes
    )


#: a free rod's rigid-body modes: |omega^2| below this fraction of EI/(rho A L^4) (measured
#: round-off: 5e-6; the lowest flexible mode of a free-free beam is ~500, of a ring ~1e4)
RIGID = 1e-3
#: above this many elements the modal round-off floor exceeds ~1e-7 (see _modes)
MODAL_ROUND_OFF_ELEMENTS = 256


def _modes(scene: Scene, model: FourFieldStatics, options: dict, summary: dict) -> ModalResult:
    """Vibration modes about the solved state; adds ``modes`` and the inertia to the summary."""
    domain = model.rod.mesh
    inertia = section_inertia(scene, domain)
    # the natural scale of the bending eigenvalues, EI/(rho A L^4)
    stiffness = scene.rod.stiffness
    bending = min(stiffness.EI, stiffness.EI2 or stiffness.EI)
    scale = bending / (scene.rod.rhoA * model.rod.curve.length**4)
    free = not model.bcs
    modal = solve_modes(
        model.jacobian,
        model.mass_form(inertia),
        model.bcs,
        model.space,
        scene.analysis.modes,
        {"st_" + k: v for k, v in model.solver_defaults.items() if k.startswith("mat_mumps")}
        | options,
        # free-free: K is singular (rigid-body modes at omega^2 = 0); shift-and-invert about
        # a negative target keeps K - sigma M regular and still finds the lowest modes first
        target=-scale if free else 0.0,
    )
    placeholder = fem.Function(model.space)
    measures = {
        name: fem.form(m) for name, m in model.motion_measures(placeholder, inertia).items()
    }
    shares = mode_fractions(modal.modes, placeholder, measures)
    prestressed = scene.prestressed
    omega = modal.omega
    if free:  # rigid-body modes: omega^2 is round-off (of either sign), omega is 0
        omega = np.where(np.abs(modal.omega_squared) < RIGID * scale, 0.0, omega)
    summary["model"]["inertia"] = scene.inertia
    summary["modes"] = {
        "about": "static state" if prestressed else "reference state",
        "omega": [None if np.isnan(w) else float(w) for w in omega],
        "omega_squared": modal.omega_squared.tolist(),
        "frequency_hz": [None if np.isnan(w) else float(w / (2 * np.pi)) for w in omega],
        "kind": [
            "rigid" if free and abs(w2) < RIGID * scale else classify(share)
            for w2, share in zip(modal.omega_squared, shares, strict=True)
        ],
        "motion_fractions": shares,
        "symmetric_stiffness": modal.symmetric,
    }
    if free:
        rigid = sum(abs(w2) < RIGID * scale for w2 in modal.omega_squared)
        summary["modes"]["free"] = (
            f"no supports: {rigid} of the {len(omega)} modes are rigid-body motions (omega ~ 0)"
        )
    if scene.rod.elements > MODAL_ROUND_OFF_ELEMENTS:
        note = (
            f"{scene.rod.elements} elements: the lowest frequencies carry a round-off error "
            "of the factorised fourth-order stiffness that grows like N^4 (measured on a "
            "clamped-free rod: 6e-8 at 256 elements, 1e-5 at 1024, 5e-3 at 16384), above the "
            "discretisation error from about 128 elements; fewer elements are more accurate"
        )
        log.warning("modes: %s", note)
        summary["modes"]["note"] = note
    return modal


def _write_modes(
    model: FourFieldStatics, modal: ModalResult, stage: io.StagedOutput, summary: dict, xdmf: bool
) -> None:
    """modes.csv (rank 0) and modes.xdmf: mode k at "time" k, scaled to unit displacement."""
    comm = model.rod.comm
    modes = summary["modes"]
    if comm.rank == 0:
        rows = [
            {"mode": i + 1, "omega": w, "frequency_hz": f, "kind": k}
            | {f"motion_{n}": v for n, v in share.items()}
            for i, (w, f, k, share) in enumerate(
                zip(
                    modes["omega"],
                    modes["frequency_hz"],
                    modes["kind"],
                    modes["motion_fractions"],
                    strict=True,
                )
            )
        ]
        io.write_history(stage.path("modes.csv"), rows)
    if not xdmf:
        return
    shape = fem.Function(model.space, name="mode")

    class _Shapes:
        def output_expressions(self) -> dict:
            return model.mode_expressions(shape)

    writer = io.SeriesWriter(_Shapes(), model.rod.mesh, stage.path("modes.xdmf"))
    for i, mode in enumerate(modal.modes, start=1):
        scale = comm.allreduce(np.max(np.abs(mode.x.array), initial=0.0), op=MPI.MAX) or 1.0
        shape.x.array[:] = mode.x.array / scale
        writer.write(float(i))
    writer.close()


def recovered_axis(model: FourFieldStatics, nodal: dict) -> np.ndarray:
    """e1 at the vertices after a four-field solve (fenics_rods.recovery; gathered arrays)."""
    return recovery.recovered_axis(model.rod.curve, nodal)


def _support_symbols(scene: Scene, nodal: dict) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """(kind, point, tangent into the rod) of each supported end for the picture."""
    out = []
    for bc, k, sign in ((scene.bcs[0], 0, 1.0), (scene.bcs[1], -1, -1.0)):
        if bc.type == "free":
            continue
        kind = "sliding" if bc.slide else bc.type
        out.append((kind, nodal["r"][k], sign * nodal["d"][k]))
    return out


def _render(model: FourFieldStatics, comm: MPI.Comm, path: Path, scene: Scene) -> bool:
    """PNG of the deformed rod (rank 0); a failed picture is a warning, not a failed run."""
    nodal = io.gather_centreline(model, comm)
    ok = False
    if comm.rank == 0:
        rod = scene.rod
        reference = model.rod.curve.position(nodal["S"])
        twist = nodal["psi"] if scene.torsion_active and scene.principle == "four-field" else None
        axis = nodal.get("e1")
        if axis is None and twist is not None:  # the decoupled path: Lambda from (r, psi)
            axis = recovered_axis(model, nodal)
        supports = _support_symbols(scene, nodal)
        if model.rod.closed:  # close the loop: the seam vertex again at S = L
            nodal = {k: np.concatenate([v, v[:1]]) for k, v in nodal.items()}
            reference = np.concatenate([reference, reference[:1]])
            axis = None if axis is None else np.concatenate([axis, axis[:1]])
        try:
            from fenics_rods.render import planar_normal, render_rod

            # a scene that stays in a plane is drawn normal to it (also the mixed principle's,
            # solved in 3D: a deep arch seen obliquely hides its shape)
            view = scene.plane_normal
            if view is None:
                view = planar_normal(np.vstack([nodal["r"], reference]))

            render_rod(
                nodal["r"],
                path,
                reference=reference,
                radius=rod.radius,
                twist=twist,
                axis=axis,
                title=f"{Path(scene.source).stem}: {model.principle} principle, "
                f"{scene.analysis.type}",
                view_normal=view,
                supports=supports,
                up=next(
                    (-np.asarray(ld.value) for ld in scene.loads if ld.type == "gravity"), None
                ),
            )
            ok = True
        except Exception as err:  # the results stand without the picture
            log.warning("rod.png was not written: %s", err)
    return bool(comm.bcast(ok, root=0))
