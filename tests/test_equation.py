import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from linkage_cli.geometry.arcs import TAU
from linkage_cli.geometry.equation import Factor, normalize, solve_triangle
from linkage_cli.geometry.polygon import closure_range, polygon_closes
from linkage_cli.geometry.solution_sets import closes, vertex_set

from .oracles.spherical import RawFactor, residual, sample_configurations
from .oracles.strategies import raw_equations, to_equation

FIG4 = [4.5, 3.5, 6.1, 1.1, 1.8]


def cyclic(sides):
    raw = []
    for k, a in enumerate(sides):
        raw.append(RawFactor("x", 0.0, f"t{k + 1}"))
        raw.append(RawFactor("z", a))
    return raw


def odd_subset_closes(sides):
    """Independent closure test: for every odd subset I,
    sum(I) - sum(not I) <= pi (|I| - 1)."""
    n = len(sides)
    for size in range(1, n + 1, 2):
        for subset in itertools.combinations(range(n), size):
            inside = sum(sides[i] for i in subset)
            outside = sum(sides) - inside
            if inside - outside > math.pi * (size - 1) + 1e-12:
                return False
    return True


def test_the_two_closure_tests_agree_on_random_polygons():
    rng = np.random.default_rng(7)
    disagree = 0
    for _ in range(3000):
        n = rng.integers(2, 8)
        s = list(rng.uniform(0, math.pi, n))
        disagree += polygon_closes(s) != odd_subset_closes(s)
    assert disagree == 0


def test_closure_of_reduced_triangles_is_the_triangle_inequality():
    assert closure_range([0.3, 0.5]) == pytest.approx((0.2, 0.8))
    assert closure_range([]) == (0.0, 0.0)
    assert closure_range([2.0]) == pytest.approx((2.0, 2.0))


def test_normal_form_merges_rotations_and_reduces_sides():
    eq = to_equation(cyclic(FIG4))
    assert all(0 < a <= math.pi for a in eq.sides)
    assert eq.sides == pytest.approx([TAU - 4.5, TAU - 3.5, TAU - 6.1, 1.1, 1.8])
    # 4.5, 3.5, 6.1 are > pi: each gives +pi to both its end vertices
    consts = [v.const for v in eq.vertices]
    assert consts == pytest.approx([math.pi, 0.0, 0.0, math.pi, 0.0])


def test_zero_side_merges_vertices_into_one():
    eq = to_equation(cyclic([0.0, 1.0, 1.2, 0.8]))
    assert eq.n == 3
    assert eq.vertices[0].variables == ("t1", "t2")


def test_rigid_vertex_is_absorbed():
    raw = cyclic([1.0, 1.2, 0.9, 1.1])
    raw.insert(2, RawFactor("x", 0.7))
    raw.insert(3, RawFactor("z", 0.4))
    eq = to_equation(raw)
    assert eq.n == 4


def test_rigid_equation_checks_its_product():
    assert normalize([Factor("z", (), 1.0), Factor("z", (), -1.0)]).rigid_closes
    assert not normalize([Factor("z", (), 1.0)]).rigid_closes


def test_n2_and_n1_and_rigid():
    # Rx(a) Rz(p) Rx(b) Rz(p) = I only at a = b = pi
    eq = to_equation(cyclic([0.7, 0.7]))
    assert vertex_set(eq, 0).arcs == ((math.pi, math.pi),)
    assert not closes(to_equation(cyclic([0.7, 0.9])))
    one = to_equation(cyclic([0.0, 0.0]))  # Rx(t1 + t2) = I
    assert one.n == 1 and vertex_set(one, 0).arcs == ((0.0, 0.0),)


def test_triangle_gives_two_isolated_values():
    eq = to_equation(cyclic([1.0, 1.2, 0.9]))
    s = vertex_set(eq, 1)
    assert s.is_finite_points() and len(s) == 2
    # cosine law for the exterior angle: cos psi = cos a cos b - sin a sin b cos v
    v = s.arcs[0][0]
    assert math.cos(0.9) == pytest.approx(
        math.cos(1.0) * math.cos(1.2) - math.sin(1.0) * math.sin(1.2) * math.cos(v)
    )


def test_flat_triangle_gives_one_exact_value():
    eq = to_equation(cyclic([0.4, 0.6, 1.0]))  # 0.4 + 0.6 = 1.0: flat
    assert vertex_set(eq, 1).arcs == ((0.0, 0.0),)
    assert vertex_set(eq, 0).arcs == ((math.pi, math.pi),)


def test_side_pi_makes_a_vertex_free_or_impossible():
    eq = to_equation(cyclic([math.pi, 1.0, 1.2, 0.8]))
    assert vertex_set(eq, 0).is_full() or vertex_set(eq, 0).is_empty()


def test_fig4_sets_against_a_dense_scan():
    """The paper's Fig. 4 equation: every sampled configuration lies in the
    sets, and the sampled extent reaches every end point to grid accuracy."""
    raw = cyclic(FIG4)
    eq = to_equation(raw)
    rng = np.random.default_rng(4)
    configs = sample_configurations(raw, rng, 6000)
    for name in ("t1", "t2", "t3", "t4", "t5"):
        k = eq.vertex_of(name)
        (term,) = eq.vertices[k].terms
        s = vertex_set(eq, k).affine(term[1], 0.0).shift(-term[1] * eq.vertices[k].const)
        seen = [c[name] for c in configs]
        assert all(s.contains(x, 1e-9) for x in seen)
        for e in s.endpoints():
            gap = min(abs((x - e + math.pi) % TAU - math.pi) for x in seen)
            assert gap < 0.02, (name, e, gap)
    # the figure: S_1 and S_5 are two arcs each, the others full circles
    assert len(vertex_set(eq, 0)) == 2 and len(vertex_set(eq, 4)) == 2
    assert vertex_set(eq, 1).is_full()


@settings(max_examples=60, derandomize=True, deadline=None)
@given(raw_equations())
def test_random_configurations_lie_in_the_solution_sets(raw):
    """Sampled configurations (closed in closed form by the oracle) lie in every vertex's
    solution set, to 1e-7 plus the square root of their residual: at a flat triangle a
    configuration closing to r is only known to about sqrt(r) in its angles (hypothesis
    found one with sides 1.05 = 1.0 + 0.05, its angle 2.5e-7 from pi at a residual of
    6e-14)."""
    eq = to_equation(raw)
    rng = np.random.default_rng(1)
    for config in sample_configurations(raw, rng, 40, tries=300):
        closes = residual(raw, config)
        assert closes < 1e-9
        for k, vertex in enumerate(eq.vertices):
            assert vertex_set(eq, k).contains(vertex.angle(config), 1e-7 + 10 * math.sqrt(closes)), (
                str(eq), k)


@settings(max_examples=40, derandomize=True, deadline=None)
@given(raw_equations(), st.integers(0, 100))
def test_normal_form_preserves_the_product(raw, seed):
    eq = to_equation(raw)
    rng = np.random.default_rng(seed)
    values = {f.var: rng.uniform(0, TAU) for f in raw if f.var}
    from .oracles.spherical import product

    raw_m = product(raw, values)
    # a cyclic product is I iff every rotation of it is; compare conjugacy class via the trace
    assert np.trace(raw_m) == pytest.approx(np.trace(eq.matrix(values)), abs=1e-9)


@settings(max_examples=60, derandomize=True, deadline=None)
@given(raw_equations(min_vars=3), st.integers(0, 100),
       st.sampled_from([None, 0.0, math.pi, math.pi / 2]))
def test_pinning_a_vertex_preserves_the_product(raw, seed, special):
    """``pin_vertex`` (closed form where it can) against the raw product with that
    vertex's angle fixed: the traces of the cyclic products agree."""
    from .oracles.spherical import product

    eq = to_equation(raw)
    if eq.n == 0:
        return
    rng = np.random.default_rng(seed)
    values = {f.var: rng.uniform(0, TAU) for f in raw if f.var}
    k = int(rng.integers(eq.n))
    vertex = eq.vertices[k]
    angle = rng.uniform(0, TAU) if special is None else special
    # fix the vertex's first variable so that the vertex takes the chosen angle
    first, sign = vertex.terms[0]
    values[first] = sign * (angle - vertex.const - sum(s * values[q] for q, s in vertex.terms[1:]))
    pinned = eq.pin_vertex(k, angle)
    expected = np.trace(product(raw, values))
    if pinned.n == 0:
        assert pinned.rigid_closes == (abs(expected - 3.0) < 1e-9)
        return
    assert np.trace(pinned.matrix(values)) == pytest.approx(expected, abs=1e-9)


@settings(max_examples=25, derandomize=True, deadline=None)
@given(st.lists(st.one_of(st.floats(0.01, 3.13), st.sampled_from([1e-5, 0.5, math.pi / 2, 1.0])),
                min_size=3, max_size=3), st.integers(0, 1000))
def test_triangle_configurations_are_every_solution_of_a_triangle(sides, seed):
    from scipy.optimize import least_squares

    eq = to_equation(cyclic(sides))
    found = solve_triangle(eq)
    assert found is not None
    # each closes and is in every vertex set
    for angles in found:
        values = {f"t{k + 1}": v - eq.vertices[k].const for k, v in enumerate(angles)}
        assert residual(cyclic(sides), values) < 1e-9
        assert all(vertex_set(eq, k).contains(v) for k, v in enumerate(angles))
    # least squares from random starts finds no other solution
    rng = np.random.default_rng(seed)

    def fun(v):
        m = np.eye(3)
        for angle, side in zip(v, sides):
            m = m @ rotation_x(angle) @ rotation_z(side)
        return (m - np.eye(3)).ravel()

    for _ in range(3):
        sol = least_squares(fun, rng.uniform(0, TAU, 3), xtol=1e-12, ftol=1e-12)
        if np.abs(sol.fun).max() > 1e-10:
            continue
        angles = [wrap(sol.x[k] + eq.vertices[k].const) for k in range(3)]
        assert any(max(angle_gap(a, b) for a, b in zip(angles, config)) < 1e-4
                   for config in found), (angles, found)
    assert closes(eq) == bool(found)


def rotation_x(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rotation_z(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def test_triangle_configurations_only_for_rigid_spherical_triangles():
    assert solve_triangle(to_equation(cyclic([1.0, 1.2, 0.9, 0.7]))) is None
    assert solve_triangle(to_equation(cyclic([math.pi, 1.0, 1.0]))) is None
    flat = solve_triangle(to_equation(cyclic([0.4, 0.6, 1.0])))
    assert len(flat) == 1
    assert solve_triangle(to_equation(cyclic([0.4, 0.6, 1.2]))) == []


def wrap(x):
    return x % TAU


def angle_gap(a, b):
    d = abs(a - b) % TAU
    return min(d, TAU - d)


@settings(max_examples=60, derandomize=True, deadline=None)
@given(st.lists(st.tuples(st.floats(-3.0, 3.0), st.floats(0.2, 3.0)), min_size=3, max_size=7),
       st.integers(0, 6), st.floats(-math.pi, math.pi))
def test_a_planar_vertex_pinned_in_closed_form_leaves_the_same_solution_sets(links, k, t):
    """``_pin_between_lengths`` (one link of length |a + b e^(it)|) against the general
    renormalisation of the factors with the vertex made constant: every remaining
    variable has the same solution set."""
    from linkage_cli.geometry.equation import _pin_between_lengths
    from linkage_cli.solving.propagation import project

    factors = []
    for i, (turn, length) in enumerate(links):
        factors += [Factor("x", ((f"q{i}", 1),), turn), Factor("z", (), length)]
    eq = normalize(factors, True, True)
    if eq.n < 3:
        return
    k %= eq.n
    fast = _pin_between_lengths(eq, k, t)
    if fast is None:
        return
    pinned = eq.factors()
    pinned[[i for i, f in enumerate(pinned) if f.axis == "x"][k]] = Factor("x", (), t)
    slow = normalize(pinned, eq.rigid_closes, True)
    for q in fast.variables:
        a, b = project(fast, {}, q), project(slow, {}, q)
        assert a.difference(b).measure() < 1e-9 and b.difference(a).measure() < 1e-9, q
        assert len(a) == len(b), q
