"""Loops of seven revolute joints (``solving.mobile_loop``) against a least-squares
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
    assert all(len(r.feasible) == 1 for r in solution.joints)
    # found by sweeps: tested, not proved, and said so
    assert all(r.tested and not r.exact for r in solution.joints)
    assert "sweep" in solution.tested


def test_a_7r_that_closes_nowhere_inside_its_limits_is_undecided_not_no():
    """The shipped 7R with q1 held to [10, 20] (its set is [73.65, 140.7]): nothing is
    found, and a sweep that finds nothing proves nothing; limits stand as the sets."""
    from linkage_cli.solving.solver import solve

    text = (EXAMPLES / "spatial-7r-loop.yaml").read_text().replace(
        "q1: {limits: [40, 160]}", "q1: {limits: [10, 20]}")
    mech = spec.loads(text, "narrow-7r.yaml")
    solution = solve(mech)
    assert not solution.assembles and solution.undecided and solution.witness is None
    assert "would miss" in solution.undecided
    assert all(r.feasible == r.joint.limits and not r.exact for r in solution.joints)


def test_a_fixed_7r_is_a_rigid_6r_and_proves_its_no():
    """With q1 fixed outside its set, the 6R left is solved exactly: a proved no."""
    from linkage_cli.solving.solver import solve

    mech, _ = solved("spatial-7r-loop")
    solution = solve(mech, {"q1": math.radians(60)})
    assert not solution.assembles and not solution.undecided and not solution.tested


@pytest.mark.parametrize("q", ["q1"])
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


def _closure_and_jacobian(loop, names, x):
    """The closure error (w, p) of the loop's product [R, p], ``[w] = (R - R^T) / 2``, and
    its Jacobian: joint k turns about its frame's x axis u_k through its origin o_k, so
    its column is ``sign_k (u_k, u_k x (p - o_k))`` (the oracles' own matrices)."""
    from .oracles.matrices import transform

    values = dict(zip(names, x))
    m = np.eye(4)
    columns = []
    for f in loop.factors:
        if f.joint and f.kind == "Rx":
            columns.append((names.index(f.joint), f.sign, m[:3, 0].copy(), m[:3, 3].copy()))
        m = m @ transform(f.kind, f.const + (f.sign * values[f.joint] if f.joint else 0.0))
    r, p = m[:3, :3], m[:3, 3]
    error = np.concatenate([0.5 * np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0],
                                            r[1, 0] - r[0, 1]]), p])
    jac = np.zeros((6, len(names)))
    for k, sign, u, o in columns:
        jac[:, k] += sign * np.concatenate([u, np.cross(u, p - o)])
    return error, jac


def _onto(loop, names, x, steps=8):
    """Least-norm Newton steps onto closure from x; (x, closes to 1e-12)."""
    for _ in range(steps):
        error, jac = _closure_and_jacobian(loop, names, x)
        if np.max(np.abs(error)) < 1e-13:
            return x, True
        x = x - np.linalg.lstsq(jac, error, rcond=None)[0]
    return x, np.max(np.abs(_closure_and_jacobian(loop, names, x)[0])) < 1e-12


def _tangent(loop, names, x):
    return np.linalg.svd(_closure_and_jacobian(loop, names, x)[1])[2][-1]


def trace(mechanism, start, step=0.05, most=4000):
    """Continuation along the one-dimensional set of closing configurations through
    start: a step along the tangent (the closure Jacobian's null vector, its sign
    kept), least-norm Newton back onto closure, the step halved where that fails or
    moves far; ends when it comes back round to start."""
    loop, names = mechanism.loops[0], [j.name for j in mechanism.joints]
    x, _ = _onto(loop, names, np.array([start[q] for q in names]))
    first, path, previous = x.copy(), [x], _tangent(loop, names, x)
    for _ in range(most):
        h = step
        while True:
            tangent = _tangent(loop, names, x)
            if tangent @ previous < 0:
                tangent = -tangent
            y, closes = _onto(loop, names, x + h * tangent)
            if closes and np.linalg.norm(y - x - h * tangent) < 0.2 * h:
                break
            h /= 2
        x, previous = y, tangent
        path.append(x)
        if len(path) > 20 and np.max(np.abs(np.remainder(x - first + math.pi, TAU) - math.pi)) < step:
            break
    return np.array(path)


def extreme_along(mechanism, x, j):
    """The extreme of joint j along the curve near the traced point x, where the unit
    tangent's j-th component vanishes: Newton steps along the curve, the component's
    rate of change by central differences of the tangent at points moved along it
    and put back onto closure."""
    loop, names = mechanism.loops[0], [q.name for q in mechanism.joints]
    for _ in range(12):
        tangent = _tangent(loop, names, x)
        if abs(tangent[j]) < 1e-13:
            break
        h = 1e-5
        ahead = _tangent(loop, names, _onto(loop, names, x + h * tangent)[0])
        behind = _tangent(loop, names, _onto(loop, names, x - h * tangent)[0])
        ahead, behind = (t if t @ tangent > 0 else -t for t in (ahead, behind))
        rate = (ahead[j] - behind[j]) / (2 * h)
        x = _onto(loop, names, x - (tangent[j] / rate) * tangent)[0]
    return x[j]


def test_cycloheptane_torsions_against_continuation_tracing():
    """Every torsion's range from tracing the ring's motion (components found from
    least-squares starts), each extreme of the trace refined along the curve: the
    solver's ends agree to 1e-9."""
    mech, solution = solved("cycloheptane")
    names = [j.name for j in mech.joints]
    lows, highs = np.full(7, np.inf), np.full(7, -np.inf)
    for start in solutions(mech, np.random.default_rng(0), 2):
        path = trace(mech, start)
        signed = np.remainder(path + math.pi, TAU) - math.pi
        for j in range(7):
            low = extreme_along(mech, path[np.argmin(signed[:, j])], j)
            high = extreme_along(mech, path[np.argmax(signed[:, j])], j)
            lows[j] = min(lows[j], math.remainder(low, TAU))
            highs[j] = max(highs[j], math.remainder(high, TAU))
    for j, q in enumerate(names):
        s = next(r.feasible for r in solution.joints if r.joint.name == q)
        ((lo, hi),) = s.arcs
        assert abs(math.remainder(lo - lows[j], TAU)) < 1e-9, (q, lo, lows[j])
        assert abs(math.remainder(hi - highs[j], TAU)) < 1e-9, (q, hi, highs[j])


RSUR = """\
name: RSUR written as revolutes
units: deg
joints: {crank: {}, b1: {}, b2: {}, b3: {}, c1: {}, c2: {}, rocker: {}}
loops:
  - name: rsur
    links:
      - {joint: crank, length: 1.0, twist: 90}
      - {joint: b1, twist: 90}
      - {joint: b2, twist: -90}
      - {joint: b3, length: 3.0}
      - {joint: c1, twist: 90}
      - {joint: c2, twist: -90}
      - {length: 2.0, twist: 90}
      - {joint: rocker, offset: 1.5, length: 2.5, twist: 60}
"""


@pytest.mark.slow
@pytest.mark.parametrize("q", ["crank", "b1", "b2", "b3", "c1", "c2", "rocker"])
def test_an_rsur_written_as_revolutes_against_least_squares(q):
    """A ball joint (b1-b3) and a universal joint (c1, c2) written as revolutes: their
    axes meet, and b3 and c1 are parallel across the rod, so every cut is solved
    through deformed loops (turned as well as moved).  Every set agrees with least
    squares."""
    from linkage_cli.solving.solver import solve

    mech = spec.loads(RSUR, "rsur.yaml")
    solution = solve(mech)
    assert solution.assembles and solution.mobility == 1
    check_joint(mech, solution, q, starts=10, rng=np.random.default_rng(0))


def test_an_end_reaches_out_only_to_verified_values_close_beyond_it():
    """``_reach_out`` moves an end out to a value at most ``near`` beyond it, along a
    chain of such values, and leaves a value further off alone (the cross-check then
    sweeps round it)."""
    from linkage_cli.geometry.arcs import ArcSet
    from linkage_cli.solving.mobile_loop import _reach_out

    s = ArcSet([(1.0, 2.0)])
    out = _reach_out(s, np.array([2.0 + 4e-4, 2.0 + 8e-4, 0.9995, 3.0]), near=5e-4)
    ((lo, hi),) = out.arcs
    assert lo == pytest.approx(0.9995) and hi == pytest.approx(2.0 + 8e-4)
    assert _reach_out(s, np.array([2.01]), near=5e-4) == s
