"""The 6R solver (``geometry.ik6r``) against loops built to close and a multistart
least-squares search written here (scipy, the oracles' own matrices)."""

import math

import numpy as np
import pytest
from scipy.optimize import least_squares

from linkage_cli.geometry import ik6r

from .oracles.matrices import transform

TAU = 2 * math.pi


def link(d, a, alpha):
    """The file format's link after a joint: ``Tx(d) Tz(a) Rz(alpha)``."""
    return transform("Tx", d) @ transform("Tz", a) @ transform("Rz", alpha)


def closing_loop(links, t):
    """B1..B6: the five links given, and a sixth that closes the loop at t."""
    b = [link(*g) for g in links]
    m = np.eye(4)
    for k in range(5):
        m = m @ transform("Rx", t[k]) @ b[k]
    m = m @ transform("Rx", t[5])
    return np.array(b + [np.linalg.inv(m)])


def closure(b, t):
    m = np.eye(4)
    for k in range(6):
        m = m @ transform("Rx", t[k]) @ b[k]
    return m - np.eye(4)


def multistart(b, starts, seed=0):
    """Distinct closing configurations from random starts (Levenberg-Marquardt on
    the 12 entries of the product's top rows)."""
    rng = np.random.default_rng(seed)
    scale = max(float(np.max(np.abs(b[:, :3, 3]))), 1.0)
    found = []
    for _ in range(starts):
        sol = least_squares(lambda t: (closure(b, t)[:3] / [1, 1, 1, scale]).ravel(),
                            rng.uniform(0, TAU, 6), xtol=1e-15, ftol=1e-15, gtol=1e-15)
        if np.max(np.abs(closure(b, sol.x))) < 1e-9 * scale:
            t = np.remainder(sol.x, TAU)
            if all(distance(t, u) > 1e-6 for u in found):
                found.append(t)
    return found


def distance(t, u):
    return float(np.max(np.abs(np.remainder(np.asarray(t) - u + math.pi, TAU) - math.pi)))


def assert_complete(b, solutions, starts):
    """Every solution closes (1e-10 of the largest length), and the multistart
    search finds none that the solver missed."""
    scale = max(float(np.max(np.abs(b[:, :3, 3]))), 1.0)
    for t in solutions.angles:
        assert np.max(np.abs(closure(b, t))) < 1e-10 * scale
    for t in multistart(b, starts):
        assert min(distance(t, u) for u in solutions.angles) < 1e-7, t


def random_links(rng, offset=(0.2, 2.0), length=(0.2, 2.0)):
    """Five links with every offset and length nonzero (signs random)."""
    sign = rng.choice([-1.0, 1.0], (5, 2))
    return [(sign[k, 0] * rng.uniform(*offset), sign[k, 1] * rng.uniform(*length),
             rng.uniform(-3, 3)) for k in range(5)]


@pytest.mark.parametrize("seed", range(6))
def test_random_loops_give_back_the_values_they_were_built_at(seed):
    rng = np.random.default_rng(seed)
    for _ in range(10):
        t = rng.uniform(0, TAU, 6)
        b = closing_loop(random_links(rng), t)
        solutions = ik6r.solve(b)
        assert not solutions.deformed
        assert min(distance(t, u) for u in solutions.angles) < 1e-9
        assert len(solutions.angles) % 2 == 0 and len(solutions.angles) <= 16


@pytest.mark.parametrize("seed", range(2))
def test_no_solution_is_missed_that_a_multistart_search_finds(seed):
    rng = np.random.default_rng(100 + seed)
    b = closing_loop(random_links(rng), rng.uniform(0, TAU, 6))
    assert_complete(b, ik6r.solve(b), starts=100)


#: loops with 16 real solutions, found by hill climbing on the count (five links as
#: (offset, length, twist), then the six joint values the sixth link closes at)
SIXTEEN = [
    [0.427296, 2.700988, -4.175857, 2.091631, 4.078715, 2.128633, -1.028982, 1.440311,
     2.171294, -1.191093, 5.623679, -1.308523, -0.527439, -1.450062, 1.231565, 0.199968,
     3.830268, 0.013987, 3.507482, 3.488373, 1.981042],
    [3.632085, 0.299845, -2.176565, -1.614726, 1.238747, -1.419714, 1.623236, 1.078154,
     1.443678, -0.633351, -0.264142, 1.533929, -1.803565, 2.249755, -2.860491, 0.096667,
     1.808407, -1.914269, 5.412961, 1.365549, 6.292027],
]


@pytest.mark.parametrize("params", SIXTEEN)
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_sixteen_real_solutions_are_all_found_whatever_the_random_shifts(params, seed):
    b = closing_loop(np.reshape(params[:15], (5, 3)), params[15:])
    solutions = ik6r.solve(b, seed=seed)
    assert len(solutions.angles) == 16
    assert min(distance(params[15:], u) for u in solutions.angles) < 1e-9
    if seed == 1:
        assert_complete(b, solutions, starts=150)


def test_a_ring_with_intersecting_axes_is_deformed_and_loses_nothing():
    """Every length 0 (neighbouring axes meet, as in a molecular ring): the pencil is
    singular, the loop is solved by deformation, and the solutions of the true loop
    close; the values it was built at are among them and a multistart search finds
    no other."""
    rng = np.random.default_rng(7)
    for _ in range(2):
        t = rng.uniform(0, TAU, 6)
        links = [(rng.uniform(0.8, 1.6), 0.0, rng.uniform(1.0, 2.2)) for _ in range(5)]
        b = closing_loop(links, t)
        solutions = ik6r.solve(b)
        assert solutions.deformed
        assert min(distance(t, u) for u in solutions.angles) < 1e-9
        assert_complete(b, solutions, starts=80)


def test_the_interpolated_coefficients_reproduce_the_products():
    """Step 2's claim, degree 1 in each angle: the coefficients from 27 and 9 products
    give the fourteen quantities at random angles to rounding."""
    rng = np.random.default_rng(3)
    b = closing_loop(random_links(rng), rng.uniform(0, TAU, 6))
    left, q, q0 = ik6r.coefficients(b)
    basis = ik6r._basis
    for t in rng.uniform(0, TAU, (5, 6)):
        direct = ik6r._left(b, t[2], t[3], t[4])
        fitted = np.einsum("abcq,a,b,c->q", left, basis(t[2]), basis(t[3]), basis(t[4]))
        assert np.allclose(direct, fitted, atol=1e-12)
        c1, s1, c2, s2 = math.cos(t[0]), math.sin(t[0]), math.cos(t[1]), math.sin(t[1])
        mono = np.array([c2, s2, c1, c1 * c2, c1 * s2, s1, s1 * c2, s1 * s2])
        assert np.allclose(ik6r._right(b, t[0], t[1]), q @ mono + q0, atol=1e-12)
