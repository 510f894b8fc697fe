"""The geometry of one loop equation: unions of arcs and intervals, rotations, the
normal form of a product of rotations (spherical) or motions (planar), its closure
and the closed-form solution set of each vertex; Grashof's classification."""
