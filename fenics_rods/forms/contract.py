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
