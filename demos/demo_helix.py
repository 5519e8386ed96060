# ---
# jupyter:
#   jupytext:
#     text_representation:
#       format_name: percent
# ---

# %% [markdown]
# # A dead end moment with a tangential part: twist and writhe couple into a helix
#
# A cantilever along $\mathbf{e}_1$ loaded at its tip by a dead moment $\mathbf{M}$ that is not
# normal to the rod has no axial force and the internal moment $\mathbf{m} = \mathbf{M}$
# everywhere. For an isotropic section $\mathbf{m} = EI\,\mathbf{d}\times\mathbf{d}' +
# GJ\,\tau\,\mathbf{d}$, so $\mathbf{d}' = (\mathbf{M}/EI)\times\mathbf{d}$: the tangent
# precesses about $\hat{\mathbf{M}}$ at the rate $|\mathbf{M}|/EI$ and the rod becomes a helix
# about $\mathbf{M}$, twisted at the uniform rate $\tau = \mathbf{M}\cdot\mathbf{d}_0/GJ$.
#
# The four-field $(\mathbf{r}, \psi)$ principle cannot produce it: its $\psi$-conjugate torque
# is not a dead moment once the rod leaves a plane. The scene is therefore solved with the
# joint (mixed) principle of the paper's Section 6 -- `principle = "auto"` chooses it and
# says why.
#
# **Weak form.** With the section frame $(\mathbf{e}_1, \mathbf{e}_2, \mathbf{d})$,
# $\mathbf{d} = \mathbf{r}'/|\mathbf{r}'|$ (Kirchhoff's constraint by construction) and the
# strains $K_i = (\mathbf{d}\times\mathbf{d}')\cdot\mathbf{e}_i$, $\tau =
# \mathbf{e}_1'\cdot\mathbf{e}_2$ (eq-mix-strains):
# $$\delta\int_0^L \tfrac12 EA\,\varepsilon^2 + \tfrac12 EI_1 K_1^2 + \tfrac12 EI_2 K_2^2
#   + \tfrac12 GJ\,\tau^2\,dS = \mathbf{M}\cdot\delta\boldsymbol{\theta}(L),$$
# with the virtual rotation of the end section
# $\delta\boldsymbol\theta = \tfrac12\sum_i \mathbf{e}_i\times\delta\mathbf{e}_i$,
# plus the nodal gauge conditions of the section-axis carrier.

# %%
import argparse
from pathlib import Path

import numpy as np
from mpi4py import MPI

from fenics_rods.io import gather_centreline
from fenics_rods.references import helix_under_end_moment
from fenics_rods.runner import run
from fenics_rods.scene import parse_scene

parser = argparse.ArgumentParser(description="Helix demo")
parser.add_argument("--out", default="out/demo_helix", help="output folder")
args = parser.parse_args()

M, GJ = np.array([2.0, 1.0, 4.0]), 0.7
scene = parse_scene(
    {
        "rod": {"length": 1.0, "elements": 32, "stiffness": {"EA": 1e4, "EI": 1.0, "GJ": GJ}},
        "bc": [{"end": "start", "type": "clamped"}],
        "load": [{"type": "moment", "end": "end", "value": M.tolist()}],
        "analysis": {"load_steps": 10},
    },
    source="demo_helix",
)
result = run(scene, Path(args.out), MPI.COMM_WORLD)
model = result.summary["model"]
if MPI.COMM_WORLD.rank == 0:
    print(f"principle: {model['principle']} ({model['principle_reason']}), {model['dofs']} DOFs")

# %% [markdown]
# ## Check against the exact helix
# Every vertex within $10^{-6}$ of the helix about $\mathbf{M}$, and the tip twist
# $\psi(L) = \int_0^L\tau\,dS = \mathbf{M}\cdot\mathbf{e}_1 L/GJ$.

# %%
nodal = gather_centreline(result.model, MPI.COMM_WORLD)
if MPI.COMM_WORLD.rank == 0:
    exact, twist = helix_under_end_moment(M, np.array([1.0, 0.0, 0.0]), 1.0, GJ, nodal["S"])
    worst = float(np.max(np.linalg.norm(nodal["r"] - exact, axis=1)))
    print(f"converged: {result.converged} in {result.summary['newton_iterations']} iterations")
    print(f"largest vertex error {worst:.2e}, tip twist {result.summary['tip']['twist']:.6f}")
    assert worst < 1e-6, worst
    assert abs(result.summary["tip"]["twist"] - twist) < 1e-5
assert result.converged and model["principle"] == "mixed"
