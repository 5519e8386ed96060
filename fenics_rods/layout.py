"""Where each unknown sits in a vertex block of the nodal field (pure Python: the model
description of `fenics-rods check` needs it without DOLFINx; fenics_rods.elements documents
the layout and the interpolation)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Layout:
    """Where the unknowns sit in a vertex block of ``u``: rho, q, and psi, psi' (four-field,
    ``with_psi``) or the axis carrier a and twist rate k (mixed, ``with_frame``), or with
    ``directors`` too (canonical principle): a = d1, the second director d2 and the five
    constraints' multipliers (fenics_rods.forms.directors)."""

    dim: int
    with_psi: bool
    with_frame: bool = False
    directors: bool = False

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
        assert not self.directors
        return 2 * self.dim + 3

    @property
    def d2(self) -> slice:
        assert self.directors
        return slice(9, 12)

    @property
    def multipliers(self) -> slice:
        assert self.directors
        return slice(12, 17)

    @property
    def frame_vectors(self) -> list[slice]:
        """The nodal vectors of the section frame, which turn with a rigid rotation: the
        mixed model's carrier a, the director model's d1 (= a) and d2."""
        if not self.with_frame:
            return []
        return [self.a, self.d2] if self.directors else [self.a]

    @property
    def block_size(self) -> int:
        if self.with_frame:
            assert self.dim == 3 and not self.with_psi
            return 17 if self.directors else 10
        return 2 * self.dim + (2 if self.with_psi else 0)


__all__ = ["Layout"]
