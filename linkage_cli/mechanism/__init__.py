"""A mechanism as the user writes it: the model, the file format and its errors, number
expressions, the loops' closure (4x4 products), and the reduction of each loop to
rotation equations (spherical, planar, triangulated spatial, the indicatrix of a loop
with sliders)."""
