"""Elementary rotations and translations for the oracles, written out.

The same matrices as scipy's ``Rotation.from_euler(axis, angle).as_matrix()``
(``tests/test_oracles.py`` checks them against it), at a tenth of its cost:
the least-squares oracles evaluate hundreds of thousands of them.
"""

from __future__ import annotations

import math

import numpy as np


def rotation(axis: str, angle: float) -> np.ndarray:
    """3x3 rotation by ``angle`` about the x, y or z axis (right-handed)."""
    c, s = math.cos(angle), math.sin(angle)
    if axis == "x":
        return np.array(((1.0, 0.0, 0.0), (0.0, c, -s), (0.0, s, c)))
    if axis == "y":
        return np.array(((c, 0.0, s), (0.0, 1.0, 0.0), (-s, 0.0, c)))
    if axis == "z":
        return np.array(((c, -s, 0.0), (s, c, 0.0), (0.0, 0.0, 1.0)))
    raise ValueError(f"axis {axis!r}")


def transform(kind: str, arg: float) -> np.ndarray:
    """4x4 homogeneous ``Rx``/``Ry``/``Rz`` (a turn by ``arg``) or ``Tx``/``Ty``/``Tz``
    (a shift by ``arg``)."""
    axis = kind[1].lower()
    if kind[0] == "R":
        (a, b, c), (d, e, f), (g, h, i) = rotation(axis, arg).tolist()
        return np.array(((a, b, c, 0.0), (d, e, f, 0.0), (g, h, i, 0.0), (0.0, 0.0, 0.0, 1.0)))
    shift = [0.0, 0.0, 0.0]
    shift["xyz".index(axis)] = arg
    x, y, z = shift
    return np.array(((1.0, 0.0, 0.0, x), (0.0, 1.0, 0.0, y), (0.0, 0.0, 1.0, z), (0.0, 0.0, 0.0, 1.0)))
