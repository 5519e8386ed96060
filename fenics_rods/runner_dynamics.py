"""The composition root of dynamic runs: scene -> initial state -> integrator -> time series."""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import ufl
from dolfinx import default_scalar_type, fem
from mpi4py import MPI

from fenics_rods import DOLFINX_VERSION, __version__, io
from fenics_rods.errors import ConvergenceError
from fenics_rods.jitclock import JitClock, Stopwatch
from fenics_rods.model import FourFieldStatics
from fenics_rods.scene import Scene
from fenics_rods.solvers.dynamics import AlphaIntegrator, EnergyIntegrator

log = logging.getLogger(__name__)


class _Energies:
    """Kinetic, stored and dead-force work of the current state, compiled once."""

    def __init__(self, model: FourFieldStatics, velocity: fem.Function, inertia) -> None:
        self.comm = model.rod.comm
        self.forms = {
            "kinetic": fem.form(model.kinetic_energy(velocity, inertia)),
            "potential": fem.form(model.energy),
            "work": fem.form(model.work_of_dead_forces()),
        }

    def __call__(self) -> dict[str, float]:
        out = {
            k: self.comm.allreduce(fem.assemble_scalar(f), op=MPI.SUM)
            for k, f in self.forms.items()
        }
        out["total"] = out["kinetic"] + out["potential"] - out["work"]
        return out


class _Outputs:
    """Output fields of a dynamic state: the static ones and the velocity Dr[v] at vertices."""

    def __init__(self, model: FourFieldStatics, velocity: fem.Function) -> None:
        self.model, self.velocity = model, velocity

    def output_expressions(self) -> dict:
        fields = self.model.output_expressions()
        fields["velocity"] = ufl.derivative(self.model.line.r_nodal, self.model.u, self.velocity)
        return fields


def initial_state(
    scene: Scene, model: FourFieldStatics, velocity: fem.Function, comm: MPI.Comm
) -> tuple[bool, str]:
    """Set u (reference or static pre-solve of initial.loads) and the uniform velocity."""
    init = scene.initial
    tangent = model  # whose Jacobian at the initial state gives the release modes
    if init.state == "static":
        from fenics_rods.runner import build_model, static_solver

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
        from fenics_rods.runner import section_inertia
        from fenics_rods.solvers.modal import solve_modes

        modal = solve_modes(
            tangent.jacobian,
            tangent.mass_form(section_inertia(scene, model.rod.mesh)),
            tangent.bcs,
            tangent.space,
            init.mode,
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
    for support in model.supports.values():  # supports rest, or move as prescribed
        values[support.blocks, model.layout.rho] = model.frame_matrix.T @ support.velocity(0.0)
    velocity.x.scatter_forward()
    return True, ""


def run_dynamic(
    scene: Scene,
    model: FourFieldStatics,
    out_dir: str | Path | None,
    comm: MPI.Comm,
    progress: Callable[[int, int, float], None] | None = None,
    clock: JitClock | None = None,
) -> tuple[bool, dict, list[dict], dict]:
    """Integrate from t = 0 to t_end; returns (converged, summary parts, history, files).

    ``progress(step, steps, t)`` is called after every step (the CLI draws a bar with it).
    """
    from fenics_rods.runner import section_inertia  # the two composition-root modules

    an = scene.analysis
    domain = model.rod.mesh
    inertia = section_inertia(scene, domain)
    velocity = fem.Function(model.space, name="velocity")
    try:
        ok, message = initial_state(scene, model, velocity, comm)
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
    t0 = time.perf_counter()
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
            scene.petsc_options,
            prescribe=model.prescribe if model.shaken else None,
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
        )
    jit = time.perf_counter() - t0
    energies = _Energies(model, velocity, inertia)
    stage = io.StagedOutput(Path(out_dir), comm) if out_dir is not None else None
    writer = None
    if stage is not None and scene.output.xdmf:
        writer = io.SeriesWriter(_Outputs(model, velocity), domain, stage.path("rod.xdmf"))
        writer.write(0.0)

    steps = max(1, int(round(an.t_end / an.dt)))
    history: list[dict] = []

    def record(t: float, its: int) -> None:
        tip = model.end_state("end")["position"]
        history.append(
            {"t": t}
            | energies()
            | {"tip_x": tip[0], "tip_y": tip[1], "tip_z": tip[2], "newton_iterations": its}
        )

    record(0.0, 0)
    rejected, stepping = 0, Stopwatch(clock or JitClock())
    try:
        for k in range(1, steps + 1 if ok else 1):
            try:
                outcome = integrator.step(an.dt)
            except RuntimeError as err:
                ok, message = False, f"at t = {(k - 1) * an.dt:.6g}: {err}"
                break
            rejected += outcome.rejected
            record(k * an.dt, outcome.iterations)
            if progress is not None:
                progress(k, steps, k * an.dt)
            if writer is not None and k % an.output_every == 0:
                writer.write(k * an.dt)
    finally:
        integrator.destroy()
        if writer is not None:
            writer.close()
    solve = stepping.read()  # the stepping without the forms it compiled on the way
    e = np.array([row["total"] for row in history])
    # relative to |E0|, or to the largest kinetic energy when E0 = 0 (a rod released from its
    # reference state, set moving by gravity: a swinging pendulum)
    scale = max(abs(e[0]), max(row["kinetic"] for row in history), 1e-300)
    parts = {
        "converged": ok,
        "message": message,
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
        },
        "newton_iterations": int(sum(row["newton_iterations"] for row in history)),
        "wall_time_s": {"jit": clock.seconds if clock is not None else jit, "solve": solve},
        "mpi_size": comm.size,
        "versions": {"fenics_rods": __version__, "dolfinx": DOLFINX_VERSION},
    }
    files = {}
    if stage is not None:
        if comm.rank == 0:
            io.write_history(stage.path("history.csv"), history)
        files = {"stage": stage}
    return ok, parts, history, files
