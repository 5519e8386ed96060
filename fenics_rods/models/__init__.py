"""The discrete models, one per principle (models.four_field, models.mixed), on a shared base
(models.base, models.inertia, models.resolution), their contract with the solvers
(models.contract) and their description (models.description: pure Python).

This package module imports nothing: ``fenics_rods.models.description`` must be importable
without DOLFINx (`fenics-rods check`).
"""
