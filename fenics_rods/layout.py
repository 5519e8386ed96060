"""Where each unknown sits in a vertex block of the nodal field (pure Python: the model
description of `fenics-rods check` needs it without DOLFINx; fenics_rods.elements documents
the layout and the interpolation)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Layout:
    """Where the unknowns sit in a vertex block of ``u``: rho, q, and psi, psi' (four-field,
    ``with_psi``) or the axis carrier a and twist rate k (mixed, ``with_frame``)."""

    dim: int
    with_psi: bool
    with_frame: bool = False

    @property
    def rho(self) -> slice:
        return slice(0, self.dim)

    @property
    def q(self) -> slice:
        return slice(self.dim, 2 * self.dim)

    @property
    def psi(self) -> int:
        return 2 * self.dim

    @property
    def psi_s(self) -> int:
        return 2 * self.dim + 1

    @property
    def a(self) -> slice:
        return slice(2 * self.dim, 2 * self.dim + 3)

    @property
    def twist_rate(self) -> int:
        return 2 * self.dim + 3

    @property
    def block_size(self) -> int:
        if self.with_frame:
            assert self.dim == 3 and not self.with_psi
            return 10
        return 2 * self.dim + (2 if self.with_psi else 0)


__all__ = ["Layout"]
