"""Which variational principle a scene is solved with, and why (no DOLFINx).

The joint principle of Section 6 decouples for transversely isotropic rods: (r, psi) solve
alone, which is the four-field problem of Section 5. So ``principle = "auto"`` takes the
four-field path when the section bends alike about both axes, the reference is straight and
untwisted, and the torsional loads are psi-conjugate (``torque``) or dead moments normal to
the plane the scene stays in; anything else -- a second bending stiffness, a pre-twist, a
follower moment, a dead moment that couples twist and writhe -- needs the section rotation.
"""

from __future__ import annotations

from collections.abc import Sequence

from fenics_rods.errors import SceneError
from fenics_rods.scene.checks import PLANAR_MESSAGE, planar_obstacle
from fenics_rods.scene.schema import BC, Analysis, Effects, Load, Rod


def _mixed_demand(
    rod: Rod,
    bcs: Sequence[BC],
    loads: Sequence[Load],
    strict: bool = False,
    imperfect: bool = False,
) -> tuple[str, str] | None:
    """(key, reason) of the first input the four-field principle cannot represent, or None.

    A clamp's ``twist`` is a four-field input (psi at the end); it becomes an end rotation
    that couples twist and writhe only with the section rotation, so only "auto" (not
    ``strict``, the forced four-field check) takes it as a reason for the mixed principle.
    """
    st = rod.stiffness
    if not st.isotropic:
        return "rod.stiffness.EI2", (
            f"EI1 = {st.EI:g} and EI2 = {st.EI2:g} differ: the section is not transversely "
            "isotropic, its orientation matters"
        )
    if rod.i1 is not None and rod.i1 != rod.i2:
        return "rod.inertia.i1", (
            "the rotary inertias about e1 and e2 differ: the section orientation matters"
        )
    if rod.shape.kind != "straight":
        return "rod.shape", (
            f'the stress-free shape is curved ("{rod.shape.kind}"): its natural curvature '
            "needs the section frame"
        )
    if rod.pretwist != 0.0:
        return "rod.pretwist", "the reference is pre-twisted: its section frame matters"
    if imperfect:
        return "imperfection", (
            "an imperfection curves the stress-free shape: its natural curvature needs the "
            "section frame"
        )
    for k, load in enumerate(loads):
        if load.type == "moment" and load.follower:
            return f"load[{k}].follower", "a follower moment turns with the section"
    for k, bc in enumerate(bcs):
        if bc.rotation is not None:
            return f"bc[{k}].rotation", "a prescribed end rotation turns the section frame"
        if bc.twist and not strict:
            return f"bc[{k}].twist", (
                "a prescribed end rotation about the tangent couples twist and writhe (the "
                "rod may buckle: Greenhill)"
            )
    obstacle = planar_obstacle(rod, bcs, loads)
    if obstacle is not None:
        key, reason = obstacle
        return key, reason + ": a dead moment out of the plane couples twist and writhe"
    return None


def _inertia_demand(effects: Effects, analysis: Analysis) -> tuple[str, str] | None:
    """The canonical kinetic energy (effects.inertia = "full", eq-kirchhoff-t) has the spin
    of the section, which the four-field principle does not see (psi is measured from a
    transported frame, Section 5.3)."""
    if effects.inertia == "full" and analysis.type in ("modal", "dynamic"):
        return "effects.inertia", (
            '"full" is the canonical kinetic energy (Section 4, eq-kirchhoff-t), whose spin '
            "about the director needs the section rotation"
        )
    return None


def choose_principle(
    rod: Rod,
    bcs: Sequence[BC],
    loads: Sequence[Load],
    effects: Effects,
    analysis: Analysis,
    imperfect: bool = False,
) -> tuple[str, str]:
    """Resolve analysis.principle: ("four-field" | "mixed", the reason, for reports).

    Raises:
        SceneError: four-field asked for a rod it cannot represent, or a scene the mixed
            principle does not (yet) support.
    """
    demand = _inertia_demand(effects, analysis) or _mixed_demand(
        rod, bcs, loads, imperfect=imperfect
    )
    if analysis.principle == "four-field":
        demand = _inertia_demand(effects, analysis) or _mixed_demand(
            rod, bcs, loads, strict=True, imperfect=imperfect
        )
        if demand is not None:
            key, reason = demand
            extra = f"; {PLANAR_MESSAGE}" if key.endswith(".value") else ""
            raise SceneError(
                key,
                f"{reason}; the four-field (r, psi) principle asked for by "
                f'analysis.principle cannot represent it: use "mixed" or "auto"{extra}',
            )
        return "four-field", 'analysis.principle = "four-field"'
    if analysis.principle == "auto" and demand is None:
        return "four-field", (
            "transversely isotropic, straight and untwisted, psi-conjugate torques and in-plane "
            "moments: (r, psi) decouple from the section rotation (paper, end of Section 6)"
        )
    reason = demand[1] if demand is not None else 'analysis.principle = "mixed"'
    _check_mixed(rod, bcs, loads, effects, analysis, reason)
    return "mixed", reason


def uses_directors(principle: str, analysis: Analysis) -> bool:
    """Whether a scene of the section-rotation principle is solved with the director model
    of the canonical principle (fenics_rods.models.directors): its dynamics by the
    energy-momentum step, whose canonical kinetic energy needs a constant section mass."""
    return principle == "mixed" and analysis.type == "dynamic" and analysis.integrator == "energy"


def canonical_obstacle(
    rod: Rod, bcs: Sequence[BC], loads: Sequence[Load], effects: Effects
) -> tuple[str, str] | None:
    """(key, reason) of the first input the director model (the energy-momentum step of the
    canonical kinetic energy) does not take, or None."""
    if effects.inertia != "full":
        return "effects.inertia", (
            'must be "full" (the canonical kinetic energy, Section 4): the energy-momentum '
            "step of a section rotation integrates the section's whole rotational inertia"
        )
    if rod.shape.kind != "straight":
        return "rod.shape", "the director model takes a straight stress-free rod"
    i1 = rod.i1 if rod.i1 is not None else rod.i_perp
    i2 = rod.i2 if rod.i1 is not None else rod.i_perp
    spin = rod.spin_inertia
    if i1 is None or spin is None or abs(spin - (i1 + i2)) > 1e-12 * spin:
        return "rod.inertia.i3", (
            f"must equal i1 + i2 (here {spin} against {i1} + {i2}): the director model's "
            "section is a plane section, rho I3 = rho (I1 + I2)"
        )
    if effects.damping is not None:
        return "effects.damping", "the director model's energy-momentum step is undamped"
    for k, bc in enumerate(bcs):
        for name in ("direction", "twist", "rotation"):
            if getattr(bc, name) is not None:
                return f"bc[{k}].{name}", "the director model's clamps hold their frame fixed"
        if bc.slide:
            return f"bc[{k}].slide", "the director model's clamps do not slide"
    for k, load in enumerate(loads):
        if load.type in ("torque", "distributed_torque"):
            return f"load[{k}].type", (
                f'"{load.type}" is conjugate to the four-field twist psi, which the director '
                'model does not have: give a dead "moment" about the axis'
            )
        if load.type == "moment" and load.follower:
            return f"load[{k}].follower", "the director model's moments are dead loads"
    return None


def _check_mixed(
    rod: Rod,
    bcs: Sequence[BC],
    loads: Sequence[Load],
    effects: Effects,
    analysis: Analysis,
    reason: str,
) -> None:
    """What the mixed model needs and does not support yet."""
    why = f"the scene is solved with the mixed principle ({reason})"
    if rod.stiffness.GJ is None:
        raise SceneError("rod.stiffness.GJ", f"required: {why}, whose section rotation twists")
    if effects.torsion is False:
        raise SceneError(
            "effects.torsion",
            f"must not be false: {why}, whose section rotation carries the twist",
        )
    if effects.planar is True or isinstance(effects.planar, tuple):
        raise SceneError(
            "effects.planar", f"must not be true or a plane: {why}, which is solved in 3D"
        )
    if effects.inertia == "rotary+spin":
        raise SceneError(
            "effects.inertia",
            f'"rotary+spin" is not available: {why}, which leaves out the spin of the section '
            'about its director (paper, Section 6): use "rotary" or "translational"',
        )
    if uses_directors("mixed", analysis):
        obstacle = canonical_obstacle(rod, bcs, loads, effects)
        if obstacle is not None:
            key, what = obstacle
            raise SceneError(
                key,
                f'{what}; {why}, and integrator = "energy" takes the director model of the '
                'canonical principle (or use integrator = "alpha")',
            )
