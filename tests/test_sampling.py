"""Random solutions of one spherical equation (``sampling``: closed-form samples and
Gauss-Newton descents), checked by their own matrix products (scipy) and against
the limits they must respect."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from linkage_cli.geometry.arcs import ArcSet
from linkage_cli.solving.sampling import (
    _product_and_axes,
    _rotation_vector,
    contains_many,
    descend,
    descend_within,
    draw,
    sample_solutions,
    start_pieces,
)


def product(angles, sides):
    m = np.eye(3)
    for v, a in zip(angles, sides):
        m = m @ Rotation.from_euler("x", v).as_matrix() @ Rotation.from_euler("z", a).as_matrix()
    return m


arcs = st.lists(st.tuples(st.floats(0, 2 * math.pi), st.floats(0, 3)), min_size=1, max_size=3)


def random_limits(data, n):
    """A limit of one to three arcs, or none, on each of n joints."""
    return [ArcSet((lo, lo + w) for lo, w in data.draw(arcs)) if data.draw(st.booleans())
            else ArcSet.full() for _ in range(n)]


def closes_within(row, sides, limits, residual=1e-9):
    return (np.abs(product(row, sides) - np.eye(3)).max() < residual
            and all(lim.contains(float(v)) for v, lim in zip(row, limits)))


@settings(max_examples=40, derandomize=True, deadline=None)
@given(st.lists(st.floats(0.2, 2.9), min_size=4, max_size=7), st.data())
def test_samples_close_the_loop_within_the_limits(sides, data):
    limits = random_limits(data, len(sides))
    for row in sample_solutions(sides, limits, limits, count=64):
        assert closes_within(row, sides, limits)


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


@settings(max_examples=40, derandomize=True, deadline=None)
@given(st.lists(st.floats(0.05, 3.1), min_size=4, max_size=8), st.data())
def test_descents_close_the_loop_within_the_limits(sides, data):
    """To 1e-11 by scipy's product: descents are kept only closing to 1e-12."""
    limits = random_limits(data, len(sides))
    for row in descend(sides, limits, limits, count=16):
        assert closes_within(row, sides, limits, residual=1e-11)


SEVEN = [0.9, 1.2, 0.7, 1.4, 0.8, 1.1, 1.0]
SEVEN_LIMITS = [ArcSet([lim]) for lim in
                [(0.5, 3.0), (4.0, 7.0), (0.3, 2.5), (2.0, 4.5), (5.0, 7.5), (1.0, 3.5), (3.0, 5.5)]]


def test_descents_find_what_samples_rarely_do():
    """Every joint of a 7-joint loop limited: about 1 sample in 150 lies within every
    limit, while most descents end on a solution within them."""
    found = descend(SEVEN, SEVEN_LIMITS, SEVEN_LIMITS, count=24)
    assert len(found) >= 12
    # 24 draws for each of three closing places, two mirror closures each
    assert len(sample_solutions(SEVEN, SEVEN_LIMITS, SEVEN_LIMITS, count=24)) < 6
    assert all(closes_within(row, SEVEN, SEVEN_LIMITS) for row in found)


def test_a_pinned_angle_stays_where_it_was_pinned():
    rng = np.random.default_rng(1)
    lo, hi = start_pieces(SEVEN_LIMITS, 24, rng)
    lo[:, 2] = hi[:, 2] = 1.3
    found = descend_within(SEVEN, lo, hi, SEVEN_LIMITS, rng)
    assert len(found) > 0
    assert np.all(found[:, 2] == 1.3)
    assert all(closes_within(row, SEVEN, SEVEN_LIMITS) for row in found)


def test_descents_of_a_loop_that_cannot_close_find_none():
    sides = [0.1, 0.1, 0.1, 0.1, 2.0]
    full = [ArcSet.full()] * 5
    assert len(descend(sides, full, full, count=16)) == 0


@settings(max_examples=30, derandomize=True, deadline=None)
@given(st.lists(st.floats(-3.1, 3.1), min_size=3, max_size=3))
def test_rotation_vector_is_scipys(vector):
    m = Rotation.from_rotvec(vector).as_matrix()
    assert np.allclose(_rotation_vector(m[None])[0], Rotation.from_matrix(m).as_rotvec(), atol=1e-7)


def test_a_near_miss_is_not_a_solution():
    """A loop whose long side exceeds the others' sum by 1e-10 does not close; descents
    end 1e-10 from closure, which a residual bound of 1e-9 would have accepted."""
    sides = [0.3, 0.4, 0.5, 0.6]
    sides.append(sum(sides) + 1e-10)
    full = [ArcSet.full()] * 5
    assert len(descend(sides, full, full, count=32, steps=30)) == 0


def test_descent_products_and_axes_are_the_loop_product_and_its_x_axes():
    rng = np.random.default_rng(3)
    sides = rng.uniform(0.05, 3.1, 6)
    angles = rng.uniform(-7, 7, (5, 6))
    found, axes = _product_and_axes(angles, np.cos(sides), np.sin(sides))
    for row in range(5):
        assert np.allclose(found[row], product(angles[row], sides), atol=1e-13)
        for k in range(6):  # the x axis of the product before Rx(v_k)
            before = product(angles[row][:k], sides[:k])
            assert np.allclose(axes[row, :, k], before[:, 0], atol=1e-13)
