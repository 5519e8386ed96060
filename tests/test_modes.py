"""Vibration modes (SLEPc) of the four-field kinetic energies against beam theory."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scenes import cantilever, cli, run_cli_scene

from fenics_rods.references.beams import (
    axial_clamped_free,
    euler_bernoulli_clamped_free_beta,
    pinned_pinned_beam_column,
    rayleigh_clamped_free,
    torsional_clamped_free,
)
from fenics_rods.runner import run
from fenics_rods.scene import parse_scene


def modes(data: dict, out_dir=None) -> dict:
    result = run(parse_scene(data), out_dir=out_dir)
    assert result.converged
    return result.summary


def distinct(values: list[float], kinds: list[str], kind: str, n: int) -> np.ndarray:
    """The first n distinct frequencies of a kind (bending modes come in pairs)."""
    out: list[float] = []
    for w, k in zip(values, kinds, strict=True):
        if k == kind and (not out or abs(w - out[-1]) > 1e-6 * w):
            out.append(w)
    assert len(out) >= n, (values, kinds)
    return np.array(out[:n])


@pytest.mark.parametrize("slenderness", [20.0, 100.0, math.inf])
def test_rayleigh_and_euler_bernoulli_clamped_free(slenderness):
    """omega L^2 sqrt(rho A/EI) of the first four bending modes to 1e-6 at 64 elements."""
    inertia = "translational" if math.isinf(slenderness) else "rotary"
    i_perp = 1e-4 if math.isinf(slenderness) else slenderness**-2  # r_g^2 (unused if transl.)
    data = cantilever(
        64,
        rod={"inertia": {"rhoA": 1.0, "i_perp": i_perp}},
        analysis={"type": "modal", "modes": 10},
        effects={"inertia": inertia},
    )
    summary = modes(data)
    m = summary["modes"]
    omega = distinct(m["omega"], m["kind"], "bending", 4)
    ref = rayleigh_clamped_free(slenderness, 4)
    rel = np.abs(omega - ref) / ref
    print(f"L/r_g = {slenderness}: {omega} vs {ref}, relative errors {rel}")
    assert np.all(rel < 1e-6)
    assert summary["model"]["inertia"] == inertia
    assert m["about"] == "reference state"


def test_axial_frequencies():
    EA, rho_a = 300.0, 2.0
    data = cantilever(
        64,
        EA=EA,
        rod={"inertia": {"rhoA": rho_a}},
        analysis={"type": "modal", "modes": 16},
    )
    m = modes(data)["modes"]
    omega = distinct(m["omega"], m["kind"], "axial", 2)
    ref = axial_clamped_free(2, 1.0, EA, rho_a)
    assert np.allclose(omega, ref, rtol=1e-6)


def test_torsional_frequencies_need_the_spin_inertia():
    GJ, i_par = 0.6, 0.01
    data = cantilever(
        64,
        GJ=GJ,
        rod={"inertia": {"rhoA": 1.0, "i_perp": 1e-4, "i_par": i_par}},
        analysis={"type": "modal", "modes": 12},
        effects={"torsion": True, "inertia": "rotary+spin"},
    )
    m = modes(data)["modes"]
    omega = distinct(m["omega"], m["kind"], "torsional", 2)
    assert np.allclose(omega, torsional_clamped_free(2, 1.0, GJ, i_par), rtol=1e-6)
    # without the spin term the twist has no inertia: no torsional modes at all
    data["effects"]["inertia"] = "rotary"
    assert "torsional" not in modes(data)["modes"]["kind"]


def test_prestressed_modes_of_a_compressed_column():
    """Pinned-pinned, end pushed in by delta: P = EA delta/L, omega_1^2 ~ (1 - P/P_cr)."""
    EA, EI = 1e6, 1.0
    p_cr = math.pi**2 * EI
    P = 0.6 * p_cr
    delta = P / EA
    data = cantilever(
        64,
        EA=EA,
        rod={"inertia": {"rhoA": 1.0}},
        analysis={"type": "modal", "modes": 4},
    )
    data["bc"] = [
        {"end": "start", "type": "pinned"},
        {"end": "end", "type": "pinned", "position": [1.0 - delta, 0.0, 0.0]},
    ]
    m = modes(data)["modes"]
    assert m["about"] == "static state"
    omega = distinct(m["omega"], m["kind"], "bending", 2)
    ref = pinned_pinned_beam_column(2, 1.0, EI, 1.0, P)
    # the beam-column formula neglects the axial strain P/EA ~ 6e-6 of the pre-stressed state
    assert np.allclose(omega, ref, rtol=5e-5)


def test_modal_run_from_the_cli(tmp_path):
    _, summary = run_cli_scene(
        "[rod]\nlength = 1.0\nelements = 32\n[rod.stiffness]\nEA = 1e4\nEI = 1.0\n"
        "[rod.inertia]\nrhoA = 1.0\ni_perp = 0.0025\n"
        '[[bc]]\nend = "start"\ntype = "clamped"\n'
        '[analysis]\ntype = "modal"\nmodes = 4\n',
        tmp_path,
    )
    out = tmp_path / "out"
    assert summary["modes"]["kind"][:2] == ["bending", "bending"]
    assert len(summary["modes"]["frequency_hz"]) == 4
    for name in ("modes.csv", "modes.xdmf", "modes.h5", "rod.png"):
        assert (out / name).is_file(), name
    assert 'Name="mode_displacement"' in (out / "modes.xdmf").read_text()
    assert Path(out / "modes.csv").read_text().count("\n") == 5


#: options SLEPc cannot converge with on any machine: one Krylov-Schur pass over a subspace
#: of dimension 7 for 6 modes leaves Ritz residuals of at least ~1e-30 of the eigenvalues (the
#: polynomial error of a 7-dimensional Krylov space from a random start), far above a
#: relative tolerance of 1e-300 (measured: with eps_max_it = 1 and eps_tol = 1e-14 one machine
#: converged all 6 modes; with 1e-300 but the default subspace of 21 and two passes, 4 of the
#: 6 residual estimates underflowed and converged here)
UNREACHABLE = {"eps_max_it": 1, "eps_ncv": 7, "eps_tol": 1e-300}


def test_unreachable_modal_tolerance_does_not_converge():
    """The premise of the next test, checked on its own: these options fail in SLEPc."""
    from fenics_rods.errors import ConvergenceError
    from fenics_rods.runner import build_model, section_inertia
    from fenics_rods.solvers.modal import solve_modes

    scene = parse_scene(
        cantilever(16, rod={"inertia": {"rhoA": 1.0}}, analysis={"type": "modal", "modes": 6})
    )
    model = build_model(scene)
    mass = model.mass_form(section_inertia(scene, model.rod.mesh))
    with pytest.raises(ConvergenceError, match="SLEPc converged [0-5] of 6"):
        solve_modes(model.jacobian_forms, mass, model.bcs, model.space, 6, UNREACHABLE)


def test_unconverged_modes_are_reported_not_raised(tmp_path):
    """SLEPc cannot converge: converged false with the reason, files still written."""
    data = cantilever(
        16,
        rod={"inertia": {"rhoA": 1.0}},
        analysis={"type": "modal", "modes": 6},
        solver=UNREACHABLE,
    )
    result = run(parse_scene(data), out_dir=tmp_path / "out")
    assert not result.converged
    assert result.summary["converged"] is False
    assert "SLEPc converged" in result.summary["message"]
    assert (tmp_path / "out" / "summary.json").is_file()


def test_free_free_beam():
    """No supports, no loads: five rigid-body modes (3D, no twist field), then the free-free
    Euler-Bernoulli pairs beta_n L = 4.7300407, 7.8532046 (cosh x cos x = 1), found by
    shift-and-invert about a negative target (K is singular)."""
    data = cantilever(64, rod={"inertia": {"rhoA": 1.0}}, analysis={"type": "modal", "modes": 9})
    data["bc"] = []
    result = run(parse_scene(data))
    assert result.converged
    assert result.summary["newton_iterations"] == 0 and not result.static.steps
    modes = result.summary["modes"]
    assert modes["kind"][:5] == ["rigid"] * 5
    beta = np.array([4.730040744862704, 7.853204624095838])
    exact = np.repeat(beta**2 * math.sqrt(1.0 / 1.0), 2)
    assert np.all(np.cosh(beta) * np.cos(beta) == pytest.approx(1.0, abs=1e-9))
    errors = np.abs(np.array(modes["omega"][5:9]) / exact - 1)
    print(f"free-free beam, 64 el.: {errors.max():.1e}")
    assert errors.max() < 1e-6


def test_free_free_beam_from_the_cli_needs_no_static_solve(tmp_path):
    """The same scene from the CLI, verbose: no load step is logged (the unsupported rod's
    singular stiffness is never factorised), five rigid modes, then beta_1 L = 4.7300407."""
    scene = tmp_path / "free.toml"
    scene.write_text(
        "[rod]\nlength = 1.0\nelements = 64\n[rod.stiffness]\nEA = 1e4\nEI = 1.0\n"
        '[rod.inertia]\nrhoA = 1.0\n[analysis]\ntype = "modal"\nmodes = 7\n'
    )
    out = tmp_path / "out"
    proc = cli("run", str(scene), "--out", str(out), "-v")
    assert proc.returncode == 0, proc.stderr
    assert "load factor" not in proc.stderr
    assert "modes are about the reference state" in proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["newton_iterations"] == 0 and summary["load_steps"] == []
    modes = summary["modes"]
    assert modes["kind"][:5] == ["rigid"] * 5 and modes["kind"][5] == "bending"
    beta = math.sqrt(modes["omega"][5])  # omega = (beta L)^2 sqrt(EI/(rho A L^4))
    assert beta == pytest.approx(4.730040744862704, rel=1e-6)


def test_free_straight_rod_with_a_twist_field_is_refused():
    """Its spin about the axis is a rigid motion without mass (translational inertia): the
    pencil would be singular, so the scene still needs a support."""
    from fenics_rods.errors import SceneError

    data = cantilever(8, GJ=0.7, rod={"inertia": {"rhoA": 1.0}}, analysis={"type": "modal"})
    data["bc"] = []
    data["effects"] = {"torsion": True}
    with pytest.raises(SceneError, match="no end is supported"):
        parse_scene(data)


def test_modes_the_round_off_cannot_resolve_are_refused():
    """The round-off of the fourth-order stiffness grows like N^4 (its bound,
    solvers.modal.round_off_bounds, reported in modes.round_off): at 1024 elements the bound
    covers the error of omega_1^2 against Euler-Bernoulli (whose discretisation error is
    ~1e-13 there), and a note says so; at 16384 the computed omega_1 was 0 and the run said
    converged: now it is refused, naming rod.elements; at 64 elements no note."""
    exact = euler_bernoulli_clamped_free_beta(1)[0] ** 4  # omega_1^2, EI = rho A = L = 1

    def modal(n: int) -> dict:
        data = cantilever(n, rod={"inertia": {"rhoA": 1.0}}, analysis={"type": "modal", "modes": 2})
        return run(parse_scene(data)).summary

    coarse, fine, finest = modal(64), modal(1024), modal(16384)
    assert coarse["converged"] and "note" not in coarse["modes"]
    assert max(coarse["modes"]["round_off"]) < 1e-6
    assert fine["converged"] and "bounds omega^2's error" in fine["modes"]["note"]
    error = abs(fine["modes"]["omega_squared"][0] - exact) / exact
    assert error <= fine["modes"]["round_off"][0], (error, fine["modes"]["round_off"])
    assert not finest["converged"]
    assert "not resolved in double precision" in finest["message"]
    assert "rod.elements" in finest["message"]
