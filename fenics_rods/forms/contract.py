"""The small contract between a discretised model and the solvers (no principle, no scene)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol

if TYPE_CHECKING:
    import ufl
    from dolfinx import fem


class StaticModel(Protocol):
    """What a static solver needs of a model, whatever its variational principle.

    The residual is the first variation of the model's functional (plus the virtual work of
    non-potential loads), the Jacobian its exact linearisation; both are UFL forms in ``u``.
    """

    u: fem.Function
    residual: ufl.Form
    jacobian: ufl.Form
    bcs: list[fem.DirichletBC]
    form_compiler_options: dict
    jit_options: dict
    #: linear-algebra needs of the model's system, e.g. a pivoting LU for a saddle point;
    #: they override the solver's defaults and are overridden by the user's options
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
#   lift_supports: bool -- start a step without a predictor from the last state with the moved
#       supports lifted (Newton's first step is then the tangent predictor) rather than applied.
#   loaded: bool -- whether the load factor acts (loads or moving supports); if not, a state
#       at round-off is accepted without factorising anything.
