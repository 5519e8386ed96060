"""Linear buckling of the reference state (analysis.type = "buckling") against the closed
forms of the Euler columns.

The reference: a straight extensible rod, W = EA eps^2/2 + EI |d'|^2/2 (both per reference
length), compressed by P = lambda P_hat. Along the straight path the stretch is
1 - lambda P_hat/EA, and the second variation in a transverse w is
int EI w''^2/stretch^2 - lambda P_hat w'^2/stretch dS. Linear buckling keeps its first order in
lambda, EI (1 + 2 lambda P_hat/EA) w'''' + lambda P_hat w'' = 0, so with w ~ sin-like modes of
wavenumber k (set by the supports) the critical load is

    P_lin = EI k^2 / (1 - 2 EI k^2 / EA),

Euler's EI k^2 for an inextensible rod (and within (EI k^2/EA)^2 of the exact extensible
critical load P (1 - P/EA) = EI k^2 less the first-order term EI k^2/EA).
"""

from __future__ import annotations

import math

import pytest
from scenes import cantilever, cli, solve, strip_stiffness

#: the supports' wavenumbers k L of the first buckling mode (clamped-pinned: tan x = x)
COLUMNS = {
    "clamped-free": ({"type": "clamped"}, {"type": "free"}, math.pi / 2),
    "pinned-pinned": ({"type": "pinned"}, {"type": "pinned", "slide": True}, math.pi),
    "clamped-clamped": ({"type": "clamped"}, {"type": "clamped", "slide": True}, 2 * math.pi),
    "clamped-pinned": ({"type": "clamped"}, {"type": "pinned", "slide": True}, 4.493409457909064),
}
EA = 1e4


def linear_critical_load(k: float, ei: float = 1.0, ea: float = EA) -> float:
    """P_lin = EI k^2 / (1 - 2 EI k^2/EA) (module docstring)."""
    return ei * k**2 / (1 - 2 * ei * k**2 / ea)


def column(name: str, elements: int = 64, **analysis: object) -> dict:
    start, end, _ = COLUMNS[name]
    data = cantilever(
        elements,
        EA=EA,
        loads=[{"type": "force", "end": "end", "value": [-1.0, 0.0, 0.0]}],
        analysis={"type": "buckling", "modes": 3} | analysis,
    )
    data["bc"] = [{"end": "start"} | start, {"end": "end"} | end]
    return data


#: the element count at which the cubic Hermite's h^4 error in the first critical load is
#: below 1e-8: it scales with (k h)^4, so the higher wavenumbers need finer meshes (measured
#: at 64 elements: 1.9e-9, 1.6e-8, 7.0e-8, 2.5e-7 in the order of COLUMNS)
ELEMENTS_FOR_1E8 = {
    "clamped-free": 64,
    "pinned-pinned": 128,
    "clamped-pinned": 128,
    "clamped-clamped": 256,
}


@pytest.mark.parametrize("name", list(COLUMNS))
def test_euler_columns(name: str) -> None:
    """The first critical load to 1e-8 and what round-off can add to it (its bound, below the
    note's 1e-6: at 256 elements round-off moved lambda_1 of the clamped-clamped column by
    1.4e-8 with one difference step and 2e-9 with another, so 1e-8 alone would hold on one
    machine's round-off only), a double one (two bending planes)."""
    result = solve(column(name, ELEMENTS_FOR_1E8[name]))
    table = result.summary["buckling"]
    factors, bound = table["load_factors"], table["round_off"][0]
    exact = linear_critical_load(COLUMNS[name][2])
    print(f"{name}: lambda_1 = {factors[0]:.12g}, closed form {exact:.12g}, bound {bound:.2e}")
    assert bound < 1e-6 and "round-off" not in table["note"]
    assert abs(factors[0] / exact - 1) <= 1e-8 + bound
    assert factors[1] == pytest.approx(factors[0], rel=1e-10 + bound)
    assert "stability" not in result.summary  # the critical loads are the answer


def test_critical_loads_the_round_off_cannot_resolve_are_refused() -> None:
    """The clamped-clamped column at 1024 elements: the round-off bound covers the error (the
    discretisation's is ~1e-12 there) and a note says so; at 16384 elements round-off can
    change lambda_1 by more than itself, and the run is refused, naming rod.elements."""
    exact = linear_critical_load(COLUMNS["clamped-clamped"][2])
    table = solve(column("clamped-clamped", 1024)).summary["buckling"]
    error, bound = abs(table["load_factors"][0] / exact - 1), table["round_off"][0]
    print(f"1024 elements: error {error:.2e}, bound {bound:.2e}")
    assert 1e-6 < bound < 1e-3 and error <= bound
    assert "round-off" in table["note"]
    from fenics_rods.runner import run
    from fenics_rods.scene import parse_scene

    refused = run(parse_scene(column("clamped-clamped", 16384)))
    assert not refused.converged and "buckling" not in refused.summary
    assert "rod.elements" in refused.summary["message"]


def test_critical_load_converges_at_fourth_order() -> None:
    """Clamped-clamped, 32 / 64 / 128 elements: the error falls like h^4."""
    exact = linear_critical_load(COLUMNS["clamped-clamped"][2])
    errors = [
        solve(column("clamped-clamped", n)).summary["buckling"]["load_factors"][0] / exact - 1
        for n in (32, 64, 128)
    ]
    orders = [math.log2(a / b) for a, b in zip(errors, errors[1:], strict=False)]
    print(f"clamped-clamped errors {errors}, orders {orders}")
    assert all(e > 0 for e in errors)  # a conforming discretisation is too stiff
    assert all(3.8 < q < 4.4 for q in orders)


def test_second_family_and_euler_limit() -> None:
    """Clamped-free: the third critical load is that of k L = 3 pi/2 (to 1e-6), and the first
    approaches Euler's pi^2 EI/(4 L^2) as EA L^2/EI grows (first order in EI k^2/EA)."""
    result = solve(column("clamped-free"))
    third = result.summary["buckling"]["load_factors"][2]
    assert third == pytest.approx(linear_critical_load(1.5 * math.pi), rel=1e-6)
    stiff = column("clamped-free")
    stiff["rod"]["stiffness"]["EA"] = 1e7
    first = solve(stiff).summary["buckling"]["load_factors"][0]
    euler = math.pi**2 / 4
    assert first == pytest.approx(linear_critical_load(math.pi / 2, ea=1e7), rel=1e-8)
    assert abs(first / euler - 1) < 1e-6


def test_mixed_principle_gives_the_same_critical_loads() -> None:
    """A transversely isotropic column solved with the joint (mixed) principle: the four-field
    critical loads to 1e-8. (Linear buckling keeps the first order in lambda of the tangent in
    each principle's own unknowns, so the two differ by a term of order (lambda P/EA)^2:
    measured 1.4e-4 at EA L^2/EI = 1e4, 1.4e-8 at 1e6, 1.4e-10 at 1e7, here.)"""
    data = column("clamped-pinned", 32)
    data["rod"]["stiffness"] |= {"GJ": 0.7, "EA": 1e7}
    four = solve(data).summary["buckling"]["load_factors"]
    data["analysis"]["principle"] = "mixed"
    mixed = solve(data)
    assert mixed.summary["model"]["principle"] == "mixed"
    factors = mixed.summary["buckling"]["load_factors"]
    assert factors[:2] == pytest.approx(four[:2], rel=1e-8)


def test_buckling_files_and_refusals(tmp_path) -> None:
    """The CLI writes summary.json, buckling.csv, buckling.xdmf and a picture of the first
    mode; a prescribed end rotation is refused (exit 2, the key named, nothing written)."""
    scene = tmp_path / "column.toml"
    scene.write_text(
        "[rod]\nlength = 1.0\nelements = 16\n[rod.stiffness]\nEA = 1e4\nEI = 1.0\n"
        '[[bc]]\nend = "start"\ntype = "clamped"\n'
        '[[load]]\ntype = "force"\nend = "end"\nvalue = [-1.0, 0.0, 0.0]\n'
        '[analysis]\ntype = "buckling"\nmodes = 2\n'
    )
    out = tmp_path / "out"
    proc = cli("run", str(scene), "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    for name in ("summary.json", "buckling.csv", "buckling.xdmf", "rod.png"):
        assert (out / name).exists(), name
    rows = (out / "buckling.csv").read_text().splitlines()
    assert rows[0] == "mode,load_factor" and len(rows) == 3
    twisted = tmp_path / "twisted.toml"
    twisted.write_text(
        scene.read_text().replace("EI = 1.0\n", "EI = 1.0\nGJ = 0.7\n")
        + '[[bc]]\nend = "end"\ntype = "clamped"\nslide = true\nrotation = [1.0, 0.0, 0.0]\n'
    )
    proc = cli("run", str(twisted), "--out", str(tmp_path / "never"))
    assert proc.returncode == 2
    assert "bc[1].rotation" in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "never").exists()


def test_prebuckling_rotation_is_refused_not_answered() -> None:
    """A strip under a tip force in its stiff plane bends before it buckles: the tangent's
    derivative along that path holds the sections' rotation, whose spurious critical loads
    (0.34 at EI_strong/EI_weak = 10, against the true 4.6) must never be reported; the run
    says not converged and names the path's critical points instead."""
    data = cantilever(16, loads=[{"type": "force", "end": "end", "value": [0.0, -1.0, 0.0]}])
    data["rod"]["stiffness"] = strip_stiffness(10.0)
    data["analysis"] = {"type": "buckling"}
    from fenics_rods.runner import run
    from fenics_rods.scene import parse_scene

    result = run(parse_scene(data))
    assert not result.converged
    assert "buckling" not in result.summary
    assert "critical_points" in result.summary["message"]


def test_cell_orientation_does_not_change_the_critical_loads() -> None:
    """Cells of alternating orientation give the forward mesh's load factors to 1e-10."""
    from fenics_rods.runner import run
    from fenics_rods.scene import parse_scene

    factors = [
        run(parse_scene(column("clamped-pinned", 32)), orientation=o).summary["buckling"]
        for o in ("forward", "alternate")
    ]
    assert factors[1]["load_factors"] == pytest.approx(factors[0]["load_factors"], rel=1e-10)
