"""Cases run both in-process (serial) and under ``mpirun -n 2`` by tests/test_mpi.py.

Run as a script, it solves every case on COMM_WORLD and writes their results as JSON (rank 0)
to the path given as its argument.
"""

from __future__ import annotations

import json
import math
import sys

import numpy as np
from mpi4py import MPI
from scenes import cantilever, spaghetti  # imports fenics_rods, which loads the wheel's MPI first

from fenics_rods.io import gather_centreline
from fenics_rods.runner import build_model, run
from fenics_rods.scene import parse_scene

CASES = {
    "elastica": (
        cantilever(64, loads=[{"type": "force", "end": "end", "value": [0, 5.0, 0]}]),
        "forward",
    ),
    "graded_flipped": (
        cantilever(
            64,
            EA=1e8,
            loads=[{"type": "force", "end": "end", "value": [0, 10.0, 0]}],
            rod={"grading": 16.0},
        ),
        "alternate",
    ),
    "rollup": (
        cantilever(
            64,
            loads=[{"type": "moment", "end": "end", "value": [0, 0, 2 * math.pi]}],
            analysis={"load_steps": 16},
        ),
        "forward",
    ),
    "torque_and_force": (
        cantilever(
            32,
            GJ=0.7,
            direction=(0.0, 0.6, 0.8),
            loads=[
                {"type": "torque", "end": "end", "value": 0.4},
                {"type": "distributed_force", "value": [1.0, 0.5, -0.2]},
            ],
            output={"resultants": True},
        ),
        "reversed",
    ),
}


# the mixed principle: an anisotropic strip under a dead 3D moment and a force, graded and
# with alternating cell orientations
CASES["mixed"] = (
    cantilever(
        24,
        loads=[
            {"type": "moment", "end": "end", "value": [1.0, 0.5, 2.0]},
            {"type": "force", "end": "end", "value": [0.0, 0.3, 0.2]},
        ],
        rod={
            "grading": 4.0,
            "stiffness": {"EA": 1e4, "EI1": 1.0, "EI2": 2.5, "GJ": 0.7, "orientation": [0, 0, 1]},
        },
        analysis={"load_steps": 4},
        output={"resultants": True},
    ),
    "alternate",
)


# a closed ring (periodic mesh across the process boundary), pushed at its far point
CASES["ring"] = (
    {
        "rod": {
            "shape": "ring",
            "radius": 1.0,
            "elements": 24,
            "stiffness": {"EA": 1e4, "EI1": 1.0, "EI2": 1.5, "GJ": 0.7},
        },
        "bc": [{"end": "start", "type": "clamped"}],
        "load": [{"type": "force", "at": math.pi, "value": [0.0, -0.3, 0.2]}],
        "analysis": {"load_steps": 2},
    },
    "alternate",
)


# free-free vibration of a closed ring: rigid-body modes at 0, shift-and-invert below 0
CASES["free_ring_modes"] = (
    {
        "rod": {
            "shape": "ring",
            "radius": 1.0,
            "elements": 24,
            "stiffness": {"EA": 1e4, "EI": 1.0, "GJ": 0.7},
            "inertia": {"rhoA": 1.0},
        },
        "analysis": {"type": "modal", "modes": 10},
    },
    "alternate",
)


CASES["modes"] = (
    cantilever(
        48,
        GJ=0.5,
        rod={"inertia": {"rhoA": 1.0, "i_perp": 2.5e-3, "i_par": 5e-3}},
        analysis={"type": "modal", "modes": 8},
        effects={"torsion": True, "inertia": "rotary+spin"},
        loads=[{"type": "force", "end": "end", "value": [0.0, 0.0, 0.5]}],
    ),
    "alternate",
)


CASES["dynamics"] = (
    cantilever(
        16,
        rod={"inertia": {"rhoA": 1.0}},
        analysis={"type": "dynamic", "t_end": 100 * 0.089, "dt": 0.089},
        initial={
            "state": "static",
            "load": [{"type": "force", "end": "end", "value": [0, 1, 1.5]}],
        },
    ),
    "alternate",
)


# both ends clamped, the end turned by 12 rad about the axis in 10 asked-for load steps (a
# flagged run of the external sweep: 2 ranks once reproduced its wrong twist exactly)
CASES["twist"] = (
    cantilever(
        32,
        GJ=0.7,
        bc=[
            {"end": "start", "type": "clamped"},
            {"end": "end", "type": "clamped", "twist": 12.0},
        ],
        analysis={"load_steps": 10},
    ),
    "alternate",
)


# a heavy rod hanging from a pin under a side force (pseudo-transient continuation), with the
# stability of its final state
CASES["hanging"] = (
    {
        "rod": {
            "length": 1.0,
            "elements": 32,
            "direction": [0.0, -1.0, 0.0],
            "stiffness": {"EA": 1e6, "EI": 0.05},
            "inertia": {"rhoA": 1.0},
        },
        "bc": [{"end": "start", "type": "pinned"}],
        "load": [
            {"type": "gravity", "value": [0.0, -1.0, 0.0]},
            {"type": "force", "end": "end", "value": [0.3, 0.0, 0.0]},
        ],
    },
    "alternate",
)


# linear buckling of a clamped column with a sliding pin at its end
CASES["buckling"] = (
    cantilever(
        32,
        loads=[{"type": "force", "end": "end", "value": [-1.0, 0.0, 0.0]}],
        bc=[
            {"end": "start", "type": "clamped"},
            {"end": "end", "type": "pinned", "slide": True},
        ],
        analysis={"type": "buckling", "modes": 3},
    ),
    "alternate",
)


# the mixed principle's psi-conjugate torques (their linearisation inside the stored energy's
# pointwise Hessian, fenics_rods.forms.mixed_pointwise): an end torque, a distributed one and
# a force on an anisotropic graded strip with alternating cell orientations, in 2 load steps
# (the second's secant predictor may be abandoned: SECANT_CEILING)
CASES["mixed_torques"] = (
    cantilever(
        20,
        loads=[
            {"type": "torque", "end": "end", "value": 0.6},
            {"type": "distributed_torque", "value": 0.3},
            {"type": "force", "end": "end", "value": [0.0, 0.4, 0.6]},
        ],
        rod={
            "grading": 2.0,
            "stiffness": {"EA": 1e4, "EI1": 1.0, "EI2": 2.0, "GJ": 0.7, "orientation": [0, 0, 1]},
        },
        analysis={"load_steps": 2},
    ),
    "alternate",
)

# the clamped Greenhill rod turned past its critical rotation (mixed principle): the
# critical point located on the path
CASES["greenhill_critical"] = (
    cantilever(
        24,
        GJ=0.7,
        bc=[
            {"end": "start", "type": "clamped"},
            {"end": "end", "type": "clamped", "rotation": [15.4, 0.0, 0.0]},
        ],
        analysis={"load_steps": 12, "stability": "steps"},
    ),
    "alternate",
)


# a free rod set tumbling (initial angular velocity) under a time-dependent distributed force:
# its momenta and energy balance
CASES["tumbling_timed"] = (
    cantilever(
        16,
        bc=[],
        rod={"inertia": {"rhoA": 2.0}},
        effects={"inertia": "translational"},
        loads=[
            {
                "type": "distributed_force",
                "value": [0.0, 0.0, 0.5],
                "time_factor": [[0.0, 0.0], [0.1, 1.0], [0.2, 0.0]],
            }
        ],
        analysis={"type": "dynamic", "t_end": 0.3, "dt": 0.005},
        initial={"angular_velocity": [0.0, 0.5, 2.0], "center": [0.5, 0.0, 0.0]},
    ),
    "alternate",
)


# the energy-momentum step with the rotary inertia (by the slope's rate): a free rod tumbling
CASES["tumbling_rotary"] = (
    cantilever(
        16,
        bc=[],
        rod={"inertia": {"rhoA": 2.0, "i_perp": 0.01}},
        effects={"inertia": "rotary"},
        analysis={"type": "dynamic", "t_end": 0.5, "dt": 0.005},
        initial={"angular_velocity": [0.3, 0.5, 2.0], "center": [0.5, 0.0, 0.0]},
    ),
    "alternate",
)


# the canonical kinetic energy (mixed model, the section's spin): a free rod spinning about
# its axis and tumbling, 100 generalised-alpha steps
CASES["spinning_canonical"] = (
    {
        "rod": {
            "length": 1.0,
            "elements": 8,
            "origin": [-0.5, 0.0, 0.0],
            "stiffness": {"EA": 1e5, "EI": 100.0, "GJ": 100.0},
            "inertia": {"rhoA": 1.0, "i_perp": 0.02, "i_par": 0.04},
        },
        "bc": [],
        "effects": {"inertia": "full"},
        "analysis": {"type": "dynamic", "t_end": 0.2, "dt": 0.002, "rho_inf": 0.5},
        "initial": {"angular_velocity": [4.0, 1.0, 0.5], "center": [0.0, 0.0, 0.0]},
    },
    "alternate",
)


# the energy-momentum step of the canonical kinetic energy (director model): Simo and Vu-Quoc's
# flying spaghetti under its hat-shaped end force and dead moment, 100 steps
CASES["spaghetti_directors"] = (spaghetti(8, 0.05, 5.0), "alternate")


# the cantilever column followed by pseudo-arclength continuation through its bifurcation
# onto the buckled branch, landing at three times the Euler load
CASES["column_continuation"] = (
    cantilever(
        32,
        EA=1e6,
        loads=[{"type": "force", "end": "end", "value": [-(math.pi**2) / 4, 0.0, 0.0]}],
        effects={"planar": [0.0, 0.0, 1.0]},
        analysis={"type": "continuation", "lambda_max": 3.0, "branch": "bifurcated"},
    ),
    "alternate",
)


# the Greenhill rod (mixed principle) followed through its bifurcation by continuation (a
# prescribed end rotation as the path parameter; the buckled branch has a neutral direction,
# a symmetry, so its states are not unique: the straight one is followed)
CASES["greenhill_continuation"] = (
    cantilever(
        16,
        GJ=0.7,
        bc=[
            {"end": "start", "type": "clamped"},
            {"end": "end", "type": "clamped", "rotation": [14.0, 0.0, 0.0]},
        ],
        analysis={"type": "continuation"},
    ),
    "alternate",
)


# an imperfect column (mode 1 of the perfect one added to its shape: mixed principle) pushed
# to twice the Euler load by continuation
CASES["imperfect_column"] = (
    cantilever(
        24,
        EA=1e6,
        loads=[{"type": "force", "end": "end", "value": [-(math.pi**2) / 4, 0.0, 0.0]}],
        rod={"stiffness": {"EA": 1e6, "EI1": 1.0, "EI2": 1.3, "GJ": 1.0}},
        imperfection={"mode": 1, "amplitude": 1e-3},
        analysis={"type": "continuation", "lambda_max": 2.0},
    ),
    "alternate",
)

# Michell's ring twisted through its seam past its critical twist (a neutral direction held by
# the phase condition)
CASES["michell"] = (
    {
        "rod": {
            "shape": "ring",
            "radius": 1.0,
            "elements": 24,
            "seam_twist": 1.2 * 2 * math.pi * math.sqrt(3),
            "stress_free": "straight",
            "stiffness": {"EA": 1e4, "EI": 1.0, "GJ": 1.0},
        },
        "bc": [{"end": "start", "type": "clamped"}],
        "analysis": {"type": "continuation"},
    },
    "alternate",
)


#: cases whose states are unique only up to a continuous symmetry (a neutral direction): the
#: ring may sit anywhere on the symmetry's orbit (turned about its seam's tangent against a
#: uniform material rotation; where depends on round-off in the start's solve), so 2 ranks are
#: compared with the serial run by what the symmetry leaves unchanged: energy, stability,
#: critical points and the clamped seam
ORBITS = {"michell"}


def solve_case(name: str, comm: MPI.Comm = MPI.COMM_WORLD) -> dict:
    """Tip, vertex positions (sorted by S) and Newton iterations of one case."""
    data, orientation = CASES[name]
    result = run(parse_scene(data), comm=comm, orientation=orientation)
    nodal = gather_centreline(result.model, comm)
    out = {
        "converged": result.converged,
        "tip": result.summary["tip"],
        "iterations": result.summary.get("newton_iterations"),
        "buckling": result.summary.get("buckling", {}).get("load_factors"),
        "critical": [p["load_factor"] for p in result.summary.get("critical_points", [])],
        "vertices": None if nodal is None else nodal["r"].tolist(),
        "omega": result.summary.get("modes", {}).get("omega"),
        "resultants": result.summary.get("resultants"),
        "stability": result.summary.get("stability"),
        "energy": (result.history or [{}])[-1].get("energy"),
        "tip_history": [
            [r["tip_x"], r["tip_y"], r["tip_z"], r["total"], r["p_z"], r["L_x"], r["L_z"]]
            for r in result.history
        ]
        if "total" in (result.history or [{}])[0]
        else None,
    }
    return out


def exterior_facets(comm: MPI.Comm = MPI.COMM_WORLD) -> dict:
    """Global counts of exterior facets of a rod mesh: by topology and by a ds integral."""
    import ufl
    from dolfinx import fem
    from dolfinx import mesh as dmesh

    model = build_model(parse_scene(cantilever(16)), comm)
    domain = model.rod.mesh
    topo = domain.topology
    topo.create_connectivity(0, 1)
    facets = dmesh.exterior_facet_indices(topo)
    owned = int(np.sum(facets < topo.index_map(0).size_local))
    one = fem.assemble_scalar(fem.form(fem.Constant(domain, 1.0) * ufl.ds(domain=domain)))
    return {
        "topological": comm.allreduce(owned, op=MPI.SUM),
        "ds_measure": comm.allreduce(one, op=MPI.SUM),
        "tagged_ends": comm.allreduce(int(model.rod.ends.indices.size > 0), op=MPI.SUM),
    }


if __name__ == "__main__":
    results = {name: solve_case(name) for name in CASES}
    results["exterior_facets"] = exterior_facets()
    results["mpi_size"] = MPI.COMM_WORLD.size
    if MPI.COMM_WORLD.rank == 0:
        with open(sys.argv[1], "w") as fh:
            json.dump(results, fh)
