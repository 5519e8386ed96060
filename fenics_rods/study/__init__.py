"""Accuracy against cost: a scene solved over a grid of discretisations (``fenics-rods study``).

Modules: grid (--vary specs and scene overrides), measure (PETSc event times, peak memory),
solution (one fresh run and the data its errors need), reference (closed forms, the finest
run, a saved run), errors (error measures and orders), report (study.csv, study.md), plot
(study.png) and driver (the study, also under mpirun).
"""

from __future__ import annotations

from fenics_rods.study.driver import StudyResult, run_study
from fenics_rods.study.grid import SHORT_KEYS

__all__ = ["SHORT_KEYS", "StudyResult", "run_study"]
