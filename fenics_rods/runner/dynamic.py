"""Dynamic runs: the initial state (reference or static, a pre-stressed mode, a velocity), the
integrator (energy-conserving or generalised-alpha), the time series and its files."""

from __future__ import annotations

import dataclasses
import logging
from collections.abc import Callable
from pathlib import Path

import numpy as np
import ufl
from dolfinx import default_scalar_type, fem
from mpi4py import MPI

from fenics_rods import checkpoint, io, stop
from fenics_rods.errors import ConvergenceError
from fenics_rods.forms import kinetic
from fenics_rods.jitclock import JitClock, Stopwatch
from fenics_rods.models.base import RodModel
from fenics_rods.models.description import describe_kinetic_energy
from fenics_rods.runner.build import build_model, section_inertia, static_solver
from fenics_rods.runner.files import commit_files
from fenics_rods.runner.momenta import Momenta, drifts
from fenics_rods.runner.picture import animate, plot_history_file
from fenics_rods.runner.result import RunResult, finish_times, summary_head, summary_tail
from fenics_rods.scene import Scene
from fenics_rods.solvers.alpha import AlphaIntegrator
from fenics_rods.solvers.dynamics import EnergyIntegrator
from fenics_rods.solvers.modal import solve_modes
from fenics_rods.solvers.records import StaticResult

log = logging.getLogger(__name__)


class _Energies:
    """Kinetic, stored and dead-force work of the current state, compiled once."""

    def __init__(self, model: RodModel, velocity: fem.Function, inertia) -> None:
        self.comm = model.rod.comm
        self.forms = {
            name: fem.form(form, jit_options=model.jit_options)
            for name, form in (
                ("kinetic", model.kinetic_energy(velocity, inertia)),
                ("potential", model.energy),
                ("work", model.work_of_dead_forces()),
            )
        }
        self.timed = [
            (spec, fem.form(form, jit_options=model.jit_options))
            for spec, form in model.timed_potentials()
        ]
        # moments have no potential: their work is summed over the steps, from the turn of
        # their section between the state of the last call (``previous``) and this one
        self.u, self.previous = model.u, fem.Function(model.space)
        self.previous.x.array[:] = model.u.x.array
        self.moments = [
            (spec, fem.form(form, jit_options=model.jit_options))
            for spec, form in model.moment_increments(self.previous)
        ]
        self.timed_work = 0.0
        self.last: tuple[float, list[float]] | None = None

    def _value(self, form: fem.Form) -> float:
        return self.comm.allreduce(fem.assemble_scalar(form), op=MPI.SUM)

    def __call__(self, t: float) -> dict[str, float]:
        """The energies at time t; the work of time-dependent loads and of moments is summed
        from the last call on, with the trapezoid of their factor, the work the energy step
        does with them (fenics_rods.models.base: prescribe)."""
        out = {k: self._value(f) for k, f in self.forms.items()}
        phis = [self._value(form) for _, form in self.timed]
        if self.last is not None:
            t0, before = self.last
            for (spec, _), phi, phi0 in zip(self.timed, phis, before, strict=True):
                self.timed_work += 0.5 * (spec.factor(t0) + spec.factor(t)) * (phi - phi0)
            for spec, form in self.moments:
                self.timed_work += 0.5 * (spec.factor(t0) + spec.factor(t)) * self._value(form)
        self.previous.x.array[:] = self.u.x.array
        self.last = (t, phis)
        out["work"] += self.timed_work
        out["total"] = out["kinetic"] + out["potential"] - out["work"]
        return out


class _Outputs:
    """Output fields of a dynamic state: the static ones and the velocity Dr[v] at vertices."""

    def __init__(self, model: RodModel, velocity: fem.Function) -> None:
        self.model, self.velocity = model, velocity
        self.jit_options = model.jit_options

    def output_expressions(self) -> dict:
        fields = self.model.output_expressions()
        fields["velocity"] = ufl.derivative(self.model.line.r_nodal, self.model.u, self.velocity)
        return fields


def initial_state(
    scene: Scene,
    model: RodModel,
    velocity: fem.Function,
    comm: MPI.Comm,
    inertia: kinetic.Inertia | None = None,
) -> tuple[bool, str]:
    """Set u (reference or static pre-solve of initial.loads) and the uniform velocity;
    ``inertia``: the kinetic energy the run integrates (its mass gives initial.mode)."""
    init = scene.initial
    tangent = model  # whose Jacobian at the initial state gives the release modes
    if init.state == "static":
        pre = build_model(scene, comm, loads=init.loads, mesh=model.rod)
        solver = static_solver(scene, pre, scene.petsc_options)
        result = solver.solve(scene.analysis.load_steps, scene.analysis.max_step_cuts)
        solver.destroy()
        if not result.converged:
            return False, f"the static pre-solve of initial.load did not converge: {result.message}"
        model.u.x.array[:] = pre.u.x.array
        model.u.x.scatter_forward()
        pre.set_load_factor(1.0)
        tangent = pre  # the pre-stressed stiffness under the loads that hold the state
    if init.mode is not None:
        modal = solve_modes(
            tangent.jacobian_forms,
            tangent.mass_form(inertia or section_inertia(scene, model.rod.mesh)),
            tangent.bcs,
            tangent.space,
            init.mode,
            jit_options=tangent.jit_options,
        )
        shape = modal.modes[init.mode - 1].x.array
        rho = shape.reshape(-1, model.layout.block_size)[:, model.layout.rho]
        nloc = model.space.dofmap.index_map.size_local
        peak = comm.allreduce(float(np.max(np.linalg.norm(rho, axis=1), initial=0.0)), op=MPI.MAX)
        # an eigenvector's sign is arbitrary: take the one whose owned rho entries sum positive
        sign = 1.0 if comm.allreduce(float(rho[:nloc].sum()), op=MPI.SUM) >= 0 else -1.0
        model.u.x.array[:] += sign * init.amplitude / peak * shape
        model.u.x.scatter_forward()
    values = velocity.x.array.reshape(-1, model.layout.block_size)
    if init.velocity is not None:
        values[:, model.layout.rho] = model.frame_matrix.T @ np.asarray(init.velocity)
    if init.angular_velocity is not None:
        values += rigid_rotation_rate(model, np.asarray(init.angular_velocity), init.center)
    for support in model.supports.values():  # supports rest, or move as prescribed
        values[support.blocks, model.layout.rho] = model.frame_matrix.T @ support.velocity(0.0)
    velocity.x.scatter_forward()
    return True, ""


def rigid_rotation_rate(model: RodModel, omega: np.ndarray, center) -> np.ndarray:
    """The nodal velocity of a rigid rotation at rate omega about ``center``: every nodal
    vector turns, rho' = Q^T (omega x (r - c)), q' = T^T (omega x T q), a' = omega x a and
    the director model's d2' = omega x d2 (sections turn with omega, spin included; the
    twist rate k and multipliers do not change). The four-field twist psi is measured from a
    transported frame: its rate is the spin omega.d, as eq-ti-kinetic-reg takes it."""
    lay = model.layout
    u = model.u.x.array.reshape(-1, lay.block_size)
    out = np.zeros_like(u)
    Q = model.frame_matrix
    r = model.offset_point + u[:, lay.rho] @ Q.T
    out[:, lay.rho] = np.cross(omega, r - np.asarray(center)) @ Q
    basis = model.basis.x.array.reshape(-1, 3, 3)[:, :, : lay.dim]
    out[:, lay.q] = np.einsum("nji,nj->ni", basis, np.cross(omega, model.slopes_of(u)))
    for frame in lay.frame_vectors:
        out[:, frame] = np.cross(omega, u[:, frame])
    if lay.with_psi:
        slope = model.slopes_of(u)
        out[:, lay.psi] = slope @ omega / np.linalg.norm(slope, axis=1)
    return out


def run_dynamic(
    scene: Scene,
    model: RodModel,
    out_dir: str | Path | None,
    comm: MPI.Comm,
    t_start: float,
    clock: JitClock,
    progress: Callable[[int, int, float], None] | None = None,
    restart: Path | None = None,
) -> RunResult:
    """Integrate from t = 0 (or from the last checkpoint in ``restart``, a run's output
    folder) to t_end; files are staged (nothing is lost when the run fails on the way), and
    with output.checkpoint_every the full state is written into out_dir/checkpoint/.

    ``progress(step, steps, t)`` is called after every step (the CLI draws a bar with it).
    """
    an = scene.analysis
    domain = model.rod.mesh
    inertia = section_inertia(scene, domain)
    if an.integrator == "energy":  # its constant mass: the rotary inertia by the slope's rate
        inertia = dataclasses.replace(inertia, slope_rate=True)
    velocity = fem.Function(model.space, name="velocity")
    scene_id = checkpoint.scene_hash(scene.describe())
    resumed = checkpoint.read(restart, comm, scene_id) if restart is not None else None
    try:
        ok, message = (
            (True, "") if resumed else initial_state(scene, model, velocity, comm, inertia)
        )
    except ConvergenceError as err:  # the mode shape of initial.mode was not found
        ok, message = False, f"initial state: {err}"
    model.set_load_factor(1.0)
    if an.integrator == "alpha" and an.rho_inf >= 1.0:
        log.warning(
            "generalised-alpha with rho_inf = 1 has no numerical dissipation and is known to "
            "blow up on stiff nonlinear rods (energy x16 to x332 measured at dt = T1/20); use "
            'rho_inf < 1 or integrator = "energy"'
        )
    damping = None
    if scene.effects.damping is not None:
        damping = tuple(
            fem.Constant(domain, default_scalar_type(c)) if c > 0 else None
            for c in scene.effects.damping
        )
    if an.integrator == "energy":
        start = fem.Function(model.space)
        dt_c = fem.Constant(domain, default_scalar_type(an.dt))
        residual, jacobian = model.energy_step_forms(start, velocity, dt_c, inertia, damping)
        integrator = EnergyIntegrator(
            model.u,
            start,
            velocity,
            dt_c,
            residual,
            jacobian,
            model.bcs,
            model.solver_defaults | scene.petsc_options,
            prescribe=model.prescribe if model.shaken else None,
            jit_options=model.jit_options,
        )
    else:
        acceleration = fem.Function(model.space)
        shifts = (fem.Constant(domain, 0.0), fem.Constant(domain, 0.0))
        residual, jacobian = model.alpha_forms(velocity, acceleration, shifts, inertia, damping)
        integrator = AlphaIntegrator(
            model.u,
            velocity,
            acceleration,
            shifts,
            residual,
            jacobian,
            model.bcs,
            an.rho_inf,
            an.dt,
            model.solver_defaults | scene.petsc_options,
            prescribe=model.prescribe if model.shaken else None,
            jit_options=model.jit_options,
        )
    if resumed is not None:
        integrator.restore(resumed.arrays)
    energies = _Energies(model, velocity, inertia)
    momenta = Momenta(model, velocity, inertia)
    stage = io.StagedOutput(Path(out_dir), comm) if out_dir is not None else None
    writer = None
    first = resumed.step if resumed is not None else 0
    if stage is not None and scene.output.xdmf:
        writer = io.SeriesWriter(_Outputs(model, velocity), domain, stage.path("rod.xdmf"))
        writer.write(first * an.dt)  # a restarted run's series starts at its restart

    steps = max(1, int(round(an.t_end / an.dt)))
    history: list[dict] = []
    frames: list[tuple[float, np.ndarray]] = []  # rod.gif's (output.animation)

    def frame(t: float) -> None:
        nodal = io.gather_centreline(model, comm) if scene.output.animation else None
        if nodal is not None:
            frames.append((t, nodal["r"]))

    def record(t: float, its: int) -> None:
        state = model.end_state("end")
        tip = state["position"]
        history.append(
            {"t": t}
            | energies(t)
            | {"tip_x": tip[0], "tip_y": tip[1], "tip_z": tip[2], "tip_twist": state["twist"]}
            | momenta()
            | {"newton_iterations": its}
        )

    if resumed is not None:
        history.extend(resumed.history)
        energies.timed_work, energies.last = resumed.meta["timed"]
    else:
        record(0.0, 0)
        frame(0.0)
    rejected, stepping = 0, Stopwatch(clock)
    stopped: dict = {}
    every = scene.output.checkpoint_every
    try:
        for k in range(first + 1, steps + 1 if ok else 1):
            try:
                outcome = integrator.step(an.dt)
            except RuntimeError as err:
                ok, message = False, f"at t = {(k - 1) * an.dt:.6g}: {err}"
                break
            rejected += outcome.rejected
            # a state the mesh does not resolve is no answer (measured: a plucked 2-element
            # cantilever folded, its tip 1.4 L off, with its energy conserved to 1e-14)
            refused = model.state_check()
            if refused is not None:
                ok, message = False, f"at t = {k * an.dt:.6g}: {refused}"
                break
            accept = getattr(model, "accept_state", None)
            if accept is not None:
                accept()
            record(k * an.dt, outcome.iterations)
            if progress is not None:
                progress(k, steps, k * an.dt)
            signum = stop.requested(comm)  # between steps, on every rank at once
            if every is not None and out_dir is not None and (k % every == 0 or signum):
                checkpoint.write(
                    Path(out_dir),
                    comm,
                    k,
                    k * an.dt,
                    integrator.state(),
                    history,
                    {"fingerprint": scene_id, "timed": [energies.timed_work, energies.last]},
                )
            if writer is not None and (k % an.output_every == 0 or signum):
                writer.write(k * an.dt)
            if k % an.output_every == 0 or signum:
                frame(k * an.dt)
            if signum:
                stopped = {"signal": stop.name(signum), "t": k * an.dt, "steps": k}
                ok = False
                message = (
                    f"stopped by {stop.name(signum)} at t = {k * an.dt:.6g} after {k} of "
                    f"{steps} steps; the steps done are written"
                )
                break
    finally:
        integrator.destroy()
        if writer is not None:
            writer.close()
    solve = stepping.read()  # the stepping without the forms it compiled on the way
    # every load's work is in the balance; a moment's is summed over the steps, exactly the
    # step's own work for the energy scheme's planar moment, to second order in dt otherwise
    moments = any(ld.type == "moment" for ld in scene.loads) or (
        scene.principle == "mixed" and any(ld.type == "distributed_torque" for ld in scene.loads)
    )
    e = np.array([row["total"] for row in history])
    # relative to |E0|, or to the largest kinetic energy when E0 = 0 (a rod released from its
    # reference state, set moving by gravity: a swinging pendulum)
    scale = max(abs(e[0]), max(row["kinetic"] for row in history), 1e-300)
    summary = summary_head(scene, model, ok, message) | {
        "time": {
            "t_end": an.t_end,
            "dt": an.dt,
            "steps": len(history) - 1,
            "rejected_steps": rejected,
            "integrator": an.integrator,
            "rho_inf": an.rho_inf if an.integrator == "alpha" else None,
        },
        "energy": {
            "initial": float(e[0]),
            "final": float(e[-1]),
            "max_relative_drift": float(np.max(np.abs(e - e[0])) / scale),
            "balance": "complete: the work of every load is in it"
            + (
                ""
                if not moments
                else (
                    "; the moments' work is summed over the steps from the turn of their "
                    "section (exact about a fixed axis and for the energy step's planar "
                    "moment, second order in dt otherwise)"
                )
            ),
        },
        "momentum": drifts(history),
        "newton_iterations": int(sum(row["newton_iterations"] for row in history)),
        "wall_time_s": {"total": 0.0, "jit": 0.0, "solve": solve},
    }
    summary["model"]["inertia"] = scene.inertia
    summary["model"]["kinetic_energy"] = describe_kinetic_energy(
        scene.inertia, scene.principle, an.integrator
    )
    summary |= summary_tail(scene, comm)
    if stopped:  # interrupted from outside (fenics_rods.stop)
        summary["reason"] = "interrupted"
        summary["stopped"] = stopped
    if resumed is not None:
        summary["restarted"] = {"from": str(restart), "step": first, "t": resumed.t}
    files: dict[str, Path] = {}
    if stage is not None:
        timing = (t_start, clock)
        extra = (
            ["history.png"]
            if scene.output.png and plot_history_file(history, scene, stage, comm)
            else []
        )
        if scene.output.animation and animate(frames, scene, stage, comm):
            extra.append("rod.gif")
        files = commit_files(stage, out_dir, scene, model, comm, summary, history, timing, extra)
    finish_times(summary, t_start, clock)
    empty = StaticResult(ok, [], summary["newton_iterations"], 0, 0.0, 0.0)
    return RunResult(ok, model, empty, summary, history, files)


__all__ = ["initial_state", "run_dynamic"]
