"""Loops with many limited joints, bracketed without strata (``many_limits``): the outer
set never misses a reachable value, the inner set never holds an unreachable one, and a
set is called exact only where the two meet.

Oracles: the strata enumeration of ``propagation`` (another algorithm, exponential, so on
8 and 9 joints), least squares with restarts (``tests/oracles``) beyond, and every
witness multiplied out by the oracles' own matrices."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from benchmarks.families import limited_loop, limited_planar_loop
from linkage_cli.geometry.arcs import ArcSet
from linkage_cli.mechanism import spec
from linkage_cli.mechanism.reduction import mechanism_equations
from linkage_cli.show.report import solution_json
from linkage_cli.solving import many_limits, solver
from linkage_cli.solving.propagation import solve_some
from linkage_cli.solving.solver import solve

from .oracles.mechanism import closure_residual, extremum, solutions


def _equation(text: str):
    mechanism = spec.loads(text)
    return mechanism, mechanism_equations(mechanism).equations[0], {
        j.name: j.limits for j in mechanism.joints}


def _inside(small: ArcSet, big: ArcSet) -> bool:
    return small.difference(big).measure() <= 1e-9


@pytest.mark.parametrize("planar, sizes", [(False, [8, 9]), (True, [7, 8])])
@settings(max_examples=3, deadline=None, derandomize=True)
@given(data=st.data(), seed=st.integers(0, 10_000),
       half=st.sampled_from([5.0, 20.0, 40.0, 80.0]))
def test_a_bracket_holds_the_exact_projection(planar, sizes, data, seed, half):
    """inner <= exact <= outer for every joint, exact = outer where proved (the planar
    loops smaller: their strata cost more)."""
    n = data.draw(st.sampled_from(sizes))
    make = limited_planar_loop if planar else limited_loop
    _, eq, limits = _equation(make(n, seed, half))
    found = many_limits.bracket(eq, limits)
    assert found is not None
    exact = solve_some(eq, limits, list(eq.variables))
    for q in eq.variables:
        assert _inside(exact[q], found.outer[q]), (q, "outer misses a reachable value")
        assert _inside(found.inner[q], exact[q]), (q, "inner holds an unreachable value")
        if q in found.proved:
            assert _inside(found.outer[q], exact[q]), q
    for c in found.configurations:
        assert eq.residual(c) < 1e-12
        assert all(limits[q].contains(c[q]) for q in eq.variables)


@pytest.mark.parametrize("n, seed", [(14, 0), (20, 1)])
def test_large_limited_loops_are_proved_and_hold_least_squares_configurations(n, seed):
    """Past the strata: proved exact, the witness closes by the oracle's matrices, and
    every configuration least squares closes within the limits lies in the sets."""
    mechanism = spec.loads(limited_loop(n, seed))
    solution = solve(mechanism)
    assert solution.assembles and all(r.exact for r in solution.joints)
    assert closure_residual(mechanism, solution.witness) < 1e-9
    sets = {r.joint.name: r.feasible for r in solution.joints}
    found = solutions(mechanism, np.random.default_rng(n), starts=6)
    for config in found:
        for q, v in config.items():
            assert sets[q].contains(v, 1e-7), (q, v)


def test_an_unproved_bracket_is_an_enclosure_with_its_verified_ends():
    """A planar loop of 12 limited joints where an inner set stops short: that set is an
    outer enclosure (exact false), the JSON gives its verified ends, each end has a
    configuration within the limits that the oracle's matrices close (the solve with the
    joint fixed there), and SLSQP pushing the joint either way from the witness stays
    inside the enclosure."""
    mechanism = spec.loads(limited_planar_loop(12, 0))
    solution = solve(mechanism)
    assert solution.assembles and solution.enclosed
    assert closure_residual(mechanism, solution.witness) < 1e-9
    loose = [r for r in solution.joints if not r.exact]
    assert loose
    by_name = {j["name"]: j for j in solution_json(solution)["joints"]}
    for r in loose:
        q = r.joint.name
        entry = by_name[q]
        assert entry["exact"] is False and entry["reached"]
        for value in entry["reached"][0]:
            at = solve(mechanism, {q: value}).witness
            assert at is not None and math.isclose(at[q], value % (2 * math.pi), abs_tol=1e-12)
            assert closure_residual(mechanism, at) < 1e-9, (q, value)
            assert all(j.limits.contains(at[j.name]) for j in mechanism.joints)
        for sign in (1.0, -1.0):
            value, residual = extremum(mechanism, solution.witness, q, sign)
            if residual < 1e-8:
                assert r.feasible.contains(value % (2 * math.pi), 1e-7), (q, sign, value)


def test_a_fixed_joint_is_pinned_before_bracketing():
    mechanism = spec.loads(limited_loop(16, 3))
    free = solve(mechanism)
    value = free.witness["q5"]
    solution = solve(mechanism, {"q5": value})
    assert solution.assembles
    assert math.isclose(solution.witness["q5"], value, abs_tol=1e-12)
    assert closure_residual(mechanism, solution.witness) < 1e-9
    assert next(r for r in solution.joints if r.joint.name == "q5").feasible.is_finite_points()


def test_few_limits_are_left_to_the_strata(monkeypatch):
    """Below BRACKET_FROM limits the bracket is not tried (nor its module imported)."""
    calls = []
    monkeypatch.setattr(many_limits, "bracket", lambda *a: calls.append(a))
    assert solve(spec.loads(limited_loop(solver.BRACKET_FROM - 1, 0))).assembles
    assert not calls
    solve(spec.loads(limited_loop(solver.BRACKET_FROM, 0)))
    assert len(calls) == 1


def test_a_fix_outside_its_limits_in_a_big_loop_is_named_not_undecided():
    """The bracket proves the pinned loop empty (its fixed joint's domain is), and the
    joint to blame is found without the strata (which would not end within a budget)."""
    mechanism = spec.loads(limited_loop(16, 3))
    (lo, hi), = mechanism.joints[5].limits.arcs
    solution = solve(mechanism, {"q5": hi + 0.3})
    assert not solution.assembles and not solution.undecided
    assert solution.blocked_by is not None and solution.blocked_by[0] == "q5"
    assert _inside(mechanism.joints[5].limits, solution.blocked_by[1])


def test_an_isolated_value_of_the_outer_set_is_not_covered_by_rounding():
    """Exactness needs the inner set to hold every piece of the outer one: an isolated
    value (measure 0) outside it keeps the set unproved."""
    inner = ArcSet([(0.0, 1.0)])
    assert not many_limits._covers(inner, ArcSet([(0.0, 1.0), (2.0, 2.0)]))
    assert many_limits._covers(inner, ArcSet([(0.0, 1.0 + 1e-10)]))
    assert not many_limits._covers(inner, ArcSet([(0.0, 1.1)]))


def test_check_decides_covers_and_reaches_inside_an_unproved_brackets_inner_set(tmp_path):
    """On a bracket's enclosure, values inside its inner set are proved reachable:
    ``covers`` and ``reaches`` there pass; ``covers`` reaching past the inner set into
    the enclosure stays undecided; ``within`` the enclosure passes."""
    from linkage_cli.show import check

    text = limited_planar_loop(12, 0)
    solution = solve(spec.loads(text))
    loose = next(r for r in solution.joints if not r.exact)
    q = loose.joint.name
    inner = solution.reachable[q]
    (lo, hi), = inner.arcs
    (out_lo, out_hi), = loose.feasible.arcs
    assert out_lo < lo  # the inner set stops short of the enclosure's low end
    deg = math.degrees
    claims = {f"covers: [{deg(lo) + 0.01}, {deg(hi) - 0.01}]": True,
              f"reaches: {deg(0.5 * (lo + hi))}": True,
              f"covers: [{deg(out_lo) + 1e-4}, {deg(hi) - 0.01}]": None,
              f"within: [{deg(out_lo) - 0.1}, {deg(out_hi) + 0.1}]": True}
    for claim, expected in claims.items():
        path = tmp_path / "claim.yaml"
        path.write_text(text + f"expect:\n  joints:\n    {q}: {{{claim}}}\n")
        (result,) = check.check_file(str(path)).assertions
        if expected is None:
            assert not result.passed and "cannot be decided" in result.measured, claim
        else:
            assert result.passed is expected, (claim, result.measured)


@pytest.mark.parametrize("planar", [False, True])
def test_narrow_limits_far_from_closing_are_proved_empty_at_once(planar):
    """Every joint held to +-3 degrees, 25 degrees from a closing configuration: the
    Lipschitz bound over the box proves "cannot be assembled" (the strata would take
    2^12 steps per stratum level), and least squares within the limits finds nothing."""
    import re

    make = limited_planar_loop if planar else limited_loop
    text = re.sub(r"limits: \[([-0-9.e]+), ([-0-9.e]+)\]",
                  lambda m: f"limits: [{float(m.group(1)) + 25}, {float(m.group(2)) + 25}]",
                  make(12, 0, half=3))
    mechanism = spec.loads(text)
    solution = solve(mechanism)
    assert not solution.assembles and not solution.undecided
    assert not solutions(mechanism, np.random.default_rng(1), starts=6, tol=1e-9)


@settings(max_examples=30, deadline=None, derandomize=True)
@given(seed=st.integers(0, 10_000), half=st.sampled_from([0.5, 3.0, 10.0, 40.0]),
       planar=st.booleans(), shift=st.floats(-0.9, 0.9))
def test_a_box_holding_a_closing_configuration_is_never_excluded(seed, half, planar, shift):
    """Soundness of the bound: limits that hold the generator's closing configuration
    (anywhere inside them, ``shift`` of the half-width off centre) are never excluded."""
    from linkage_cli.solving import box_exclusion

    make = limited_planar_loop if planar else limited_loop
    mechanism = spec.loads(make(8, seed, half=half))
    eq = mechanism_equations(mechanism).equations[0]
    moved = {j.name: j.limits.shift(shift * math.radians(half)) for j in mechanism.joints}
    assert not box_exclusion.excluded(eq, moved)
