"""The model a scene is solved with, in words and numbers (pure Python, no DOLFINx: the
report of `fenics-rods check`, and each model's own describe())."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from fenics_rods.layout import Layout

#: the fields of each principle's unknown, as reported
FOUR_FIELD_FIELDS = ["r (cubic Hermite in arc length: nodal r and r' in P1)"]
TWIST_FIELD = "psi (cubic Hermite in arc length: nodal psi and psi' in P1)"
MIXED_FIELDS = [
    "r (cubic Hermite in arc length: nodal r and r' in P1)",
    "nodal section frames: e3 = d, e1 = the axis carrier a projected normal to d (P1, its "
    "length and its part along d fixed by a gauge energy that vanishes at the solution), "
    "e2 = d x e1",
    "nodal twist rate k (P1); in a cell the frame is the no-drill rotation from its first "
    "vertex turned by a cubic drill angle (Kirchhoff's constraint and psi' = Omega.E3 hold by "
    "construction: eta and mu are not fields)",
]


def four_field(
    elements: int,
    psi_field: bool,
    plane_normal: Sequence[float] | None,
    dead_moment: bool,
    closed: bool = False,
) -> dict:
    """Fields, DOFs and notes of the four-field principle's model."""
    fields = list(FOUR_FIELD_FIELDS)
    notes = []
    if psi_field:
        fields.append(TWIST_FIELD)
    else:
        notes.append("no torque, twist or torsion effect: psi is not a field (twist = 0)")
    if plane_normal is not None:
        why = (
            "a dead moment is represented by the four-field principle only in its plane"
            if dead_moment
            else "out-of-plane motion is not called for (effects.planar = false solves in 3D)"
        )
        notes.append(
            f"planar scene: solved in the plane normal to {np.round(plane_normal, 12).tolist()} "
            f"with planar unknowns; {why}"
        )
    layout = Layout(3 if plane_normal is None else 2, psi_field)
    vertices = elements if closed else elements + 1
    return {
        "principle": "four-field",
        "fields": fields,
        "dofs": vertices * layout.block_size,
        "planar": plane_normal is not None,
        "notes": notes,
    }


def mixed(elements: int, closed: bool = False) -> dict:
    """Fields, DOFs and notes of the joint (mixed) principle's model."""
    layout = Layout(3, with_psi=False, with_frame=True)
    vertices = elements if closed else elements + 1
    return {
        "principle": "mixed",
        "fields": list(MIXED_FIELDS),
        "dofs": vertices * layout.block_size,
        "planar": False,
        "notes": [],
    }


CANONICAL_FIELDS = [
    "r (cubic Hermite in arc length: nodal r and r' in P1)",
    "section directors d1, d2 (P1 vectors; d3 = r'/|r'|)",
    "multipliers of d1.d1 = d2.d2 = 1, d1.d2 = 0 and Kirchhoff's d1.r' = d2.r' = 0 at each "
    "vertex (P1, vertex rule; those of r' are the shear force eta)",
]


def canonical(elements: int) -> dict:
    """Fields, DOFs and notes of the canonical principle's director model."""
    layout = Layout(3, with_psi=False, with_frame=True, directors=True)
    return {
        "principle": "canonical",
        "fields": list(CANONICAL_FIELDS),
        "dofs": (elements + 1) * layout.block_size,
        "planar": False,
        "notes": [
            "the canonical constrained principle (Section 4) with director unknowns, for the "
            "energy-momentum step of the canonical kinetic energy (a constant section mass)"
        ],
    }


def describe_kinetic_energy(
    inertia: str | None, principle: str, integrator: str | None = None
) -> str | None:
    """The kinetic energy a modal or dynamic scene is solved with, in words (None: statics);
    ``integrator``: a dynamic scene's."""
    if inertia is None:
        return None
    if inertia in ("rotary", "rotary+spin") and integrator == "energy":
        spin = " + 1/2 i_par psi_dot^2 (eq-ti-kinetic-reg)" if inertia == "rotary+spin" else ""
        return (
            "1/2 A_rho |r_dot|^2 + 1/2 i_perp |r'_dot|^2" + spin + ": eq-ti-kinetic2's rotary "
            "inertia by the rate of the slope r' = (1 + eps) d, not of the director (they differ "
            "by terms of the order of the axial strain): a constant mass, which the "
            "energy-momentum step needs"
        )
    if inertia == "translational":
        return "1/2 A_rho |r_dot|^2: no rotary inertia"
    if inertia == "full" and integrator == "energy":
        return (
            "the canonical principle's kinetic energy (Section 4, eq-kirchhoff-t): 1/2 A_rho "
            "|r_dot|^2 + 1/2 w . i_rho w with the section's spin about the director, as "
            "1/2 (rho I2 |d1_dot|^2 + rho I1 |d2_dot|^2) in the director model's d1, d2 (a "
            "plane section, rho I3 = rho (I1 + I2)): a constant mass, integrated by the "
            "energy-momentum step"
        )
    if inertia == "full":
        return (
            "the canonical principle's kinetic energy (Section 4, eq-kirchhoff-t): 1/2 A_rho "
            "|r_dot|^2 + 1/2 w . i_rho w with the section's spin about the director"
        )
    if inertia == "rotary+spin":
        return (
            "the four-field spin regularisation (eq-ti-kinetic-reg): 1/2 A_rho |r_dot|^2 + "
            "1/2 i_perp |d_dot|^2 + 1/2 i_par psi_dot^2, an approximation: psi_dot is not the "
            "section's spin and has no gyroscopic coupling with the axis"
        )
    if principle == "mixed":
        return (
            "eq-mix-kinetic: 1/2 A_rho |r_dot|^2 + 1/2 W_perp . I_perp W_perp, the spin about "
            "the director left out (the twist is quasi-static)"
        )
    return (
        "eq-ti-kinetic2: 1/2 A_rho |r_dot|^2 + 1/2 i_perp |d_dot|^2, no spin (the twist is "
        "quasi-static)"
    )


def describe_scene(scene) -> dict:
    """The model a scene asks for (for `fenics-rods check`; the solved model's describe()
    gives the same with its actual DOF count)."""
    closed = scene.rod.shape.kind == "ring"
    if (
        scene.principle == "mixed"
        and scene.analysis.type == "dynamic"
        and (scene.analysis.integrator == "energy")
    ):  # fenics_rods.scene.principle.uses_directors
        base = canonical(scene.rod.elements)
    elif scene.principle == "mixed":
        base = mixed(scene.rod.elements, closed)
    else:
        moment = any(ld.type == "moment" for ld in scene.loads + scene.initial.loads)
        base = four_field(
            scene.rod.elements, scene.torsion_active, scene.plane_normal, moment, closed
        )
    return (
        base
        | {
            "principle_reason": scene.principle_reason,
            "elements": scene.rod.elements,
            "axial_strain": scene.discretisation.axial,
            "quadrature_degree": scene.discretisation.quadrature_degree,
            "stability": stability(scene),
        }
        | (
            {
                "kinetic_energy": describe_kinetic_energy(
                    scene.inertia,
                    scene.principle,
                    scene.analysis.integrator if scene.analysis.type == "dynamic" else None,
                )
            }
            if scene.inertia is not None
            else {}
        )
    )


def stability(scene) -> str:
    """Whether and when the stability of the equilibrium is computed."""
    when = scene.analysis.stability
    if scene.analysis.type == "buckling":
        return "not computed: a buckling analysis gives the critical load factors themselves"
    if when == "off":
        return 'not computed (analysis.stability = "off")'
    if scene.analysis.type == "modal" and not scene.prestressed:
        return "not computed: the modes are about the reference state"
    step = "state on the path" if scene.analysis.type == "continuation" else "accepted load step"
    what = "the final state" if when == "final" else f"every {step}"
    found = (
        "; critical points located and classified"
        if when == "steps" and scene.analysis.type == "continuation"
        else ""
    )
    return f"computed for {what}: negative eigenvalues of the tangent stiffness (inertia){found}"


__all__ = [
    "canonical",
    "describe_kinetic_energy",
    "describe_scene",
    "four_field",
    "mixed",
    "stability",
]
