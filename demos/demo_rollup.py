# ---
# jupyter:
#   jupytext:
#     text_representation:
#       format_name: percent
# ---

# %% [markdown]
# # Rolling a rod into two circles with an end moment
#
# A dead end moment $M\,\mathbf{e}_3$ on a cantilever gives a constant bending moment, so the
# rod bends into a circular arc of curvature $M/EI$ with no axial force. At
# $ML/EI = 4\pi$ it closes into two full circles: the tip returns to the clamp with the clamp's
# direction.
#
# **Strong form.** $EI\,\theta' = M$, $\theta(0) = 0$: $x(s) = \sin(\kappa s)/\kappa$,
# $y(s) = (1 - \cos\kappa s)/\kappa$, $\kappa = M/EI$.
#
# **Weak form.** The moment enters through its virtual work $\mathbf{M}\cdot(\mathbf{d}\times
# \delta\mathbf{d})$ at $s = L$, not through a potential in $\mathbf{d}(L)$ (which could not
# tell $0$, $2\pi$ and $4\pi$ apart):
# $$\int_0^L EA\,\varepsilon\,\delta\varepsilon + EI\,\mathbf{d}'\cdot\delta\mathbf{d}'\,dS
#   = \mathbf{M}\cdot(\mathbf{d}\times\delta\mathbf{d})\big|_{s=L}.$$
# The four-field principle represents a dead moment exactly for a rod in the plane normal to
# it, so the rod is solved with planar unknowns. The load is applied in 32 steps.

# %%
import argparse
import math
from pathlib import Path

import numpy as np
from mpi4py import MPI

from fenics_rods.io import gather_centreline
from fenics_rods.references import rollup_centreline
from fenics_rods.runner import run
from fenics_rods.scene import parse_scene

parser = argparse.ArgumentParser(description="Roll-up demo")
parser.add_argument("--out", default="out/demo_rollup", help="output folder")
args = parser.parse_args()

M = 4 * math.pi  # M L/EI
scene = parse_scene(
    {
        "rod": {"length": 1.0, "elements": 128, "stiffness": {"EA": 1e4, "EI": 1.0}},
        "bc": [{"end": "start", "type": "clamped"}],
        "load": [{"type": "moment", "end": "end", "value": [0.0, 0.0, M]}],
        "analysis": {"load_steps": 32},
    },
    source="demo_rollup",
)
result = run(scene, Path(args.out), MPI.COMM_WORLD)

# %% [markdown]
# ## Check against the exact circle
# The closure gap $|\mathbf{r}(L) - \mathbf{r}(0)|$ must be below $10^{-6} L$ at 128 elements,
# and every vertex must lie on the exact arc.

# %%
gap = float(np.linalg.norm(result.summary["tip"]["position"]))
nodal = gather_centreline(result.model, MPI.COMM_WORLD)
if MPI.COMM_WORLD.rank == 0:
    exact = rollup_centreline(M, 1.0, 1.0, nodal["S"])
    worst = float(np.max(np.linalg.norm(nodal["r"] - exact, axis=1)))
    print(f"converged: {result.converged} in {result.summary['newton_iterations']} iterations")
    print(f"closure gap {gap:.2e}, largest vertex error {worst:.2e}")
    assert worst < 1e-6, worst
assert result.converged and gap < 1e-6, gap
