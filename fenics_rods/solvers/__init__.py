"""Solvers that see only the model contracts (models.contract): statics (SNES load stepping),
stability (inertia of the tangent), modes (SLEPc) and time integration (PETSc TS)."""
