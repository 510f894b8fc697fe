"""Closed forms on intervals (``rigid_cut``) against the functions at points inside
them (numpy, rotation matrices) and against configurations built one value of the
cut at a time, each checked by its equations' residuals."""

import math

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from linkage_cli.geometry.arcs import TAU, ArcSet
from linkage_cli.geometry.equation import solve_triangle
from linkage_cli.geometry.rotations import decompose_xzx, rx, rz
from linkage_cli.mechanism import spec
from linkage_cli.mechanism.reduction import mechanism_equations
from linkage_cli.solving import cut_rows, cycles, graph, rigid_cut
from linkage_cli.solving import intervals as iv

from .test_spatial import EXAMPLES, seven_r_loops


def on_circle(value: float, lo: float, hi: float, tol: float = 1e-12) -> bool:
    """Whether the angle lies in the circular interval [lo, hi]."""
    if hi - lo >= TAU:
        return True
    d = (value - lo) % TAU
    return d <= hi - lo + tol or d >= TAU - tol


def pair(lo: float, hi: float):
    return np.array([lo]), np.array([hi])


def side(lo: float, hi: float):
    """A side of the rows (cos, sin, angles) over the angles [lo, hi]."""
    return iv.Side.of_angles(pair(lo, hi))


intervals = st.tuples(st.floats(-10, 10), st.floats(0, 7))
fractions = st.lists(st.floats(0, 1), min_size=1, max_size=8)
sides = st.tuples(st.floats(0.01, math.pi - 0.01), st.floats(0, 0.3))


@settings(max_examples=200, derandomize=True, deadline=None)
@given(intervals, fractions)
def test_cos_and_sin_of_an_interval_hold_every_value_and_no_more(interval, fracs):
    lo, width = interval
    c, s = iv.cos_sin(pair(lo, lo + width))
    for f in fracs:
        t = lo + f * width
        assert c[0][0] <= math.cos(t) <= c[1][0]
        assert s[0][0] <= math.sin(t) <= s[1][0]
    # the image, not more: within a grid step (both are 1-Lipschitz) of a dense sample
    grid = np.linspace(lo, lo + width, 20001)
    for (low, high), values in ((c, np.cos(grid)), (s, np.sin(grid))):
        assert values.min() - width / 20000 - 1e-12 <= low[0] <= values.min()
        assert values.max() <= high[0] <= values.max() + width / 20000 + 1e-12


@settings(max_examples=100, derandomize=True, deadline=None)
@given(st.floats(-10, 10))
def test_cos_and_sin_of_a_constant_are_floats_about_it(t):
    (clo, chi), (slo, shi) = iv.cos_sin((t, t))
    assert all(isinstance(v, float) for v in (clo, chi, slo, shi))
    assert clo <= math.cos(t) <= chi and chi - clo < 1e-12
    assert slo <= math.sin(t) <= shi and shi - slo < 1e-12


@settings(max_examples=200, derandomize=True, deadline=None)
@given(st.tuples(st.floats(-3, 3), st.floats(0, 2)), st.tuples(st.floats(-3, 3), st.floats(0, 2)),
       fractions, fractions)
def test_arithmetic_on_intervals_holds_every_result(a, b, fa, fb):
    x, y = pair(a[0], a[0] + a[1]), pair(b[0], b[0] + b[1])
    for f, g in zip(fa, fb):
        p, q = a[0] + f * a[1], b[0] + g * b[1]
        for (lo, hi), value in ((iv.add(x, y), p + q), (iv.sub(x, y), p - q),
                                (iv.mul(x, y), p * q)):
            assert lo[0] <= value <= hi[0]


@settings(max_examples=300, derandomize=True, deadline=None)
@given(st.tuples(st.floats(-2, 2), st.floats(0, 1.5)), st.tuples(st.floats(-2, 2), st.floats(0, 1.5)),
       fractions, fractions)
def test_atan2_of_a_box_holds_the_angle_of_every_point(x, y, fx, fy):
    lo, hi = iv.atan2(pair(y[0], y[0] + y[1]), pair(x[0], x[0] + x[1]))
    for f, g in zip(fx, fy):
        px, py = x[0] + f * x[1], y[0] + g * y[1]
        if px or py:
            assert on_circle(math.atan2(py, px), lo[0], hi[0])


@settings(max_examples=200, derandomize=True, deadline=None)
@given(st.tuples(st.floats(-1.5, 1.5), st.floats(0, 1)), fractions)
def test_acos_holds_every_angle_and_says_which_rows_have_one(c, fracs):
    (lo, hi), closes = iv.acos(pair(c[0], c[0] + c[1]))
    inside = [c[0] + f * c[1] for f in fracs if -1 <= c[0] + f * c[1] <= 1]
    assert closes[0] or not inside
    for v in inside:
        assert lo[0] <= math.acos(v) <= hi[0]


@settings(max_examples=300, derandomize=True, deadline=None)
@given(sides, sides, intervals, fractions)
def test_pinning_on_intervals_holds_the_matrix_decomposition_of_every_point(a, b, t, fracs):
    """``Rz(a) Rx(t) Rz(b) = Rx(u) Rz(p) Rx(w)``: u, p, w read from the matrix
    (``decompose_xzx``) lie in the intervals for every a, b, t inside theirs."""
    p, u, w = iv.pin(side(a[0], min(a[0] + a[1], math.pi)),
                             side(b[0], min(b[0] + b[1], math.pi)), pair(t[0], t[0] + t[1]))
    (plo, phi), (clo, chi), (slo, shi) = p.angles(), p.cos, p.sin
    for f in fracs:
        sa, sb = min(a[0] + f * a[1], math.pi), min(b[0] + (1 - f) * b[1], math.pi)
        uu, pp, ww = decompose_xzx(rz(sa) @ rx(t[0] + f * t[1]) @ rz(sb))
        assert plo[0] - 1e-12 <= pp <= phi[0] + 1e-12
        assert clo[0] - 1e-12 <= math.cos(pp) <= chi[0] + 1e-12
        assert slo[0] - 1e-12 <= math.sin(pp) <= shi[0] + 1e-12
        if 1e-6 < pp < math.pi - 1e-6:  # else the split of u and w is free
            assert on_circle(uu, u[0][0], u[1][0], 1e-9)
            assert on_circle(ww, w[0][0], w[1][0], 1e-9)


@settings(max_examples=300, derandomize=True, deadline=None)
@given(st.floats(-1.0, 1.0), st.floats(0.0, 2.0), st.floats(0.0, 1.0),
       st.sampled_from([1.0, 1e-6, 1e-12]), fractions)
def test_a_side_of_its_cosine_holds_the_sine_of_every_angle_there(c, w, near, scale, fracs):
    """``_Side.of_cosine``: for every cosine in the interval (some within 1e-12 of
    +-1, where ``1 - c*c`` loses every digit), the sine of its angle in [0, pi] lies in
    the sine's interval, and the angle in ``angles``."""
    lo = max(-1.0, 1.0 - near * scale) if c > 0 else c
    hi = min(1.0, lo + w * scale)
    s = iv.Side.of_cosine(pair(lo, hi))
    (slo, shi), (alo, ahi) = s.sin, s.angles()
    for f in fracs + [0.0, 1.0]:
        angle = math.acos(lo + f * (hi - lo))
        assert slo[0] - 1e-15 <= math.sin(angle) <= shi[0] + 1e-15
        assert alo[0] - 1e-15 <= angle <= ahi[0] + 1e-15


@settings(max_examples=300, derandomize=True, deadline=None)
@given(sides, sides, sides, fractions)
def test_a_triangle_on_intervals_holds_both_configurations_of_every_point(x, y, z, fracs):
    from linkage_cli.geometry.equation import Equation, Vertex

    box = [side(s[0], min(s[0] + s[1], math.pi)) for s in (x, y, z)]
    angles, closes = iv.triangle(box, 1)
    for f in fracs:
        point = tuple(min(s[0] + f * s[1], math.pi - 1e-9) for s in (x, y, z))
        eq = Equation(tuple(Vertex(((q, 1),), 0.0) for q in "uvw"), point)
        for config in solve_triangle(eq) or []:
            rows = [r for r in (0, 1) if all(on_circle(v, lo[r], hi[r], 1e-9)
                                              for v, (lo, hi) in zip(config, angles))]
            assert rows and all(closes[r] for r in rows), (point, config)


@settings(max_examples=200, derandomize=True, deadline=None)
@given(intervals, st.lists(st.tuples(st.floats(0, TAU), st.floats(0, 3)), min_size=1, max_size=3),
       fractions)
def test_a_domain_cuts_an_interval_to_a_hull_of_what_it_keeps(interval, arcs, fracs):
    lo, width = interval
    domain = ArcSet((a, a + w) for a, w in arcs)
    (clo, chi), meets = iv.clip(pair(lo, lo + width), domain)
    for f in fracs:
        t = lo + f * width
        if domain.contains(t, 0.0):
            assert meets[0] and on_circle(t, clo[0], chi[0], 1e-9)


def assert_rows_hold_every_configuration(mech, blocks: int, seed: int):
    reduced = mechanism_equations(mech)
    equations = list(reduced.equations)
    (cut,) = cycles.cut_variables(equations)
    steps = rigid_cut.plan(equations, cut)
    assert steps is not None
    domains = {**{j.name: j.limits for j in mech.joints},
               **{a: ArcSet.full() for a in reduced.auxiliary}}
    edges = np.linspace(0.0, TAU, blocks + 1)
    values, origin = cut_rows.rows(steps, cut, (edges[:-1], edges[1:]), domains)
    xs = np.random.default_rng(seed).uniform(0, TAU, 200)
    found = rigid_cut.points(steps, cut, xs, domains)  # each value's, all in one batch
    checked = 0
    for i, x in enumerate(xs):
        for config in found.at(i) or []:
            if max(eq.residual(config) for eq in equations) > 1e-9:
                continue  # rounding at a flat triangle: not a configuration
            checked += 1
            block = min(int(x / TAU * blocks), blocks - 1)
            assert any(all(on_circle(config[q], values[q][0][r], values[q][1][r], 1e-9)
                           for q in config)
                       for r in np.flatnonzero(origin == block)), (x, config)
    return checked


@settings(max_examples=12, derandomize=True, deadline=None)
@given(seven_r_loops(), st.integers(0, 2**16))
def test_rows_of_random_triangulated_loops_hold_every_configuration(text, seed):
    """Configurations at random cut values (``rigid_cut.points``, each checked
    by the equations' residuals) lie in a row of their block, with blocks of 1/4 degree
    and of 10 degrees."""
    mech = spec.loads(text)
    assume(len(cycles.cut_variables(mechanism_equations(mech).equations)) == 1)  # equal
    # offsets can leave the loop a single equation
    checked = [assert_rows_hold_every_configuration(mech, blocks, seed) for blocks in (1440, 36)]
    assume(min(checked) > 0)  # a loop that does not assemble checks nothing: draw another


@st.composite
def two_spherical_loops(draw):
    """Two spherical loops sharing a and b (a four-gon and a five-gon), random twists
    and limits, as mechanisms/two-loops-sharing-two-joints.yaml."""
    twists = [draw(st.floats(10, 120)) for _ in range(9)]
    limits = {}
    for q in "abcdefg":
        if draw(st.integers(0, 3)) == 0:
            lo = draw(st.floats(0, 360))
            limits[q] = f"{{limits: [{lo:.6g}, {lo + draw(st.floats(20, 220)):.6g}]}}"
    first = ", ".join(f"{{joint: {q}, twist: {t:.6g}}}" for q, t in zip("abcd", twists[:4]))
    second = ", ".join(f"{{joint: {q}, twist: {t:.6g}}}" for q, t in zip("abefg", twists[4:]))
    joints = ", ".join(f"{q}: {limits.get(q, '{}')}" for q in "abcdefg")
    return (f"name: two spherical loops\nunits: deg\njoints: {{{joints}}}\nloops:\n"
            f"  - name: one\n    links: [{first}]\n  - name: two\n    links: [{second}]\n")


@settings(max_examples=12, derandomize=True, deadline=None)
@given(two_spherical_loops(), st.integers(0, 2**16))
def test_rows_of_random_spherical_cycles_within_limits_hold_every_configuration(text, seed):
    mech = spec.loads(text)
    assume(assert_rows_hold_every_configuration(mech, 720, seed) > 0)


def test_cyclohexane_two_gon_closes_along_the_boat_family():
    """Cyclohexane's third equation, both shared angles pinned, is a two-gon: its rows
    survive on the boat family (the example's a-set) and its configurations there lie in
    them."""
    mech = spec.load(EXAMPLES / "cyclohexane.yaml")
    assert assert_rows_hold_every_configuration(mech, 1440, 3) > 0


@settings(max_examples=12, derandomize=True, deadline=None)
@given(two_spherical_loops())
def test_configurations_at_a_cut_value_close_and_are_what_propagation_decides(text):
    """``rigid_cut.points`` at 36 values of the cut (those within its limit): every one
    closes every equation, and their shared values are those propagation decides exactly
    there."""
    mech = spec.loads(text)
    reduced = mechanism_equations(mech)
    equations = list(reduced.equations)
    (cut,) = cycles.cut_variables(equations)
    steps = rigid_cut.plan(equations, cut)
    domains = {**{j.name: j.limits for j in mech.joints},
               **{a: ArcSet.full() for a in reduced.auxiliary}}
    for x in np.linspace(0.0, TAU, 36, endpoint=False):
        if not domains[cut].contains(float(x)):
            continue  # the scan asks only within the cut's domain
        found = rigid_cut.points(steps, cut, [float(x)], domains).at(0)
        if found is None:
            continue  # a degenerate pinning: left to propagation
        for config in found:
            assert max(eq.residual(config) for eq in equations) < 1e-9
        exact = cycles.shared_domains_at(equations, domains, cut, float(x), 1e-9)
        for q in graph.shared_variables(equations) - {cut}:
            ours = ArcSet.points(c[q] for c in found)
            theirs = exact[q] if exact else ArcSet.empty()
            assert len(ours) == len(theirs) and all(
                theirs.contains(lo, 1e-12) for lo, _ in ours), (x, q, ours, theirs)


@settings(max_examples=200, derandomize=True, deadline=None)
@given(st.lists(st.tuples(st.floats(-10, 10), st.sampled_from([0.0, 1e-10, 0.01, 0.5, 3.0, 7.0]),
                          st.sampled_from([0, 1, 2, 3, 4, 300, 1000])), min_size=1, max_size=40))
def test_unions_by_piece_hold_each_pieces_intervals_and_nothing_else(rows):
    """Each piece's union holds its intervals and is their union to 1e-12, and to the
    rounding of the shift by the piece's label past that (large labels: every variable's
    pieces of ``propagate_pieces`` in one pass)."""
    lo = np.array([r[0] for r in rows])
    hi = lo + np.array([r[1] for r in rows])
    piece = np.array([r[2] for r in rows])
    found = cut_rows._unions_by_piece(lo, hi, piece)
    tol = 1e-12 + 3 * float(np.spacing(cut_rows.GROUP * (piece.max() + 1.0)))  # slack + shift
    for k in set(piece.tolist()):
        union = ArcSet(found[k])
        mine = [(a, b) for a, b, p in zip(lo, hi, piece) if p == k]
        for a, b in mine:
            assert all(union.contains(v, 1e-12) for v in (a, 0.5 * (a + b), b))
        assert len(union) == len(ArcSet(mine))
        for (a, b), (c, d) in zip(union.arcs, ArcSet(mine).arcs):
            assert abs(a - c) < tol and abs(b - d) < tol


@settings(max_examples=150, derandomize=True, deadline=None)
@given(st.lists(st.tuples(st.floats(-10, 10), st.floats(0, 0.5), st.floats(0, 1), st.floats(0, 1)),
                min_size=1, max_size=30))
def test_a_union_narrowed_to_shrunk_rows_holds_them_and_ends_at_theirs(rows):
    """``_narrowed``: rows shrunk inside themselves (as a split block's rows lie inside
    its row) stay inside the narrowed arcs, and each arc's ends are a shrunk row's."""
    lo = np.array([r[0] for r in rows])
    hi = lo + np.array([r[1] for r in rows])
    before = cut_rows.union_arcs(lo, hi)
    width = hi - lo
    new_lo = lo + width * np.array([min(r[2], r[3]) for r in rows])
    new_hi = lo + width * np.array([max(r[2], r[3]) for r in rows])
    narrowed = cut_rows._narrowed((new_lo, new_hi), before)
    for a, b in zip(new_lo, new_hi):
        assert all(narrowed.contains(v, 1e-9) for v in (a, 0.5 * (a + b), b))
    for a, b in narrowed.arcs:
        assert any(abs(math.remainder(a - v, TAU)) < 1e-9 for v in new_lo)
        assert any(abs(math.remainder(b - v, TAU)) < 1e-9 for v in new_hi)


def test_each_variables_values_by_cut_value_are_those_of_its_configurations():
    """``Points.each`` against ``Points.at``, on the six-bar at 200 values of its cut."""
    mech = spec.load(EXAMPLES / "spatial-six-bar.yaml")
    equations = list(mechanism_equations(mech).equations)
    (cut,) = cycles.cut_variables(equations)
    steps = rigid_cut.plan(equations, cut)
    domains = {q: ArcSet.full() for eq in equations for q in eq.variables}
    found = rigid_cut.points(steps, cut, np.linspace(0.0, TAU, 200), domains)
    for q in found.values:
        for i, values in enumerate(found.each(q)):
            configurations = found.at(i)
            assert (values is None) == (configurations is None)
            if values is not None:
                assert sorted(values.tolist()) == sorted(c[q] for c in configurations)


def assert_pieces_hold_every_configuration(mech, seed: int) -> int:
    """``propagate_pieces`` over 4-degree pieces of the whole circle (its rows split at
    the unions' ends): every configuration at a random cut value lies in the domains
    of a piece holding that value."""
    reduced = mechanism_equations(mech)
    equations = list(reduced.equations)
    (cut,) = cycles.cut_variables(equations)
    steps = rigid_cut.plan(equations, cut)
    domains = {**{j.name: j.limits for j in mech.joints},
               **{a: ArcSet.full() for a in reduced.auxiliary}}
    edges = np.linspace(0.0, TAU, 91)
    pieces = [ArcSet.closed(a - 1e-8, b + 1e-8) for a, b in zip(edges[:-1], edges[1:])]
    found = cut_rows.propagate_pieces(steps, cut, domains, pieces, 16, domains, graph.TINY)
    union = found.union()
    xs = np.random.default_rng(seed).uniform(0, TAU, 200)
    at_xs = rigid_cut.points(steps, cut, xs, domains)  # each value's, all in one batch
    checked = 0
    for i, x in enumerate(xs):
        k = min(int(x / TAU * 90), 89)
        for config in at_xs.at(i) or []:
            if max(eq.residual(config) for eq in equations) > 1e-9:
                continue
            checked += 1
            piece = found.at(k)
            assert piece is not None, (x, config)
            for q, v in config.items():
                assert piece[q].contains(v, 1e-9), (x, q, v, piece[q])
                assert union[q].contains(v, 1e-9), (x, q, v)
    return checked


@settings(max_examples=10, derandomize=True, deadline=None)
@given(seven_r_loops(), st.integers(0, 2**16))
def test_pieces_of_random_triangulated_loops_hold_every_configuration(text, seed):
    mech = spec.loads(text)
    assume(len(cycles.cut_variables(mechanism_equations(mech).equations)) == 1)
    assume(assert_pieces_hold_every_configuration(mech, seed) > 0)


@settings(max_examples=10, derandomize=True, deadline=None)
@given(two_spherical_loops(), st.integers(0, 2**16))
def test_pieces_of_random_spherical_cycles_within_limits_hold_every_configuration(text, seed):
    assume(assert_pieces_hold_every_configuration(spec.loads(text), seed) > 0)
