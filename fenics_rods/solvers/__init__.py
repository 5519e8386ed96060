"""Solvers that see only the model contract: statics (SNES) now; dynamics and modes later."""
