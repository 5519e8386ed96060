"""The small contracts between a discretised model and the solvers (no principle, no scene).

Residuals and Jacobians are sums of forms (``residual_forms``, ``jacobian_forms``), the model's
internal energy first (it sets the matrix sparsity), compiled term by term
(fenics_rods.solvers.assembly). The residual is the first variation of the model's functional
plus the virtual work of its loads, the Jacobian its exact linearisation; all are UFL forms in
``u``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

if TYPE_CHECKING:
    import ufl
    from dolfinx import fem

    from fenics_rods.forms.kinetic import Inertia


class StaticModel(Protocol):
    """What a static solver needs of a model, whatever its variational principle."""

    u: fem.Function
    residual_forms: list[ufl.Form]
    jacobian_forms: list[ufl.Form]
    bcs: list[fem.DirichletBC]
    jit_options: dict
    #: linear-algebra needs of the model's system; they override the solver's defaults and
    #: are overridden by the user's options
    solver_defaults: dict

    def set_load_factor(self, load_factor: float) -> None:
        """Scale the loads and move the prescribed ends to ``load_factor`` in [0, 1]."""
        ...

    def state_check(self) -> str | None:
        """Why the current (converged) state is not a resolved solution, or None if it is:
        a discrete equilibrium the mesh cannot represent faithfully is not accepted."""
        ...


# Optional parts of a static model, used when present (getattr):
#   frame_turn_rate: float -- how fast prescribed section frames turn with the load factor
#       [rad per unit]; the load stepping keeps each step's turn below a fraction of a turn.
#   accept_state() -> None -- called on the start state and on every accepted load step (a
#       state check may compare the next state with it).
#   correct_step(x: PETSc.Vec, y: PETSc.Vec) -> bool -- may change the Newton step y so that
#       x - y is an equivalent state (a gauge), called before each update.
#   polar_blocks() -> np.ndarray | None -- local indices (n, k) of owned vector unknowns of a
#       length and a direction (nodal slopes) that no support prescribes: Newton's Jacobian
#       takes them in polar coordinates (fenics_rods.solvers.polar).
#   polar_aside: tuple[int, ...] -- positions in residual_forms of terms whose gradient that
#       polar tangent leaves aside (the axial energy's).
#   lift_supports: bool -- start a step without a predictor from the last state with the moved
#       supports lifted (Newton's first step is then the tangent predictor) rather than applied.
#   loaded: bool -- whether the load factor acts (loads or moving supports); if not, a state
#       at round-off is accepted without factorising anything.


class ModalModel(Protocol):
    """What the modal and stability solvers need: the tangent, a mass or metric, the space."""

    space: fem.FunctionSpace
    jacobian_forms: list[ufl.Form]
    bcs: list[fem.DirichletBC]
    jit_options: dict

    def mass_form(self, inertia: Inertia) -> ufl.Form: ...

    def metric_form(self) -> ufl.Form: ...


class DynamicModel(Protocol):
    """What the time integrators need: the unknown, the supports and their motion."""

    u: fem.Function
    bcs: list[fem.DirichletBC]
    jit_options: dict
    solver_defaults: dict

    def prescribe(self, *times: float) -> None: ...


__all__ = ["DynamicModel", "ModalModel", "StaticModel"]
