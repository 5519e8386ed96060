"""Stress resultants of a solved static state: contact force n, moment m, section frame and the
multipliers mu, eta of the joint principle, as vertex fields for output.

The contact force is recovered from the balance of forces, not differentiated: the support
reaction R0 at S = 0 is the residual of the unconstrained equations at the start vertex's
position unknowns (the variationally consistent reaction), and the piece [0, S] is in
equilibrium under R0, the point forces at S = 0, the distributed dead forces and n(S), the force
the part beyond S exerts on it::

    n(S) = -(R0 + F(0)) - int_0^S n_bar dS.

At an exact equilibrium this is the paper's n (eq-mix-el-proof3, with its shear part
eq-mix-el-proof9); it is exact wherever the discrete solution balances the loads (to the
Newton tolerance), whereas differentiating the cubic's moment (d x m'/|r'|) is first-order
accurate and the vertex axial strain times EA carries the reduced axial rule's remainder.

The moment is constitutive, m = Lambda C (K - K0) (eq-mix-v) or EI kappa + GJ psi' d
(eq-ti-v, the decoupled path, whose section frame is recovered by
:func:`fenics_rods.recovery.recovered_axis`); the twisting moment mu = m.d is the multiplier
of psi' = Omega.E3
(eq-mix-el-cons: mu' = (dU/dtau)' without distributed twisting loads), and eta follows from
(Lambda eta) x d = mu d x d'/|r'| (eq-mix-el-proof9): eta = mu (-K2, K1)/|r'| in the section
basis (e1, e2).
"""

from __future__ import annotations

import numpy as np
from dolfinx import fem, la
from mpi4py import MPI

from fenics_rods import elements, io
from fenics_rods.meshes.interval import END, START
from fenics_rods.recovery import recovered_axis


class Resultants:
    """Vertex fields n, m (and e1, e2, mu, eta where defined) of a static model.

    Args:
        model: a solved (or being solved) static model (fenics_rods.models).

    ``functions`` holds the P1 fields written to XDMF; :meth:`update` recomputes them at the
    current state and load factor.
    """

    def __init__(self, model) -> None:
        self.model = model
        domain = model.rod.mesh
        vec, scal = elements.vector_space(domain), elements.scalar_space(domain)
        opts = {"jit_options": model.jit_options}
        self._residual = [fem.form(f, **opts) for f in model.residual_forms if not f.empty()]
        self._exprs: dict[str, fem.Expression] = {}
        self.functions: dict[str, fem.Function] = {"contact_force": fem.Function(vec)}
        pts = vec.element.interpolation_points
        for name, expr in model.resultant_fields().items():
            space = vec if expr.ufl_shape == (3,) else scal
            self.functions[name] = fem.Function(space)
            self._exprs[name] = fem.Expression(expr, pts, **opts)
        self._recover_frame = model.recovers_frame
        if self._recover_frame:
            for name in ("e1", "e2", "eta"):
                self.functions[name] = fem.Function(vec)
        for name, f in self.functions.items():
            f.name = name
        self._start_blocks = self._owned(elements.vertex_blocks(model.space, self._ends(START)))

    def _at_start(self, spec) -> bool:
        """A point load at S = 0 (by end or by arc length) acts with the support reaction."""
        tol = 1e-9 * self.model.rod.curve.length
        return spec.end == "start" or (spec.at is not None and spec.at <= tol)

    def _ends(self, tag: int) -> np.ndarray:
        return self.model.rod.end_vertices(tag)

    def _owned(self, blocks: np.ndarray) -> np.ndarray:
        return blocks[blocks < self.model.space.dofmap.index_map.size_local]

    # -- the contact force -----------------------------------------------------------------
    def _start_force(self) -> np.ndarray:
        """R0 + F(0): the reaction (residual at the start's position unknowns) and point loads."""
        model = self.model
        space = model.space
        vector = la.vector(space.dofmap.index_map, space.dofmap.index_map_bs)
        for form in self._residual:
            fem.assemble_vector(vector.array, form)
        vector.scatter_reverse(la.InsertMode.add)
        bs = model.layout.block_size
        local = np.zeros(3)
        for b in self._start_blocks:
            local += model.frame_matrix @ vector.array[b * bs : (b + 1) * bs][model.layout.rho]
        lam = float(model.load_factor.value)
        if model.rod.comm.rank == 0:  # the point loads, once
            for spec in model.load_specs:
                if spec.type == "force" and self._at_start(spec):
                    local += lam * np.asarray(spec.value, dtype=float)
        return model.rod.comm.allreduce(local, op=MPI.SUM)

    def _distributed(self) -> np.ndarray:
        """The dead force per unit reference length, at the current load factor."""
        total = np.zeros(3)
        for spec in self.model.load_specs:
            if spec.type == "distributed_force":
                total += np.asarray(spec.value, dtype=float)
            elif spec.type == "gravity":
                total += self.model.mass_per_length * np.asarray(spec.value, dtype=float)
        return float(self.model.load_factor.value) * total

    def update(self) -> None:
        """Recompute every field at the current state."""
        model = self.model
        s = model.rod.arclength.x.array
        n = -self._start_force()[None, :] - s[:, None] * self._distributed()[None, :]
        lam = float(model.load_factor.value)
        tol = 1e-9 * model.rod.curve.length
        for spec in model.load_specs:  # point forces inside the rod: n jumps there
            if spec.type == "force" and spec.at is not None and not self._at_start(spec):
                beyond = (s > spec.at + tol)[:, None]
                n -= beyond * lam * np.asarray(spec.value, dtype=float)[None, :]
        self.functions["contact_force"].x.array[:] = n.ravel()
        for name, expr in self._exprs.items():
            self.functions[name].interpolate(expr)
        if self._recover_frame:
            self._update_frame()

    def _update_frame(self) -> None:
        """e1, e2 of the decoupled path: the Bishop frame turned by psi (recovery module),
        computed on rank 0 from the gathered centreline and matched back by arc length."""
        model, comm = self.model, self.model.rod.comm
        nodal = io.gather_centreline(model, comm)
        table = None
        if comm.rank == 0:
            e1 = recovered_axis(model.rod.curve, nodal)
            table = (nodal["S"], e1, np.cross(nodal["d"], e1))
        s_all, e1_all, e2_all = comm.bcast(table, root=0)
        s = model.rod.arclength.x.array
        idx = np.clip(np.searchsorted(s_all, s), 0, s_all.size - 1)
        e1, e2 = e1_all[idx], e2_all[idx]
        self.functions["e1"].x.array[:] = e1.ravel()
        self.functions["e2"].x.array[:] = e2.ravel()
        # eta = mu (-K2, K1)/|r'| in (e1, e2) with kappa = m_perp / EI (eq-mix-el-proof9)
        nloc = model.space.dofmap.index_map.size_local
        slope = model.nodal_slopes()
        stretch = np.linalg.norm(slope, axis=1)
        d = slope / stretch[:, None]
        m = self.functions["moment"].x.array.reshape(-1, 3)
        mu = self.functions["mu"].x.array
        kappa = (m - mu[:, None] * d) / float(model.section.EI.value)
        k1, k2 = np.einsum("ni,ni->n", kappa, e1), np.einsum("ni,ni->n", kappa, e2)
        eta = np.column_stack([-mu * k2, mu * k1, 0 * mu]) / stretch[:, None]
        self.functions["eta"].x.array[: 3 * nloc] = eta[:nloc].ravel()
        self.functions["eta"].x.scatter_forward()

    # -- summary -----------------------------------------------------------------------------
    def at_ends(self) -> dict[str, dict[str, list[float] | float]]:
        """The fields at the two ends (the same on every rank)."""
        out = {}
        for end, tag in (("start", START), ("end", END)):
            verts = self._ends(tag)
            row = {}
            for name, f in self.functions.items():
                space = f.function_space
                bs = space.dofmap.index_map_bs
                blocks = self._owned_in(space, fem.locate_dofs_topological(space, 0, verts))
                vals = np.zeros(bs + 1)
                if blocks.size:
                    vals[:bs] = f.x.array[blocks[0] * bs : (blocks[0] + 1) * bs]
                    vals[-1] = 1.0
                vals = self.model.rod.comm.allreduce(vals, op=MPI.SUM)
                row[name] = vals[:bs].tolist() if bs > 1 else float(vals[0])
            out[end] = row
        return out

    @staticmethod
    def _owned_in(space: fem.FunctionSpace, blocks: np.ndarray) -> np.ndarray:
        return blocks[blocks < space.dofmap.index_map.size_local]
