"""The oracles' own matrices agree with scipy's rotations (the oracles stand on them)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from .oracles.matrices import rotation, transform


@settings(max_examples=60, derandomize=True, deadline=None)
@given(st.sampled_from("xyz"), st.floats(-10, 10))
def test_rotations_are_scipys(axis, angle):
    assert np.allclose(rotation(axis, angle), Rotation.from_euler(axis, angle).as_matrix(),
                       atol=1e-15, rtol=0)


@settings(max_examples=60, derandomize=True, deadline=None)
@given(st.sampled_from(["Rx", "Ry", "Rz", "Tx", "Ty", "Tz"]), st.floats(-10, 10))
def test_transforms_turn_or_shift(kind, arg):
    m = transform(kind, arg)
    axis = "xyz".index(kind[1].lower())
    expected = np.eye(4)
    if kind[0] == "R":
        expected[:3, :3] = Rotation.from_euler(kind[1].lower(), arg).as_matrix()
    else:
        expected[axis, 3] = arg
    assert np.allclose(m, expected, atol=1e-15, rtol=0)
