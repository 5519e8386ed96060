"""Checks of the nonlinear lateral-torsional buckling reference (cantilever strip, tip load).

Values of :func:`lateral_torsional_critical_load` (``EI_weak = GJ = L = 1``, default
tolerances ``rtol = atol = 1e-13``; halving them moves the digits below by < 1e-13 relative,
``1e-10`` by < 3e-11), :math:`P_{\\text{classical}} = 4.012599343578901`:

=========  ==========  ===================  =============================
ratio      EA          P_cr                 P_cr/P_classical - 1
=========  ==========  ===================  =============================
10         inf         4.624632264476194    0.1525277927
10         1e5         4.624589724091254    0.1525171910
10         1e9         4.624632260222074    0.1525277916
100        inf         4.059627405541218    0.01172009910
100        1e6         4.059627112232955    0.01172002600
100        1e10        4.059627405511887    0.01172009909
1000       inf         4.017194831150245    1.145264498e-3
10000      inf         4.013057845141232    1.142654731e-4
=========  ==========  ===================  =============================

Planar pre-buckling tip displacement at P_cr, ratio 10, EA = inf:
(-0.013706347303079, -0.150549570241658, 0).

Finite element tests compare with the function, not with these numbers.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from fenics_rods.errors import ConvergenceError
from fenics_rods.references.elastica import extensible_elastica
from fenics_rods.references.kirchhoff import KirchhoffSection, kirchhoff_shot
from fenics_rods.references.lateral_torsional import (
    classical_lateral_torsional_load,
    lateral_torsional_critical_load,
    planar_cantilever,
)

FRAME = np.array([[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]])  # [E_z, -E_y, E_x]

TABLE = {
    (10.0, math.inf): 4.624632264476194,
    (10.0, 1e5): 4.624589724091254,
    (10.0, 1e9): 4.624632260222074,
    (100.0, math.inf): 4.059627405541218,
    (100.0, 1e6): 4.059627112232955,
    (100.0, 1e10): 4.059627405511887,
}


@functools.cache
def critical(ratio: float, EA: float = math.inf, **kwargs: float) -> float:
    return lateral_torsional_critical_load(ratio, EA, **kwargs)


def test_classical_gamma() -> None:
    p = classical_lateral_torsional_load()
    assert p == pytest.approx(4.0126, abs=5e-5)
    # gamma sqrt(EI GJ)/L^2
    assert classical_lateral_torsional_load(2.0, 3.0, 0.75) == pytest.approx(p * 1.5 / 4.0)


@pytest.mark.parametrize(("ratio", "EA"), sorted(TABLE))
def test_tabulated_values(ratio: float, EA: float) -> None:
    assert critical(ratio, EA) == pytest.approx(TABLE[ratio, EA], rel=1e-10)


def test_classical_limit_excess_falls_like_one_over_ratio() -> None:
    p_classical = classical_lateral_torsional_load()
    scaled = []
    for ratio in (1e3, 1e4):
        excess = critical(ratio) / p_classical - 1.0
        scaled.append(excess * ratio)
        assert 0.5 < excess * ratio < 2.0
    # excess * ratio = 1.1453 at 1e3 and 1.1427 at 1e4 (finite elements: 1.15, 1.14)
    assert scaled[0] == pytest.approx(scaled[1], rel=0.01)
    assert scaled[1] == pytest.approx(1.1427, abs=1e-3)


def test_scaling_with_length_and_stiffnesses() -> None:
    ratio, kappa = 20.0, 0.5  # GJ / EI_weak = kappa
    base = critical(ratio, L=1.0, EI_weak=1.0, GJ=kappa) / math.sqrt(kappa)
    L, EI = 2.0, 3.0
    scaled = critical(ratio, L=L, EI_weak=EI, GJ=kappa * EI) * L**2 / math.sqrt(EI * kappa * EI)
    assert scaled == pytest.approx(base, rel=1e-11)
    # a softer torsion lowers the load (not just by the sqrt(GJ) factor of the classical law)
    assert base != pytest.approx(critical(20.0), rel=1e-3)


def test_tolerance_halving() -> None:
    p = critical(10.0)
    halved = critical(10.0, rtol=5e-14, atol=5e-14)
    loose = critical(10.0, rtol=1e-10, atol=1e-10)
    assert abs(halved / p - 1.0) < 1e-9
    assert abs(loose / p - 1.0) < 1e-8


@pytest.mark.parametrize("ratio", [10.0, 100.0])
def test_nearly_inextensible_matches_inextensible(ratio: float) -> None:
    assert abs(critical(ratio, 1e8 * ratio) / critical(ratio) - 1.0) < 1e-6
    # extensibility lowers the critical load slightly
    assert critical(ratio, 1e4 * ratio) < critical(ratio, 1e8 * ratio) < critical(ratio)


def test_planar_state_and_bifurcation_at_the_critical_load() -> None:
    ratio = 10.0
    p = critical(ratio)
    state = planar_cantilever(p, ratio)
    # the planar state is the cantilever elastica (independent reference), EI = ratio
    elastica = extensible_elastica(-p / ratio, math.inf)
    tip = state.tip_displacement
    assert tip[0] == pytest.approx(elastica.x_tip - 1.0, rel=1e-9)
    assert tip[1] == pytest.approx(elastica.y_tip, rel=1e-9)
    assert abs(tip[2]) < 1e-14
    assert state.in_plane_slope > 0.0
    # m_y is constant (n along E_y): B = [[b, .], [0, 1]]
    assert abs(state.block[1, 0]) < 1e-12 and state.block[1, 1] == pytest.approx(1.0, abs=1e-12)
    assert abs(state.determinant) < 1e-11
    assert planar_cantilever(0.999 * p, ratio).determinant > 0.0
    assert planar_cantilever(1.001 * p, ratio).determinant < 0.0
    # finite-difference check of d m_x(L) / d m_x(0) = 0 at P_cr
    section = KirchhoffSection(EA=math.inf, EI1=ratio, EI2=1.0, GJ=1.0)
    force = np.array([0.0, -p, 0.0])
    h = 1e-6
    tips = [
        kirchhoff_shot(
            section, 1.0, np.array([dm, 0.0, state.root_moment]), force, Lambda0=FRAME
        ).tip_moment
        for dm in (h, -h)
    ]
    assert np.abs((tips[0] - tips[1]) / (2 * h)).max() < 1e-7


def test_no_buckling_for_a_nearly_isotropic_strip() -> None:
    with pytest.raises(ConvergenceError, match="no lateral-torsional buckling"):
        lateral_torsional_critical_load(2.0, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"ratio": 0.0}, "ratio"),
        ({"ratio": -1.0}, "ratio"),
        ({"ratio": 0.5}, "ratio"),
        ({"ratio": math.nan}, "ratio"),
        ({"ratio": math.inf}, "ratio"),
        ({"ratio": 10.0, "L": 0.0}, "L"),
        ({"ratio": 10.0, "L": -1.0}, "L"),
        ({"ratio": 10.0, "EI_weak": 0.0}, "EI_weak"),
        ({"ratio": 10.0, "GJ": -2.0}, "GJ"),
        ({"ratio": 10.0, "EA": 0.0}, "EA"),
    ],
)
def test_bad_input(kwargs: dict[str, float], name: str) -> None:
    with pytest.raises(ValueError, match=rf"^{name} "):
        lateral_torsional_critical_load(**kwargs)


def test_bad_planar_input() -> None:
    with pytest.raises(ValueError, match=r"^P "):
        planar_cantilever(-1.0, 10.0)
    with pytest.raises(ValueError, match=r"^L "):
        classical_lateral_torsional_load(L=0.0)
