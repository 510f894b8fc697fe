"""Solving: projections under limits within one equation, the graph of equations and its
fixed point, cuts of cycles, exact sets over a rigid cut and their certification,
witnesses, the work budget, and the whole-mechanism solve (``solver``)."""
