"""Mechanisms of several loops (graphs of rotation equations) against a
numerical oracle (least squares over every joint of every loop)."""

import math
from pathlib import Path

import numpy as np
import pytest

from linkage_cli.geometry.arcs import ArcSet
from linkage_cli.mechanism import spec
from linkage_cli.mechanism.reduction import mechanism_equations
from linkage_cli.solving import cycles, graph
from linkage_cli.solving.solver import solve

from .oracles.mechanism import closure_residual, solutions

EXAMPLES = Path(__file__).resolve().parents[1] / "mechanisms"
TAU = 2 * math.pi


def load(name):
    return spec.load(EXAMPLES / f"{name}.yaml")


def sets_of(solution):
    return {r.joint.name: r.feasible for r in solution.joints}


def arc_witness(equations, sets, limits, name, lo, hi):
    """The solver's whole-mechanism witness with ``name`` in [lo, hi]; the
    domains are widened by the solver's proof margin when the exact ones fail
    (the end points of an enclosure of an isolated value are known to rounding)."""
    margin = cycles.PROOF_MARGIN
    widened = {q: v.widened(margin) for q, v in sets.items()}
    kind = type(sets[name])
    for doms, piece in ((sets, kind.closed(lo, hi)),
                        (widened, kind.closed(lo - margin, hi + margin))):
        narrowed = graph.propagate(equations, {**doms, name: piece})
        if narrowed is not None:
            w = cycles.mechanism_witness(equations, narrowed, limits={**limits, name: piece})
            if w is not None:
                return w
    return None


def assert_every_arc_has_a_witness(mechanism, sets, auxiliary=None):
    """Every arc of every joint holds a configuration closing every loop (the
    solver's auxiliary angles, if any, in their computed sets)."""
    reduced = mechanism_equations(mechanism)
    equations = list(reduced.equations)
    limits = {j.name: j.limits for j in mechanism.joints}
    limits.update({a: ArcSet.full() for a in reduced.auxiliary})
    joint_sets = dict(sets)
    sets = {**sets, **(auxiliary or {})}
    found = []  # verified witnesses so far: one may serve several arcs
    for name, s in joint_sets.items():
        for lo, hi in s:
            arc = type(s).closed(lo, hi)
            w = next((w for w in found if arc.contains(w[name], 2 * cycles.PROOF_MARGIN)), None)
            if w is None:
                w = arc_witness(equations, sets, limits, name, lo, hi)
            assert w is not None, (name, lo, hi)
            assert closure_residual(mechanism, w) < 1e-9
            assert arc.contains(w[name], 2 * cycles.PROOF_MARGIN)
            for q, v in w.items():
                assert limits[q].contains(v, 1e-9)
            found.append(w)


@pytest.fixture(scope="module")
def fig8():
    mechanism = load("paper-fig8-loop")
    return mechanism, solve(mechanism)


def test_fig8_fixed_points_are_the_oracles_and_isolated(fig8):
    mechanism, sol = fig8
    assert sol.assembles and sol.mobility == 0
    t31 = sets_of(sol)["t31"]
    # isolated values are enclosed in arcs about 2 * graph.TINY wide: domains that thin
    # are widened by TINY before each projection (rounding decides branches below it)
    assert len(t31) == 4 and t31.measure() < 4 * 2 * graph.TINY + 1e-7
    found = solutions(mechanism, np.random.default_rng(8), starts=40)
    assert found, "the oracle should find configurations"
    seen = set()
    for config in found:
        assert t31.contains(config["t31"], 1e-7), config["t31"]
        seen.add(min(range(4), key=lambda k: abs(t31.arcs[k][0] - config["t31"])))
    assert seen == {0, 1, 2, 3}  # every computed fixed point is found by the oracle too


def test_fig8_every_fixed_point_has_a_witness(fig8):
    mechanism, sol = fig8
    assert_every_arc_has_a_witness(mechanism, {"t31": sets_of(sol)["t31"]} | {
        q: s for q, s in sets_of(sol).items() if q != "t31"})
    assert sol.residual < 1e-9


def test_fig9_loop_cannot_be_assembled_and_the_oracle_agrees():
    mechanism = load("paper-fig9-loop")
    sol = solve(mechanism)
    assert not sol.assembles
    assert solutions(mechanism, np.random.default_rng(9), starts=12, tol=1e-6) == []


@pytest.mark.parametrize("name, probe", [("two-loop-chain", "output"),
                                          ("two-loops-sharing-two-joints", "f")])
def test_multiloop_sets_agree_with_least_squares(name, probe):
    mechanism = load(name)
    sol = solve(mechanism)
    assert sol.assembles and sol.residual < 1e-9
    sets = sets_of(sol)
    rng = np.random.default_rng(4)
    # (a) nothing the oracle reaches is missing
    for config in solutions(mechanism, rng, starts=12):
        for q, s in sets.items():
            assert s.contains(config[q], 1e-7), (q, config[q], s)
    # (b) membership of the probe joint on a grid agrees with the oracle
    s = sets[probe]
    own = next(j.limits for j in mechanism.joints if j.name == probe)
    for x in np.linspace(0, TAU, 25, endpoint=False):
        if not own.contains(x):
            assert not s.contains(x)
            continue
        if min((abs((x - e + math.pi) % TAU - math.pi) for e in s.endpoints()), default=1) < 0.03:
            continue
        reached = bool(solutions(mechanism, rng, starts=6, fixed={probe: float(x)}))
        if s.contains(x):
            assert reached or bool(solutions(mechanism, rng, starts=20, fixed={probe: float(x)})), x
        else:
            assert not reached, x


def test_multiloop_every_arc_has_a_witness():
    mechanism = load("two-loops-sharing-two-joints")
    sol = solve(mechanism)
    assert all(r.exact for r in sol.joints)  # over the rigid cut (``branches``)
    assert_every_arc_has_a_witness(mechanism, sets_of(sol))


def test_chain_is_exact():
    sol = solve(load("two-loop-chain"))
    assert all(r.exact for r in sol.joints)


def test_fig8_table_shows_isolated_values_exactly(fig8):
    from rich.console import Console

    from linkage_cli.show import report

    _, sol = fig8
    console = Console(width=200, record=True)
    console.print(report.solution_table(sol, "rad"))
    text = console.export_text()
    assert "{2.3991} ∪ {2.8747} ∪ {3.4085} ∪ {3.8841}" in text
    assert "isolated values" in text and "enclosures" not in text


def verified_configurations_at(mechanism, equations, domains, x, p):
    """Configurations with the cut x at ``p`` that close every loop's 4x4 product
    (formed by the oracle): along each trajectory there, one per value of each
    private joint (``reach``)."""
    from linkage_cli.solving import reach

    exact = cycles.shared_domains_at(equations, domains, x, p, 1e-9, domains)
    if exact is None:
        return []
    found = []
    for combo, sets in reach.trajectories(equations, exact, domains):
        pins = [(None, None)] + [(q, v) for q, s in sets.items() for arc in s for v in arc]
        for q, v in pins:
            config = reach.configuration(equations, combo, domains, q, v)
            joints = {j.name: config[j.name] for j in mechanism.joints} if config else None
            if joints is not None and closure_residual(mechanism, joints) < 1e-9:
                found.append(config)
    return found


@pytest.mark.parametrize("name", ["two-loops-sharing-two-joints", "planar-stephenson-six-bar",
                                  "spatial-six-bar"])
def test_a_thin_block_of_the_cut_keeps_what_its_points_reach(name):
    """Propagation with the cut joint in [p, p + 1e-8] keeps (to 1e-7) every value of
    every configuration with it at p that closes the 4x4 loops.  Limits that thin
    once let rounding decide which branches survive."""
    mechanism = load(name)
    reduced = mechanism_equations(mechanism)
    equations = list(reduced.equations)
    domains = {**{j.name: j.limits for j in mechanism.joints},
               **{q: ArcSet.full() for q in reduced.auxiliary}}
    start = graph.propagate(equations, domains)
    (x,) = cycles.cut_variables(equations)
    lo, hi = max(start[x].arcs, key=lambda arc: arc[1] - arc[0])
    checked = 0
    for p in np.linspace(lo, hi, 7)[1:-1]:
        configurations = verified_configurations_at(mechanism, equations, domains, x, p)
        if not configurations:
            continue
        thin = graph.propagate(equations, {**start, x: ArcSet.closed(p, p + 1e-8)})
        assert thin is not None, p
        for config in configurations:
            for q, value in config.items():
                assert thin[q].contains(value, 1e-7), (q, p, value, thin[q])
                checked += 1
    assert checked


def test_a_fixed_joint_makes_the_stephenson_six_bar_rigid():
    """With o4 fixed at 100 degrees the six-bar is rigid: the sets are isolated
    values and every configuration least squares finds is among them.  (Propagation
    once split every arc into several per round around them, and never ended; then
    the witness tried only the first of the two configurations, which its
    polishing missed, and the mechanism was said not to assemble.)"""
    mechanism = load("planar-stephenson-six-bar")
    fixed = math.radians(100)
    sol = solve(mechanism, fix={"o4": fixed})
    assert sol.assembles and sol.mobility == 0 and sol.residual < 1e-9
    sets = sets_of(sol)
    assert all(hi - lo < 1e-6 for s in sets.values() for lo, hi in s)  # isolated values
    found = solutions(mechanism, np.random.default_rng(2), starts=30, fixed={"o4": fixed})
    assert found, "the oracle should find configurations"
    for config in found:
        for q, s in sets.items():
            assert s.contains(config[q], 1e-6), (q, config[q], s)
    assert_every_arc_has_a_witness(mechanism, sets)


def test_coarsening_merges_the_smallest_gaps_into_a_superset():
    pieces = [(0.0, 0.1), (0.2, 0.3), (0.31, 0.4), (1.0, 1.1), (1.105, 1.2)]
    domain = ArcSet(pieces)
    coarse = graph._coarsened(domain, 3)
    assert len(coarse) == 3
    assert coarse == ArcSet([(0.0, 0.1), (0.2, 0.4), (1.0, 1.2)])
    assert (domain - coarse).measure() == 0


def equations_and_limits(mechanism):
    reduced = mechanism_equations(mechanism)
    limits = {j.name: j.limits for j in mechanism.joints}
    limits.update({a: ArcSet.full() for a in reduced.auxiliary})
    return list(reduced.equations), limits


def same_set(one, other, tol=1e-12):
    return len(one) == len(other) and all(
        abs(a - c) <= tol and abs(b - d) <= tol for (a, b), (c, d) in zip(one, other))


@pytest.mark.parametrize("name", ["spatial-six-bar", "cyclohexane",
                                  "two-loops-sharing-two-joints"])
def test_private_projections_after_the_shared_propagation_narrow_as_the_whole(name):
    """Propagating the shared joints only, then each private joint's projection under
    their domains (``graph.private_projections``), gives the whole propagation's shared
    sets, private sets inside its own, and every configuration least squares finds."""
    mechanism = load(name)
    equations, limits = equations_and_limits(mechanism)
    shared_names = graph.shared_variables(equations)
    whole = graph.propagate(equations, limits, graph.CYCLE_PROGRESS)
    shared = graph.propagate(equations, limits, graph.CYCLE_PROGRESS, only=shared_names)
    private = graph.private_projections(equations, shared)
    assert set(private) == {q for eq in equations for q in eq.variables} - shared_names
    for q in shared_names:
        assert same_set(shared[q], whole[q], 1e-9), q
    for q, s in private.items():
        assert (s & whole[q].widened(1e-9)).measure() == pytest.approx(s.measure(), abs=1e-9), q
    found = solutions(mechanism, np.random.default_rng(6), starts=8)
    assert found
    for config in found:
        for q, s in private.items():
            assert s.contains(config[q], 1e-7), (q, config[q], s)


def test_a_rigid_cut_solve_gives_the_sets_of_the_whole_propagation_refined():
    """The solver propagates the shared joints only where the cut leaves the equations
    rigid, and cuts the union over blocks by the private joints' projections at the
    end (``cycle_sets.refine_rigid``): the same sets as refining the whole propagation."""
    from linkage_cli.solving import branches  # the enclosure, before it is made exact

    mechanism = load("cyclohexane")
    equations, limits = equations_and_limits(mechanism)
    whole = graph.propagate(equations, limits, graph.CYCLE_PROGRESS)
    refined = cycles.refine(equations, whole, own_limits=limits)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(branches, "exact_sets", lambda *args: None)
        sol = solve(mechanism)
    for q, s in {**sets_of(sol), **dict(sol.auxiliary)}.items():
        assert same_set(s, refined[q]), (q, s, refined[q])
