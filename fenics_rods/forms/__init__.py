"""Pure UFL weak forms: one module per variational principle, the loads and the model contract."""
