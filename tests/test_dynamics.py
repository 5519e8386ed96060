"""Time integration: energy conservation, second order, frequencies, bounded generalised-alpha."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scenes import cantilever, run_cli_scene

from fenics_rods.references.beams import euler_bernoulli_clamped_free_beta
from fenics_rods.runner import run
from fenics_rods.scene import parse_scene

OMEGA1 = euler_bernoulli_clamped_free_beta(1)[0] ** 2  # EI = rho A = L = 1
T1 = 2 * math.pi / OMEGA1


def released(elements: int, tip_load, steps: int, dt: float, EA: float = 1e4, **analysis) -> dict:
    """A cantilever (EA L^2/EI = 1e4) released at rest from its static state under tip_load,
    with translational inertia (its i_perp is there for the tests that ask for "rotary")."""
    return cantilever(
        elements,
        EA=EA,
        rod={"inertia": {"rhoA": 1.0, "i_perp": 1e-4}},
        effects={"inertia": "translational"},
        analysis={"type": "dynamic", "t_end": steps * dt, "dt": dt} | analysis,
        initial={"state": "static", "load": [{"type": "force", "end": "end", "value": tip_load}]},
    )


def history(data: dict) -> tuple[dict, list[dict]]:
    result = run(parse_scene(data))
    assert result.converged, result.summary["message"]
    return result.summary, result.history


def test_energy_scheme_conserves_energy_of_a_large_3d_motion():
    """Released from a bent 3D state, dt = T1/20, 1000 steps: |E - E0|/E0 <= 1e-8."""
    summary, rows = history(released(16, [0.0, 1.0, 1.5], 1000, T1 / 20))
    drift = summary["energy"]["max_relative_drift"]
    print(f"energy scheme: max |E - E0|/E0 = {drift:.2e} over 1000 steps")
    assert drift <= 1e-8
    assert summary["time"]["steps"] == 1000
    kinetic = np.array([r["kinetic"] for r in rows])
    assert kinetic.max() > 0.3 * summary["energy"]["initial"]  # it really moves


def test_energy_scheme_is_second_order_in_time():
    """Released in its first mode shape (amplitude 0.01 L): tip at t = T1/2 for dt = T1/20,
    /40, /80 against dt = T1/1280.

    A release from a static deflection excites every mode, and the unresolved high ones hide
    the order at practical steps (measured: "orders" 0.5 to 2.5 even at small amplitude); the
    mode-shape release keeps the motion smooth. A linear mode shape is not inextensible, so a
    large amplitude would itself put energy into (unresolved) axial waves.
    """

    def tip_at_half_period(n: int) -> np.ndarray:
        data = cantilever(
            8,
            rod={"inertia": {"rhoA": 1.0}},
            analysis={"type": "dynamic", "t_end": T1 / 2, "dt": T1 / n},
            initial={"mode": 1, "amplitude": 0.01},
            # a faint weight fixes the plane, so that the first mode is not a degenerate pair
            load=[{"type": "gravity", "value": [0.0, -1e-6, 0.0]}],
            effects={"planar": True},
        )
        _, rows = history(data)
        return rows[-1]["tip_y"]

    # The transverse tip displacement: the axial one carries the small unresolved axial
    # oscillation (period T1/45) that the inextensible-looking mode shape starts.
    reference = tip_at_half_period(1280)
    errors = [abs(tip_at_half_period(n) - reference) for n in (20, 40, 80)]
    orders = [math.log2(errors[i] / errors[i + 1]) for i in range(2)]
    print(f"energy scheme: tip errors {errors}, observed orders {orders}")
    assert min(orders) > 1.5  # measured 1.6 and 2.5 (pre-asymptotic at T1/20)


def test_first_frequency_from_the_tip_time_series():
    """Small amplitude: a least-squares fit of the tip signal gives omega_1 to 1e-4.

    Released from a tip-load deflection the tip moves in the first three bending modes
    (mode 2 shifts zero crossings by ~0.3 %), so the signal is fitted with three sinusoids:
    variable projection (the amplitudes by linear least squares for given frequencies) with
    each frequency bounded to 5 % about Euler-Bernoulli's. A free nonlinear fit of all nine
    parameters wandered (cost 1000x the minimum, omega_2 = -31, omega_3 = 101) and its omega_1
    then depended on round-off: 4.5e-5 off with one JIT's flags, 3e-3 with -march=native
    -ffp-contract=fast (scripts/shakeout.sh). The time step T1/400 puts the midpoint rule's
    period error (omega dt)^2/12 at 2e-5 for mode 1.
    """
    from scipy.optimize import least_squares

    n_per_period = 400
    _, rows = history(released(32, [0.0, 1e-4, 0.0], 4 * n_per_period, T1 / n_per_period))
    t = np.array([r["t"] for r in rows])
    y = np.array([r["tip_y"] for r in rows]) * 1e4
    guess = euler_bernoulli_clamped_free_beta(3) ** 2

    def misfit(w: np.ndarray) -> np.ndarray:
        basis = np.column_stack([f(wk * t) for wk in w for f in (np.cos, np.sin)])
        amplitudes, *_ = np.linalg.lstsq(basis, y, rcond=None)
        return basis @ amplitudes - y

    fit = least_squares(
        misfit, guess, bounds=(0.95 * guess, 1.05 * guess), xtol=1e-15, ftol=1e-15, gtol=1e-15
    )
    assert fit.success and np.all(np.abs(fit.x / guess - 1) < 0.02)  # an interior minimum
    omega = fit.x[0]
    print(f"omega_1 from the time series {omega:.8f}, Euler-Bernoulli {OMEGA1:.8f}")
    assert abs(omega - OMEGA1) / OMEGA1 < 1e-4


@pytest.mark.parametrize("inertia", ["translational", "rotary"])
def test_generalised_alpha_stays_bounded(inertia):
    """rho_inf = 0.8 on the stiff large motion that blows up without dissipation."""
    data = released(16, [0.0, 1.0, 1.5], 300, T1 / 20, integrator="alpha", rho_inf=0.8)
    data["effects"] = {"inertia": inertia}
    summary, rows = history(data)
    total = np.array([r["total"] for r in rows])
    e0 = total[0]
    print(f"alpha ({inertia}): E/E0 in [{total.min() / e0:.3f}, {total.max() / e0:.3f}]")
    assert np.all(np.isfinite(total))
    assert total.max() < 2.0 * e0  # no blow-up (rho_inf = 1 grows x16 to x332, notes)


def test_generalised_alpha_takes_full_newton_steps_first():
    """One set of discrete equations, two globalisations: the alpha step's default (full
    Newton steps, backtracking as a second attempt) and backtracking alone, which shortened
    good steps too (the first steps crawled: the residual falling 8 % per damped iteration).
    The same state after 20 steps of T1/20 at 64 elements (to the solver's tolerance) in at
    most 0.7 times the iterations (measured: 128 against 220)."""
    data = released(64, [0.0, 1.0, 1.5], 20, T1 / 20, integrator="alpha")
    default = run(parse_scene(data)).summary
    damped = run(parse_scene(data | {"solver": {"snes_linesearch_type": "bt"}})).summary
    assert default["converged"] and damped["converged"]
    assert default["time"]["rejected_steps"] == damped["time"]["rejected_steps"] == 0
    assert default["newton_iterations"] <= 0.7 * damped["newton_iterations"]
    tips = [np.array(s["tip"]["position"]) for s in (default, damped)]
    assert np.linalg.norm(tips[0] - tips[1]) < 1e-8


@pytest.mark.parametrize("inertia", ["rotary", "rotary+spin"])
def test_energy_momentum_step_with_rotary_inertia(inertia):
    """A free rod with rotary (and spin) inertia set translating and tumbling: the energy
    step takes the rotary inertia by the slope's rate (a constant mass, reported as such) and
    keeps the energy and the linear momentum to 1e-10 (measured 2e-13, 5e-13), and with
    "rotary" the angular momentum too (2e-13). With the spin regularisation the reported L,
    which counts i_par psi_dot d as the spin's angular momentum, is not conserved (measured
    1.6e-2): psi_dot does not couple with the turning axis (eq-ti-kinetic-reg)."""
    data = cantilever(
        16,
        GJ=0.8,
        rod={"inertia": {"rhoA": 2.0, "i_perp": 0.01, "i_par": 0.02}},
        effects={"inertia": inertia, "torsion": inertia == "rotary+spin"},
        analysis={"type": "dynamic", "t_end": 0.5, "dt": 0.005},
        initial={
            "velocity": [0.1, 0.0, 0.0],
            "angular_velocity": [0.3, 0.5, 2.0],
            "center": [0.5, 0.0, 0.0],
        },
    )
    data["bc"] = []
    summary, rows = history(data)
    assert summary["time"]["integrator"] == "energy"
    assert "slope" in summary["model"]["kinetic_energy"]
    assert summary["energy"]["max_relative_drift"] < 1e-10
    assert summary["momentum"]["linear_drift"] < 1e-10
    if inertia == "rotary":
        assert summary["momentum"]["angular_drift"] < 1e-10
    else:
        assert summary["momentum"]["angular_drift"] > 1e-4
    assert max(abs(r["tip_z"]) for r in rows) > 0.1


def test_dynamic_run_from_the_cli(tmp_path):
    _, summary = run_cli_scene(
        "[rod]\nlength = 1.0\nelements = 8\n[rod.stiffness]\nEA = 1e4\nEI = 1.0\n"
        "[rod.inertia]\nrhoA = 1.0\n"
        '[[bc]]\nend = "start"\ntype = "clamped"\n'
        '[analysis]\ntype = "dynamic"\nt_end = 0.5\ndt = 0.05\noutput_every = 2\n'
        "[initial]\nvelocity = [0.0, 0.0, 0.1]\n",
        tmp_path,
    )
    out = tmp_path / "out"
    assert summary["time"]["steps"] == 10 and summary["converged"]
    assert summary["energy"]["max_relative_drift"] < 1e-8
    header = (out / "history.csv").read_text().splitlines()[0]
    assert header.startswith("t,kinetic,potential,work,total,tip_x,tip_y,tip_z")
    assert 'Name="velocity"' in (out / "rod.xdmf").read_text()


def swing(dt: float, t_end: float) -> tuple[dict, list[dict]]:
    """A heavy rod pinned at its top end, released from the horizontal under gravity."""
    data = cantilever(
        16,
        rod={"inertia": {"rhoA": 1.0}},
        bc=[{"end": "start", "type": "pinned"}],
        load=[{"type": "gravity", "value": [0.0, -10.0, 0.0]}],
        analysis={"type": "dynamic", "t_end": t_end, "dt": dt},
    )
    return history(data)


def test_heavy_swinging_rod():
    """Pinned at the top, released horizontal: energy (with the work of gravity) conserved, and
    the time the tip takes to pass below the pin (a quarter swing) converges in dt."""
    t_end = 0.6  # past the first quarter swing (rigid pendulum from the horizontal: ~0.48)

    def quarter_swing(dt: float) -> tuple[float, dict]:
        summary, rows = swing(dt, t_end)
        t = np.array([r["t"] for r in rows])
        x = np.array([r["tip_x"] for r in rows])
        i = int(np.nonzero(x <= 0.0)[0][0])
        return float(t[i - 1] - x[i - 1] * (t[i] - t[i - 1]) / (x[i] - x[i - 1])), summary

    reference, summary = quarter_swing(0.02 / 32)
    assert summary["energy"]["max_relative_drift"] < 1e-8
    assert summary["converged"]
    errors = [abs(quarter_swing(dt)[0] - reference) for dt in (0.02, 0.01, 0.005)]
    orders = [math.log2(errors[i] / errors[i + 1]) for i in range(2)]
    print(f"swinging rod: quarter swing {reference:.6f}, errors {errors}, orders {orders}")
    assert 0.4 < reference < 0.6
    assert errors[2] < errors[0] / 3  # converging (flexural waves make the order irregular)


@pytest.mark.parametrize("integrator", ["energy", "alpha"])
def test_mass_proportional_damping(integrator):
    """Rayleigh damping a_M M: the energy falls as exp(-a_M t) on average (dE/dt = -2 a_M T,
    T = E/2 on average), monotonically for the energy scheme."""
    a_m, periods = 0.2, 5
    data = released(16, [0.0, 1e-3, 0.0], 40 * periods, T1 / 40, integrator=integrator)
    data["effects"] = {"damping": {"mass": a_m}}  # alpha: inertia "auto" is rotary here
    if integrator == "energy":
        data["effects"]["inertia"] = "translational"
    summary, rows = history(data)
    total = np.array([r["total"] for r in rows])
    ratio = total[-1] / total[0]
    expected = math.exp(-a_m * periods * T1)
    print(f"{integrator}: E_end/E0 = {ratio:.4f}, exp(-a_M t) = {expected:.4f}")
    assert abs(ratio - expected) < 0.1 * expected
    if integrator == "energy":
        assert np.all(np.diff(total) <= 1e-12 * total[0])
    assert summary["scene"]["effects"]["damping"] == [a_m, 0.0]


@pytest.mark.parametrize("integrator", ["energy", "alpha"])
def test_slowly_shaken_clamp_carries_the_rod(integrator):
    """A clamp shaken at Omega = 0.05 omega_1 (prescribed p(t) = A sin(Omega t)): the rod
    follows quasi-statically, the tip within 1 % of A of the clamp (the first mode's
    amplification is (Omega/omega_1)^2 = 0.25 %)."""
    A, omega = 1e-3, 0.05 * OMEGA1
    period = 2 * math.pi / omega
    data = cantilever(
        16,
        rod={"inertia": {"rhoA": 1.0}},
        analysis={"type": "dynamic", "t_end": period, "dt": period / 200, "integrator": integrator},
        initial={"velocity": [0.0, A * omega, 0.0]},  # moving with the clamp at t = 0
    )
    data["bc"] = [
        {
            "end": "start",
            "type": "clamped",
            "motion": {"amplitude": [0.0, A, 0.0], "frequency": omega / (2 * math.pi)},
        }
    ]
    _, rows = history(data)
    t = np.array([r["t"] for r in rows])
    tip = np.array([r["tip_y"] for r in rows])
    base = A * np.sin(omega * t)
    print(f"{integrator}: max |tip - clamp| / A = {np.max(np.abs(tip - base)) / A:.2e}")
    assert np.max(np.abs(tip - base)) < 0.01 * A
    assert np.max(np.abs(tip)) > 0.9 * A


def test_given_inertia_is_never_dropped_silently():
    """i_perp with inertia = "auto" is taken with either integrator ("rotary"; the energy
    step used to integrate the translational kinetic energy only and dropped it silently);
    "translational" leaves it out knowingly."""
    data = released(8, [0.0, 0.1, 0.0], 10, 0.01)
    data["effects"] = {}
    assert parse_scene(data).inertia == "rotary"
    data["effects"] = {"inertia": "translational"}
    assert parse_scene(data).inertia == "translational"
    data["effects"] = {}
    data["analysis"]["integrator"] = "alpha"
    assert parse_scene(data).inertia == "rotary"


@pytest.mark.parametrize(
    ("inertia", "principle", "refused"),
    [
        ("translational", "four-field", True),
        ("rotary", "four-field", True),
        ("rotary+spin", "four-field", False),
        ("rotary", "mixed", True),
    ],
)
def test_a_loaded_twist_without_inertia_is_refused(inertia, principle, refused):
    """A torque in a dynamic run loads the twist psi; without its inertia the time step
    extrapolates a massless field (psi flipped between 0 and 2 psi* from step to step and
    the reported energy drift was 77 while the run said converged): refused unless the spin
    inertia is there (four-field "rotary+spin")."""
    from fenics_rods.errors import SceneError

    data = released(8, [0.0, 0.1, 0.0], 10, 0.01, integrator="alpha", principle=principle)
    data["rod"]["inertia"]["i_par"] = 2e-4
    data["rod"]["stiffness"]["GJ"] = 0.7
    data["load"] = [{"type": "torque", "end": "end", "value": 0.5}]
    data["effects"] = {"inertia": inertia, "torsion": True}
    if refused:
        with pytest.raises(SceneError, match="loads the twist") as err:
            parse_scene(data)
        assert err.value.key == "effects.inertia"
    else:
        assert parse_scene(data).inertia == "rotary+spin"


def test_mixed_distributed_torque_without_a_clamp_is_refused():
    """A distributed torque's work holds for any supports (its lever arm includes the
    start's virtual turn about the tangent), but a rod without a clamp (pinned-pinned, or
    pinned and free in a dynamic run) holds no twist: refused with a reason naming the
    supports."""
    from fenics_rods.errors import SceneError

    data = cantilever(
        8,
        GJ=0.7,
        loads=[{"type": "distributed_torque", "value": 0.3}],
        analysis={"principle": "mixed"},
    )
    for bcs in (
        [{"end": "start", "type": "pinned"}, {"end": "end", "type": "pinned"}],
        [{"end": "start", "type": "pinned"}],
    ):
        data["bc"] = bcs
        with pytest.raises(SceneError, match="clamp an end") as err:
            parse_scene(data)
        assert err.value.key == "bc"


def test_torque_work_is_in_the_energy_balance():
    """A clamped rod with the spin inertia (four-field "rotary+spin") suddenly loaded by an
    end torque T = 0.5: the torsional motion is linear and generalised-alpha with
    rho_inf = 1 conserves its energy, so E + T psi(L) balances to 1e-8 only with the torque's
    work in it (the balance used to leave it out); psi oscillates about T L/GJ between 0
    and 2 T L/GJ, smoothly, without a step-to-step flip."""
    data = cantilever(
        16,
        GJ=0.7,
        rod={"inertia": {"rhoA": 1.0, "i_perp": 1e-4, "i_par": 2e-4}},
        loads=[{"type": "torque", "end": "end", "value": 0.5}],
        effects={"inertia": "rotary+spin"},
        analysis={
            "type": "dynamic",
            "t_end": 0.3,
            "dt": 0.005,
            "integrator": "alpha",
            "rho_inf": 1.0,
        },
    )
    summary, rows = history(data)
    assert summary["energy"]["balance"].startswith("complete")
    assert summary["energy"]["max_relative_drift"] < 1e-8
    twist = np.array([r["tip_twist"] for r in rows])
    static = 0.5 / 0.7
    assert twist.max() > 1.5 * static  # it swings past the static twist
    assert twist.max() < 2.05 * static and twist.min() > -0.05 * static
    # smooth in time: second differences ~ (omega dt)^2 x amplitude = 0.2 static here, a
    # flip between 0 and 2 psi* would give 4 static
    assert np.abs(np.diff(twist, 2)).max() < 0.5 * static


def test_torque_case_balances_with_the_energy_step():
    """Issue 13's torque case with the energy step: a clamped rod with the spin inertia
    released from its reference under an end torque T = 0.5 and a dead tip force (16
    elements, dt = 0.01): the balance with the torque's potential T psi(L) holds to 1e-8 of
    the largest energy (measured 4e-15) and psi moves smoothly (its second differences stay
    below 2 T L/GJ, measured 0.61 = (omega_1 dt)^2 x amplitude; a flip between 0 and 2 psi*
    from step to step would be 4 T L/GJ)."""
    data = cantilever(
        16,
        GJ=0.7,
        rod={"inertia": {"rhoA": 1.0, "i_perp": 1e-4, "i_par": 2e-4}},
        loads=[
            {"type": "torque", "end": "end", "value": 0.5},
            {"type": "force", "end": "end", "value": [0.0, 0.3, 0.2]},
        ],
        effects={"inertia": "rotary+spin"},
        analysis={"type": "dynamic", "t_end": 1.0, "dt": 0.01},
    )
    summary, rows = history(data)
    total = np.array([r["total"] for r in rows])
    largest = max(max(abs(r["kinetic"]), abs(r["potential"]), abs(r["work"])) for r in rows)
    assert np.abs(total - total[0]).max() < 1e-8 * largest
    twist = np.array([r["tip_twist"] for r in rows])
    static = 0.5 / 0.7
    assert twist.max() > 1.5 * static
    assert np.abs(np.diff(twist, 2)).max() < 2 * static


def test_time_dependent_loads_do_their_work():
    """A hat-shaped tip force and a ramped distributed force (time_factor, piecewise linear):
    the energy step's balance E - W holds to 1e-10 of the largest energy with W summed over
    the steps with the factor the step applied (a time-dependent load has no potential)."""
    data = cantilever(
        16,
        rod={"inertia": {"rhoA": 1.0}},
        loads=[
            {
                "type": "force",
                "end": "end",
                "value": [0.0, 1.0, 0.5],
                "time_factor": [[0.0, 0.0], [0.5, 1.0], [1.0, 0.0]],
            },
            {
                "type": "distributed_force",
                "value": [0.0, 0.0, -0.3],
                "time_factor": [[0.0, 1.0], [2.0, 0.2]],
            },
        ],
        analysis={"type": "dynamic", "t_end": 2.0, "dt": 0.01},
    )
    summary, rows = history(data)
    assert summary["energy"]["balance"].startswith("complete")
    assert summary["energy"]["max_relative_drift"] < 1e-10
    assert max(r["kinetic"] for r in rows) > 0.1  # the loads did set it moving


def test_a_slow_ramp_follows_the_static_deflection():
    """A tip force ramped over 20 periods (then held): the tip follows the static beam
    deflection f(t) P L^3/3EI, to 2 % at half and at full load (the ramp's residual
    oscillation is ~1/(2 pi 20) of it)."""
    force = 1e-3
    ramp = 20 * T1
    data = cantilever(
        16,
        rod={"inertia": {"rhoA": 1.0}},
        loads=[
            {
                "type": "force",
                "end": "end",
                "value": [0.0, force, 0.0],
                "time_factor": [[0.0, 0.0], [ramp, 1.0]],
            }
        ],
        analysis={"type": "dynamic", "t_end": ramp, "dt": T1 / 20},
    )
    summary, rows = history(data)
    static = force / 3.0
    half = min(rows, key=lambda r: abs(r["t"] - ramp / 2))
    assert half["tip_y"] == pytest.approx(0.5 * static, rel=0.02)
    assert rows[-1]["tip_y"] == pytest.approx(static, rel=0.02)


def test_time_factor_is_checked():
    from fenics_rods.errors import SceneError

    load = {"type": "force", "end": "end", "value": [0.0, 1.0, 0.0]}
    with pytest.raises(SceneError, match="dynamic") as err:
        parse_scene(cantilever(4, loads=[load | {"time_factor": [[0.0, 0.0], [1.0, 1.0]]}]))
    assert err.value.key == "load[0].time_factor"
    dynamic = {"type": "dynamic", "t_end": 0.1, "dt": 0.01}
    for bad, key in (
        ([[0.0, 0.0], [0.0, 1.0]], "load[0].time_factor[1]"),
        ([[0.0, float("nan")]], "load[0].time_factor[0][1]"),
        ([1.0, 2.0], "load[0].time_factor[0]"),
        ([], "load[0].time_factor"),
    ):
        data = cantilever(
            4, loads=[load | {"time_factor": bad}], analysis=dynamic, rod={"inertia": {"rhoA": 1}}
        )
        with pytest.raises(SceneError) as err:
            parse_scene(data)
        assert err.value.key == key, (bad, err.value.key)


def test_free_tumbling_rod_keeps_its_momenta():
    """A free rod set translating and tumbling (initial velocity v0 and angular_velocity
    omega about its centre c): history.csv's momenta start at the rigid body's P = m v0 and
    L = m c x v0 + rho A L^3/12 (omega - (omega.e) e) (to 1e-12), and the energy step keeps
    P and L (and the energy) to 1e-10 while the rod stretches and vibrates under its own
    rotation (measured: 9e-13, 9e-14, 1e-13)."""
    data = cantilever(
        16,
        rod={"inertia": {"rhoA": 2.0}},
        effects={"inertia": "translational"},
        analysis={"type": "dynamic", "t_end": 0.5, "dt": 0.005},
        initial={
            "velocity": [0.1, 0.0, 0.0],
            "angular_velocity": [0.0, 0.5, 2.0],
            "center": [0.5, 0.0, 0.0],
        },
    )
    data["bc"] = []
    summary, rows = history(data)
    mass, centre = 2.0, np.array([0.5, 0.0, 0.0])
    v0, omega = np.array([0.1, 0.0, 0.0]), np.array([0.0, 0.5, 2.0])
    P0 = np.array([rows[0][k] for k in ("p_x", "p_y", "p_z")])
    L0 = np.array([rows[0][k] for k in ("L_x", "L_y", "L_z")])
    assert np.allclose(P0, mass * v0, rtol=0, atol=1e-12)
    spin = omega - omega[0] * np.array([1.0, 0.0, 0.0])
    assert np.allclose(L0, mass * np.cross(centre, v0) + 2.0 / 12 * spin, rtol=0, atol=1e-12)
    assert summary["momentum"]["linear_drift"] < 1e-10
    assert summary["momentum"]["angular_drift"] < 1e-10
    assert summary["energy"]["max_relative_drift"] < 1e-10
    assert max(abs(r["tip_z"]) for r in rows) > 0.1  # it did tumble out of its plane


def test_planar_dead_moment_is_an_exact_increment_of_the_energy_step():
    """A cantilever suddenly loaded by a dead end moment M = 2 EI/L in its plane, released at
    rest from the reference, swings its tip through more than 90 degrees: the energy step's
    moment work is the exact discrete gradient of -M theta(L) (it was the midpoint product
    M.(d x dd), not an increment), so E - W balances to 1e-10 of the largest energy
    (measured 4e-14), W = M (theta(L) - theta_0(L)) summed over the steps."""
    data = cantilever(
        16,
        loads=[{"type": "moment", "end": "end", "value": [0.0, 0.0, 2.0]}],
        rod={"inertia": {"rhoA": 1.0}},
        analysis={"type": "dynamic", "t_end": 1.0, "dt": 0.01},
    )
    summary, rows = history(data)
    assert summary["model"]["planar"] and summary["time"]["integrator"] == "energy"
    assert summary["energy"]["max_relative_drift"] < 1e-10
    angle = np.degrees(np.arctan2([r["tip_y"] for r in rows], [r["tip_x"] for r in rows]))
    assert angle.max() > 90.0


def test_mixed_moment_work_is_summed_from_the_section_turns():
    """Under the mixed principle a dead moment M e_x about the axis of a straight clamped rod
    and a torque T = M at its end are the same load: their work, one summed over the steps
    from the end section's turns (a moment has no potential on SO(3)), the other the torque's
    potential T int tau dS, agree to 1e-12 along the whole motion, and so do the motions
    (canonical kinetic energy: the twist has its inertia)."""
    runs = []
    for load in (
        {"type": "moment", "end": "end", "value": [0.5, 0.0, 0.0]},
        {"type": "torque", "end": "end", "value": 0.5},
    ):
        data = cantilever(
            16,
            GJ=0.7,
            loads=[load],
            rod={"inertia": {"rhoA": 1.0, "i_perp": 1e-4, "i3": 2e-4}},
            effects={"inertia": "full"},
            analysis={"type": "dynamic", "t_end": 0.1, "dt": 0.005, "rho_inf": 0.8},
        )
        summary, rows = history(data)
        assert summary["model"]["principle"] == "mixed"
        runs.append(np.array([[r["work"], r["tip_twist"], r["kinetic"]] for r in rows]))
    assert np.abs(runs[0] - runs[1]).max() < 1e-12
    assert np.abs(runs[0][:, 0] - 0.5 * runs[0][:, 1]).max() < 1e-12  # W = M theta
    assert runs[0][:, 1].max() > 0.5 * 0.5 / 0.7  # it twisted


@pytest.mark.parametrize("integrator", ["energy", "alpha"])
def test_an_unresolved_motion_is_not_an_answer(integrator):
    """A cantilever plucked by a tip force pulse (sin^2 over T1/2): on 2 elements the rod
    folds into the reduced axial rule's spurious mode (its tip 1.4 L off in PyElastica's
    side-by-side, the energy conserved to 1e-14, the run "converged"); every step's state is
    now checked as in statics, and the run stops there and says why. On 3 elements it is
    resolved."""
    pulse = [[0.5 * T1 * k / 64, math.sin(math.pi * k / 64) ** 2] for k in range(65)]

    def plucked(elements: int) -> dict:
        return cantilever(
            elements,
            loads=[{"type": "force", "end": "end", "value": [0, 1.0, 0], "time_factor": pulse}],
            rod={"inertia": {"rhoA": 1.0, "i_perp": 1e-4}},
            effects={"planar": True},
            analysis={"type": "dynamic", "t_end": 3 * T1, "dt": T1 / 40, "integrator": integrator},
        )

    result = run(parse_scene(plucked(2)))
    assert not result.converged
    assert "spurious mode" in result.summary["message"]
    assert "use more elements" in result.summary["message"]
    assert history(plucked(3))[0]["converged"]
