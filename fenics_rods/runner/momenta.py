"""Linear and angular momentum of a dynamic state, from the generalised momenta p = dT/du'
(the kinetic energy's derivative in the nodal velocity).

Every nodal vector of the discrete rod turns with a rigid rotation (positions r, slopes r',
the mixed model's axis carriers a, the director model's d1 = a and d2), and the kinetic
energies are invariant under it, so the discrete momenta conjugate to those rotations and
translations are P = sum_v p_r and L = sum_v (r x p_r + r' x p_r' + a x p_a + d2 x p_d2)
(+ p_psi d, the spin of the four-field model's twist), about the origin. For a free rod they
are what a momentum-conserving time step keeps.
"""

from __future__ import annotations

import numpy as np
import ufl
from dolfinx import fem, la
from mpi4py import MPI

from fenics_rods.models.base import RodModel


class Momenta:
    """P and L of the model's state and ``velocity`` (compiled once; call after each step)."""

    def __init__(self, model: RodModel, velocity: fem.Function, inertia) -> None:
        self.model = model
        v = ufl.TestFunction(model.space)
        energy = model.kinetic_energy(velocity, inertia)
        self.form = fem.form(ufl.derivative(energy, velocity, v), jit_options=model.jit_options)

    def __call__(self) -> dict[str, float]:
        model, lay = self.model, self.model.layout
        vec = fem.assemble_vector(self.form)
        vec.scatter_reverse(la.InsertMode.add)
        nloc = model.space.dofmap.index_map.size_local
        p = vec.array.reshape(-1, lay.block_size)[:nloc]
        u = model.u.x.array.reshape(-1, lay.block_size)[:nloc]
        Q = model.frame_matrix
        r = model.offset_point + u[:, lay.rho] @ Q.T
        p_r = p[:, lay.rho] @ Q.T
        slope, p_slope = model.slopes_of(u), model.slopes_of(p)
        angular = np.cross(r, p_r) + np.cross(slope, p_slope)
        for frame in lay.frame_vectors:
            angular += np.cross(u[:, frame], p[:, frame])
        if lay.with_psi:  # the twist's spin about the tangent
            d = slope / np.linalg.norm(slope, axis=1)[:, None]
            angular += p[:, lay.psi][:, None] * d
        local = np.concatenate([p_r.sum(axis=0), angular.sum(axis=0)])
        total = model.rod.comm.allreduce(local, op=MPI.SUM)
        names = ("p_x", "p_y", "p_z", "L_x", "L_y", "L_z")
        return {name: float(value) for name, value in zip(names, total, strict=True)}


def drifts(history: list[dict]) -> dict[str, float]:
    """The largest change of |P| and |L| components over the run, relative to their largest
    magnitude (0 when they stay 0)."""
    out = {}
    for kind, names in (("linear", ("p_x", "p_y", "p_z")), ("angular", ("L_x", "L_y", "L_z"))):
        values = np.array([[row[n] for n in names] for row in history])
        scale = max(float(np.max(np.linalg.norm(values, axis=1))), 1e-300)
        out[f"{kind}_drift"] = float(np.max(np.linalg.norm(values - values[0], axis=1)) / scale)
    return out


__all__ = ["Momenta", "drifts"]
