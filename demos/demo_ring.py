# ---
# jupyter:
#   jupytext:
#     text_representation:
#       format_name: percent
# ---

# %% [markdown]
# # A closed ring pinched across a diameter
#
# A stress-free circular ring of radius $R$ (natural curvature $1/R$), clamped at one point
# $A$ and pushed at the diametrically opposite point $B$ towards $A$ by a dead force $P$. By
# symmetry this is the classic thin ring under a pair of diametral loads: the slope is
# stationary at $A$ and $B$, so the clamp at $A$ only removes the rigid motion. Castigliano's
# theorem on an inextensible, linearly elastic ring gives the approach of $A$ and $B$,
# $$\delta = \frac{P R^3}{EI}\left(\frac{\pi}{4} - \frac{2}{\pi}\right),$$
# which the geometrically exact rod must reproduce for a small load ($P R^2/EI = 10^{-3}$, so
# the nonlinear part is $\sim 10^{-4}\delta$).
#
# **Model.** A curved reference needs the section rotation: `principle = "auto"` takes the
# joint (mixed) principle of the paper's Section 6 with the energy
# $$\int_0^{2\pi R} \tfrac12 EA\,\varepsilon^2 + \tfrac12 EI_1 (K_1 - K_1^0)^2
#   + \tfrac12 EI_2 (K_2 - K_2^0)^2 + \tfrac12 GJ\,(\tau - \tau^0)^2\,dS$$
# (eq-mix-v), the reference strains those of the discretised circle. The mesh itself is
# closed -- the last cell ends at the first vertex -- so position, slope and section axis are
# continuous across the seam without constraint equations. The force acts at the vertex at
# arc length $S = \pi R$ (`at = S`).

# %%
import argparse
import math
from pathlib import Path

import numpy as np
from mpi4py import MPI

from fenics_rods.io import gather_centreline
from fenics_rods.runner import run
from fenics_rods.scene import parse_scene

parser = argparse.ArgumentParser(description="Ring demo")
parser.add_argument("--out", default="out/demo_ring", help="output folder")
args = parser.parse_args()

R, EI, P = 1.0, 1.0, 1e-3
scene = parse_scene(
    {
        "rod": {
            "shape": "ring",
            "radius": R,
            "elements": 32,
            "stiffness": {"EA": 1e6, "EI": EI, "GJ": 0.7},
        },
        "bc": [{"end": "start", "type": "clamped"}],
        "load": [{"type": "force", "at": math.pi * R, "value": [0.0, -P, 0.0]}],
    },
    source="demo_ring",
)
result = run(scene, Path(args.out), MPI.COMM_WORLD)
model = result.summary["model"]
if MPI.COMM_WORLD.rank == 0:
    print(f"principle: {model['principle']} ({model['principle_reason']}), {model['dofs']} DOFs")

# %% [markdown]
# ## Check against the closed form
# The ring starts at the origin along $\mathbf{e}_1$ and turns about $\mathbf{e}_3$, so $B$ sits
# at $(0, 2R, 0)$; its approach to $A$ must match $\delta$ to $2\cdot 10^{-4}$ (the 32-element
# discretisation error is $7.5\cdot 10^{-5}$).

# %%
nodal = gather_centreline(result.model, MPI.COMM_WORLD)
if MPI.COMM_WORLD.rank == 0:
    k = int(np.argmin(np.abs(nodal["S"] - math.pi * R)))
    approach = 2 * R - nodal["r"][k][1]
    exact = P * R**3 / EI * (math.pi / 4 - 2 / math.pi)
    error = abs(approach / exact - 1)
    print(f"converged: {result.converged} in {result.summary['newton_iterations']} iterations")
    print(f"approach {approach:.6e}, closed form {exact:.6e}, relative error {error:.1e}")
    assert error < 2e-4, error
assert result.converged and model["principle"] == "mixed"
