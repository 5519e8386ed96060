# ---
# jupyter:
#   jupytext:
#     text_representation:
#       format_name: percent
# ---

# %% [markdown]
# # Post-buckling of Euler's column: path following through a bifurcation
#
# A straight rod of length $L$, clamped at $s = 0$, is pushed by a dead axial force
# $-\lambda P_E\,\mathbf{e}_1$ at its free end, $P_E = \pi^2 EI/(4L^2)$. Load control stays on
# the straight state, which is unstable above $\lambda = 1$. This demo follows the equilibrium
# path by pseudo-arclength continuation in $(\mathbf{r}, \lambda)$, detects the change of the
# tangent's count of negative eigenvalues, locates the bifurcation, switches onto the buckled
# branch along the critical mode and follows it to three times the Euler load, where the
# tip has turned by about 150 degrees.
#
# **Strong form.** With $\theta$ the tangent's angle, $EI\,\theta'' + \lambda P_E \sin\theta = 0$,
# $\theta(0) = 0$, $\theta'(L) = 0$; on the buckled branch (Timoshenko & Gere)
# $$\sqrt{\lambda P_E L^2/EI} = K(k),\qquad \frac{x_L}{L} = \frac{2E(k)}{K(k)} - 1,\qquad
#   \frac{y_L}{L} = \frac{2k}{K(k)},\qquad k = \sin\frac{\theta_L}{2}.$$
#
# **Weak form.** Stationarity of the four-field energy (`eq-ti-v`, no twist field)
# $$V(\mathbf{r}, \lambda) = \int_0^L \tfrac12 EA\,\varepsilon^2 + \tfrac12 EI\,|\mathbf{d}'|^2
#   \,dS + \lambda P_E\,\mathbf{e}_1\cdot\mathbf{r}(L),$$
# its residual $R(\mathbf{r}, \lambda)$ by `ufl.derivative`; continuation adds the arclength
# condition $t\cdot(\mathbf{r} - \mathbf{r}_k, \lambda - \lambda_k) = \Delta s$ and solves the
# bordered Newton system by block elimination on the static solver's SNES. The scene is
# solved in the plane normal to $\mathbf{e}_3$ (`effects.planar = [0, 0, 1]`: an axial load
# alone fixes no plane).

# %%
import argparse
import math
from pathlib import Path

from mpi4py import MPI

from fenics_rods.references.closed_forms import column_postbuckling
from fenics_rods.runner import run
from fenics_rods.scene import parse_scene
from fenics_rods.scene.examples import euler_column

parser = argparse.ArgumentParser(description="Post-buckling of Euler's column")
parser.add_argument("--out", default="out/demo_postbuckling", help="output folder")
args = parser.parse_args()

data = euler_column(32, 1e8, lambda_max=3.0, branch="bifurcated")
data["output"] = {"png": True, "path_plot": "tip_y"}
scene = parse_scene(data, source="demo_postbuckling")

# %% [markdown]
# Follow the path, writing `path.csv`, `path.png` (the load factor against the tip's
# deflection, stable parts solid, the critical point marked), `rod.xdmf` (the states along
# the path), `critical_modes.xdmf` and `summary.json`.

# %%
result = run(scene, Path(args.out), MPI.COMM_WORLD)
summary = result.summary
[critical] = summary["critical_points"]
tip = summary["tip"]["position"]
if MPI.COMM_WORLD.rank == 0:
    path = summary["continuation"]
    print(f"{path['steps']} steps, {summary['newton_iterations']} Newton iterations")
    print(f"{critical['kind']} at load factor {critical['load_factor']:.10f}")
    print(f"tip at ({tip[0]:.8f}, {tip[1]:.8f}) at load factor {path['final_load_factor']}")

# %% [markdown]
# ## Check against the closed forms
# The bifurcation at the extensible Euler load, $P(1 - P/EA) = P_E$, to $10^{-7}$; the tip on
# the buckled branch at $\lambda = 3$ to $10^{-6} L$ (32 elements).

# %%
ea = 1e8
exact = ea * (1 - math.sqrt(1 - 4 * (math.pi**2 / 4) / ea)) / 2 / (math.pi**2 / 4)
_, x, y = column_postbuckling(3.0 * math.pi**2 / 4, 1.0, 1.0)
errors = abs(critical["load_factor"] / exact - 1), max(abs(tip[0] - x), abs(tip[1] - y))
if MPI.COMM_WORLD.rank == 0:
    print(f"critical load error {errors[0]:.1e}, tip error {errors[1]:.1e} L")
assert result.converged and summary["continuation"]["switched_branch"]
assert errors[0] < 1e-7 and errors[1] < 1e-6, errors
