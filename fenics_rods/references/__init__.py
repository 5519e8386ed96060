"""Independent reference solutions (numpy/scipy only) used to verify the finite element code."""

from __future__ import annotations

from fenics_rods.references.beams import (
    axial_clamped_free,
    euler_bernoulli_clamped_free_beta,
    pinned_pinned_beam_column,
    rayleigh_clamped_free,
    rayleigh_clamped_free_matrix,
    rayleigh_pinned_pinned,
    torsional_clamped_free,
)
from fenics_rods.references.closed_forms import (
    axial_pull_tip,
    elastica_inextensible,
    end_torque_twist,
    helix_under_end_moment,
    rollup_centreline,
    rollup_tip,
)
from fenics_rods.references.elastica import ElasticaSolution, extensible_elastica

__all__ = [
    "ElasticaSolution",
    "axial_pull_tip",
    "elastica_inextensible",
    "end_torque_twist",
    "extensible_elastica",
    "helix_under_end_moment",
    "rollup_centreline",
    "rollup_tip",
    "axial_clamped_free",
    "euler_bernoulli_clamped_free_beta",
    "pinned_pinned_beam_column",
    "rayleigh_clamped_free",
    "rayleigh_clamped_free_matrix",
    "rayleigh_pinned_pinned",
    "torsional_clamped_free",
]
