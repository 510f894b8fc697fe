"""Loops of seven revolute joints (``solving.seven_r``) against a least-squares
projection with restarts written in the tests (``oracles.mechanism.solutions``: the
oracles' own matrices, the limits as penalties)."""

import math

import numpy as np
import pytest

from linkage_cli.mechanism import spec

from .examples import EXAMPLES, solved
from .oracles.mechanism import closure_residual, solutions

TAU = 2 * math.pi
#: how far outside an end the oracle must find nothing (the issue's 1e-8)
OUTSIDE = 1e-8


def closes_at(mechanism, q, value, rng, starts):
    """Whether the oracle finds a closing configuration inside every limit with q at
    value (closure to 1e-10 with no limit violated)."""
    return bool(solutions(mechanism, rng, starts, fixed={q: value}, tol=1e-10))


def check_joint(mechanism, solution, q, starts, rng):
    """Each arc of q's set: the oracle closes just inside both ends and at the middle,
    and finds nothing just outside an end that is not a limit of q itself, nor in the
    middle of a gap between arcs."""
    s = next(r.feasible for r in solution.joints if r.joint.name == q)
    limits = mechanism.joint(q).limits
    arcs = list(s.arcs)
    for lo, hi in arcs:
        assert closes_at(mechanism, q, 0.5 * (lo + hi), rng, starts), (q, lo, hi)
        for end, outward in ((lo, -1.0), (hi, 1.0)):
            inner = end - outward * OUTSIDE
            assert closes_at(mechanism, q, inner, rng, starts), (q, "inside", end)
            outer = end + outward * OUTSIDE
            if limits.contains(outer, 0.0) and not s.contains(outer, 0.0):
                assert not closes_at(mechanism, q, outer, rng, starts), (q, "outside", end)
    for (_, hi), (lo, _) in zip(arcs, arcs[1:] + arcs[:1]):
        gap = hi + 0.5 * ((lo - hi) % TAU)
        if len(arcs) > 1 and limits.contains(gap, 0.0):
            assert not closes_at(mechanism, q, gap, rng, starts), (q, "gap", gap)


def test_the_shipped_7r_has_one_degree_of_freedom_and_a_closing_witness():
    mech, solution = solved("spatial-7r-loop")
    assert solution.assembles and solution.mobility == 1
    assert closure_residual(mech, solution.witness) < 1e-10
    assert all(r.exact and len(r.feasible) == 1 for r in solution.joints)


@pytest.mark.parametrize("q", ["q1", "q5"])
def test_the_shipped_7r_against_least_squares(q):
    mech, solution = solved("spatial-7r-loop")
    check_joint(mech, solution, q, starts=12, rng=np.random.default_rng(1))


@pytest.mark.slow
@pytest.mark.parametrize("q", [f"q{k}" for k in range(1, 8)])
def test_every_joint_of_the_shipped_7r_against_least_squares(q):
    mech, solution = solved("spatial-7r-loop")
    check_joint(mech, solution, q, starts=30, rng=np.random.default_rng(2))


def unlimited():
    text = (EXAMPLES / "spatial-7r-loop.yaml").read_text()
    for line in [ln for ln in text.splitlines() if "limits:" in ln]:
        text = text.replace(line, line.split(":")[0] + ": {}")
    return spec.loads(text, "free-7r.yaml")


def test_without_stops_a_piece_narrower_than_a_sweep_step_is_found():
    """Without stops, q2's set has a piece 0.53° wide beside a wide arc, and q4's a
    piece 3.2° wide between two: the pieces and the gaps around them are there, and
    the oracle agrees at their middles and in the gaps."""
    from linkage_cli.solving.solver import solve

    mech = unlimited()
    solution = solve(mech)
    sets = {r.joint.name: r.feasible for r in solution.joints}
    assert len(sets["q2"]) == 2 and len(sets["q4"]) == 3
    narrow = min(sets["q2"].arcs, key=lambda a: a[1] - a[0])
    assert 0.005 < narrow[1] - narrow[0] < 0.02
    check_joint(mech, solution, "q2", starts=8, rng=np.random.default_rng(4))


@pytest.mark.slow
@pytest.mark.parametrize("q", [f"q{k}" for k in range(1, 8)])
def test_every_joint_of_the_7r_without_stops_against_least_squares(q):
    from linkage_cli.solving.solver import solve

    mech = unlimited()
    check_joint(mech, solve(mech), q, starts=30, rng=np.random.default_rng(5))
