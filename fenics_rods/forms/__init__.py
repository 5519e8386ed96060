"""Pure UFL weak forms: one module per variational principle (four_field, mixed), paired with
models/ one to one, and the pieces they share (axial, loads, kinetic, discrete_gradient,
pointwise)."""
