"""Exact sets over a rigid cut (``branches``) against independent oracles.

Each end of an exact set is compared with the extremum that scipy's SLSQP finds
when it maximises (or minimises) the joint subject to every loop's 4x4 product
being the identity (the oracles' own matrices), from the reported configuration
shaken by 1e-3 (or 1e-5): the oracle must close, and must not get past the end.  Holes are
checked by least squares with the joint fixed in them (nothing closes) and in the
arcs beside them (something does).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from linkage_cli.geometry.arcs import TAU
from linkage_cli.mechanism import spec
from linkage_cli.solving.solver import solve

from .oracles.mechanism import closure_residual, extremum, solutions
from .test_rigid_cut import two_spherical_loops
from .test_spatial import seven_r_loops

EXAMPLES = Path(__file__).resolve().parents[1] / "mechanisms"
CYCLIC = ["spatial-six-bar", "two-loops-sharing-two-joints", "cyclohexane"]


def _wrap(x: float) -> float:
    return (x + math.pi) % TAU - math.pi


@pytest.mark.parametrize("name", CYCLIC)
def test_every_end_of_an_exact_set_is_the_oracles_extremum(name):
    mechanism = spec.load(EXAMPLES / f"{name}.yaml")
    solution = solve(mechanism)
    assert solution.assembles and not solution.cyclic
    names = [j.name for j in mechanism.joints]
    checked = 0
    for r in solution.joints:
        assert r.exact
        q = r.joint.name
        if r.feasible.is_full():
            continue
        for (lo, hi), pair in zip(r.feasible.arcs, solution.reached_at[q]):
            for end, config, sign in ((lo, pair[0], 1.0), (hi, pair[1], -1.0)):
                assert closure_residual(mechanism, {n: config[n] for n in names}) < 1e-9
                assert abs(_wrap(config[q] - end)) < 1e-9  # reached
                if any(abs(_wrap(end - e)) < 1e-9 for e in r.joint.limits.endpoints()):
                    continue  # a limit: nothing to find beyond
                found, closes = extremum(mechanism, config, q, sign)
                assert closes < 1e-8
                assert r.feasible.contains(found, 1e-8), (q, end, found)  # it gets no further
                checked += 1
    assert checked >= 4


def test_the_six_bars_holes_are_holes():
    """t4 and t5 of the paper's spatial six-bar have two arcs each: least squares with
    the joint fixed in the middle of a hole closes nothing, in each arc's middle it does."""
    mechanism = spec.load(EXAMPLES / "spatial-six-bar.yaml")
    solution = solve(mechanism)
    rng = np.random.default_rng(11)
    for r in solution.joints:
        arcs = r.feasible.arcs
        if r.joint.name not in ("t4", "t5"):
            continue
        assert len(arcs) == 2 and r.exact
        holes = [(arcs[0][1], arcs[1][0]), (arcs[1][1], arcs[0][0] + TAU)]
        for lo, hi in holes:
            assert not any(solutions(mechanism, rng, starts=1, fixed={r.joint.name: 0.5 * (lo + hi)})
                           for _ in range(6))
        for lo, hi in arcs:
            assert any(solutions(mechanism, rng, starts=1, fixed={r.joint.name: 0.5 * (lo + hi)})
                       for _ in range(40))


def test_the_enclosures_loose_ends_are_gone():
    """The six-bar's t6 and t1 enclosures reached 0.018 and 0.008 rad past the truth;
    the exact sets end where verified configurations do (``tight_to`` 0)."""
    solution = solve(spec.load(EXAMPLES / "spatial-six-bar.yaml"))
    t6 = next(r for r in solution.joints if r.joint.name == "t6")
    (lo, hi), = t6.feasible.arcs
    assert lo == pytest.approx(0.70864, abs=1e-5) and hi == pytest.approx(5.57454, abs=1e-5)
    for q, ends in solution.reached.items():
        for (a, b), (lo, hi) in zip(ends, dict(solution.auxiliary).get(q, next(
                (r.feasible for r in solution.joints if r.joint.name == q), None)).arcs):
            assert abs(_wrap(a - lo)) < 1e-9 and abs(_wrap(b - hi)) < 1e-9


def assert_boxes_hold_every_configuration(mech, width: float, seed: int) -> int:
    """Configurations of every branch at random points of random cells (``branches.
    branch_values``: closing with a margin, a two-gon's gap below 1e-12, within the limits;
    a sample of them checked by the equations' residuals) lie in their branch's
    mean-value box over the cell (``slopes.boxes``), which is alive."""
    from linkage_cli.geometry.arcs import ArcSet
    from linkage_cli.mechanism.reduction import mechanism_equations
    from linkage_cli.solving import branches, cycles, rigid_cut, slopes

    reduced = mechanism_equations(mech)
    equations = list(reduced.equations)
    cuts = cycles.cut_variables(equations)
    if len(cuts) != 1 or (steps := rigid_cut.plan(equations, cuts[0])) is None:
        return 0
    cut = cuts[0]
    limits = {**{j.name: j.limits for j in mech.joints},
              **{a: ArcSet.full() for a in reduced.auxiliary}}
    rng = np.random.default_rng(seed)
    lo = rng.uniform(0.0, TAU, 300)
    hi = lo + width
    boxes, alive = slopes.boxes(steps, cut, lo, hi, limits)
    n, checked = len(lo), 0
    for t in (0.0, 0.3, 0.5, 0.9, 1.0):
        e = rigid_cut.branch_values(steps, cut, lo + t * (hi - lo))
        real = (e.margin > 1e-9) & ~e.bad
        if e.gap is not None:
            real &= np.abs(e.gap) <= 1e-12
        for q, v in e.values.items():
            real &= branches.limit_margin(v, limits[q]) >= 0.0
        b, i = np.nonzero(real)
        for k in range(0, len(b), max(1, len(b) // 20)):  # the closed forms, verified
            config = {q: float(v[b[k], i[k]]) for q, v in e.values.items()}
            assert max(eq.residual(config) for eq in equations) < 1e-9
        row = b * n + i
        assert alive[row].all()
        for q, v in e.values.items():
            blo, bhi = boxes[q][0][row], boxes[q][1][row]
            assert np.all(np.remainder(v[b, i] - blo, TAU) <= bhi - blo + 1e-12), q
        checked += len(b)
    return checked


@pytest.mark.parametrize("name", CYCLIC)
@pytest.mark.parametrize("width", [1e-2, 1e-5])
def test_mean_value_boxes_hold_every_configuration_of_the_examples(name, width):
    assert assert_boxes_hold_every_configuration(spec.load(EXAMPLES / f"{name}.yaml"), width, 5) > 0


@settings(max_examples=10, derandomize=True, deadline=None)
@given(two_spherical_loops(), st.integers(0, 2**16))
def test_mean_value_boxes_hold_every_configuration_of_random_cycles(text, seed):
    assume(assert_boxes_hold_every_configuration(spec.loads(text), 1e-3, seed) > 0)


@settings(max_examples=8, derandomize=True, deadline=None)
@given(seven_r_loops(), st.integers(0, 2**16))
def test_mean_value_boxes_hold_every_configuration_of_random_spatial_loops(text, seed):
    assume(assert_boxes_hold_every_configuration(spec.loads(text), 1e-3, seed) > 0)
