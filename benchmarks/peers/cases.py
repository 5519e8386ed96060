"""The compared cases, their error measures and references, and PyElastica's model gaps."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from continuum import Rod, cosserat_elastica, timoshenko_omega1

from fenics_rods.references import (
    elastica_inextensible,
    extensible_elastica,
    rayleigh_clamped_free,
    rollup_centreline,
)

TARGETS = (1e-2, 1e-3, 1e-4)


@dataclass(frozen=True)
class Case:
    """A physical case and one error measure of it.

    kind: "force" (dead tip force P e2, alpha = P L^2/EI), "moment" (dead end moment M e3,
    alpha = M L/EI) or "modal" (first bending frequency). metric: "tip" (tip distance to the
    reference / L), "centreline" (largest nodal distance to the reference at the same arc
    length / L) or "frequency" (relative error of omega_1).
    """

    name: str
    kind: str
    alpha: float = 0.0
    metric: str = "tip"

    @property
    def runs_key(self) -> str:
        """Cases measured on the same runs (the roll-up's two error measures)."""
        return f"{self.kind}{self.alpha:g}"


CASES = (
    Case("elastica P L²/EI = 2", "force", 2.0),
    Case("elastica P L²/EI = 10", "force", 10.0),
    Case("roll-up M L/EI = 2π (tip)", "moment", 2.0 * math.pi),
    Case("first bending frequency", "modal", 0.0, "frequency"),
    Case("roll-up M L/EI = 2π (centreline)", "moment", 2.0 * math.pi, "centreline"),
)


@dataclass
class References:
    """Kirchhoff references of the rod (what the errors are measured against)."""

    rod: Rod
    GA_s: float  # PyElastica's shear stiffness, for its model gap
    _elastica: dict = field(default_factory=dict)

    def elastica(self, alpha: float):
        """The extensible Kirchhoff elastica at the rod's EA (fenics_rods' model), shooting."""
        if alpha not in self._elastica:
            self._elastica[alpha] = extensible_elastica(
                alpha, self.rod.slenderness, length=self.rod.length, EI=self.rod.EI
            )
        return self._elastica[alpha]

    def omega1(self) -> float:
        """The Rayleigh beam's omega_1 at L/r_g = sqrt(EA L^2/EI)."""
        rod = self.rod
        scale = math.sqrt(rod.EI / (rod.mass_per_length * rod.length**4))
        return float(rayleigh_clamped_free(math.sqrt(rod.slenderness), 1)[0]) * scale

    def error(self, case: Case, tip: np.ndarray, nodes: np.ndarray, s: np.ndarray) -> float:
        """The case's error of a static state (tip (3,), nodes (n, 3) at arc lengths s)."""
        L = self.rod.length
        if case.kind == "force":
            ref = self.elastica(case.alpha)
            return math.hypot(tip[0] - ref.x_tip, tip[1] - ref.y_tip) / L
        if case.metric == "centreline":
            exact = rollup_centreline(case.alpha * self.rod.EI / L, L, self.rod.EI, s)
            return float(np.linalg.norm(nodes - exact, axis=1).max()) / L
        return float(np.linalg.norm(tip)) / L  # a full circle: the tip is back at the clamp

    def frequency_error(self, omega: float) -> float:
        return abs(omega - self.omega1()) / self.omega1()

    def signed(self, case: Case, tip: np.ndarray | None, error: float, omega: float | None):
        """The error as a signed vector (for the convergence fit in n)."""
        if case.kind == "force":
            ref = self.elastica(case.alpha)
            return (np.array(tip[:2]) - np.array([ref.x_tip, ref.y_tip])) / self.rod.length
        if case.kind == "modal":
            return np.array([(omega - self.omega1()) / self.omega1()])
        if case.metric == "centreline":
            return np.array([error])
        return np.array(tip[:2]) / self.rod.length

    def model_gap(self, case: Case) -> dict:
        """PyElastica's n -> infinity limit against the Kirchhoff reference, as a vector."""
        if case.kind == "force":
            ref = self.elastica(case.alpha)
            x, y = cosserat_elastica(case.alpha, self.rod, self.GA_s)
            u, v, _ = elastica_inextensible(case.alpha)
            vec = np.array([x - ref.x_tip, y - ref.y_tip]) / self.rod.length
            return {
                "gap": float(np.linalg.norm(vec)),
                "vector": vec.tolist(),
                "how": "PyElastica's continuum (shear stiffness GA_s; stiffnesses rescaled by "
                "the dilatation e: n = Qᵀ S σ/e, m = Qᵀ B κ/e³) shot against the Kirchhoff "
                "elastica",
                "cosserat_tip": [x, y],
                "kirchhoff_tip": [ref.x_tip, ref.y_tip],
                "inextensible_tip": [self.rod.length * (1.0 - u), self.rod.length * v],
            }
        if case.kind == "modal":
            ray, tim = self.omega1(), timoshenko_omega1(self.rod, self.GA_s)
            return {
                "gap": abs(tim - ray) / ray,
                "vector": [(tim - ray) / ray],
                "how": "the Timoshenko beam (shear GA_s, rotary inertia ρI) against the "
                "Rayleigh beam",
                "timoshenko_omega1": tim,
                "rayleigh_omega1": ray,
            }
        return {
            "gap": 0.0,
            "vector": [0.0, 0.0] if case.metric == "tip" else [0.0],
            "how": "a pure end moment: n = 0, no shear or stretch; the continuum is the circle",
        }
