"""Stress resultants for output (`[output] resultants = true`): the contact force n by the balance
of forces from the consistent support reaction, the constitutive moment m, and the
multipliers mu, eta of the joint principle, against closed forms."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scenes import cantilever, solve, vertex_fields

from fenics_rods.cli import main as cli_main


def propped_cantilever(elements: int, principle: str, q: float = -1e-4) -> dict:
    data = cantilever(
        elements,
        EA=1e6,
        EI=1.0,
        GJ=0.7,
        loads=[{"type": "distributed_force", "value": [0.0, q, 0.0]}],
    )
    data["bc"].append({"end": "end", "type": "pinned"})
    data["output"] = {"resultants": True}
    data["analysis"] = {"principle": principle}
    data["effects"] = {"planar": False}
    return data


@pytest.mark.parametrize("principle", ["four-field", "mixed"])
def test_propped_cantilever_shear_and_moment(principle: str) -> None:
    """Clamped at 0, pinned at L, uniform load q (statically indeterminate, small load):
    n_y = q (5L/8 - S), m_z = EI w'' = q (L^2/8 - 5LS/8 + S^2/2) (linear beam theory)."""
    q = -1e-4
    errors = []
    for n in (16, 32):
        result = solve(propped_cantilever(n, principle, q))
        f = vertex_fields(result)
        s = f["S"]
        shear = np.abs(f["contact_force"][:, 1] - q * (5 / 8 - s)).max() / abs(q)
        moment = np.abs(f["moment"][:, 2] - q * (1 / 8 - 5 * s / 8 + s**2 / 2)).max() / abs(q)
        errors.append(moment)
        print(f"{principle}, {n} el.: shear error {shear:.1e}, moment error {moment:.1e} (x|q|)")
        # geometric nonlinearity at this load is ~ (w/L)^2 ~ 1e-10
        assert shear < 1e-7
    assert errors[1] < 3e-4
    assert errors[0] / errors[1] > 3.0  # the vertex moment converges at second order
    ends = result.summary["resultants"]
    assert ends["start"]["contact_force"][1] == pytest.approx(5 / 8 * q, rel=1e-6)
    assert ends["end"]["contact_force"][1] == pytest.approx(-3 / 8 * q, rel=1e-6)
    assert ends["start"]["moment"][2] == pytest.approx(q / 8, rel=1e-3)


def test_elastica_contact_force_and_moment_balance() -> None:
    """Large deflection under a tip force P: n = P along the whole rod (reaction and balance),
    and the constitutive moment equals the moment of P about each section, (r(L) - r) x P."""
    force = np.array([0.0, 3.0, 0.0])
    data = cantilever(32, loads=[{"type": "force", "end": "end", "value": force.tolist()}])
    data["output"] = {"resultants": True}
    result = solve(data)
    f = vertex_fields(result)
    nodes = result.model.nodal_arrays()
    order = np.argsort(nodes["S"])
    r = nodes["r"][order]
    assert np.abs(f["contact_force"] - force).max() < 1e-8 * np.linalg.norm(force)
    lever = np.cross(r[-1] - r, force)
    err = np.abs(f["moment"] - lever).max() / np.abs(lever).max()
    print(f"elastica P L^2/EI = 3, 32 el.: max |m - (r(L) - r) x P| = {err:.1e} of max |m|")
    assert err < 2e-3


def test_gravity_cantilever_carries_the_weight_beyond_each_section() -> None:
    """n(S) = rhoA g (L - S) (the weight of the part beyond S), in 3D."""
    g = np.array([0.0, 0.0, -2.0])
    data = cantilever(24, loads=[{"type": "gravity", "value": g.tolist()}])
    data["rod"]["inertia"] = {"rhoA": 0.5}
    data["effects"] = {"planar": False}
    data["output"] = {"resultants": True}
    f = vertex_fields(solve(data))
    expected = 0.5 * g[None, :] * (1.0 - f["S"])[:, None]
    assert np.abs(f["contact_force"] - expected).max() < 1e-9


def test_helix_multipliers_are_smooth_and_match_the_closed_form() -> None:
    """Dead end moment M on an isotropic rod (the helix about M): m = M, so mu = M.d and
    |eta| = |mu| |d'| = |M.d| |M x d| / EI along the rod, with no node-to-node oscillation."""
    moment = np.array([2.0, 1.0, 4.0])
    errs = []
    for n in (16, 32):
        data = cantilever(n, GJ=0.7, loads=[{"type": "moment", "end": "end", "value": [2, 1, 4]}])
        data["analysis"] = {"load_steps": 10}
        data["output"] = {"resultants": True}
        result = solve(data)
        assert result.summary["model"]["principle"] == "mixed"
        f = vertex_fields(result)
        d = result.model.nodal_arrays()["d"][np.argsort(result.model.nodal_arrays()["S"])]
        mu_exact = d @ moment
        eta_exact = np.abs(mu_exact) * np.linalg.norm(np.cross(moment, d), axis=1)
        eta = np.linalg.norm(f["eta"], axis=1)
        errs.append(np.abs(eta - eta_exact).max() / eta_exact.max())
        assert np.abs(f["mu"] - mu_exact).max() < 1e-3 * np.linalg.norm(moment)
        # on the helix mu and |eta| are constant: no oscillation from vertex to vertex
        assert np.ptp(eta) < 1e-3 * eta.mean()
        assert np.abs(f["contact_force"]).max() < 1e-8
    print(f"helix: |eta| errors {errs[0]:.1e}, {errs[1]:.1e} (16, 32 el.)")
    assert errs[1] < errs[0] and errs[1] < 1e-3


def test_decoupled_path_writes_the_recovered_frame(tmp_path) -> None:
    """A four-field scene with twist writes e1, e2 (recovered) beside n and m; the tip's e1
    equals the mixed principle's e1 of the same scene."""
    loads = [
        {"type": "force", "end": "end", "value": [0.0, 1.0, 1.5]},
        {"type": "torque", "end": "end", "value": 0.8},
    ]
    data = cantilever(32, GJ=0.7, loads=loads)
    data["output"] = {"resultants": True}
    four = vertex_fields(solve(data))
    data["analysis"] = {"principle": "mixed"}
    mixed = solve(data)
    assert mixed.summary["model"]["principle"] == "mixed"
    e1_mixed = np.array(mixed.summary["tip"]["e1"])
    assert np.abs(four["e1"][-1] - e1_mixed).max() < 1e-6
    assert np.abs(np.cross(four["e1"], four["e2"])).max() > 0.99
    # the multipliers of the decoupled path equal those of the full mixed solve
    full = vertex_fields(mixed)
    scale = np.abs(full["eta"]).max()
    print(
        f"decoupled vs mixed: mu {np.abs(four['mu'] - full['mu']).max():.1e}, "
        f"eta {np.abs(four['eta'] - full['eta']).max() / scale:.1e} of max |eta|"
    )
    assert np.abs(four["mu"] - 0.8).max() < 1e-10  # the end torque, carried unchanged
    assert np.abs(full["mu"] - 0.8).max() < 1e-5  # the mixed frame's tau at the vertices
    assert np.abs(four["eta"] - full["eta"]).max() < 1e-5 * scale


def test_resultants_in_summary_and_refused_for_dynamics(tmp_path) -> None:
    scene = tmp_path / "scene.toml"
    scene.write_text(
        """
[rod]
length = 1.0
elements = 8
stiffness = { EA = 1e4, EI = 1.0 }
inertia = { rhoA = 1.0 }
[[bc]]
end = "start"
type = "clamped"
[[load]]
type = "force"
end = "end"
value = [0.0, 0.5, 0.0]
[output]
resultants = true
png = false
"""
    )
    out = tmp_path / "out"
    assert cli_main(["run", str(scene), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["resultants"]["start"]["contact_force"] == pytest.approx([0, 0.5, 0], abs=1e-9)
    assert "contact_force" in (out / "rod.xdmf").read_text()
    text = scene.read_text().replace(
        "[output]", '[analysis]\ntype = "dynamic"\nt_end = 0.1\ndt = 0.01\n[output]'
    )
    scene.write_text(text)
    assert cli_main(["run", str(scene), "--out", str(tmp_path / "dyn")]) == 2
    assert not (tmp_path / "dyn").exists()
