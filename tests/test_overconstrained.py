"""Overconstrained loops that move (``solving.mobile_loop``): the shipped Bennett 4R
against its closed-form input-output relation, and the shipped line-symmetric Bricard
6R against least squares with restarts (``oracles.mechanism.solutions``)."""

import math

import numpy as np
import pytest

from linkage_cli.mechanism import spec

from .examples import EXAMPLES, solved
from .oracles.mechanism import closure_residual
from .test_mobile_loop import check_joint

TAU = 2 * math.pi
#: the shipped Bennett's twists: alpha (links 1, 3) and beta (links 2, 4)
ALPHA, BETA = math.radians(30), math.radians(60)
#: tan(t1/2) tan(t2/2) = K (Bennett 1903, in the file format's conventions)
K = math.sin((BETA + ALPHA) / 2) / math.sin((BETA - ALPHA) / 2)


def bennett(t1):
    """The Bennett's configuration at t1, from the closed form: t2 = 2 atan(K /
    tan(t1/2)), t3 = -t1, t4 = -t2 (every angle in [0, 2 pi))."""
    t1 = np.asarray(t1, dtype=float)
    t2 = 2.0 * np.arctan2(K * np.cos(t1 / 2), np.sin(t1 / 2))
    return {q: np.remainder(v, TAU) for q, v in zip(("t1", "t2", "t3", "t4"),
                                                     (t1, t2, -t1, -t2))}


def test_the_bennett_relation_closes_the_loop():
    """The closed form against the oracles' own 4x4 product, at 50 random inputs."""
    mech = spec.load(EXAMPLES / "bennett.yaml")
    for t1 in np.random.default_rng(0).uniform(0, TAU, 50):
        config = {q: float(v) for q, v in bennett(t1).items()}
        assert closure_residual(mech, config) < 1e-12


def _inside(mech, config) -> np.ndarray:
    ok = np.ones(len(config["t1"]), dtype=bool)
    for j in mech.joints:
        if j.limited:
            ok &= np.array([j.limits.contains(float(v), 0.0) for v in config[j.name]])
    return ok


def closed_form_sets(mech, samples=20001):
    """Each joint's set under the limits, from the closed form alone: the feasible t1
    (every joint inside its limits) sampled, each change bisected to 1e-13, and each
    feasible t1 interval mapped through the joint's monotone relation."""
    grid = np.linspace(0.0, TAU, samples, endpoint=False)
    ok = _inside(mech, bennett(grid))
    assert ok.any() and not ok.all()
    changes = [i for i in range(samples) if ok[i] != ok[i - 1]]
    ends = []
    for i in changes:
        lo, hi = grid[i - 1], grid[i] if i else TAU
        inside_hi = ok[i]
        while hi - lo > 1e-13:
            mid = 0.5 * (lo + hi)
            if _inside(mech, bennett([mid]))[0] == inside_hi:
                hi = mid
            else:
                lo = mid
        ends.append((hi if inside_hi else lo, inside_hi))
    starts = [v for v, rising in ends if rising]
    stops = [v for v, rising in ends if not rising]
    intervals = [(a, min((b for b in stops if b > a), default=stops[0] + TAU))
                 for a in starts]
    sets = {}
    for q in ("t1", "t2", "t3", "t4"):
        arcs = []
        for a, b in intervals:
            va, vb = float(bennett(a)[q]), float(bennett(b)[q])
            increasing = q in ("t1", "t4")  # t2 = 2 atan(K cot(t1/2)) falls as t1 rises
            lo, hi = (va, vb) if increasing else (vb, va)
            arcs.append((lo, lo + (hi - lo) % TAU))
        sets[q] = arcs
    return sets


def _arc_distance(a, b) -> float:
    return max(abs(math.remainder(a[0] - b[0], TAU)), abs(math.remainder(a[1] - b[1], TAU)))


def test_the_shipped_bennett_sets_are_the_closed_form_ones():
    """Every joint's set under the stops of t1, t2, t4: the same arcs, ends to 1e-8,
    and exact (the product recognises the geometry and fits its own relations)."""
    mech, solution = solved("bennett")
    assert solution.assembles and solution.mobility == 1
    assert all(r.exact and not r.tested for r in solution.joints)
    want = closed_form_sets(mech)
    for r in solution.joints:
        got = list(r.feasible.arcs)
        assert len(got) == len(want[r.joint.name]), r.joint.name
        for arc in want[r.joint.name]:
            assert min(_arc_distance(arc, g) for g in got) < 1e-8, (r.joint.name, arc, got)


def test_the_shipped_bricard_moves_with_one_degree_of_freedom():
    """Its closure loses rank at every configuration: it is solved as a loop that moves
    (not as six isolated modes), and its sets keep the line symmetry t4 = t1, t6 = t3."""
    mech, solution = solved("bricard-line-symmetric")
    assert solution.assembles and solution.mobility == 1 and not solution.isolated
    assert closure_residual(mech, solution.witness) < 1e-10
    sets = {r.joint.name: r.feasible for r in solution.joints}
    assert len(sets["t3"]) == 2
    for a, b in (("t1", "t4"), ("t3", "t6"), ("t2", "t5")):
        assert all(_arc_distance(x, y) < 1e-8 for x, y in zip(sets[a].arcs, sets[b].arcs))


@pytest.mark.parametrize("q", ["t3"])
def test_the_shipped_bricard_against_least_squares(q):
    mech, solution = solved("bricard-line-symmetric")
    check_joint(mech, solution, q, starts=8, rng=np.random.default_rng(6))


@pytest.mark.slow
@pytest.mark.parametrize("q", [f"t{k}" for k in range(1, 7)])
def test_every_joint_of_the_shipped_bricard_against_least_squares(q):
    mech, solution = solved("bricard-line-symmetric")
    check_joint(mech, solution, q, starts=30, rng=np.random.default_rng(7))


def test_a_bennett_with_a_twist_reversed_and_a_joint_offset_against_least_squares():
    """Twists (30, -60) (|a1 sin a2| = |a2 sin a1| still) and a constant angle at t3:
    recognised, exact, and least squares agrees at every end of t2's set."""
    from linkage_cli.solving.solver import solve

    text = (EXAMPLES / "bennett.yaml").read_text().replace("twist: 60}", "twist: -60}").replace(
        "{joint: t3, length: 1.0", "{joint: t3, angle: 25, length: 1.0")
    mech = spec.loads(text, "bennett-variant.yaml")
    solution = solve(mech)
    assert solution.assembles and all(r.exact for r in solution.joints)
    check_joint(mech, solution, "t2", starts=12, rng=np.random.default_rng(8))


def test_a_four_joint_loop_near_bennett_is_not_taken_for_one():
    """One length 1e-3 off Bennett's condition: the loop is rigid and closes nowhere
    (least squares finds nothing); the sweep finds nothing either, which proves
    nothing: undecided, not "no", and not Bennett's sets."""
    from linkage_cli.solving.solver import solve

    from .oracles.mechanism import solutions

    text = (EXAMPLES / "bennett.yaml").read_text().replace(
        "{joint: t4, length: 1.7320508075688772", "{joint: t4, length: 1.7330508075688772")
    mech = spec.loads(text, "near-bennett.yaml")
    solution = solve(mech)
    assert not solution.assembles and solution.undecided
    assert not solutions(mech, np.random.default_rng(9), starts=20)
