"""The compared rod, and PyElastica's continuum limits (its model gap to the Kirchhoff rod).

NumPy/SciPy only. The Kirchhoff references themselves are fenics_rods.references; this module
adds what PyElastica's discretisation converges to as n -> infinity: the shearable,
extensible Cosserat elastica with its dilatation-rescaled stiffnesses, and the Timoshenko
beam's first frequency.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from fenics_rods.references import extensible_elastica, rayleigh_clamped_free


@dataclass(frozen=True)
class Rod:
    """A straight rod with a circular section: L = EI = rho A = 1, EA L^2/EI and G/E given.

    The section radius R follows from EA L^2/EI = A L^2/I = 4 L^2/R^2, then E = EI/I and the
    density rho = rho A/A; the rotary inertia is rho I = rho A r_g^2 with r_g = R/2.
    """

    slenderness: float = 1e4  # EA L^2/EI = (L/r_g)^2
    shear_ratio: float = 1.0  # G/E given to PyElastica
    length: float = 1.0
    EI: float = 1.0
    mass_per_length: float = 1.0  # rho A

    @property
    def radius(self) -> float:
        return 2.0 * self.length / math.sqrt(self.slenderness)

    @property
    def area(self) -> float:
        return math.pi * self.radius**2

    @property
    def second_moment(self) -> float:
        """I = A^2/(4 pi) for a disc."""
        return self.area**2 / (4.0 * math.pi)

    @property
    def E(self) -> float:
        return self.EI / self.second_moment

    @property
    def density(self) -> float:
        return self.mass_per_length / self.area

    @property
    def EA(self) -> float:
        return self.E * self.area

    @property
    def i_perp(self) -> float:
        """rho I, the rotary inertia per length."""
        return self.density * self.second_moment


def cosserat_elastica(alpha: float, rod: Rod, GA_s: float) -> tuple[float, float]:
    r"""Tip of PyElastica's continuum cantilever under the dead tip load P e2, by shooting.

    PyElastica's constitutive law (elastica/rod/cosserat_rod.py): strain
    sigma = Q r_s - E3, internal force n = Q^T S sigma / e, couple m = Q^T B kappa / e^3,
    e = |r_s|, derivatives in the reference arc length, S = diag(GA_s, GA_s, EA). In the
    plane, with the section angle phi and n = P e2 everywhere, the material components of n
    give sigma_3 = e a, sigma_perp = e b with a = P sin(phi)/EA, b = P cos(phi)/GA_s, so
    r_s = (1 + e a) d3 + e b d_perp and e^2 = (1 + e a)^2 + (e b)^2:
    e = (a + sqrt(1 - b^2))/(1 - a^2 - b^2). Moment balance m' + r_s x n = 0 with
    m = EI phi'/e^3: m' = -P (r_s . e1); phi(0) = 0, m(L) = 0 (DOP853, rtol 1e-13; the
    root in m(0) by brentq about the Kirchhoff value).

    Returns:
        The tip position (x, y).
    """
    P, EA = alpha * rod.EI / rod.length**2, rod.EA

    def rhs(_s: float, q: np.ndarray) -> list[float]:
        phi, m = q[0], q[1]
        a, b = P * math.sin(phi) / EA, P * math.cos(phi) / GA_s
        e = (a + math.sqrt(1.0 - b * b)) / (1.0 - a * a - b * b)
        c, s = math.cos(phi), math.sin(phi)
        rx = (1.0 + e * a) * c - e * b * s
        ry = (1.0 + e * a) * s + e * b * c
        return [m * e**3 / rod.EI, -P * rx, rx, ry]

    def shoot(m0: float):
        return solve_ivp(
            rhs, (0.0, rod.length), [0.0, m0, 0.0, 0.0], method="DOP853", rtol=1e-13, atol=1e-14
        )

    guess = extensible_elastica(alpha, rod.slenderness, length=rod.length, EI=rod.EI).kappa[0]
    guess *= rod.EI
    m0 = brentq(lambda m: shoot(m).y[1, -1], 0.8 * guess, 1.2 * guess, xtol=1e-15)
    tip = shoot(m0).y[2:, -1]
    return float(tip[0]), float(tip[1])


def timoshenko_omega1(rod: Rod, GA_s: float) -> float:
    r"""First clamped-free bending frequency of the Timoshenko beam (shear GA_s, rotary rho I).

    EI psi'' + GA_s (w' - psi) + rho I omega^2 psi = 0 and
    GA_s (w'' - psi') + rho A omega^2 w = 0; w = psi = 0 at the clamp, EI psi' = 0 and
    GA_s (w' - psi) = 0 at the free end. Two shots (w'(0), psi'(0)) = (1, 0), (0, 1) give the
    2x2 boundary determinant, whose root is bracketed below the Rayleigh beam's omega_1
    (shear only softens).
    """
    EI, rhoA, rhoI, L = rod.EI, rod.mass_per_length, rod.i_perp, rod.length

    def det(omega: float) -> float:
        w2 = omega * omega

        def rhs(_s: float, y: np.ndarray) -> list[float]:
            w, dw, psi, dpsi = y
            return [
                dw,
                dpsi - rhoA * w2 * w / GA_s,
                dpsi,
                -(GA_s * (dw - psi) + rhoI * w2 * psi) / EI,
            ]

        cols = []
        for start in ([0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]):
            y = solve_ivp(rhs, (0.0, L), start, method="DOP853", rtol=1e-13, atol=1e-15).y[:, -1]
            cols.append([y[3], y[1] - y[2]])
        return float(np.linalg.det(np.array(cols)))

    scale = math.sqrt(EI / (rhoA * L**4))
    rayleigh = float(rayleigh_clamped_free(math.sqrt(rod.slenderness), 1)[0]) * scale
    return brentq(det, 0.9 * rayleigh, 1.0001 * rayleigh, xtol=1e-14, rtol=1e-14)
