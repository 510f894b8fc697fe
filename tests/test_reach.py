"""How tight the enclosures of cyclic solves are (``reach``): every reached end is
checked by least squares on the full 4x4 loops with the joint fixed there."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from linkage_cli.geometry.arcs import ATOL, ArcSet, IntervalSet
from linkage_cli.mechanism import spec
from linkage_cli.show.report import tightness
from linkage_cli.solving.reach import JOIN, TRIES, approach, join_slivers, nearest_ends, place
from linkage_cli.solving.solver import solve

from .conftest import examples
from .examples import solved
from .oracles.mechanism import solutions

TAU = 2 * math.pi


def enclosures(solution):
    sets = {r.joint.name: r.feasible for r in solution.joints}
    return sets | dict(solution.auxiliary)


def reached_ends(solution, names):
    """(joint, end value) of every reached end of the given joints."""
    return [(q, v) for q in names for ends in solution.reached[q] if ends for v in ends]


def assert_oracle_closes_at(mech, q, value, rng):
    """Least squares finds a configuration with ``q`` fixed at ``value``: near an end
    of a joint's range the closing configuration is flat, so it converges slowly."""
    assert any(solutions(mech, rng, starts=1, fixed={q: value % TAU}, tol=1e-8)
               for _ in range(30)), (q, value)


@pytest.mark.parametrize("name, joints", [("spatial-six-bar", ("t6", "t2")),
                                          ("planar-stephenson-six-bar", ("c",))])
def test_reached_ends_close_by_least_squares(name, joints):
    mech, solution = solved(name)
    rng = np.random.default_rng(5)
    for q, v in reached_ends(solution, joints):
        assert_oracle_closes_at(mech, q, v, rng)


@pytest.mark.parametrize("name", ["spatial-six-bar", "cyclohexane", "paper-fig8-loop",
                                  "planar-stephenson-six-bar", "two-loops-sharing-two-joints"])
def test_every_arc_of_every_enclosure_holds_its_reached_ends(name):
    """Reached ends lie in their arc, ordered, and no farther from its ends than
    the arc is wide; every arc holds one (each is a verified configuration's)."""
    _, solution = solved(name)
    sets = enclosures(solution)
    assert set(solution.reached) == set(sets)
    for q, s in sets.items():
        assert len(solution.reached[q]) == len(s)
        for (lo, hi), ends in zip(s, solution.reached[q]):
            assert ends is not None, (q, lo, hi)
            assert lo - 1e-6 <= ends[0] <= ends[1] <= hi + 1e-6, (q, lo, hi, ends)
        assert 0.0 <= tightness(s, solution.reached[q]) <= s.measure() + 1e-6


def test_six_bar_cut_angle_and_t6_ends_are_reached():
    """The six-bar's sets are exact over the rigid cut (``branches``): every end,
    the cut angle a's and t6's (whose enclosure was 0.018 rad loose), is reached."""
    _, solution = solved("spatial-six-bar")
    sets = enclosures(solution)
    assert tightness(sets["a"], solution.reached["a"]) < 1e-9
    assert tightness(sets["t6"], solution.reached["t6"]) < 1e-9


def test_six_bar_t6_reached_end_is_near_the_least_squares_minimum():
    """Least squares cannot close with t6 0.01 below its lowest reached value:
    the reached end is within 0.01 of the truth (the enclosure's end is 0.018 below)."""
    mech, solution = solved("spatial-six-bar")
    (low, _), = solution.reached["t6"]
    rng = np.random.default_rng(3)
    assert not solutions(mech, rng, starts=20, fixed={"t6": low - 0.01}, tol=1e-8)


def test_isolated_fixed_points_are_each_reached():
    """Fig. 8 is rigid: each of the four values of every joint is an isolated
    configuration, built and verified on its own."""
    _, solution = solved("paper-fig8-loop")
    for q, s in enclosures(solution).items():
        assert tightness(s, solution.reached[q]) < 1e-6, q


def test_place_reads_values_in_the_coordinates_of_an_arc():
    through_zero = ArcSet.closed(5.0, 7.0)  # 5 .. 2pi and 0 .. 0.717
    ((lo, hi),) = through_zero.arcs
    assert place(through_zero, lo, hi, 0.5) == pytest.approx(0.5 + TAU)
    assert place(through_zero, lo, hi, 5.5) == pytest.approx(5.5)
    assert place(through_zero, lo, hi, 2.0) is None
    line = IntervalSet.closed(-1.0, 2.0)
    assert place(line, -1.0, 2.0, 1.5) == 1.5
    assert place(line, -1.0, 2.0, 2.5) is None


def test_tightness_is_the_largest_gap_at_an_end_and_none_without_a_value():
    s = ArcSet([(0.0, 1.0), (2.0, 3.0)])
    assert tightness(s, [(0.1, 0.95), (2.0, 2.7)]) == pytest.approx(0.3)
    assert tightness(s, [(0.1, 0.95), None]) is None


def test_approach_steps_towards_both_ends_by_factors_of_ten():
    points = approach(1.0, 2.0)
    assert min(points) == pytest.approx(1.0 + 1e-8) and max(points) == pytest.approx(2.0 - 1e-8)
    assert all(1.0 < p < 2.0 for p in points)
    assert approach(1.0, 1.01) == []


def test_a_fixed_shared_joint_reaches_every_isolated_value():
    """Two loops sharing a and b, with a fixed: rigid, two configurations; the
    exact trajectories at the fixed value reach both (each verified)."""
    mech = solved("two-loops-sharing-two-joints")[0]
    solution = solve(mech, fix={"a": math.radians(90)})
    assert solution.assembles and solution.mobility == 0
    for q, s in enclosures(solution).items():
        assert tightness(s, solution.reached[q]) < 1e-6, q


def test_pictures_at_the_limits_of_an_enclosure_use_the_reached_configurations():
    """``draw --at-limits`` of a cycle: the configurations at the reached ends
    (an enclosure's own ends may be unreachable), each closing the 4x4 loops."""
    from linkage_cli.show import motion

    from .oracles.mechanism import closure_residual

    mech, solution = solved("planar-stephenson-six-bar")
    items = motion.at_limits(mech, solution)
    assert {name for name, _, _ in items} == {j.name for j in mech.joints}
    for name, value, config in items:
        assert closure_residual(mech, config) < 1e-9
        assert abs(math.remainder(config[name] - value, TAU)) < 1e-12
        assert any(ends and any(abs(math.remainder(value - e, TAU)) < 1e-12 for e in ends)
                   for ends in solution.reached[name])


def two_loops(twists, limit=None, limits=None):
    """Two spherical loops sharing joints a and b (as mechanisms/two-loops-sharing-
    two-joints.yaml), with the given twists (degrees) and a's ``limit`` or the
    joints' ``limits`` (degrees)."""
    first = ", ".join(f"{{joint: {q}, twist: {t!r}}}" for q, t in zip("abcd", twists[:4]))
    second = ", ".join(f"{{joint: {q}, twist: {t!r}}}" for q, t in zip("abefg", twists[4:]))
    limits = dict(limits or {}) | ({"a": limit} if limit is not None else {})
    joints = ", ".join(f"{q}: {{limits: [{limits[q][0]!r}, {limits[q][1]!r}]}}" if q in limits
                       else f"{q}: {{}}" for q in "abcdefg")
    return spec.loads(
        f"name: random two loops\nunits: deg\njoints: {{{joints}}}\n"
        f"loops:\n  - name: one\n    links: [{first}]\n  - name: two\n    links: [{second}]\n")


@settings(max_examples=examples(8), derandomize=True, deadline=None)
@given(st.lists(st.floats(25, 80), min_size=9, max_size=9),
       st.tuples(st.floats(0, 180), st.floats(20, 180)))
def test_random_cycles_reach_their_ends_with_closing_configurations(twists, limit):
    """Every reached end of every enclosure comes with a configuration that closes
    both loops (products formed by the oracle) and lies in the joints' limits."""
    from .oracles.mechanism import closure_residual

    mech = two_loops(twists, (limit[0], limit[0] + limit[1]))
    solution = solve(mech)
    if not solution.assembles:
        return
    joints = {j.name: j.limits for j in mech.joints}
    for q, pairs in solution.reached_at.items():
        for pair, ends in zip(pairs, solution.reached[q]):
            assert pair is not None, q
            for config, end in zip(pair, ends):
                assert closure_residual(mech, config) < 1e-9
                assert abs(math.remainder(config[q] - end, TAU)) < 1e-12
                assert all(lim.contains(config[j], 1e-9) for j, lim in joints.items())


SPURIOUS = [49.69868143606601, 36.49623870515585, 66.0842286101068, 58.27833090618536,
            72.40898887063094, 47.185838735510245, 32.29035335445331, 45.048609448248946,
            44.70474623171833]


def test_arcs_without_a_verified_value_that_propagation_excludes_are_dropped():
    """In this cycle the union over blocks of the cut kept two thin arcs of b below
    its range (near where a branch ends) that no configuration reaches: least
    squares cannot close there.  They hold no verified value, propagation proves
    them empty, and they are dropped; what stays still holds all the oracle finds."""
    mech = two_loops(SPURIOUS, (0.0, 113.05608934554157))
    solution = solve(mech)
    sets = enclosures(solution)
    rng = np.random.default_rng(6)
    for b in (0.9865, 1.06):
        assert not sets["b"].contains(b)
        assert not any(solutions(mech, rng, starts=1, fixed={"b": b}, tol=1e-9) for _ in range(20))
    for q, ends in solution.reached.items():
        assert None not in ends, q
    for config in solutions(mech, rng, starts=12):
        for q, s in sets.items():
            if q in config:
                assert s.contains(config[q], 1e-7), (q, config[q])


def test_slivers_beside_a_verified_value_are_joined_to_its_arc():
    """An arc with no verified value is joined to the neighbouring arc whose verified
    value nearest it is within JOIN of its far end (below it, above it, across 0, a
    run of them); a sliver farther away, or beside an arc without verified values,
    stays."""
    c_lo, c_hi, c_mid = {"q": 1.0}, {"q": 2.0}, {"q": 1.5}
    below = ArcSet([(0.9999996, 0.9999997), (0.9999999, 2.0)])
    sets, reached, at = join_slivers({"q": below}, {"q": [None, (1.0, 2.0)]},
                                     {"q": [None, (c_lo, c_hi)]})
    assert list(sets["q"]) == [(0.9999996, 2.0)]
    assert reached["q"] == [(1.0, 2.0)] and at["q"] == [(c_lo, c_hi)]

    above = IntervalSet([(1.0, 2.0000001), (2.0000003, 2.0000005)])
    sets, reached, at = join_slivers({"q": above}, {"q": [(1.0, 2.0), None]},
                                     {"q": [(c_lo, c_hi), None]})
    assert list(sets["q"]) == [(1.0, 2.0000005)] and reached["q"] == [(1.0, 2.0)]

    across = ArcSet([(1e-7, 3.0), (TAU - 4e-7, TAU - 3e-7)])  # the sliver just below 0
    sets, reached, at = join_slivers({"q": across}, {"q": [(4e-7, 3.0), None]},
                                     {"q": [(c_lo, c_mid), None]})
    ((lo, hi),) = sets["q"]
    assert abs(lo - (TAU - 4e-7)) < 1e-12 and abs(hi - TAU - 3.0) < 1e-12
    assert reached["q"] == [(TAU + 4e-7, TAU + 3.0)] and at["q"] == [(c_lo, c_mid)]

    # a run of slivers joins one by one, from the verified arc out
    run = ArcSet([(0.9999990, 0.9999991), (0.9999993, 0.9999994), (0.9999996, 2.0)])
    sets, reached, at = join_slivers({"q": run}, {"q": [None, None, (1.0, 2.0)]},
                                     {"q": [None, None, (c_lo, c_hi)]})
    assert list(sets["q"]) == [(0.9999990, 2.0)] and reached["q"] == [(1.0, 2.0)]

    # a sliver "reached" only at a value of the next arc (placed in it with slack)
    outside = ArcSet([(0.9999996, 0.9999997), (0.9999999, 2.0)])
    sets, reached, at = join_slivers({"q": outside}, {"q": [(1.0, 1.0), (1.0, 2.0)]},
                                     {"q": [(c_lo, c_lo), (c_lo, c_hi)]})
    assert list(sets["q"]) == [(0.9999996, 2.0)] and reached["q"] == [(1.0, 2.0)]

    isolated = ArcSet([(0.9999996, 0.9999997), (0.9999999, 2.0)])  # verified inside: stays
    sets, reached, _ = join_slivers({"q": isolated}, {"q": [(0.9999996, 0.9999996), (1.0, 2.0)]},
                                    {"q": [(c_lo, c_lo), (c_lo, c_hi)]})
    assert sets["q"] == isolated

    far = ArcSet([(1.0 - 2 * JOIN, 1.0 - 1.5 * JOIN), (1.0, 2.0)])
    unverified = ArcSet([(0.9999996, 0.9999997), (0.9999999, 2.0)])
    for s, ends in ((far, [None, (1.0, 2.0)]), (unverified, [None, None])):
        sets, reached, _ = join_slivers({"q": s}, {"q": ends}, {"q": [None, (c_lo, c_hi)]})
        assert sets["q"] == s and reached["q"] == ends


FOLD = [34.72527086310141, 68.0, 72.15917339760003, 27.0, 32.77355015880691, 68.0, 27.0, 43.0,
        30.0]


def test_a_sliver_at_a_fold_of_the_cut_is_joined_and_every_arc_is_reached():
    """Found by a random sweep: a's enclosure had a sliver 1.6e-7 wide, 7e-7 below its
    arc, where its branch ends (b, c and d had one each beside theirs).  Least squares
    cannot close there; propagation cannot exclude it.  Joined, every arc holds
    verified values, and what least squares finds is still inside.  (Since the loops
    are rigid once a is fixed, the scan's proofs come from closed forms on intervals
    (``rigid_cut``) and leave no sliver: a's end is its verified value, least squares
    closes from 1e-8 above it and not 1e-7 below.)"""
    mech = two_loops(FOLD, (19.0, 87.0))
    solution = solve(mech)
    sets = enclosures(solution)
    for q in "abcd":  # c's sliver was "reached" only at values of its next arc
        assert len(sets[q]) == 1, (q, sets[q])
    for q, ends in solution.reached.items():
        assert None not in ends, q
        assert tightness(sets[q], ends) is not None
    lo = sets["a"].arcs[0][0]
    assert solution.reached["a"][0][0] - lo <= JOIN
    rng = np.random.default_rng(2)
    assert not any(solutions(mech, rng, starts=1, fixed={"a": lo - 1e-7}, tol=1e-9)
                   for _ in range(10))
    for config in solutions(mech, rng, starts=10):
        for q, s in sets.items():
            if q in config:
                assert s.contains(config[q], 1e-7), (q, config[q])


FOLD_FARTHER = [15.568244491610198, 67.11934868396094, 92.25235575280581, 78.17964890813494,
                93.84429922026429, 98.44713251475234, 34.0117932017815, 40.19564562862976,
                61.523780417860074]


def test_slivers_up_to_join_from_the_last_verified_value_are_joined():
    """Found by a random sweep: slivers of a and b 1.5e-6 past their last verified
    values, where least squares cannot close.  Joined, every arc is reached, and the
    report says how far past the truth the ends may be.  (The loops are rigid once a
    is fixed: the scan's proofs now come from closed forms on intervals, ``rigid_cut``,
    and leave no sliver; a's end lies within 1e-7 of its verified value, least
    squares closes 5e-8 inside it and not 5e-8 outside.)"""
    mech = two_loops(FOLD_FARTHER)
    solution = solve(mech)
    sets = enclosures(solution)
    assert len(sets["a"]) == 4 and len(sets["b"]) == 3
    for q, ends in solution.reached.items():
        assert None not in ends, q
    lo, hi = sets["a"].arcs[0]
    assert tightness(sets["a"], solution.reached["a"]) < JOIN
    rng = np.random.default_rng(3)
    assert not any(solutions(mech, rng, starts=1, fixed={"a": hi + 5e-8}, tol=1e-9)
                   for _ in range(10))


BETWEEN_TRAJECTORIES = [35.44584836745844, 64.84715929410675, 37.046007597967865,
                        50.61606698413621, 26.14126250279608, 92.3514497868223,
                        45.07164203602701, 53.94368385009736, 64.58464562355725]


def test_an_arc_between_the_traced_trajectories_gets_a_witness_of_its_own():
    """Found by a random sweep: g crosses [158.44, 158.64] degrees (from its limit)
    between two traced values of the cut, so no trajectory reached that arc.  Least
    squares closes inside it; its own witness now reaches it and closes the loops."""
    from .oracles.mechanism import closure_residual

    g_limit = (158.4449684585796, 211.40438816757538)
    mech = two_loops(BETWEEN_TRAJECTORIES, limits={"g": g_limit})
    solution = solve(mech)
    arc = enclosures(solution)["g"].arcs[0]
    assert arc[1] - arc[0] < 0.01
    ends, pair = solution.reached["g"][0], solution.reached_at["g"][0]
    assert ends is not None
    for config, end in zip(pair, ends):
        assert closure_residual(mech, config) < 1e-9
        # within ATOL of the arc: a limit is met within ATOL (``ArcSet.contains``), and
        # the exact sets' configuration at an end where g meets its limit may lie there
        assert arc[0] - ATOL <= config["g"] <= arc[1] + ATOL and abs(config["g"] - end) < 1e-12
        assert math.radians(g_limit[0]) - 1e-9 <= config["g"] <= math.radians(g_limit[1]) + 1e-9
    rng = np.random.default_rng(4)
    assert any(solutions(mech, rng, starts=1, fixed={"g": arc[0] + 1e-4}, tol=1e-9)
               for _ in range(10))


@settings(max_examples=examples(6), derandomize=True, deadline=None)
@given(st.lists(st.floats(25, 80), min_size=9, max_size=9), st.sampled_from("abcdefg"))
def test_random_cycles_assemble_with_a_joint_fixed_at_a_witness_value(twists, joint):
    """A joint fixed at its value in a verified configuration leaves a rigid cycle
    that must assemble (the configuration itself closes).  Rigid cycles once made
    propagation split arcs without end, or the witness miss the configuration."""
    from .oracles.mechanism import closure_residual

    mech = two_loops(twists, (0.0, 180.0))
    free = solve(mech)
    if not free.assembles:
        return
    assert closure_residual(mech, free.witness) < 1e-9
    fixed = solve(mech, fix={joint: free.witness[joint]})
    assert fixed.assembles and fixed.residual < 1e-9, joint
    assert abs(math.remainder(fixed.witness[joint] - free.witness[joint], TAU)) < 1e-9


LIMIT_AT_A_FOLD = """name: random Stephenson six-bar (sweep find)
units: deg
joints: {o1: {limits: [117.8468279841847, 224.80945359080397]}, a: {}, b: {}, o2: {}, c: {},
         d: {limits: [324.36883555038276, 405.8318836029732]}, o4: {}}
loops:
  - name: four-bar
    links: [{joint: o1, length: 1.027758324672403}, {joint: a, length: 0.8514334816245732},
            {joint: b, length: 1.8956127008715815}, {joint: o2, length: 3.15436882540744}]
  - name: five-bar
    links: [{joint: -o2, angle: 125.74273764329351, length: 2.6576600676968267},
            {joint: -b, angle: 22.700818627906173, length: 1.6977964722526355},
            {joint: c, length: 3.2688750371989483}, {joint: d, length: 1.8824632938645085},
            {joint: o4, length: 0.8977097279197274}]
"""


def test_an_end_where_a_limit_meets_a_fold_keeps_every_reachable_value():
    """Found by benchmarks/sweep_cycles.py: d reaches its upper limit where o2 is
    almost stationary in b.  Least squares closes the loops at a = 6.245953508 with
    every limit held (checked to 40 digits with mpmath: d is 5.9e-12 inside its
    limit), but a's enclosure started 1.05e-7 above, b's ended 6.6e-8 below the
    configuration's b.  The cause: with b in [1.1831228, 1.1831229] the four-bar's
    projection onto o2, an arc 1.6e-9 wide, came out as its low end (the merging
    of candidates within 4*ATOL kept the first only), and the five-bar then pinned
    b to a point.  Merged candidates now keep their span."""
    from .oracles.mechanism import closure_residual

    mech = spec.loads(LIMIT_AT_A_FOLD)
    rng = np.random.default_rng(0)
    found = [c for _ in range(40)
             for c in solutions(mech, rng, starts=1, fixed={"a": 6.245953508}, tol=1e-13)]
    assert found and closure_residual(mech, found[0]) < 1e-14
    sets = enclosures(solve(mech))
    for q in ("a", "b", "o1"):
        assert sets[q].contains(found[0][q], 1e-9), (q, found[0][q], sets[q])


@settings(max_examples=200, derandomize=True, deadline=None)
@given(st.lists(st.tuples(st.floats(0, 2 * math.pi), st.floats(0, 3)), min_size=1, max_size=3),
       st.lists(st.floats(-7, 14), min_size=0, max_size=30))
def test_nearest_ends_keeps_the_values_reached_ends_would_try(arcs, values):
    """Per arc, the TRIES values nearest each end among those ``place`` puts inside it."""
    s = ArcSet((a, a + w) for a, w in arcs)
    kept = set(nearest_ends(s, np.array(values, dtype=float)).tolist())
    for lo, hi in s:
        inside = sorted((at, i) for i, v in enumerate(values)
                        if (at := place(s, lo, hi, v)) is not None)
        for _, i in inside[:TRIES] + inside[-TRIES:]:
            assert i in kept
