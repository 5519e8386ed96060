"""The energy-momentum step of the canonical kinetic energy (effects.inertia = "full",
integrator = "energy"): the director model of the canonical principle (models.directors)
against momentum and energy conservation, the rigid top, the compound pendulum and the
torsional wave of a suddenly applied end moment."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scenes import run_cli_scene, spaghetti
from test_canonical_inertia import axes, quarter_swing, rigid_top, spinning_rod, turned

from fenics_rods.errors import SceneError
from fenics_rods.models.description import describe_scene
from fenics_rods.references import extensible_elastica
from fenics_rods.references.closed_forms import compound_pendulum_period
from fenics_rods.runner import run
from fenics_rods.scene import parse_scene
from fenics_rods.scene.examples import cantilever


def test_flying_spaghetti_keeps_its_momenta_and_energy():
    """After the loads are off (t >= 5) the linear momentum is the impulse (50, 0, 0) and the
    energy and the angular momentum stay constant, all to 1e-10 relative (measured 3e-14,
    9e-15, 3e-14 at 16 elements, dt = 0.05; generalised-alpha on the mixed model, rho_inf =
    0.8: 7e-6, 6e-4, 7e-4, test_canonical_inertia); the energy balance with the dead moment's
    work holds over the whole run; the rod tumbles."""
    result = run(parse_scene(spaghetti(16, 0.05, 7.0)))
    assert result.converged, result.summary["message"]
    summary = result.summary
    assert summary["model"]["principle"] == "canonical"
    assert "energy-momentum" in summary["model"]["kinetic_energy"]
    after = [r for r in result.history if r["t"] >= 5.0 - 1e-9]
    momentum = np.array([[r[k] for k in ("p_x", "p_y", "p_z")] for r in after])
    spin = np.array([[r[k] for k in ("L_x", "L_y", "L_z")] for r in after])
    energy = np.array([r["kinetic"] + r["potential"] for r in after])
    assert np.abs(momentum - [50.0, 0.0, 0.0]).max() < 1e-10 * 50
    assert np.linalg.norm(spin - spin[0], axis=1).max() < 1e-10 * np.linalg.norm(spin[0])
    assert np.abs(energy - energy[0]).max() < 1e-10 * energy[0]
    assert np.linalg.norm(spin[0]) > 100.0 and energy[0] > 100.0  # it tumbles
    assert summary["energy"]["max_relative_drift"] < 1e-10


def test_spaghetti_converges_with_the_mesh():
    """Invariance: the tip at t = 1 on 8, 16 and 32 elements (dt = 0.025) converges with order
    2 in the elements (the P1 directors; measured differences 3.3e-3 and 8.6e-4)."""
    tips = []
    for elements in (8, 16, 32):
        result = run(parse_scene(spaghetti(elements, 0.025, 1.0)))
        assert result.converged, result.summary["message"]
        row = result.history[-1]
        tips.append(np.array([row["tip_x"], row["tip_y"], row["tip_z"]]))
    d_coarse, d_fine = np.linalg.norm(tips[0] - tips[1]), np.linalg.norm(tips[1] - tips[2])
    print(f"spaghetti tip differences {d_coarse:.2e}, {d_fine:.2e}")
    assert math.log2(d_coarse / d_fine) > 1.7
    assert d_fine < 1e-2


def test_rigid_top_precession_with_the_energy_momentum_step():
    """The torque-free spinning rod of test_canonical_inertia, by the director model's
    energy-momentum step (the default integrator without rho_inf), over one precession
    period: its axis turns about H at the rigid top's rate to 1e-4 (measured 4.2e-5 at
    dt = 0.004, 1.1e-5 at 0.002: order 1.94), and the energy is kept to 1e-10."""
    h, rate = rigid_top()
    t_end = 2 * np.pi / rate
    errors = []
    for dt in (0.004, 0.002):
        data = spinning_rod("mixed", "full", dt, t_end)
        for key in ("integrator", "rho_inf"):
            del data["analysis"][key]
        result = run(parse_scene(data))
        assert result.converged, result.summary["message"]
        assert result.summary["model"]["principle"] == "canonical"
        assert result.summary["energy"]["max_relative_drift"] < 1e-10
        t, d = axes(result.history)
        expected = np.array([turned(h, rate * ti, np.array([1.0, 0.0, 0.0])) for ti in t])
        errors.append(float(np.linalg.norm(d - expected, axis=1).max()))
    print(f"director top: axis errors {errors}")
    assert errors[-1] < 1e-4
    assert math.log2(errors[0] / errors[1]) > 1.7


def test_compound_pendulum_with_the_canonical_energy_momentum_step():
    """The stiff pinned rod with rotary inertia (i_perp = 0.05) swung from the horizontal: the
    quarter period against the rigid compound pendulum's elliptic integral, with order 2 in
    dt (measured 3.7e-5, 9.5e-6, 2.5e-6: orders 1.97, 1.92) and the balance to 1e-10."""
    quarter = compound_pendulum_period(math.pi / 2, 1.0, 1.0, 0.05, 10.0) / 4
    errors = [
        abs(quarter_swing(1e5, dt, "mixed", "full", "energy") - quarter) / quarter
        for dt in (0.005, 0.0025)
    ]
    assert math.log2(errors[0] / errors[1]) > 1.8
    assert errors[-1] < 2e-5


def test_director_statics_against_the_elastica_and_the_linear_beam():
    """The director model's static pre-solve (initial.state = "static" of a dynamic scene):
    the elastica P L^2/EI = 5 (EA L^2/EI = 1e4) against the shooting reference to 1e-5 at 16
    elements (measured 2.8e-6; the four-field model's 1.5e-6), and an anisotropic section
    (EI1 = 1, EI2 = 4 about d1 = e_y, d2 = e_z) under a small oblique tip force against the
    linear cantilever's P L^3/(3 EI) about each axis, to 1e-4."""
    ref = extensible_elastica(5.0, 1e4)
    cases = [
        ({"EA": 1e4, "EI": 1.0, "GJ": 0.7}, [0.0, 5.0, 0.0]),
        ({"EA": 1e6, "EI1": 1.0, "EI2": 4.0, "GJ": 0.7}, [0.0, 1e-4, 1e-4]),
    ]
    tips = []
    for stiffness, force in cases:
        data = cantilever(
            16,
            rod={"stiffness": stiffness, "inertia": {"rhoA": 1.0, "i_perp": 1e-4}},
            effects={"inertia": "full"},
            analysis={"type": "dynamic", "t_end": 1e-4, "dt": 1e-4},
            initial={"state": "static", "load": [{"type": "force", "end": "end", "value": force}]},
            output={"png": False, "xdmf": False},
        )
        result = run(parse_scene(data))
        assert result.converged, result.summary["message"]
        assert result.summary["model"]["principle"] == "canonical"
        row = result.history[0]
        tips.append(np.array([row["tip_x"], row["tip_y"], row["tip_z"]]))
    scale = math.hypot(ref.x_tip - 1, ref.y_tip)
    assert math.hypot(tips[0][0] - ref.x_tip, tips[0][1] - ref.y_tip) / scale < 1e-5
    # force along e_y bends about d2 = e_z (EI2), along e_z about d1 = e_y (EI1)
    linear = np.array([1e-4 / (3 * 4.0), 1e-4 / (3 * 1.0)])
    assert np.abs(tips[1][1:] - linear).max() < 1e-4 * linear.max()


def torsion_wave(elements: int, dt: float, loads: list[dict], t_end: float) -> dict:
    return cantilever(
        elements,
        GJ=0.7,
        loads=loads,
        rod={"inertia": {"rhoA": 1.0, "i_perp": 1e-3, "i3": 2e-3}},
        effects={"inertia": "full"},
        analysis={"type": "dynamic", "t_end": t_end, "dt": dt},
        output={"png": False, "xdmf": False},
    )


def test_dead_moment_work_balances_the_energy():
    """A clamped rod released from its reference under a suddenly applied dead end moment
    about its axis and a dead tip force (16 elements, dt = 0.01): the energy balance with the
    moment's work, summed over the steps as the step does it, holds to 1e-8 of the largest
    energy (measured 5e-15); and so does a moment across the axis, about an oblique axis of
    the section, that swings the isotropic rod in the plane normal to it without a twist
    (measured 1e-14 rad)."""
    for loads in (
        [
            {"type": "moment", "end": "end", "value": [0.5, 0.0, 0.0]},
            {"type": "force", "end": "end", "value": [0.0, 0.3, 0.2]},
        ],
        [{"type": "moment", "end": "end", "value": [0.0, 2.0, 1.0]}],
    ):
        result = run(parse_scene(torsion_wave(16, 0.01, loads, 1.0)))
        assert result.converged, result.summary["message"]
        rows = result.history
        total = np.array([r["total"] for r in rows])
        largest = max(max(abs(r["kinetic"]), abs(r["potential"]), abs(r["work"])) for r in rows)
        assert np.abs(total - total[0]).max() < 1e-8 * largest
        assert max(abs(r["work"]) for r in rows) > 0.1  # the moment did work
    assert max(abs(r["tip_twist"]) for r in rows) < 1e-8


def test_suddenly_applied_end_moment_drives_the_torsional_wave():
    """The end twist of a clamped shaft under a suddenly applied end moment M about its axis,
    against the modal series (M L/GJ)[1 - sum 8/((2n - 1)^2 pi^2) cos(omega_n t)], omega_n =
    (2n - 1) pi/(2L) sqrt(GJ/rho I3): its mean over [0, 0.2] to 2e-3 at 32 elements and
    converging with order 2 (measured 4.3e-3, 1.1e-3 at 16, 32 elements, dt = h/400 ... the
    kinks of the triangle wave keep the largest error at 3e-2, 1.8e-2)."""
    GJ, i3, M = 0.7, 2e-3, 0.5
    c = math.sqrt(GJ / i3)
    n = np.arange(1, 4001)
    omega = (2 * n - 1) * np.pi * c / 2

    def exact(t: np.ndarray) -> np.ndarray:
        series = np.cos(np.outer(t, omega)) * 8 / ((2 * n - 1) ** 2 * np.pi**2)
        return M / GJ * (1 - series.sum(axis=1))

    errors = []
    for elements, dt in ((16, 0.0025), (32, 0.00125)):
        loads = [{"type": "moment", "end": "end", "value": [M, 0.0, 0.0]}]
        result = run(parse_scene(torsion_wave(elements, dt, loads, 0.2)))
        assert result.converged, result.summary["message"]
        t = np.array([r["t"] for r in result.history])
        twist = np.array([r["tip_twist"] for r in result.history])
        mean = np.trapezoid(exact(t), t)
        errors.append(abs(np.trapezoid(twist, t) - mean) / mean)
    print(f"torsional wave: mean twist errors {errors}")
    assert errors[-1] < 2e-3
    assert math.log2(errors[0] / errors[1]) > 1.7


def test_the_director_model_is_chosen_reported_and_bounded():
    """Without an integrator (and rho_inf) a "full" scene takes the energy-momentum step on
    the director model, and check reports it; what the model does not take is refused with
    the key (exit 2 in the CLI); rho_inf given keeps generalised-alpha on the mixed model."""
    data = spaghetti(8, 0.05, 0.1)
    scene = parse_scene(data)
    assert (scene.principle, scene.analysis.integrator) == ("mixed", "energy")
    described = describe_scene(scene)
    assert described["principle"] == "canonical"
    assert "energy-momentum" in described["kinetic_energy"]
    alpha = spaghetti(8, 0.05, 0.1)
    alpha["analysis"]["rho_inf"] = 0.8
    assert parse_scene(alpha).analysis.integrator == "alpha"
    refusals = [
        ("rod.inertia.i3", lambda d: d["rod"]["inertia"].update({"i3": 25.0})),
        (
            "load[1].type",
            lambda d: d["load"].__setitem__(1, {"type": "torque", "end": "start", "value": 1.0}),
        ),
        ("load[1].follower", lambda d: d["load"][1].update({"follower": True})),
        ("effects.damping", lambda d: d["effects"].update({"damping": {"mass": 0.1}})),
        ("initial.mode", lambda d: d.update({"initial": {"mode": 1, "amplitude": 0.1}})),
        ("bc[0].direction", lambda d: d.update({"bc": [_turned_clamp()]})),
    ]
    for key, change in refusals:
        bad = spaghetti(8, 0.05, 0.1)
        bad["analysis"]["integrator"] = "energy"
        change(bad)
        with pytest.raises(SceneError) as err:
            parse_scene(bad)
        assert err.value.key == key, err.value


def _turned_clamp() -> dict:
    return {"end": "start", "type": "clamped", "direction": [0.0, 1.0, 0.0]}


def test_director_run_from_the_cli(tmp_path):
    """The command line: a spinning free rod with the canonical kinetic energy runs on the
    director model, summary.json names it (and validates against its schema), and the files
    hold the section axes and the momenta."""
    _, summary = run_cli_scene(
        "[rod]\nlength = 1.0\nelements = 4\n[rod.stiffness]\nEA = 1e4\nEI = 1.0\nGJ = 0.8\n"
        "[rod.inertia]\nrhoA = 1.0\ni_perp = 0.01\n"
        '[effects]\ninertia = "full"\n'
        '[analysis]\ntype = "dynamic"\nt_end = 0.2\ndt = 0.02\n'
        "[initial]\nangular_velocity = [3.0, 1.0, 0.0]\ncenter = [0.5, 0.0, 0.0]\n",
        tmp_path,
    )
    out = tmp_path / "out"
    assert summary["converged"] and summary["model"]["principle"] == "canonical"
    assert summary["model"]["dofs"] == 5 * 17
    assert summary["energy"]["max_relative_drift"] < 1e-10
    assert summary["momentum"]["angular_drift"] < 1e-10
    header = (out / "history.csv").read_text().splitlines()[0]
    assert "L_x" in header
    xdmf = (out / "rod.xdmf").read_text()
    assert 'Name="e1"' in xdmf and 'Name="e2"' in xdmf


def test_angular_momentum_is_exact_with_directors_only():
    """A free rod struck by two end-force pulses (16 elements, strongly bent): after them the
    director model keeps L to 1e-10 (measured 8e-14); the four-field energy step keeps E and P
    exactly but L only to second order in dt (measured 2.5e-6 at dt = 0.01): its bending
    invariant's increment (X_0 + X_1).DX(u_m) is exact but not rotation-equivariant."""
    hat = [[0.0, 0.0], [0.5, 1.0], [1.0, 0.0]]
    drifts = {}
    for inertia in ("translational", "full"):
        data = {
            "rod": {
                "length": 1.0,
                "elements": 16,
                "stiffness": {"EA": 1e3, "EI": 1.0, "GJ": 0.8},
                "inertia": {"rhoA": 1.0, "i_perp": 1e-3},
            },
            "bc": [],
            "load": [
                {"type": "force", "end": "start", "value": [0.0, 20.0, 10.0], "time_factor": hat},
                {"type": "force", "end": "end", "value": [0.0, -20.0, 5.0], "time_factor": hat},
            ],
            "effects": {"inertia": inertia, "planar": False},
            "analysis": {"type": "dynamic", "t_end": 2.0, "dt": 0.01},
            "output": {"png": False, "xdmf": False},
        }
        result = run(parse_scene(data))
        assert result.converged, result.summary["message"]
        after = [r for r in result.history if r["t"] >= 1.0 - 1e-9]
        spin = np.array([[r[k] for k in ("L_x", "L_y", "L_z")] for r in after])
        energy = np.array([r["kinetic"] + r["potential"] for r in after])
        assert np.abs(energy - energy[0]).max() < 1e-10 * energy[0]
        drifts[inertia] = np.linalg.norm(spin - spin[0], axis=1).max() / np.linalg.norm(spin[0])
    print(f"angular momentum drifts: {drifts}")
    assert drifts["full"] < 1e-10
    assert drifts["translational"] > 1e-7
