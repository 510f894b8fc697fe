"""Planar loops (method notes §8b) against closed forms and a numerical oracle.

Closed forms: Grashof's theorem for four-bars, the rocker's extreme angles from
the two positions where crank and coupler line up (coordinates by circle
intersection), the slider-crank's stroke.  Oracle: least squares over the
4x4 loop products (``oracles.mechanism``), which knows nothing of polygons.
"""

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from linkage_cli.geometry.equation import Factor, normalize
from linkage_cli.geometry.grashof import classify
from linkage_cli.geometry.planar import split_rigid
from linkage_cli.mechanism import spec
from linkage_cli.mechanism.closure import residual
from linkage_cli.mechanism.errors import UnsupportedMechanism
from linkage_cli.mechanism.reduction import loop_equation
from linkage_cli.solving.solver import solve

from .conftest import examples
from .examples import solved
from .oracles.mechanism import closure_residual, solutions
from .test_graph import assert_every_arc_has_a_witness

EXAMPLES = Path(__file__).resolve().parents[1] / "mechanisms"
TAU = 2 * math.pi


def sets_of(solution):
    return {r.joint.name: r.feasible for r in solution.joints}


def four_bar(lengths, limits=None, units="rad"):
    limits = limits or {}
    joints = ", ".join(f"j{k}: {{limits: {list(limits[k])}}}" if k in limits else f"j{k}: {{}}"
                       for k in range(4))
    links = ", ".join(f"{{joint: j{k}, length: {a!r}}}" for k, a in enumerate(lengths))
    return spec.loads(f"name: four-bar\nunits: {units}\njoints: {{{joints}}}\n"
                      f"loops:\n  - name: fb\n    links: [{links}]\n")


def slider_crank(r, rod, e, stroke=None):
    lim = f", limits: {list(stroke)}" if stroke else ""
    return spec.loads(
        "name: slider-crank\nunits: deg\n"
        f"joints: {{crank: {{}}, rod: {{}}, pin: {{}}, s: {{type: prismatic{lim}}}}}\n"
        "loops:\n  - links:\n"
        f"      - {{joint: crank, length: {r!r}}}\n      - {{joint: rod, length: {rod!r}}}\n"
        "      - {joint: pin}\n      - {joint: s, slide: length}\n"
        f"      - {{angle: 90, length: {e!r}}}\n      - {{angle: 90}}\n")


# ---------------------------------------------------------------------------
# closed forms


@settings(max_examples=40, derandomize=True, deadline=None)
@given(st.lists(st.floats(0.3, 4.0), min_size=4, max_size=4))
def test_which_joints_turn_fully_follows_grashof(lengths):
    """Grashof: if s + l < p + q the two joints of the shortest link, and only they,
    turn fully; if s + l > p + q no joint does."""
    ordered = sorted(lengths)
    gap = ordered[0] + ordered[3] - ordered[1] - ordered[2]
    if abs(gap) < 1e-6 or 2 * max(lengths) >= sum(lengths) - 1e-6:
        return  # change points and (nearly) unassemblable bars: exercised below
    solution = solve(four_bar(lengths))
    assert solution.assembles
    full = {q for q, s in sets_of(solution).items() if s.is_full()}
    k = min(range(4), key=lambda i: lengths[i])
    expected = {f"j{k}", f"j{(k + 1) % 4}"} if gap < 0 else set()
    assert full == expected
    assert solution.residual < 1e-9


def test_grashof_type_depends_on_where_the_shortest_link_is():
    assert classify((1.5, 4.5, 3.5, 4)) == "crank-rocker"
    assert classify((4.5, 3.5, 1.5, 4)) == "crank-rocker"
    assert classify((3, 4.5, 3.5, 1.5)) == "double-crank"
    assert classify((3, 1.5, 3.5, 4)) == "double-rocker"
    assert classify((4, 3, 5, 2.5)) == "double-rocker"  # non-Grashof
    assert classify((2, 1, 2, 1)) == "change point"
    assert classify((1, 3, 2, 2)) == "change point"


def rocker_extremes(crank, coupler, rocker, ground):
    """Exterior angles at the rocker pivot P3 (from link P2->P3 to P3->P0) when crank
    and coupler line up (|P0 P2| = coupler -+ crank), P2 above the ground line."""
    out = []
    for d in (coupler - crank, coupler + crank):
        x = (rocker ** 2 - d ** 2 + ground ** 2) / (2 * ground)
        p2 = np.array([x, math.sqrt(rocker ** 2 - x ** 2)])
        incoming = -p2  # P3 - P2 with P3 at the origin
        outgoing = np.array([ground, 0.0])  # P0 - P3
        cross = incoming[0] * outgoing[1] - incoming[1] * outgoing[0]
        out.append(math.atan2(cross, incoming @ outgoing) % TAU)
    return sorted(out)


@pytest.mark.parametrize("lengths", [(1.5, 4.5, 3.5, 4.0), (1.0, 3.2, 2.5, 3.0), (0.7, 2.0, 2.2, 2.4)])
def test_rocker_swings_between_the_lined_up_positions(lengths):
    lo, hi = rocker_extremes(*lengths)
    mech = four_bar(lengths)
    branch = {3: ((lo + hi) / 2 - 1.0, (lo + hi) / 2 + 1.0)}  # one assembly mode
    assert hi - lo < 2.0
    solution = solve(four_bar(lengths, branch))
    ((got_lo, got_hi),) = sets_of(solution)["j3"].arcs
    assert got_lo == pytest.approx(lo, abs=1e-9) and got_hi == pytest.approx(hi, abs=1e-9)
    both = sets_of(solve(mech))["j3"]  # the mirror assembly mode: the reflected arc
    assert both.contains(TAU - lo) and both.contains(TAU - hi) and len(both) == 2


@settings(max_examples=25, derandomize=True, deadline=None)
@given(st.floats(0.2, 2.0), st.floats(0.2, 3.0), st.floats(0.0, 1.0))
def test_slider_stroke_is_the_closed_form(r, extra, e_fraction):
    rod = r + extra
    e = e_fraction * (rod - r) * 0.999
    inner = math.sqrt((rod - r) ** 2 - e ** 2)
    outer = math.sqrt((rod + r) ** 2 - e ** 2)
    stroke = sets_of(solve(slider_crank(r, rod, e)))["s"]
    expected = [(-outer, -inner), (inner, outer)] if inner > 1e-9 else [(-outer, outer)]
    assert len(stroke) == len(expected)
    for (lo, hi), (elo, ehi) in zip(stroke, expected):
        assert lo == pytest.approx(elo, abs=1e-9) and hi == pytest.approx(ehi, abs=1e-9)


def test_a_limited_stroke_stops_the_crank():
    mech = spec.load(EXAMPLES / "planar-slider-crank.yaml")
    solution = solve(mech)
    sets = sets_of(solution)
    assert not sets["crank"].is_full()
    assert len(sets["stroke"]) == 1
    assert sets["stroke"].intervals[0] == pytest.approx((2.5, 3.9), abs=1e-12)
    found = solutions(mech, np.random.default_rng(4), starts=40)
    assert found
    for config in found:
        assert all(sets[q].contains(v, 1e-7) for q, v in config.items())
    assert_every_arc_has_a_witness(mech, sets)
    assert_every_end_point_is_reached(mech, sets)


# ---------------------------------------------------------------------------
# the numerical oracle on random planar loops with limits


@st.composite
def planar_loops(draw):
    n = draw(st.integers(4, 5))
    lengths = [draw(st.floats(0.5, 3.0)) for _ in range(n)]
    slider = draw(st.integers(-1, n - 1))  # -1: no slider
    joints, links = [], []
    for k in range(n):
        lim = ""
        if draw(st.booleans()):
            lo = draw(st.floats(0, 300))
            lim = f"limits: [{lo:.6g}, {lo + draw(st.floats(30, 200)):.6g}]"
        joints.append(f"q{k}: {{{lim}}}")
        links.append(f"{{joint: q{k}, length: {lengths[k]:.6g}}}")
    if slider >= 0:
        lo = draw(st.floats(-2.0, 2.0))
        joints.append(f"s: {{type: prismatic, limits: [{lo:.6g}, {lo + draw(st.floats(0.3, 3)):.6g}]}}")
        links.insert(slider + 1, f"{{joint: s, slide: length, angle: {draw(st.floats(0, 180)):.6g}}}")
        links.insert(slider + 2, f"{{angle: {draw(st.floats(0, 360)):.6g}, length: "
                                 f"{draw(st.just(0.0) | st.floats(1e-3, 1.0)):.6g}}}")
    return ("name: random planar loop\nunits: deg\njoints: {" + ", ".join(joints)
            + "}\nloops:\n  - links: [" + ", ".join(links) + "]\n")


@settings(max_examples=examples(8), derandomize=True, deadline=None)
@given(planar_loops())
def test_random_planar_loops_agree_with_least_squares(text):
    mech = spec.loads(text)
    solution = solve(mech)
    sets = sets_of(solution)
    found = solutions(mech, np.random.default_rng(3), starts=25)
    if not solution.assembles:
        assert found == []
        return
    for config in found:  # nothing the oracle reaches is missing
        for q, v in config.items():
            assert sets[q].contains(v, 1e-6), (q, v, sets[q])
    assert residual(mech, solution.witness) < 1e-9
    assert_every_arc_has_a_witness(mech, sets)
    assert_every_end_point_is_reached(mech, sets)


def assert_every_end_point_is_reached(mech, sets):
    """Nothing unreachable is included at the ends: the mechanism closes with each
    joint fixed at each end point of its set (witness checked by the oracle's product)."""
    for q, s in sets.items():
        for end in s.endpoints():
            fixed = solve(mech, fix={q: end})
            assert fixed.assembles, (q, end)
            assert closure_residual(mech, fixed.witness) < 1e-9


@pytest.mark.parametrize("name", ["planar-watt-six-bar", "planar-stephenson-six-bar"])
def test_six_bars_agree_with_least_squares(name):
    """Watt (loops sharing one joint: a chain, exact) and Stephenson (sharing two:
    a cycle, an enclosure) six-bars against the oracle over both loops."""
    mech, solution = solved(name)
    sets = sets_of(solution)
    assert solution.assembles and closure_residual(mech, solution.witness) < 1e-9
    assert all(r.exact for r in solution.joints) == (name == "planar-watt-six-bar")
    found = solutions(mech, np.random.default_rng(5), starts=30)
    assert len(found) >= 3
    for config in found:
        for q, v in config.items():
            assert sets[q].contains(v, 1e-6), (q, v, sets[q])
    assert_every_arc_has_a_witness(mech, sets)
    if name == "planar-watt-six-bar":
        assert_every_end_point_is_reached(mech, sets)


# ---------------------------------------------------------------------------
# normal form in the plane


@settings(max_examples=50, derandomize=True, deadline=None)
@given(st.lists(st.tuples(st.sampled_from("xzy"), st.floats(-4, 4)), min_size=1, max_size=6))
def test_a_rigid_planar_stretch_is_turn_step_turn(steps):
    """Planar eq. 20: prod(steps) = Rx(u) Tz(d) Rx(w), checked with 4x4 transforms."""
    from linkage_cli.geometry.rotations import rx4, tz4

    def ty4(h):
        m = np.eye(4)
        m[1, 3] = h
        return m

    product = np.eye(4)
    for axis, v in steps:
        product = product @ {"x": rx4, "z": tz4, "y": ty4}[axis](v)
    u, d, w = split_rigid(steps)
    assert d >= 0
    assert np.allclose(rx4(u) @ tz4(d) @ rx4(w), product, atol=1e-12)


@settings(max_examples=50, derandomize=True, deadline=None)
@given(st.lists(st.tuples(st.sampled_from("xz"), st.floats(-4, 4)), min_size=0, max_size=4),
       st.lists(st.tuples(st.sampled_from("xz"), st.floats(-4, 4)), min_size=0, max_size=4),
       st.floats(-3, 3))
def test_a_stretch_with_a_slider_keeps_its_product(before, after, value):
    """Normal form of ``... Tz(q) ...`` between two joints: the product at every slider
    value is unchanged (4x4 matrices of the written factors against the equation's)."""
    factors = ([Factor("x", (("a", 1),), 0.3)] + [Factor(a, (), v) for a, v in before]
               + [Factor("z", (("s", 1),), 0.5)] + [Factor(a, (), v) for a, v in after]
               + [Factor("x", (("b", 1),), -0.2), Factor("z", (), 1.3)])
    eq = normalize(factors, planar=True)
    values = {"a": 0.7, "b": -1.1, "s": value}
    from linkage_cli.geometry.rotations import rx4, tz4
    product = np.eye(4)
    for f in factors:
        arg = f.const + sum(sign * values[q] for q, sign in f.terms)
        product = product @ (rx4(arg) if f.axis == "x" else tz4(arg))
    m = eq.matrix(values)
    assert np.allclose(m[:2, :2], product[1:3, 1:3], atol=1e-12)
    assert np.allclose(m[:2, 2], product[1:3, 3], atol=1e-12)


def test_twists_of_180_reverse_the_axes():
    """A four-bar written with two twists of 180° is the same planar linkage."""
    plain = four_bar((1.5, 4.5, 3.5, 4.0))
    flipped = spec.loads(
        "name: f\nunits: rad\njoints: {j0: {}, j1: {}, j2: {}, j3: {}}\nloops:\n  - links: "
        "[{joint: j0, length: 1.5, twist: pi}, {joint: -j1, length: 4.5, twist: pi},"
        " {joint: j2, length: 3.5}, {joint: j3, length: 4.0}]\n")
    a, b = sets_of(solve(plain)), sets_of(solve(flipped))
    for q in a:
        assert a[q].measure() == pytest.approx(b[q].measure(), abs=1e-9)
    assert closure_residual(flipped, solve(flipped).witness) < 1e-9


def test_offsets_along_the_axes_must_cancel():
    text = ("name: f\nunits: deg\njoints: {a: {}, b: {}, c: {}, d: {}}\nloops:\n  - links: "
            "[{joint: a, length: 1.5, offset: 0.2}, {joint: b, length: 4.5},"
            " {joint: c, length: 3.5, offset: %s}, {joint: d, length: 4}]\n")
    assert solve(spec.loads(text % "-0.2")).assembles
    assert not solve(spec.loads(text % "0.3")).assembles


# ---------------------------------------------------------------------------
# outside the planar method: clear refusals


def refusal(text):
    with pytest.raises(UnsupportedMechanism) as info:
        loop_equation(spec.loads(text).loops[0])
    return str(info.value)


def test_an_almost_planar_loop_is_refused_by_name():
    message = refusal("name: f\nunits: deg\njoints: {a: {}, b: {}, c: {}, d: {}}\nloops:\n"
                      "  - name: nearly\n    links: [{joint: a, length: 1.5, twist: 0.01},"
                      " {joint: b, length: 4.5}, {joint: c, length: 3.5}, {joint: d, length: 4}]\n")
    assert "loop 'nearly'" in message and "almost but not quite planar" in message


def test_two_sliders_in_one_loop_are_refused():
    message = refusal("name: f\nunits: deg\njoints: {a: {}, b: {}, s: {type: prismatic},"
                      " t: {type: prismatic}}\nloops:\n  - name: yoke\n    links: "
                      "[{joint: a, length: 1}, {joint: s, slide: length}, {joint: b, angle: 90},"
                      " {joint: t, slide: length}]\n")
    assert "loop 'yoke'" in message and "2 sliders" in message


def test_a_slider_along_the_axes_of_a_planar_loop_is_refused():
    message = refusal("name: f\nunits: deg\njoints: {a: {}, b: {}, c: {}, s: {type: prismatic}}"
                      "\nloops:\n  - name: odd\n    links: [{joint: a, length: 1}, {joint: b,"
                      " length: 2}, {joint: c, length: 2}, {joint: s}]\n")
    assert "slides along the revolute axes" in message and "slide: length" in message


FLAT_AT_AN_END = """name: flat at an end
units: deg
joints: {q0: {}, q1: {limits: [0.0001, 30.0001]}, q2: {}, q3: {}, q4: {}}
loops:
  - links: [{joint: q0, length: 1.9}, {joint: q1, length: 2.00001}, {joint: q2, length: 0.5},
            {joint: q3, length: 1.85123}, {joint: q4, length: 2.58204}]
"""


def test_a_joint_fixed_at_an_end_where_the_loop_is_flat_still_assembles():
    """q4's lowest value is reached with q1 at its limit 0.0001 deg, the loop nearly
    flat there: pinned at exactly that end, the closed forms missed the configuration
    by rounding and the mechanism was said not to assemble with q4 outside a set that
    holds the value (found by hypothesis).  Now it is solved with the value widened by
    1e-7: it assembles, the witness closes the oracle's product, every configuration
    least squares finds with q4 there lies in the sets, and they say they are not exact."""
    mech = spec.loads(FLAT_AT_AN_END)
    low = sets_of(solve(mech))["q4"].arcs[0][0]
    fixed = solve(mech, fix={"q4": low})
    assert fixed.assembles and fixed.fix_widened_by > 0
    assert closure_residual(mech, fixed.witness) < 1e-9
    assert abs(fixed.witness["q4"] - low) <= fixed.fix_widened_by
    sets = sets_of(fixed)
    assert sets["q4"] == type(sets["q4"]).point(low)
    assert not any(r.exact for r in fixed.joints if r.joint.name != "q4")
    found = solutions(mech, np.random.default_rng(5), starts=20, fixed={"q4": low})
    for config in found:
        for q, v in config.items():
            assert sets[q].contains(v, 1e-6), (q, v, sets[q])


def test_a_fixed_value_just_outside_the_set_is_still_refused():
    mech = spec.loads(FLAT_AT_AN_END)
    low = sets_of(solve(mech))["q4"].arcs[0][0]
    refused = solve(mech, fix={"q4": low - 1e-6})
    assert not refused.assembles and refused.blocked_by[0] == "q4"


# ---------------------------------------------------------------------------
# the witness shown: uncrossed, away from folds


def planar_loop(lengths):
    joints = ", ".join(f"j{k}: {{}}" for k in range(len(lengths)))
    links = "\n".join(f"      - {{joint: j{k}, length: {a!r}}}" for k, a in enumerate(lengths))
    return spec.loads(f"name: loop\nunits: rad\njoints: {{{joints}}}\nloops:\n  - links:\n"
                      f"{links}\n", "loop.yaml")


def crossing_pairs(mechanism, values):
    """Pairs of non-adjacent bars of the drawn loop (``motion.planar_points``) that
    cross: segment intersection by orientations, written here."""
    from linkage_cli.show.motion import planar_points

    _, links = planar_points(mechanism.loops[0], values)
    bars = [(a, b) for a, b, _, _ in links]

    def orient(p, q, r):
        return np.sign((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]))

    n = len(bars)
    return [(i, j) for i in range(n) for j in range(i + 2, n) if (i, j) != (0, n - 1)
            and orient(*bars[j], bars[i][0]) * orient(*bars[j], bars[i][1]) < 0
            and orient(*bars[i], bars[j][0]) * orient(*bars[i], bars[j][1]) < 0]


@settings(max_examples=40, derandomize=True, deadline=None)
@given(st.lists(st.floats(1.0, 4.0), min_size=4, max_size=6))
def test_the_witness_of_a_planar_loop_is_not_crossed(lengths):
    """Random planar loops of 4 to 6 bars: the witness closes and no two bars of its
    picture cross (a crossed polygon was the first construction for about one loop
    in seven)."""
    if 2 * max(lengths) >= sum(lengths) - 1e-6:
        return  # does not assemble, or only flat
    mechanism = planar_loop(lengths)
    solution = solve(mechanism)
    assert solution.assembles and residual(mechanism, solution.witness) < 1e-9
    assert crossing_pairs(mechanism, solution.witness) == []


def test_the_witness_is_not_at_another_joint_s_fold():
    """A four-bar whose rocker j0 swings symmetrically about pi: the middle of j0's
    range puts j0's bars in line and j2 at an end of its range (a fold, where the
    first construction stopped); the witness keeps every joint away from the ends of
    its exact set."""
    lengths = (2.91088506, 1.80936014, 1.12292057, 1.04958291)
    solution = solve(planar_loop(lengths))
    for q, s in sets_of(solution).items():
        if not s.is_full():
            v = solution.witness[q]
            assert min(abs(math.remainder(v - e, 2 * math.pi)) for e in s.endpoints()) > 0.05, q
