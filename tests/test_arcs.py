import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from linkage_cli.geometry.arcs import ATOL, TAU, ArcSet, IntervalSet, wrap_angle

angle = st.floats(-20, 20, allow_nan=False)
span = st.floats(0, 7, allow_nan=False)
arcsets = st.lists(st.tuples(angle, span), max_size=4).map(
    lambda xs: ArcSet([(lo, lo + s) for lo, s in xs])
)
probes = [k * TAU / 997 + 1e-4 for k in range(997)]


def members(s):
    return {i for i, x in enumerate(probes) if s.contains(x, 0.0)}


def test_arc_through_zero_follows_the_contract():
    s = ArcSet.closed(5.9, 0.317)
    assert s.arcs == ((5.9, pytest.approx(0.317 + TAU)),)
    assert 0.0 in s and 6.2 in s and 0.3 in s and 1.0 not in s


def test_full_circle_and_empty():
    assert ArcSet.closed(1.0, 1.0 + TAU).is_full()
    assert ArcSet.full().arcs == ((0.0, TAU),)
    assert ArcSet.empty().is_empty()
    assert (~ArcSet.full()).is_empty()
    assert (~ArcSet.empty()).is_full()


def test_touching_arcs_merge_and_touching_intersection_is_a_point():
    a = ArcSet.closed(0.0, 1.0)
    b = ArcSet.closed(1.0 + ATOL / 2, 2.0)
    assert (a | b).arcs == ((0.0, 2.0),)
    assert (ArcSet.closed(0.0, 1.0) & ArcSet.closed(1.0, 2.0)).arcs == ((1.0, 1.0),)
    assert (ArcSet.closed(5.0, TAU) & ArcSet.closed(0.0, 1.0)).arcs == ((0.0, 0.0),)


def test_isolated_points_survive_normalisation():
    s = ArcSet.points([1.0, 3.0]) | ArcSet.closed(2.0, 2.5)
    assert s.arcs == ((1.0, 1.0), (2.0, 2.5), (3.0, 3.0))
    assert s.is_finite_points() is False and ArcSet.points([1, 2]).is_finite_points()
    assert s.measure() == pytest.approx(0.5)


def test_endpoints_and_wrap():
    s = ArcSet([(-0.5, 0.5), (2, 3)])
    assert s.endpoints() == pytest.approx([0.5, 2, 3, TAU - 0.5])
    assert wrap_angle(-1e-15) == 0.0
    assert wrap_angle(TAU + 1) == pytest.approx(1)


@settings(max_examples=150, derandomize=True)
@given(arcsets, arcsets)
def test_set_algebra_agrees_with_pointwise_membership(a, b):
    assert members(a | b) == members(a) | members(b)
    assert members(a & b) == members(a) & members(b)
    # closure of the complement: differs from the true complement only at end points
    comp = members(~a)
    assert members(a) | comp == set(range(len(probes)))
    assert len(members(a) & comp) <= 2 * len(a)
    assert members(a - b) <= members(a)


@settings(max_examples=150, derandomize=True)
@given(arcsets)
def test_normal_form_is_canonical(a):
    again = ArcSet(list(a.arcs))
    assert again == a
    for lo, hi in a.arcs:
        assert 0 <= lo < TAU and lo <= hi <= lo + TAU
    los = [lo for lo, _ in a.arcs]
    assert los == sorted(los)
    assert 0 <= a.measure() <= TAU + 1e-9


@settings(max_examples=100, derandomize=True)
@given(arcsets, angle)
def test_shift_and_negate_move_members(a, c):
    for x in probes[::50]:
        assert a.shift(c).contains(x + c, 1e-9) == a.contains(x, 1e-9) or any(
            abs(wrap_angle(x - e)) < 1e-6 or abs(wrap_angle(e - x)) < 1e-6 for e in a.endpoints()
        )
        assert a.negate().contains(-x, 1e-9) == a.contains(x, 1e-9)


def test_minkowski_sum():
    s = ArcSet.closed(0, 1).minkowski_sum(ArcSet.closed(2, 2.5))
    assert s.arcs == ((2.0, 3.5),)
    assert ArcSet.closed(0, 4).minkowski_sum(ArcSet.closed(0, 3)).is_full()


def test_interval_set_operations():
    a = IntervalSet([(0, 1), (2, 3)])
    b = IntervalSet.closed(0.5, 2.5)
    assert (a & b).intervals == ((0.5, 1), (2, 2.5))
    assert (a | b).intervals == ((0, 3),)
    assert (~IntervalSet.closed(0, 1)).intervals == ((-math.inf, 0), (1, math.inf))
    assert IntervalSet.real_line().is_full()
    assert (a - b).intervals == ((0, 0.5), (2.5, 3))
    assert a.measure() == 2 and a.endpoints() == [0, 1, 2, 3]
    with pytest.raises(ValueError, match="lo <= hi"):
        IntervalSet([(1, 0)])


def test_widened_extends_every_arc_and_closes_the_circle():
    s = ArcSet([(1.0, 2.0), (6.0, 6.2)])
    assert [e for arc in s.widened(0.1).arcs for e in arc] == pytest.approx([0.9, 2.1, 5.9, 6.3])
    assert ArcSet([(0.0, 3.0), (3.2, 6.2)]).widened(0.1).is_full()


@settings(max_examples=300, derandomize=True, deadline=None)
@given(arcsets, angle, span)
def test_meets_arc_is_a_non_empty_intersection_with_the_arc(s, lo, width):
    assert s.meets_arc(lo, lo + width) == (not (ArcSet([(lo, lo + width)]) & s).is_empty())


def test_meets_arc_within_tolerance_and_across_zero():
    s = ArcSet.closed(5.0, TAU - ATOL / 2)
    assert s.meets_arc(ATOL / 4, 1.0)  # touches across 0
    assert ArcSet.closed(1.0, 2.0).meets_arc(2.0 + ATOL / 2, 3.0)
    assert not ArcSet.closed(1.0, 2.0).meets_arc(2.0 + 3 * ATOL, 3.0)
    assert not ArcSet.empty().meets_arc(0.0, 7.0)
