"""End supports of the nodal unknowns: clamps and pins, fixed or moving over the load steps."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from dolfinx import default_scalar_type, fem

from fenics_rods.elements import Layout
from fenics_rods.rotations import great_circle_rotation, orthonormal_basis, rotation_matrix


class Support(Protocol):
    """An end condition: type "clamped" | "pinned" | "free", optional targets."""

    end: str
    type: str
    position: tuple[float, float, float] | None
    direction: tuple[float, float, float] | None
    twist: float | None
    motion: tuple[tuple[float, float, float], float] | None
    rotation: tuple[float, float, float] | None
    slide: bool


@dataclass
class EndSupport:
    """The Dirichlet conditions of one supported end and how they move with the load factor.

    Position: rho = Q^T (p(lambda) - o), p linear from the reference end point to the target.
    Clamp: q[1:] = 0 with the nodal basis T turned along the great circle from the reference
    tangent to the target direction; psi = lambda * twist. With a section frame (mixed
    principle), the clamp also fixes the axis carrier a: the reference axis turned with the
    tangent and then by lambda * twist about it.
    """

    type: str
    blocks: np.ndarray
    bcs: list[fem.DirichletBC]
    position: list[fem.Constant]
    twist: fem.Constant | None
    start_position: np.ndarray
    goal_position: np.ndarray
    start_direction: np.ndarray
    goal_direction: np.ndarray
    goal_twist: float
    amplitude: np.ndarray | None = None
    frequency: float = 0.0
    axis: list[fem.Constant] | None = None
    start_axis: np.ndarray | None = None
    rotation: np.ndarray | None = None

    def update(
        self,
        lam: float,
        frame: np.ndarray,
        offset: np.ndarray,
        normal: np.ndarray | None,
        basis: np.ndarray,
    ) -> None:
        """Move the prescribed values to load factor ``lam`` (basis: nodal T, (n, 3, 3))."""
        p = self.start_position + lam * (self.goal_position - self.start_position)
        for c, value in zip(self.position, frame.T @ (p - offset), strict=True):
            c.value = value
        if self.type == "clamped":
            if self.rotation is not None:  # the whole section, by lambda theta
                angle = float(np.linalg.norm(self.rotation))
                axis = self.rotation / angle if angle > 0 else np.array([1.0, 0.0, 0.0])
                turn = rotation_matrix(axis, lam * angle)
            else:
                turn = great_circle_rotation(self.start_direction, self.goal_direction, lam)
            d = turn @ self.start_direction
            basis[self.blocks] = clamp_basis(d, frame, normal)
            if self.axis is not None:
                a = rotation_matrix(d, lam * self.goal_twist) @ turn @ self.start_axis
                for c, value in zip(self.axis, a, strict=True):
                    c.value = value
        if self.twist is not None:
            self.twist.value = lam * self.goal_twist

    @property
    def moves(self) -> bool:
        """Whether the load factor moves this support (a target position, direction, twist or
        rotation)."""
        return (
            not np.array_equal(self.start_position, self.goal_position)
            or self.turns
            or self.goal_twist != 0.0
        )

    @property
    def turns(self) -> bool:
        """Whether the load factor turns the prescribed direction (a target direction or a
        rotation)."""
        return not np.array_equal(self.start_direction, self.goal_direction) or (
            self.rotation is not None and bool(np.any(self.rotation))
        )

    def keeps_basis(self, completed: np.ndarray, normal: np.ndarray | None) -> bool:
        """Whether this support leaves the nodal slope basis T at Q's completion
        (``completed``, 3 x 3) at every load factor: a pin, or a clamp along Q's first column
        that does not turn (then the frame-coordinate kernels hold on its cells too:
        models.measures.CellSplit)."""
        if self.type != "clamped":
            return True
        start = clamp_basis(self.start_direction, completed, normal)
        return not self.turns and bool(np.abs(start - completed).max() <= 1e-14)

    @property
    def turn_rate(self) -> float:
        """A bound on the angle the prescribed frame of a clamp turns by per unit load factor
        [rad]: |theta| for a rotation, else the great-circle angle of the direction plus the
        twist (0 for a pin)."""
        if self.type != "clamped":
            return 0.0
        if self.rotation is not None:
            return float(np.linalg.norm(self.rotation))
        cos = np.clip(np.dot(self.start_direction, self.goal_direction), -1.0, 1.0)
        return float(np.arccos(cos)) + abs(self.goal_twist)

    def shake(self, times: list[float], frame: np.ndarray, offset: np.ndarray) -> None:
        """Prescribed harmonic motion: position p0 + A mean_k sin(2 pi f t_k).

        One time gives the position at that time; two give the average of the positions at
        both, the value the midpoint unknowns of the energy-conserving step must take.
        """
        if self.amplitude is None:
            return
        phase = np.mean([np.sin(2 * np.pi * self.frequency * t) for t in times])
        p = self.start_position + self.amplitude * phase
        for c, value in zip(self.position, frame.T @ (p - offset), strict=True):
            c.value = value

    def velocity(self, t: float) -> np.ndarray:
        """d/dt of the prescribed position (zero without a motion)."""
        if self.amplitude is None:
            return np.zeros(3)
        w = 2 * np.pi * self.frequency
        return self.amplitude * w * np.cos(w * t)


def clamp_basis(d: np.ndarray, frame: np.ndarray, normal: np.ndarray | None) -> np.ndarray:
    """The nodal slope basis T of a clamp along the unit vector d: in a plane (``normal``),
    (d, n x d, n); in 3D the completed frame Q (``frame``, 3 x 3) turned along the great
    circle from its first column to d, so that T = Q for a clamp along Q's first column and
    the cells there need no kernel through T (models.measures.CellSplit)."""
    if normal is not None:
        return orthonormal_basis(d, normal)
    return great_circle_rotation(frame[:, 0], d, 1.0) @ frame


def end_support(
    support: Support,
    space: fem.FunctionSpace,
    layout: Layout,
    vertices: np.ndarray,
    reference_point: np.ndarray,
    reference_tangent: np.ndarray,
    reference_axis: np.ndarray | None = None,
) -> EndSupport | None:
    """Dirichlet conditions of a clamped or pinned end (None for a free end).

    A pin fixes rho; a clamp also fixes q[1:] (the direction of r', not its length |r'| =
    q[0]: the axial strain at a clamp is free) and, with a twist field, psi; with a section
    frame (``reference_axis`` given), the axis carrier a (not the twist rate).
    """
    if support.type == "free":
        return None
    domain = space.mesh
    bcs, position = [], []
    # a sliding clamp leaves rho[0], the position along its axis (Q's first column), free
    slides = bool(getattr(support, "slide", False))
    for i in range(layout.dim):
        c = fem.Constant(domain, default_scalar_type(0.0))
        position.append(c)
        if slides and i == 0:
            continue
        dofs = fem.locate_dofs_topological(space.sub(i), 0, vertices)
        bcs.append(fem.dirichletbc(c, dofs, space.sub(i)))
    twist, axis = None, None
    if support.type == "clamped" and layout.with_frame:
        assert reference_axis is not None
        axis = []
        for k, i in enumerate(range(layout.a.start, layout.a.stop)):
            c = fem.Constant(domain, default_scalar_type(reference_axis[k]))
            dofs = fem.locate_dofs_topological(space.sub(i), 0, vertices)
            bcs.append(fem.dirichletbc(c, dofs, space.sub(i)))
            axis.append(c)
    if support.type == "clamped":
        for i in range(layout.q.start + 1, layout.q.stop):
            dofs = fem.locate_dofs_topological(space.sub(i), 0, vertices)
            bcs.append(fem.dirichletbc(default_scalar_type(0.0), dofs, space.sub(i)))
        if layout.with_psi:
            twist = fem.Constant(domain, default_scalar_type(0.0))
            dofs = fem.locate_dofs_topological(space.sub(layout.psi), 0, vertices)
            bcs.append(fem.dirichletbc(twist, dofs, space.sub(layout.psi)))
    goal_p = reference_point if support.position is None else np.asarray(support.position)
    goal_d = reference_tangent if support.direction is None else np.asarray(support.direction)
    return EndSupport(
        type=support.type,
        blocks=fem.locate_dofs_topological(space, 0, vertices),
        bcs=bcs,
        position=position,
        twist=twist,
        start_position=np.asarray(reference_point, dtype=float),
        goal_position=np.asarray(goal_p, dtype=float),
        start_direction=np.asarray(reference_tangent, dtype=float),
        goal_direction=np.asarray(goal_d, dtype=float) / np.linalg.norm(goal_d),
        goal_twist=float(support.twist or 0.0),
        amplitude=None if support.motion is None else np.asarray(support.motion[0], dtype=float),
        frequency=0.0 if support.motion is None else float(support.motion[1]),
        axis=axis,
        start_axis=None if reference_axis is None else np.asarray(reference_axis, dtype=float),
        rotation=None if support.rotation is None else np.asarray(support.rotation, dtype=float),
    )
