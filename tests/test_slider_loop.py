"""A spatial loop of five revolute joints and a slider (``solving.slider_loop``) against
least squares with restarts (``oracles.mechanism.solutions``): every closing
configuration the oracle finds is found, every one found closes, and the stroke keeps
exactly those inside it."""

import math

import numpy as np

from linkage_cli.mechanism import spec
from linkage_cli.solving.solver import solve

from .examples import EXAMPLES
from .oracles.mechanism import closure_residual, solutions


def _distance(a, c):
    return max(abs(a["d"] - c["d"]),
               *[abs(math.remainder(a[q] - c[q], 2 * math.pi)) for q in a if q != "d"])


def _distinct(configs):
    out = []
    for c in configs:
        if not any(_distance(c, u) < 1e-6 for u in out):
            out.append(c)
    return out


def unstroked():
    text = (EXAMPLES / "spatial-5r-slider.yaml").read_text()
    return spec.loads(text.replace("d: {type: prismatic, limits: [-2.4, 2.0]}",
                                   "d: {type: prismatic}"), "free.yaml")


def test_every_configuration_least_squares_finds_is_found():
    mech = unstroked()
    solution = solve(mech)
    assert solution.assembles and solution.mobility == 0 and solution.tested
    found = list(solution.isolated)
    oracle = _distinct(solutions(mech, np.random.default_rng(0), 300, tol=1e-10))
    assert len(oracle) == 6
    for c in oracle:
        assert any(_distance(c, f) < 1e-7 for f in found), c
    for f in found:
        assert closure_residual(mech, f) < 1e-9
    assert len(found) == len(oracle)


def test_the_stroke_keeps_the_modes_inside_it():
    free = solve(unstroked()).isolated
    mech = spec.load(EXAMPLES / "spatial-5r-slider.yaml")
    kept = solve(mech).isolated
    want = [c for c in free if -2.4 <= c["d"] <= 2.0]
    assert len(kept) == len(want) == 5
    assert all(any(_distance(k, w) < 1e-9 for w in want) for k in kept)


def test_a_fixed_revolute_keeps_the_modes_at_its_value():
    mech = unstroked()
    free = solve(mech).isolated
    t1 = free[0]["t1"]
    fixed = solve(mech, {"t1": t1})
    assert fixed.assembles and all(abs(math.remainder(c["t1"] - t1, 2 * math.pi)) < 1e-9
                                   for c in fixed.isolated)
