"""The canonical kinetic energy with the section's spin (effects.inertia = "full", paper
Section 4, eq-kirchhoff-t) against rigid-body and torsional closed forms, and against the
four-field spin regularisation (eq-ti-kinetic-reg), which has no gyroscopic coupling."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scenes import cantilever, spaghetti

from fenics_rods.errors import SceneError
from fenics_rods.models.description import describe_scene
from fenics_rods.references.beams import torsional_clamped_free
from fenics_rods.references.closed_forms import compound_pendulum_period
from fenics_rods.runner import run
from fenics_rods.scene import parse_scene

#: the spinning rod: L = rho A = 1, i_perp = 0.02, i3 = 2 i_perp (a round section), spin
#: omega_3 about its axis e_x and a transverse rate omega_p about e_y, centred at the origin
I_PERP, SPIN, TRANSVERSE = 0.02, 4.0, 1.0


def spinning_rod(principle: str, inertia: str, dt: float, t_end: float) -> dict:
    """A stiff free rod in rigid motion (EI = GJ = 1e4, EA = 1e7: elastic effects ~1e-6)."""
    return {
        "rod": {
            "length": 1.0,
            "elements": 4,
            "origin": [-0.5, 0.0, 0.0],
            "direction": [1.0, 0.0, 0.0],
            "stiffness": {"EA": 1e7, "EI": 1e4, "GJ": 1e4},
            "inertia": {"rhoA": 1.0, "i_perp": I_PERP, "i_par": 2 * I_PERP},
        },
        "bc": [],
        "effects": {"inertia": inertia, "torsion": True},
        "analysis": {
            "type": "dynamic",
            "t_end": t_end,
            "dt": dt,
            "integrator": "alpha",
            "rho_inf": 0.5,
            "principle": principle,
        },
        "initial": {"angular_velocity": [SPIN, TRANSVERSE, 0.0], "center": [0.0, 0.0, 0.0]},
        "output": {"png": False, "xdmf": False},
    }


def rigid_top() -> tuple[np.ndarray, float]:
    """Euler's equations of the torque-free symmetric top, I1 = rho A L^3/12 + i_perp L,
    I3 = i3 L: the angular momentum H = I1 omega_p e_y + I3 omega_3 e_x is fixed and the axis
    turns about it at the rate |H|/I1 (on the cone of half-angle acos(I3 omega_3/|H|))."""
    i1, i3 = 1.0 / 12 + I_PERP, 2 * I_PERP
    h = np.array([i3 * SPIN, i1 * TRANSVERSE, 0.0])
    return h / np.linalg.norm(h), float(np.linalg.norm(h) / i1)


def turned(axis: np.ndarray, angle: float, v: np.ndarray) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return c * v + s * np.cross(axis, v) + (1 - c) * np.dot(axis, v) * axis


def axes(rows: list[dict]) -> tuple[np.ndarray, np.ndarray]:
    """(times, unit chord directions): the rod's axis, through its centre at the origin."""
    t = np.array([r["t"] for r in rows])
    tip = np.array([[r["tip_x"], r["tip_y"], r["tip_z"]] for r in rows])
    return t, tip / np.linalg.norm(tip, axis=1)[:, None]


def test_full_inertia_is_the_mixed_model_and_is_reported():
    """ "full" needs the section rotation: the mixed principle and generalised-alpha are
    chosen (rho_inf given), the kinetic energy is named; the spin inertia defaults to i_par,
    else i1 + i2, else 2 i_perp; the four-field principle is refused with the key, the energy
    step takes the director model."""
    data = spinning_rod("auto", "full", 0.01, 0.1)
    del data["analysis"]["integrator"]
    scene = parse_scene(data)
    assert (scene.principle, scene.analysis.integrator, scene.inertia) == ("mixed", "alpha", "full")
    assert "eq-kirchhoff-t" in describe_scene(scene)["kinetic_energy"]
    assert scene.describe()["rod"]["i3"] == pytest.approx(2 * I_PERP)
    data["rod"]["inertia"] = {"rhoA": 1.0, "i_perp": 0.03}
    assert parse_scene(data).rod.spin_inertia == pytest.approx(0.06)
    data["rod"]["inertia"] |= {"i1": 0.01, "i2": 0.04}
    assert parse_scene(data).rod.spin_inertia == pytest.approx(0.05)
    data["rod"]["inertia"] |= {"i3": 0.07}
    assert parse_scene(data).rod.spin_inertia == pytest.approx(0.07)
    bad = spinning_rod("auto", "full", 0.01, 0.1)
    bad["analysis"]["principle"] = "four-field"
    with pytest.raises(SceneError) as err:
        parse_scene(bad)
    assert err.value.key == "effects.inertia", err.value
    # the energy step takes the director model of the canonical principle
    # (tests/test_director_dynamics.py); its kinetic energy needs "full"
    energy = spinning_rod("auto", "full", 0.01, 0.1)
    energy["analysis"]["integrator"] = "energy"
    assert describe_scene(parse_scene(energy))["principle"] == "canonical"
    energy["effects"]["inertia"] = "rotary"
    energy["rod"]["stiffness"] |= {"EI1": 1e4, "EI2": 2e4}  # a mixed scene
    del energy["rod"]["stiffness"]["EI"]
    with pytest.raises(SceneError) as err:
        parse_scene(energy)
    assert err.value.key == "effects.inertia", err.value


def test_torsional_frequencies_of_the_canonical_spin():
    """Clamped-free torsional frequencies (2n - 1) pi/(2L) sqrt(GJ/rho I3) from the
    section's spin in the canonical kinetic energy (the mixed model's frame), to 1e-6 at 32
    elements (measured 2e-13 and 1.6e-10); the bending pairs come first as for the four-field
    energies."""
    GJ, i3 = 0.6, 0.01
    data = cantilever(
        32,
        GJ=GJ,
        rod={"inertia": {"rhoA": 1.0, "i_perp": 1e-4, "i3": i3}},
        analysis={"type": "modal", "modes": 12},
        effects={"inertia": "full"},
    )
    result = run(parse_scene(data))
    assert result.converged
    m = result.summary["modes"]
    assert result.summary["model"]["principle"] == "mixed"
    torsional = [w for w, k in zip(m["omega"], m["kind"], strict=True) if k == "torsional"]
    assert np.allclose(torsional[:2], torsional_clamped_free(2, 1.0, GJ, i3), rtol=1e-6)


def test_spinning_rod_precesses_with_the_canonical_energy_only():
    """A torque-free spinning rod (spin 4 about its axis, transverse rate 1): with the
    canonical kinetic energy the axis turns about the fixed angular momentum H at the rigid
    top's rate |H|/I1, on its cone (33 degrees), to 1e-4 over two precession periods at
    dt = 0.002 (measured 5.3e-5; 2.1e-4 at dt = 0.004: second order); the axis leaves the
    plane of its initial motion. The four-field spin regularisation instead keeps the axis on
    the great circle of that plane at the transverse rate (to 1e-4, measured 1.1e-5): its
    psi_dot does not couple with the motion of the axis."""
    h, rate = rigid_top()
    t_end = 2 * 2 * np.pi / rate
    result = run(parse_scene(spinning_rod("mixed", "full", 0.002, t_end)))
    assert result.converged, result.summary["message"]
    t, d = axes(result.history)
    expected = np.array([turned(h, rate * ti, np.array([1.0, 0.0, 0.0])) for ti in t])
    error = np.linalg.norm(d - expected, axis=1).max()
    print(f"canonical: axis error {error:.2e} over {t_end:.2f} (2 precession periods)")
    assert error < 1e-4
    assert np.abs(d[:, 1]).max() > 0.3  # out of the x-z plane: the gyroscopic coupling

    result = run(parse_scene(spinning_rod("four-field", "rotary+spin", 0.002, t_end)))
    assert result.converged, result.summary["message"]
    t, d = axes(result.history)
    circle = np.stack([np.cos(TRANSVERSE * t), 0 * t, -np.sin(TRANSVERSE * t)], axis=1)
    error = np.linalg.norm(d - circle, axis=1).max()
    print(f"four-field spin regularisation: great-circle error {error:.2e}")
    assert np.abs(d[:, 1]).max() < 1e-12
    assert error < 1e-4


def test_spinning_rod_is_the_same_on_another_mesh():
    """Invariance: the canonical spinning rod on 4 and on 8 elements turns its axis the same
    way over 1 time unit (dt = 0.004) to 1e-6 (measured 5.5e-8: the stiff rod's elastic
    deformation, resolved differently)."""
    turned_axes = []
    for elements in (4, 8):
        data = spinning_rod("mixed", "full", 0.004, 1.0)
        data["rod"]["elements"] = elements
        result = run(parse_scene(data))
        assert result.converged, result.summary["message"]
        turned_axes.append(axes(result.history)[1])
    assert np.abs(turned_axes[0] - turned_axes[1]).max() < 1e-6
    assert np.abs(turned_axes[0][:, 1]).max() > 0.1  # it precessed out of its plane


def test_flying_spaghetti_takes_the_impulse():
    """Simo & Vu-Quoc's 3D flying spaghetti (free rod L = 10, EA = 1e4, EI = GJ = 500,
    rho A = 1, rho J = (20, 10, 10), F = (20, 0, 0) f, M = (0, 200, 100) f at one end, f the
    hat 0 -> 1 -> 0 on [0, 5]) with the canonical kinetic energy: after t = 5 the linear
    momentum is the impulse (50, 0, 0) (to 1e-4; generalised-alpha is not momentum-exact:
    measured 7e-6 at 16 elements and dt = 0.05), the rod tumbles (its angular momentum is
    not small), and the balance holds the dead moment's work, summed over the steps."""
    data = spaghetti(16, 0.05, 7.0, integrator="alpha", rho_inf=0.8)
    result = run(parse_scene(data))
    assert result.converged, result.summary["message"]
    after = [r for r in result.history if r["t"] >= 5.0 - 1e-9]
    momentum = np.array([[r[k] for k in ("p_x", "p_y", "p_z")] for r in after])
    assert np.abs(momentum - [50.0, 0.0, 0.0]).max() < 1e-4 * 50
    spin = np.array([[r[k] for k in ("L_x", "L_y", "L_z")] for r in after])
    assert np.linalg.norm(spin, axis=1).min() > 100.0
    assert result.summary["energy"]["balance"].startswith("complete")
    assert "summed over the steps" in result.summary["energy"]["balance"]
    # generalised-alpha (rho_inf = 0.8) is not energy-conserving: measured 6e-4 of E0
    assert result.summary["energy"]["max_relative_drift"] < 1e-2


def quarter_swing(
    EI: float, dt: float, principle: str, inertia: str, integrator: str = "alpha"
) -> float:
    """The time a rod pinned at its top end (L = rho A = 1, i_perp = 0.05, g = 10, 8
    elements), released horizontal at rest, takes to swing through the vertical (tip_x = 0,
    interpolated linearly between steps); generalised-alpha (rho_inf = 0.8) or the energy
    step (its balance checked to 1e-10)."""
    data = {
        "rod": {
            "length": 1.0,
            "elements": 8,
            "stiffness": {"EA": 1e3 * EI, "EI": EI, "GJ": EI},
            "inertia": {"rhoA": 1.0, "i_perp": 0.05},
        },
        "bc": [{"end": "start", "type": "pinned"}],
        "load": [{"type": "gravity", "value": [0.0, -10.0, 0.0]}],
        "effects": {"inertia": inertia},
        "analysis": {
            "type": "dynamic",
            "t_end": 0.62,
            "dt": dt,
            "integrator": integrator,
            "principle": principle,
        }
        | ({"rho_inf": 0.8} if integrator == "alpha" else {}),
        "output": {"png": False, "xdmf": False},
    }
    result = run(parse_scene(data))
    assert result.converged, result.summary["message"]
    if integrator == "energy":
        assert result.summary["energy"]["max_relative_drift"] < 1e-10
    t = np.array([r["t"] for r in result.history])
    x = np.array([r["tip_x"] for r in result.history])
    i = int(np.nonzero(x <= 0.0)[0][0])
    return float(t[i - 1] - x[i - 1] * (t[i] - t[i - 1]) / (x[i] - x[i - 1]))


def test_compound_pendulum_with_rotary_inertia():
    """The quarter period of the stiff swinging rod tends to the rigid compound pendulum's,
    T/4 = sqrt(I_O/(m g L/2)) K(sin^2(pi/4)) with I_O = rho A L^3/3 + i_perp L (the rotary
    inertia adds 15 % to I_O here): at EI = 1e5 the error falls with order 2 in dt (measured
    2.1e-5, 5.4e-6 at dt = 0.0025, 0.00125: orders 2.0 from dt = 0.005); at dt = 0.00125
    the flexible rod (EI = 100) is further off (measured 5.5e-5), the stiff one closer. The
    canonical kinetic energy on the mixed model gives the same swing (the rod does not spin),
    and so does the energy-momentum step, with order 2."""
    quarter = compound_pendulum_period(math.pi / 2, 1.0, 1.0, 0.05, 10.0) / 4
    errors = [
        abs(quarter_swing(1e5, dt, "four-field", "rotary") - quarter) / quarter
        for dt in (0.005, 0.0025, 0.00125)
    ]
    orders = [math.log2(errors[k] / errors[k + 1]) for k in range(2)]
    flexible = abs(quarter_swing(1e2, 0.00125, "four-field", "rotary") - quarter) / quarter
    print(f"compound pendulum: errors {errors}, orders {orders}, EI = 100: {flexible:.2e}")
    assert min(orders) > 1.8
    assert errors[-1] < 1e-5
    assert flexible > 3 * errors[-1]
    # without the rotary inertia the rod would swing faster by 7 %: the test can tell
    assert (
        abs(compound_pendulum_period(math.pi / 2, 1.0, 1.0, 0.0, 10.0) / 4 - quarter)
        > 0.05 * quarter
    )
    canonical = quarter_swing(1e5, 0.0025, "mixed", "full")
    assert abs(canonical - quarter) / quarter < 2 * errors[1]
    # the energy-momentum step (rotary inertia by the slope's rate, exact for a rigid rod):
    # measured 3.7e-5, 9.5e-6, 2.4e-6 (orders 1.97, 1.96), the balance to 3e-13
    errors = [
        abs(quarter_swing(1e5, dt, "four-field", "rotary", "energy") - quarter) / quarter
        for dt in (0.005, 0.0025, 0.00125)
    ]
    orders = [math.log2(errors[k] / errors[k + 1]) for k in range(2)]
    print(f"energy step: errors {errors}, orders {orders}")
    assert min(orders) > 1.8
    assert errors[-1] < 5e-6
