# ---
# jupyter:
#   jupytext:
#     text_representation:
#       format_name: percent
# ---

# %% [markdown]
# # The extensible elastica: a cantilever under a dead tip load
#
# A straight rod of length $L$, clamped at $s = 0$, carries a dead force $P\,\mathbf{e}_2$ at
# its free end, normal to its axis. This demo solves it with the four-field principle of
# Romero & Gebhardt (Section 5.1) and checks the tip against a high-accuracy shooting solution.
#
# **Strong form.** With $\theta$ the angle of the tangent, $\varepsilon = N/EA$ the axial
# strain and $N = P \sin\theta$ the axial force,
# $$EI\,\theta'' + (1 + \varepsilon)\,P\cos\theta = 0,\qquad \theta(0) = 0,\quad
#   \theta'(L) = 0,$$
# $x' = (1+\varepsilon)\cos\theta$, $y' = (1+\varepsilon)\sin\theta$.
#
# **Weak form.** Stationarity of (`eq-ti-v`)
# $$V(\mathbf{r}) = \int_0^L \tfrac12 EA\,\varepsilon^2 + \tfrac12 EI\,|\mathbf{d}'|^2\,dS
#   - P\,\mathbf{e}_2\cdot\mathbf{r}(L),\qquad \varepsilon = |\mathbf{r}'| - 1,\quad
#   \mathbf{d} = \mathbf{r}'/|\mathbf{r}'|,$$
# over cubic Hermite centrelines with $\mathbf{r}(0) = \mathbf{0}$ and $\mathbf{r}'(0)$ along
# $\mathbf{e}_1$ (its length, the axial strain at the clamp, is free). The residual is
# `ufl.derivative` of $V$ and the Jacobian its derivative, solved by Newton (PETSc SNES).
# There is no torque, so the twist $\psi$ is not a field; the scene is planar, so it is solved
# with planar unknowns.

# %%
import argparse
import math
from pathlib import Path

from mpi4py import MPI

from fenics_rods.references import extensible_elastica
from fenics_rods.runner import run
from fenics_rods.scene import parse_scene

parser = argparse.ArgumentParser(description="Extensible elastica demo")
parser.add_argument("--out", default="out/demo_elastica", help="output folder")
args = parser.parse_args()

alpha, slenderness = 5.0, 1e4  # P L^2/EI and EA L^2/EI
scene = parse_scene(
    {
        "rod": {"length": 1.0, "elements": 64, "stiffness": {"EA": slenderness, "EI": 1.0}},
        "bc": [{"end": "start", "type": "clamped"}],
        "load": [{"type": "force", "end": "end", "value": [0.0, alpha, 0.0]}],
        "output": {"png": True},
    },
    source="demo_elastica",
)

# %% [markdown]
# Solve, writing `summary.json`, `history.csv`, `rod.xdmf` (for ParaView) and `rod.png`.

# %%
result = run(scene, Path(args.out), MPI.COMM_WORLD)
model = result.summary["model"]
tip = result.summary["tip"]["position"]
if MPI.COMM_WORLD.rank == 0:
    print(f"{model['principle']} principle, fields {model['fields']}, {model['dofs']} DOFs")
    print(
        f"converged: {result.converged}, Newton iterations: {result.summary['newton_iterations']}"
    )
    print(f"tip at ({tip[0]:.10f}, {tip[1]:.10f})")

# %% [markdown]
# ## Check against the shooting reference
# The tip error relative to the tip displacement must be below $10^{-6}$ at 64 elements.

# %%
ref = extensible_elastica(alpha, slenderness)
error = math.hypot(tip[0] - ref.x_tip, tip[1] - ref.y_tip) / math.hypot(ref.x_tip - 1, ref.y_tip)
if MPI.COMM_WORLD.rank == 0:
    print(f"reference tip ({ref.x_tip:.10f}, {ref.y_tip:.10f}); relative error {error:.2e}")
assert result.converged and error < 1e-6, error
