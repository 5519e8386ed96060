"""Checks of the deep-arch snap-through reference (:mod:`fenics_rods.references.arch`).

DaDeppo & Schmidt's clamped-hinged arch (R = 100, beta = 215 degrees, EI = 1e6, crown load),
inextensible: P_lim = 897.30899697228 (P_lim R^2/EI = 8.9730899697228) at the crown
displacement (u, v) = (61.1414657950, -113.7320631255). Against the literature (about 897),
against itself (tolerances halved, other R and EI), against linear curved-beam theory at zero
load, and for the extensible rod.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from fenics_rods.references.arch import (
    ArchLimit,
    ArchPath,
    DeepArch,
    arch_limit_load,
    arch_path,
)

R, BETA, EI = 100.0, math.radians(215.0), 1e6
LITERATURE_P_LIM = 897.0  # DaDeppo & Schmidt (1975), Simo & Vu-Quoc (1986): P R^2/EI = 8.97
PATH_V = [-120.0, -50.0, -115.0, -100.0]  # unsorted on purpose; -115, -120: past the limit


@pytest.fixture(scope="module")
def limit() -> ArchLimit:
    return arch_limit_load()


@pytest.fixture(scope="module")
def path() -> ArchPath:
    return arch_path(PATH_V)


def test_literature_limit_load(limit: ArchLimit, record_property) -> None:
    record_property("P_lim", repr(limit.P_lim))
    print(f"P_lim = {limit.P_lim!r}, crown (u, v) = ({limit.u!r}, {limit.v!r})")
    assert abs(limit.P_lim / LITERATURE_P_LIM - 1.0) < 5e-3
    assert limit.load_parameter == pytest.approx(limit.P_lim * R**2 / EI, rel=1e-15)
    # the crown goes down and towards the hinge (+x): the asymmetric path
    assert limit.v < -R and limit.u > 0.5 * R


def test_limit_is_the_first_maximum(limit: ArchLimit) -> None:
    arch = DeepArch()
    start = np.array([*limit.n0, limit.m0, limit.P_lim])
    here = arch.solve(v=limit.v, start=start)
    assert abs(here.P / limit.P_lim - 1.0) < 1e-12
    assert abs(here.slope) * R / limit.P_lim < 1e-8  # dP/dv = 0, relative to P/R
    for dv in (-0.01 * R, 0.01 * R):
        near = arch.solve(v=limit.v + dv, start=start)
        assert near.P < limit.P_lim
        # dP/dv < 0 before the limit (v > v_lim: P rises as the crown goes down), > 0 after
        assert math.copysign(1.0, near.slope) == -math.copysign(1.0, dv)


def test_scaling_with_R_and_EI(limit: ArchLimit) -> None:
    other = arch_limit_load(R=2.5, beta=BETA, EI=3.0)
    change = abs(other.load_parameter / limit.load_parameter - 1.0)
    print(f"P_lim R^2/EI: {limit.load_parameter!r} vs {other.load_parameter!r} ({change:.1e})")
    assert change < 1e-9
    assert other.u / 2.5 == pytest.approx(limit.u / R, abs=1e-8)
    assert other.v / 2.5 == pytest.approx(limit.v / R, abs=1e-8)
    assert other.m0 * 2.5 / 3.0 == pytest.approx(limit.m0 * R / EI, rel=1e-8)


def test_tolerance_halving(limit: ArchLimit, record_property) -> None:
    fine = arch_limit_load(rtol=5e-13, atol=5e-14)
    change = abs(fine.P_lim / limit.P_lim - 1.0)
    record_property("P_lim_change_on_halving", f"{change:.2e}")
    print(f"P_lim {limit.P_lim!r} -> {fine.P_lim!r} on halving rtol, atol: {change:.1e}")
    assert change < 1e-9
    assert abs(fine.v - limit.v) < 1e-7 * R
    assert abs(fine.u - limit.u) < 1e-7 * R


def test_stress_free_at_zero_load() -> None:
    state = DeepArch().solve(P=0.0)
    # the unloaded shot from the clamp reaches the hinge: no force, no moment needed
    assert max(abs(state.n0[0]), abs(state.n0[1])) < 1e-10 * EI / R**2
    assert abs(state.m0) < 1e-10 * EI / R
    assert max(abs(state.u), abs(state.v)) < 1e-10 * R
    assert state.residual < 1e-12


def _linear_crown_flexibility() -> tuple[float, float]:
    """(du/dP, dv/dP) at zero load by the unit-load method (bending only): the hinge reactions
    are the redundants of the cantilever clamped at S = 0, moments m(S) = sum (r_F - r) x F."""
    L = R * BETA

    def r(s: float) -> np.ndarray:
        phi = 0.5 * math.pi + 0.5 * BETA - s / R
        return R * np.array([math.cos(phi), math.sin(phi)])

    crown, hinge = np.array([0.0, R]), r(L)

    def moment(s: float, point: np.ndarray, force: tuple[float, float]) -> float:
        d = point - r(s)
        return d[0] * force[1] - d[1] * force[0]

    def unit(s: float, which: str) -> float:  # unit loads: crown x, crown y, hinge x, hinge y
        point, force = {"cx": (crown, (1, 0)), "cy": (crown, (0, 1)), "hx": (hinge, (1, 0)),
                        "hy": (hinge, (0, 1))}[which]  # fmt: skip
        return moment(s, point, force) if which[0] == "h" or s < 0.5 * L else 0.0

    def work(a: str, b: str) -> float:  # the virtual work of unit loads a and b, int m_a m_b/EI
        def f(s: float) -> float:
            return unit(s, a) * unit(s, b) / EI

        parts = [(0.0, 0.5 * L), (0.5 * L, L)]
        return sum(quad(f, lo, hi, epsabs=0.0, epsrel=1e-13, limit=200)[0] for lo, hi in parts)

    # a unit downward crown load: hinge reactions X from zero hinge displacement
    flex = np.array([[work("hx", "hx"), work("hx", "hy")], [work("hy", "hx"), work("hy", "hy")]])
    X = np.linalg.solve(flex, [work("hx", "cy"), work("hy", "cy")])  # -(-1) * delta_h,cy
    crown_u = -work("cx", "cy") + X[0] * work("cx", "hx") + X[1] * work("cx", "hy")
    crown_v = -work("cy", "cy") + X[0] * work("cy", "hx") + X[1] * work("cy", "hy")
    return crown_u, crown_v


def test_small_loads_against_linear_theory() -> None:
    arch = DeepArch()
    du_dp, dv_dp = _linear_crown_flexibility()
    print(f"linear crown flexibility (du/dP, dv/dP) = ({du_dp!r}, {dv_dp!r})")
    # the tangent at the stress-free arch is the linear stiffness, exactly
    assert 1.0 / arch.solve(v=0.0).slope == pytest.approx(dv_dp, rel=1e-9)
    p = 1e-6 * EI / R**2
    one, two = arch.solve(P=p), arch.solve(P=2.0 * p)
    assert two.v / one.v == pytest.approx(2.0, rel=1e-5)  # linear in P for small loads
    assert two.u / one.u == pytest.approx(2.0, rel=1e-5)
    assert one.v / p == pytest.approx(dv_dp, rel=1e-5)
    assert one.u / p == pytest.approx(du_dp, rel=1e-5)
    assert one.u > 0.0 > one.v  # asymmetric from the start


def test_extensible_rod(limit: ArchLimit) -> None:
    stiff = arch_limit_load(EA=1e8 * EI / R**2)
    change = abs(stiff.P_lim / limit.P_lim - 1.0)
    print(f"EA R^2/EI = 1e8: P_lim = {stiff.P_lim!r} ({change:.2e} from inextensible)")
    assert 1e-9 < change < 1e-6  # EA is used, and the effect is O(EI/(EA R^2)) small
    soft = arch_limit_load(EA=1e3 * EI / R**2)
    change = soft.P_lim / limit.P_lim - 1.0
    print(f"EA R^2/EI = 1e3: P_lim = {soft.P_lim!r} ({change:.2e} from inextensible)")
    assert -0.03 < change < -0.01  # measured -1.5e-2: the softer arch snaps earlier


def test_path_samples(limit: ArchLimit, path: ArchPath) -> None:
    np.testing.assert_array_equal(path.v, PATH_V)  # in the order asked
    assert np.all(path.P < limit.P_lim)
    order = np.argsort(-np.asarray(PATH_V))
    P, u = path.P[order], path.u[order]
    assert P[0] < P[1] < limit.P_lim and limit.P_lim > P[2] > P[3]  # up, limit, down
    assert np.all(np.diff(u) > 0.0)  # the crown keeps moving towards the hinge
    at_limit = arch_path([-50.0, limit.v])
    assert at_limit.P[0] == pytest.approx(path.P[PATH_V.index(-50.0)], rel=1e-11)
    assert at_limit.P[1] == pytest.approx(limit.P_lim, rel=1e-11)
    assert at_limit.u[1] == pytest.approx(limit.u, rel=1e-9)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"R": 0.0}, "R"),
        ({"R": math.nan}, "R"),
        ({"beta": 0.0}, "beta"),
        ({"beta": 2.0 * math.pi}, "beta"),
        ({"EI": -1.0}, "EI"),
        ({"EI": math.inf}, "EI"),
        ({"EA": 0.0}, "EA"),
        ({"EA": math.nan}, "EA"),
        ({"rtol": 0.0}, "rtol"),
        ({"rtol": 1e-3}, "rtol"),
        ({"atol": -1.0}, "atol"),
    ],
)
def test_bad_arch_arguments(kwargs: dict[str, float], name: str) -> None:
    with pytest.raises(ValueError, match=rf"^{name} must"):
        DeepArch(**kwargs)
    with pytest.raises(ValueError, match=rf"^{name} must"):
        arch_limit_load(**kwargs)
    with pytest.raises(ValueError, match=rf"^{name} must"):
        arch_path([-1.0], **kwargs)


def test_bad_solve_and_path_arguments() -> None:
    arch = DeepArch()
    for kwargs in ({}, {"P": 1.0, "v": -1.0}, {"P": math.inf}, {"v": math.nan}):
        with pytest.raises(ValueError, match="exactly one of P and v"):
            arch.solve(**kwargs)
    for v in ([1.0], [-1.0, math.nan]):
        with pytest.raises(ValueError, match="^v must"):
            arch_path(v)
