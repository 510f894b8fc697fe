"""Random solutions of one spherical equation (``sampling``), checked by their own
matrix products (scipy) and against the limits they must respect."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from linkage_cli.arcs import ArcSet
from linkage_cli.sampling import contains_many, draw, sample_solutions


def product(angles, sides):
    m = np.eye(3)
    for v, a in zip(angles, sides):
        m = m @ Rotation.from_euler("x", v).as_matrix() @ Rotation.from_euler("z", a).as_matrix()
    return m


arcs = st.lists(st.tuples(st.floats(0, 2 * math.pi), st.floats(0, 3)), min_size=1, max_size=3)


@settings(max_examples=40, derandomize=True, deadline=None)
@given(st.lists(st.floats(0.2, 2.9), min_size=4, max_size=7), st.data())
def test_samples_close_the_loop_within_the_limits(sides, data):
    n = len(sides)
    limits = [ArcSet((lo, lo + w) for lo, w in data.draw(arcs)) if data.draw(st.booleans())
              else ArcSet.full() for _ in range(n)]
    found = sample_solutions(sides, limits, limits, count=64)
    for row in found:
        assert np.abs(product(row, sides) - np.eye(3)).max() < 1e-9
        for value, lim in zip(row, limits):
            assert lim.contains(float(value))


def test_a_generic_unlimited_loop_has_samples():
    sides = [0.9, 1.2, 0.7, 1.4, 0.8]
    full = [ArcSet.full()] * 5
    assert len(sample_solutions(sides, full, full, count=32)) > 10


def test_a_loop_that_cannot_close_has_none():
    sides = [0.1, 0.1, 0.1, 2.0]  # the long side cannot be spanned
    full = [ArcSet.full()] * 4
    assert len(sample_solutions(sides, full, full, count=64)) == 0


@settings(max_examples=40, derandomize=True, deadline=None)
@given(arcs)
def test_draws_lie_in_the_set_and_membership_agrees(pieces):
    s = ArcSet((lo, lo + w) for lo, w in pieces)
    values = draw(s, np.random.default_rng(0).random(50))
    assert all(s.contains(float(v)) for v in values)
    probe = np.linspace(-7, 7, 301)
    assert list(contains_many(s, probe)) == [s.contains(float(x)) for x in probe]
