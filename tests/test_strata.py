"""The strata built level by level (``strata``) hold every stratum of the walk one at a
time (``feasibility.each_stratum``): a stratum missing would lose the end points it gives."""

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from linkage_cli.geometry.arcs import ArcSet
from linkage_cli.geometry.equation import Factor, _pin_between_sides, normalize
from linkage_cli.solving import strata
from linkage_cli.solving.feasibility import binding_slots, each_stratum, pinned_strata, slot_boxes
from linkage_cli.solving.limits import slot_key, slots

from .conftest import examples
from .oracles.strategies import limits_for, raw_equations, to_arcsets, to_equation


def _shape(eq):
    """A stratum as its variables, sides and constants (angles wrapped)."""
    return (tuple(v.terms for v in eq.vertices), eq.sides,
            tuple(v.const % (2 * math.pi) for v in eq.vertices))


def _same(a, b, tol=1e-9):
    (terms_a, sides_a, consts_a), (terms_b, sides_b, consts_b) = a, b
    return (terms_a == terms_b
            and all(abs(x - y) <= tol for x, y in zip(sides_a, sides_b))
            and all(min(abs(x - y), 2 * math.pi - abs(x - y)) <= tol
                    for x, y in zip(consts_a, consts_b)))


def assert_holds_every_stratum(eq, limits):
    boxes = slot_boxes(eq, limits)
    if boxes is None or not strata.applies(eq):
        return []
    names = [slot_key(eq, slot) for slot in slots(eq)]
    keys = [names[i] for i in binding_slots(boxes)]
    walked = []

    def subtree(parent, slot, value, rest):
        walked.append(value)
        return pinned_strata(parent, limits, slot, value, rest)

    one_by_one = [_shape(s) for s in each_stratum(eq, limits, keys)]
    batched = [_shape(s) for s in strata.Batch(eq, limits, keys, subtree).equations()]
    for shape in one_by_one:
        assert any(_same(shape, other) for other in batched), shape
    return walked


@settings(max_examples=examples(50), derandomize=True, deadline=None)
@given(st.data())
def test_the_batch_holds_every_stratum_of_random_equations(data):
    raw = data.draw(raw_equations(min_vars=4, max_vars=8))
    names = [f.var for f in raw if f.var]
    limits = to_arcsets(data.draw(limits_for(names, min_size=2)))
    assert_holds_every_stratum(to_equation(raw), limits)


def test_a_pinning_that_makes_a_side_of_pi_is_walked_one_stratum_at_a_time():
    """Sides 1 and pi - 1 around q1, pinned at 0 by its limit, become one side of pi:
    outside the batch (``_pin_between_sides`` gives None there), yet its strata are
    all found."""
    sides = [1.0, math.pi - 1.0, 0.8, 1.3, 0.9, 1.1]
    factors = []
    for k, a in enumerate(sides):
        factors += [Factor("x", ((f"q{k}", 1),), 0.0), Factor("z", (), a)]
    eq = normalize(factors)
    limits = {"q1": ArcSet([(0.0, 1.0)]), "q3": ArcSet([(2.0, 4.0)]),
              "q4": ArcSet([(5.0, 6.0)])}
    assert strata.applies(eq) and _pin_between_sides(eq, 1, 0.0) is None
    assert 0.0 in assert_holds_every_stratum(eq, limits)


def test_limits_at_zero_and_pi_and_sides_of_a_right_angle():
    """Degenerate but ordinary: sides of pi/2, limits ending at 0 and pi."""
    sides = [math.pi / 2, 0.7, math.pi / 2, 1.2, math.pi / 2, 0.4, 2.9]
    factors = []
    for k, a in enumerate(sides):
        factors += [Factor("x", ((f"q{k}", 1 if k % 2 else -1),), 0.0), Factor("z", (), a)]
    eq = normalize(factors)
    limits = {f"q{k}": ArcSet([(0.0, math.pi)]) if k % 2 else ArcSet([(math.pi, 2 * math.pi)])
              for k in range(len(sides))}
    assert_holds_every_stratum(eq, limits)
