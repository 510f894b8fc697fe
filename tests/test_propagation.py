"""Projections under joint limits against independent oracles."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from linkage_cli.geometry.arcs import TAU, ArcSet
from linkage_cli.solving.feasibility import _sets_meet_limits, feasible, slot_boxes
from linkage_cli.solving.limits import vertex_limit
from linkage_cli.solving.propagation import Candidate, _without, project, solve_all
from linkage_cli.solving.witness import witness

from .conftest import examples
from .oracles.spherical import (
    RawFactor,
    in_arcs,
    least_squares_feasible,
    residual,
    sample_configurations,
)
from .oracles.strategies import limits_for, raw_equations, to_arcsets, to_equation

FIG4 = [4.5, 3.5, 6.1, 1.1, 1.8]


def cyclic(sides):
    raw = []
    for k, a in enumerate(sides):
        raw += [RawFactor("x", 0.0, f"t{k + 1}"), RawFactor("z", a)]
    return raw


def check_witness(raw, w, limits):
    assert w is not None
    assert residual(raw, w) < 1e-9
    for q, arcs in limits.items():
        assert in_arcs(arcs, w[q], 1e-9), (q, w[q], arcs)


def shortest_side(raw):
    """The shortest side after reduction: a side s and pi - s are equally
    conditioned (eq. 3 swaps them), so sides near pi count as short too."""
    folded = [min(f.const % TAU, TAU - f.const % TAU) for f in raw if f.axis == "z"]
    reduced = [min(s, math.pi - s) for s in folded]
    return min([s for s in reduced if s > 1e-12] + [1.0])


def singular_slack(raw, config):
    """How far an angle of a sampled configuration may sit from the exact set.

    Near a flat (singular) configuration the loop residual grows like
    side * delta**2, so a configuration closing to rounding error r can be
    delta ~ sqrt(r / shortest side) away from the exact solution."""
    r = max(residual(raw, config), 1e-16)
    return 1e-7 + 10 * math.sqrt(r / shortest_side(raw))


def endpoint_slack(raw):
    """How closely a witness must reach an end point: 4e-9 for ordinary geometry,
    the span of candidates merged within 4*ATOL, which a projection holds whole
    (docs/method.md, Tolerances: hypothesis found an end 1.08e-9 short of where
    another joint meets its limit, inside such a span); for sides below 1e-3, flat
    configurations fix angles only to ~sqrt(eps / side) in floating point."""
    shortest = shortest_side(raw)
    return 4e-9 if shortest >= 1e-3 else max(4e-9, 10 * math.sqrt(1e-16 / shortest))


def assert_sound_and_tight(raw, limits, seed=0, samples=60):
    eq = to_equation(raw)
    sets = solve_all(eq, to_arcsets(limits))
    rng = np.random.default_rng(seed)
    # (a) no reachable value is missed
    for config in sample_configurations(raw, rng, samples, limits=limits, tries=400):
        slack = singular_slack(raw, config)
        for q, s in sets.items():
            assert s.contains(config[q], slack), (q, config[q], s)
    # (b) nothing unreachable: every end point and every arc's middle has a witness
    for q, s in sets.items():
        probes = list(s.endpoints()) + [0.5 * (lo + hi) for lo, hi in s.arcs]
        if s.is_full():
            probes = [0.0, 2.0, 4.0]
        slack = endpoint_slack(raw)
        for x in probes:
            pinned = dict(limits)
            pinned[q] = [(x - slack, x + slack)] if slack > 1e-9 else [(x, x)]
            w = witness(eq, to_arcsets(pinned))
            check_witness(raw, w, limits | {q: pinned[q]})
    return sets


def test_fig4_with_three_limited_joints():
    limits = {"t2": [(0.5, 2.0)], "t3": [(1.0, 3.0)], "t4": [(5.0, 1.0 + TAU)]}
    sets = assert_sound_and_tight(cyclic(FIG4), limits, samples=300)
    assert len(sets["t1"]) == 2 and len(sets["t5"]) == 2


def test_single_limit_matches_the_papers_propagation_by_least_squares():
    """M_1j([i1, i2]) for Fig. 4: membership on a grid agrees with least squares."""
    raw = cyclic(FIG4)
    eq = to_equation(raw)
    limits = {"t1": [(1.6, 2.2)]}
    s5 = project(eq, to_arcsets(limits), "t5")
    rng = np.random.default_rng(3)
    for x in np.linspace(0, TAU, 37, endpoint=False):
        if min(abs((x - e + math.pi) % TAU - math.pi) for e in s5.endpoints()) < 0.02:
            continue
        expected = least_squares_feasible(raw, {"t5": x}, limits, rng)
        assert s5.contains(x) == expected, x


def test_fixing_a_joint_outside_its_set_is_infeasible():
    eq = to_equation(cyclic(FIG4))
    assert not feasible(eq, {"t1": ArcSet.point(0.0)})
    assert feasible(eq, {"t1": ArcSet.point(2.0)})


def test_limits_that_touch_the_solution_set_give_an_isolated_value():
    raw = cyclic([1.0, 1.2, 0.9, 0.6])
    eq = to_equation(raw)
    free = project(eq, {}, "t2")
    lo = free.arcs[0][0]
    sets = solve_all(eq, {"t2": ArcSet.closed(lo - 0.5, lo)})
    assert sets["t2"].is_finite_points()
    w = witness(eq, {"t2": ArcSet.closed(lo - 0.5, lo)})
    assert residual(raw, w) < 1e-9


def test_unassemblable_equation_has_no_witness():
    eq = to_equation(cyclic([0.2, 0.2, 2.9]))
    assert witness(eq, {}) is None
    assert all(s.is_empty() for s in solve_all(eq, {}).values())


@settings(max_examples=examples(20), derandomize=True, deadline=None)
@given(st.data())
def test_random_equations_with_random_limits(data):
    raw = data.draw(raw_equations(min_vars=3, max_vars=7))
    names = [f.var for f in raw if f.var]
    limits = data.draw(limits_for(names))
    assert_sound_and_tight(raw, limits, samples=30)


@settings(max_examples=30, derandomize=True, deadline=None)
@given(st.data())
def test_a_known_set_only_spares_decisions_inside_it(data):
    """``project`` with ``known`` (a set the caller unites the result with) holds every
    sampled configuration, and outside ``known`` nothing unreachable: every end point
    there and the middle of every piece outside it have verified witnesses."""
    raw = data.draw(raw_equations(min_vars=4, max_vars=6))
    names = [f.var for f in raw if f.var]
    eq = to_equation(raw)
    raw_limits = data.draw(limits_for(names, min_size=2))
    limits = to_arcsets(raw_limits)
    q = data.draw(st.sampled_from(eq.variables)) if eq.n else None
    if q is None:
        return
    lo, width = data.draw(st.floats(0, TAU)), data.draw(st.floats(0.1, 3.0))
    known = ArcSet.closed(lo, lo + width)
    spared = project(eq, limits, q, known=known)
    rng = np.random.default_rng(1)
    for config in sample_configurations(raw, rng, 30, limits=raw_limits, tries=400):
        assert spared.contains(config[q], singular_slack(raw, config)), (q, config[q], spared)
    outside = spared - known.widened(1e-6)
    probes = [e for e in spared.endpoints() if outside.contains(e, 1e-9)]
    probes += [0.5 * (a + b) for a, b in outside.arcs if b - a > 1e-6]
    slack = endpoint_slack(raw)
    for x in probes:
        pinned = dict(raw_limits)
        pinned[q] = [(x - slack, x + slack)] if slack > 1e-9 else [(x, x)]
        check_witness(raw, witness(eq, to_arcsets(pinned)), raw_limits | {q: pinned[q]})


def test_end_points_where_limits_touch_at_an_isolated_configuration_have_witnesses():
    """Found by an unseeded run of the random test above: at the end 0.7741 of q4's
    set the limits of q1, q3 and q5 pin the rest to one configuration, and the
    exact construction met rounding there (a side of 1e-4 too); the polishing
    fallback now also widens limits that are not narrow."""
    def joint(name, sign):
        return RawFactor("x", 0.0, name, sign)

    raw = [joint("q0", 1), RawFactor("z", 3 * math.pi / 2), joint("q1", -1),
           RawFactor("z", 3 * math.pi / 2), joint("q2", 1), RawFactor("z", 0.5699514938628599),
           joint("q3", -1), RawFactor("z", TAU - 1e-4), joint("q4", 1), RawFactor("z", 2.0),
           joint("q5", -1), RawFactor("z", 1.9), RawFactor("z", 0.7634580120850675)]
    limits = {"q0": [(3.467744632849572, 9.550929940029159)],
              "q1": [(5.601278197905854, 8.138158947337459)],
              "q2": [(2.549829381160094, 4.8372349589768735)],
              "q3": [(2.560920055295458, 4.788226368589583)],
              "q4": [(5.429245483145065, 8.469582753315333)],
              "q5": [(1e-07, 2.0000001)]}
    assert_sound_and_tight(raw, limits, samples=30)


def test_an_end_where_another_limit_touches_has_a_witness_within_its_span():
    """Found by hypothesis (the eighth session): q2's set ends at 5.4589 where q0
    meets its limit.  With q2 limited to 4e-9 about that end, every rough solution
    of the polishing fallback left the band, and a band (unlike a single value) had
    no target to polish onto: the witness was None."""
    def joint(name, sign, const=0.0):
        return RawFactor("x", const, name, sign)

    raw = [joint("q0", 1, math.pi), RawFactor("z", 0.5), joint("q1", 1, math.pi),
           RawFactor("z", 0.0), joint("q2", 1), RawFactor("z", 4.654945225720604),
           joint("q3", -1), RawFactor("z", 1.875168454780431), joint("q4", -1),
           RawFactor("z", 1.875168454780431), joint("q5", -1), RawFactor("z", 2.9971399010825457)]
    limits = {"q0": [(6.103515625e-05, 4.3446494461164695)],
              "q1": [(4.501081396926099, 5.372005903164803)],
              "q2": [(4.364095692257267, 8.826776153837692)],
              "q3": [(1.0, 5.462680461580423)],
              "q4": [(4.157343260361792e-149, 4.295854861429398)],
              "q5": [(3.265104133097398, 7.39676079595992)]}
    sets = assert_sound_and_tight(raw, limits, samples=30)
    assert 5.4589157 <= sets["q2"].arcs[0][1] <= 5.4589158


def test_dropping_a_candidate_merges_its_gaps_open_if_either_was():
    """Candidates at 1, 2, 3 (circular); the gap (2, 3) is open.  Dropping 2 leaves
    the gap (1, 3), which holds (2, 3) and so is open; dropping 1 and 2 leaves the
    gap round from 3 to 3 + 2 pi, open too."""
    def cands():
        return [Candidate(1.0), Candidate(2.0, opens_after=True), Candidate(3.0)]

    kept = _without(cands(), {1})
    assert [c.angle for c in kept] == [1.0, 3.0]
    assert kept[0].opens_after and not kept[1].opens_after
    kept = _without(cands(), {0, 1})
    assert [c.angle for c in kept] == [3.0] and kept[0].opens_after
    kept = _without(cands(), {0})
    assert [(c.angle, c.opens_after) for c in kept] == [(2.0, True), (3.0, False)]


@settings(max_examples=80, derandomize=True, deadline=None)
@given(st.data())
def test_the_fast_pruning_of_strata_is_the_box_test(data):
    """``_sets_meet_limits`` (no sets built) says what ``slot_boxes`` says, on random
    equations and on their pinnings at limit ends, where the strata are."""
    raw = data.draw(raw_equations(min_vars=3, max_vars=7))
    names = [f.var for f in raw if f.var]
    limits = to_arcsets(data.draw(limits_for(names)))
    eq = to_equation(raw)
    equations = [eq]
    if eq.n > 3:
        k = data.draw(st.integers(0, eq.n - 1))
        equations += [eq.pin_vertex(k, e) for e in vertex_limit(eq, k, limits).endpoints()]
    for e in equations:
        if e.n == 0 or e.planar or e.has_slides or any(s >= math.pi - 1e-12 for s in e.sides):
            continue
        assert _sets_meet_limits(e, limits) == (slot_boxes(e, limits) is not None)
