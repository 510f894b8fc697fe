"""Triangulated spatial loops (method notes §8, paper §9.2 and §10) against the
paper's numbers, closed forms and least squares on the full 4x4 loop equation."""

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from linkage_cli.geometry.arcs import TAU, ArcSet, IntervalSet
from linkage_cli.geometry.rotations import rx4, rz4, transforms, tx4, tz4
from linkage_cli.mechanism import spec
from linkage_cli.mechanism.closure import loop_matrices, loop_matrix
from linkage_cli.mechanism.reduction import mechanism_equations
from linkage_cli.mechanism.triangulation import merge_pair
from linkage_cli.solving import cycles, graph
from linkage_cli.solving.conformations import _distinct_offsets
from linkage_cli.solving.cycle_sets import closing_each
from linkage_cli.solving.solver import solve

from .conftest import examples
from .examples import solved
from .oracles.mechanism import closure_residual, solutions
from .test_graph import assert_every_arc_has_a_witness, verified_configurations_at

EXAMPLES = Path(__file__).resolve().parents[1] / "mechanisms"
PAPER = {"t1": 1.823, "t2": 0.593, "t3": 0.363, "t4": 4.859, "t5": 1.649, "t6": 0.902,
         "t7": 2.288}


def sets_of(solution):
    return {r.joint.name: r.feasible for r in solution.joints}


@settings(max_examples=60, derandomize=True, deadline=None)
@given(st.floats(-3, 3), st.floats(0, math.pi), st.floats(-3, 3))
def test_eq20_merges_two_translations(d1, f1, d2):
    f2, d3, f3 = merge_pair(d1, f1, d2)
    assert np.allclose(tx4(d1) @ rz4(f1) @ tx4(d2), rz4(f2) @ tx4(d3) @ rz4(f3), atol=1e-12)


@settings(max_examples=40, derandomize=True, deadline=None)
@given(st.lists(st.floats(-10, 10), min_size=1, max_size=6))
def test_transforms_at_many_values_are_the_4x4_factors(xs):
    for kind, one in (("Rx", rx4), ("Rz", rz4), ("Tx", tx4), ("Tz", tz4)):
        assert np.allclose(transforms(kind, np.array(xs)), [one(x) for x in xs], atol=1e-15)


def test_loop_products_and_closure_at_many_configurations_are_those_one_by_one():
    """``loop_matrices`` against ``loop_matrix`` at random joint values; ``closing_each``
    on a witness (closes), the witness nudged off the loop (does not), and the witness
    turned a whole turn (closes), and the witness under a limit that excludes it."""
    mech, solution = solved("two-loops-sharing-two-joints")
    rng = np.random.default_rng(5)
    random = {j.name: rng.uniform(0, 2 * math.pi, 7) for j in mech.joints}
    for loop in mech.loops:
        batch = loop_matrices(loop, random)
        for k in range(7):
            assert np.allclose(batch[k], loop_matrix(loop, {q: v[k] for q, v in random.items()}),
                               atol=1e-13)
    equations = mechanism_equations(mech).equations
    limits = {j.name: j.limits for j in mech.joints}
    config = solution.witness
    nudged = [{**config, "b": config["b"] + 1e-6}, {q: v + 2 * math.pi for q, v in config.items()}]
    many = {q: np.array([c[q] for c in [config, *nudged]]) for q in config}
    assert closing_each(mech, equations, many, limits).tolist() == [True, False, True]
    elsewhere = {**limits, "a": ArcSet.closed(config["a"] + 0.1, config["a"] + 0.2)}
    assert closing_each(mech, equations, many, elsewhere).tolist() == [False, False, False]


def test_six_bar_triangle_and_equations_are_the_papers():
    mech, _ = solved("spatial-six-bar")
    reduced = mechanism_equations(mech)
    assert reduced.auxiliary == ("a", "b", "c")
    text = [str(eq) for eq in reduced.equations]
    assert "Rx(t2) Rz(1.0472) Rx(t3) Rz(1.02055) Rx(-b) Rz(2.21543) Rx(a) Rz(0.391144)" in text[0]
    assert "Rx(-c) Rz(1.94575) Rx(b) Rz(0.724783)" in text[1]
    assert "Rx(t1) Rz(1.70325) Rx(-a) Rz(2.122) Rx(c) Rz(1.72419)" in text[2]


def test_six_bar_fixed_points_of_a_are_the_papers_interval():
    mech, solution = solved("spatial-six-bar")
    ((lo, hi),) = dict(solution.auxiliary)["a"].arcs
    assert round(lo, 3) == 1.832 and round(hi, 3) == 4.451
    assert solution.assembles and closure_residual(mech, solution.witness) < 1e-9


def test_six_bar_at_a_equal_2_has_the_papers_configuration():
    """Pinning a = 2 leaves isolated configurations (the periodic trajectories);
    one of them is the paper's, to its three decimals, and closes exactly."""
    mech, solution = solved("spatial-six-bar")
    reduced = mechanism_equations(mech)
    equations = list(reduced.equations)
    domains = {**{j.name: j.limits for j in mech.joints},
               **{a: ArcSet.full() for a in reduced.auxiliary}, "a": ArcSet.point(2.0)}
    at2 = graph.propagate(equations, domains)
    for q, v in PAPER.items():
        assert at2[q].is_finite_points() and at2[q].contains(v, 2e-3), (q, at2[q])
    near = {**at2, **{q: at2[q] & ArcSet.closed(v - 0.01, v + 0.01) for q, v in PAPER.items()}}
    near = graph.propagate(equations, near)
    config = cycles.mechanism_witness(equations, near, limits=domains)
    assert config is not None and abs(config["a"] - 2.0) < 1e-9
    assert closure_residual(mech, config) < 1e-9
    assert max(abs(config[q] - v) for q, v in PAPER.items()) < 2e-3
    assert abs(config["b"] - 3.882) < 2e-3 and abs(config["c"] - 4.182) < 2e-3


def six_bar_graph(a):
    """The six-bar's equations and their domains propagated with a in ``a``."""
    mech, _ = solved("spatial-six-bar")
    reduced = mechanism_equations(mech)
    equations = list(reduced.equations)
    domains = {**{j.name: j.limits for j in mech.joints},
               **{q: ArcSet.full() for q in reduced.auxiliary}, "a": a}
    return mech, equations, domains, graph.propagate(equations, domains)


def test_six_bar_at_a_fixed_every_value_of_every_domain_closes():
    """With a fixed the graph is a chain, so every propagated value extends to a
    configuration closing the 4x4 loop.  (A regression: a value of c whose pinned
    equation had empty projections used to be kept, and with it t5 = 4.6416.)"""
    mech, equations, domains, at3 = six_bar_graph(ArcSet.point(3.0))
    for q in ("t1", "t5", "c"):
        for value, _ in at3[q].arcs:
            narrowed = graph.propagate(equations, {**at3, q: ArcSet.point(value)})
            config = cycles.mechanism_witness(equations, narrowed, limits=domains)
            assert config is not None and closure_residual(mech, config) < 1e-9, (q, value)
    assert len(at3["t1"]) == 6 and len(at3["t5"]) == 3


def test_six_bar_thin_block_of_a_keeps_every_value_of_its_points():
    """Propagation with a in [3, 3 + 1e-8] must keep every value of the configurations
    at a = 3 that close the 4x4 loop (a regression: limits that thin decided by
    rounding which branches survived)."""
    mech, equations, domains, _ = six_bar_graph(ArcSet.full())
    configurations = verified_configurations_at(mech, equations, domains, "a", 3.0)
    assert len({round(c["t1"], 9) for c in configurations}) == 6  # every value of t1 there
    _, _, _, thin = six_bar_graph(ArcSet.closed(3.0, 3.0 + 1e-8))
    for config in configurations:
        for q, value in config.items():
            assert thin[q].contains(value, 1e-7), (q, value, thin[q])


def assert_contains_what_least_squares_finds(mech, sets, seed):
    """Configurations least squares finds on the 4x4 loop (12 random starts) all
    lie in the sets; it must find some."""
    found = solutions(mech, np.random.default_rng(seed), starts=12)
    assert found
    for config in found:
        for q, v in config.items():
            assert sets[q].contains(v, 1e-6), (q, v)


def test_six_bar_contains_what_least_squares_finds():
    mech, solution = solved("spatial-six-bar")
    assert_contains_what_least_squares_finds(mech, sets_of(solution), 11)


@pytest.mark.slow
def test_six_bar_membership_agrees_with_least_squares_on_a_grid():
    """With a joint fixed on a grid the oracle closes exactly where the set says
    (away from its ends).  About a minute: ``python -m pytest -m slow``."""
    mech, solution = solved("spatial-six-bar")
    sets = sets_of(solution)
    rng = np.random.default_rng(11)
    for probe in ("t3", "t5"):
        for x in np.linspace(0, 2 * math.pi, 10, endpoint=False):
            inside = sets[probe].contains(x, 1e-9)
            reached = bool(solutions(mech, rng, starts=4, fixed={probe: float(x)}))
            assert inside or not reached, (probe, x)
            margin = min(abs(math.remainder(x - e, 2 * math.pi)) for e in sets[probe].endpoints())
            if inside and margin > 0.05:
                assert reached or solutions(mech, rng, starts=20, fixed={probe: float(x)}), x


def test_six_bar_every_arc_holds_a_verified_witness():
    mech, solution = solved("spatial-six-bar")
    assert_every_arc_has_a_witness(mech, sets_of(solution), dict(solution.auxiliary))


def ring(angle_deg, bond=1.526):
    twist = 180 - angle_deg
    links = ", ".join(f"{{joint: w{k}, offset: {bond}, twist: {twist!r}}}" for k in range(1, 7))
    joints = ", ".join(f"w{k}: {{}}" for k in range(1, 7))
    return spec.loads(f"name: ring\nunits: deg\njoints: {{{joints}}}\n"
                      f"loops:\n  - name: ring\n    links: [{links}]\n")


def test_ideal_chair_torsions_are_exactly_60_degrees():
    """With the tetrahedral bond angle, w1 = 60° and the other torsions alternate
    -60°, 60°, ... exactly (isolated values of the exact sets), and close."""
    mech = ring(math.degrees(math.acos(-1 / 3)))
    fixed = solve(mech, fix={"w1": math.radians(60)})
    sets = sets_of(fixed)
    chair = {f"w{k}": math.radians(60 if k % 2 else -60) for k in range(1, 7)}
    for q, v in chair.items():
        assert sets[q].contains(v, 1e-9), (q, sets[q])
    assert closure_residual(mech, chair) < 1e-12


def test_cyclohexane_chairs_are_found_isolated_beside_the_boat_family():
    """The two chairs (torsions alternating +-59.93° for 109.5°) are rigid, found
    where a branch of Succ crosses the diagonal inside the boats' interval."""
    mech, solution = solved("cyclohexane")
    assert solution.mobility == 1  # the witness: a boat or twist-boat
    chairs = solution.isolated
    assert len(chairs) == 2
    signs = set()
    for chair in chairs:
        assert closure_residual(mech, chair) < 1e-9
        torsions = [math.remainder(chair[f"w{k}"], 2 * math.pi) for k in range(1, 7)]
        assert all(abs(abs(t) - math.radians(59.9294)) < 1e-5 for t in torsions)
        assert all(torsions[k] * torsions[k + 1] < 0 for k in range(5))
        signs.add(torsions[0] > 0)
    assert signs == {True, False}


@settings(max_examples=150, derandomize=True, deadline=None)
@given(st.lists(st.tuples(st.floats(0, 2 * math.pi), st.sampled_from([0.0, 1e-10, 5e-10, 1e-3])),
                min_size=1, max_size=12), st.floats(0, 2 * math.pi))
def test_offsets_of_configurations_are_those_of_their_values_as_a_set_of_angles(pairs, p):
    """``conformations._distinct_offsets`` against ``ArcSet.points`` of the same values
    (values near p + pi, where the offsets wrap, left out: there the two split a run
    of values within ATOL differently)."""
    values = np.array([v + d for v, d in pairs for v in (v, v)])  # twice each: a flat triangle
    assume(all(abs(abs(math.remainder(v - p, TAU)) - math.pi) > 1e-6 for v in values))
    offsets = _distinct_offsets(values, p)
    as_set = ArcSet.points(values.tolist())
    assert offsets == sorted(offsets) and len(offsets) == len(as_set)
    assert all(as_set.contains(p + d, 1e-12) for d in offsets)


@settings(max_examples=60, derandomize=True, deadline=None)
@given(st.floats(0.1, 0.9), st.floats(0.2, 3.0), st.floats(-2.0, 2.0))
def test_a_crossing_is_narrowed_onto_the_root_of_its_branch(frac, slope, bend):
    """``conformations._bisect`` on a synthetic Succ: the family on the diagonal (offset
    0) and a branch whose offset ``slope * (p - r) + bend * (p - r)**2`` crosses it at
    r; by halving and about the secant's root, each to within BRACKET of r, or where its
    offset is within ON_DIAGONAL, the family's (then polished onto the equations)."""
    from linkage_cli.solving.conformations import BRACKET, ON_DIAGONAL, _about_secant, _bisect, _middle

    lo, hi = 1.0, 1.1
    root = lo + frac * (hi - lo)

    def offset(p):
        return slope * (p - root) + bend * (p - root) ** 2

    def offsets(points):
        return [[0.0, offset(p)] for p in points]

    for inner in (_middle, _about_secant):
        (found,) = _bisect(offsets, [(lo, hi, offset(lo), offset(hi))], inner)
        assert abs(found - root) <= BRACKET + 2 * ON_DIAGONAL / slope


def test_cyclohexane_boat_family_against_least_squares():
    mech, solution = solved("cyclohexane")
    sets = sets_of(solution)
    assert_contains_what_least_squares_finds(mech, sets, 12)
    assert_every_arc_has_a_witness(mech, sets, dict(solution.auxiliary))


@st.composite
def seven_r_loops(draw):
    """7R loops with offsets on six joints (the six-bar's shape), random geometry."""
    links = []
    for k in range(7):
        offset = draw(st.floats(0.3, 1.5)) if k < 6 else 0.0
        links.append(f"{{joint: q{k}, offset: {offset:.5g}, twist: {draw(st.floats(40, 140)):.5g}}}")
    joints = ", ".join(f"q{k}: {{}}" for k in range(7))
    return (f"name: random 7R\nunits: deg\njoints: {{{joints}}}\nloops:\n"
            f"  - links: [{', '.join(links)}]\n")


@settings(max_examples=examples(4), derandomize=True, deadline=None)
@given(seven_r_loops())
def test_triangulation_of_random_loops_keeps_and_adds_no_configuration(text):
    """Every configuration least squares finds on the 4x4 loop extends to the three
    rotation equations (auxiliary angles exist), and configurations built from the
    equations close the 4x4 loop."""
    mech = spec.loads(text)
    reduced = mechanism_equations(mech)
    equations = list(reduced.equations)
    free = {**{j.name: j.limits for j in mech.joints},
            **{a: ArcSet.full() for a in reduced.auxiliary}}
    for config in solutions(mech, np.random.default_rng(13), starts=6):
        pinned = {**free, **{q: ArcSet.point(v) for q, v in config.items()}}
        narrowed = graph.propagate(equations, pinned)
        assert narrowed is not None, config
        aux = {a: narrowed[a].midpoint_of_largest() for a in reduced.auxiliary}
        assert max(eq.residual({**config, **aux}) for eq in equations) < 1e-7
    domains = graph.propagate(equations, free)
    if domains is not None:
        built = cycles.mechanism_witness(equations, domains, limits=free)
        if built is not None:
            assert closure_residual(mech, built) < 1e-9


def test_three_sliders_extend_every_indicatrix_solution():
    """§9.1: the revolute joints' isolated values are the spherical indicatrix's,
    the slider values follow exactly (one per configuration), and least squares
    on the 4x4 loop finds nothing else."""
    mech = spec.load(EXAMPLES / "spatial-three-sliders.yaml")
    solution = solve(mech)
    sets = sets_of(solution)
    assert all(r.exact for r in solution.joints)
    assert all(s.is_finite_points() and len(s) == 2 for s in sets.values())
    assert closure_residual(mech, solution.witness) < 1e-12
    found = solutions(mech, np.random.default_rng(14), starts=12)
    assert found
    for config in found:
        for q, v in config.items():
            assert sets[q].contains(v, 1e-6), (q, v)


def three_sliders(x_limits=None, moving=False):
    """The shipped gantry, with limits on slider x, and with a fourth revolute joint
    (its rotations then move) when ``moving``."""
    text = (EXAMPLES / "spatial-three-sliders.yaml").read_text().split("expect:")[0]
    if moving:
        text = text.replace("  r3: {}\n", "  r3: {}\n  r4: {}\n").replace(
            "      - {joint: r3, offset: 0.5, twist: 70}",
            "      - {joint: r3, offset: 0.5, twist: 70}\n      - {joint: r4, twist: 35}")
    if x_limits:
        text = text.replace("  x: {type: prismatic}", f"  x: {{type: prismatic, limits: {x_limits}}}")
    return spec.loads(text)


def assert_holds_what_least_squares_finds(mech, sets, seed, starts=12):
    """Every configuration least squares finds within the limits lies in the sets."""
    found = solutions(mech, np.random.default_rng(seed), starts=starts)
    for config in found:
        for q, v in config.items():
            assert sets[q].contains(v, 1e-6), (q, v)
    return found


# the gantry's constant translations: 0.3 + 1 + 0.8 + 0.5, its sliders orthonormal
GANTRY_REACH = 2.6


def test_a_moving_indicatrix_gives_revolute_sets_and_a_witness():
    """With a fourth revolute joint the rotations move: revolute sets stay exact;
    the sliders' sets are the bound |q| <= |row of U^-1| * (sum of the constant
    translations), an enclosure holding every least-squares configuration."""
    mech = three_sliders(moving=True)
    solution = solve(mech)
    exact = {r.joint.name: r.exact for r in solution.joints}
    assert exact == {"x": False, "y": False, "z": False, "r1": True, "r2": True, "r3": True,
                     "r4": True}
    assert closure_residual(mech, solution.witness) < 1e-9
    sets = sets_of(solution)
    assert sets["x"] == IntervalSet.closed(-GANTRY_REACH, GANTRY_REACH)
    assert assert_holds_what_least_squares_finds(mech, sets, 15, starts=8)


def test_slider_limits_proved_slack_change_nothing():
    free, limited = solve(three_sliders()), solve(three_sliders("[-3, 3]"))
    assert all(r.exact for r in limited.joints)
    assert sets_of(free) == sets_of(limited)


def test_a_slider_limit_selects_configurations_of_rigid_rotations():
    """The gantry's two configurations have x = -0.9186 and x = -0.5799; a stroke
    of [-0.7, 0] keeps the second, exactly, and least squares within the limit
    finds only it."""
    mech = three_sliders("[-0.7, 0]")
    solution = solve(mech)
    sets = sets_of(solution)
    assert solution.assembles and all(r.exact for r in solution.joints)
    assert all(s.is_finite_points() and len(s) == 1 for s in sets.values())
    assert abs(solution.witness["x"] - sets["x"].intervals[0][0]) < 1e-9
    assert -0.7 <= solution.witness["x"] <= 0 and closure_residual(mech, solution.witness) < 1e-9
    assert assert_holds_what_least_squares_finds(mech, sets, 16)


def test_a_slider_limit_cutting_moving_rotations_gives_an_enclosure_and_a_witness_within():
    mech = three_sliders("[-0.6, -0.3]", moving=True)
    solution = solve(mech)
    sets = sets_of(solution)
    assert solution.assembles and not any(r.exact for r in solution.joints)
    assert -0.6 <= solution.witness["x"] <= -0.3
    assert closure_residual(mech, solution.witness) < 1e-9
    assert sets["x"] == IntervalSet.closed(-0.6, -0.3)
    assert assert_holds_what_least_squares_finds(mech, sets, 17, starts=16)


@pytest.mark.parametrize("moving", [False, True])
def test_a_slider_limit_beyond_its_bound_does_not_assemble(moving):
    solution = solve(three_sliders("[3, 4]", moving=moving))
    assert not solution.assembles and all(r.feasible.is_empty() for r in solution.joints)


@pytest.mark.parametrize("change, message", [
    # a revolute joint between the sliders: no bound on them, so limits are refused
    ("      - {joint: z, twist: 40}\n      - {joint: r1, offset: 0.3, length: 1, twist: 60}",
     "      - {joint: r1, offset: 0.3, length: 1, twist: 60}\n      - {joint: z, twist: 40}"),
    ("      - {joint: z, twist: 40}", "      - {twist: 40}"),
])
def test_prismatic_loops_outside_the_method_are_refused(change, message):
    from linkage_cli.mechanism.errors import UnsupportedMechanism

    text = (EXAMPLES / "spatial-three-sliders.yaml").read_text().split("expect:")[0]
    assert change in text
    text = text.replace(change, message)
    if "joint: r1" in message:
        text = text.replace("  x: {type: prismatic}", "  x: {type: prismatic, limits: [0, 1]}")
    if "twist: 40}" in message and "joint: z" not in message:
        text = text.replace("  z: {type: prismatic}\n", "")
    with pytest.raises(UnsupportedMechanism) as info:
        solve(spec.loads(text))
    assert "loop 'gantry'" in str(info.value)


def test_fixing_a_slider_selects_its_configuration():
    mech = spec.load(EXAMPLES / "spatial-three-sliders.yaml")
    values = [lo for lo, _ in sets_of(solve(mech))["x"]]
    seen = set()
    for v in values:
        fixed = solve(mech, fix={"x": v})
        assert fixed.assembles and abs(fixed.witness["x"] - v) < 1e-9
        assert closure_residual(mech, fixed.witness) < 1e-9
        seen.add(round(fixed.witness["r1"], 6))
        assert sets_of(fixed)["r1"].contains(fixed.witness["r1"], 1e-9)
    assert len(seen) == 2  # the two configurations
    assert not solve(mech, fix={"x": 0.3}).assembles


def test_fixing_a_slider_of_moving_rotations_is_refused_with_a_reason():
    from linkage_cli.mechanism.errors import UnsupportedMechanism

    with pytest.raises(UnsupportedMechanism, match="fixed slider value"):
        solve(three_sliders(moving=True), fix={"x": -0.5})


def spherical_four_bar(arcs, offsets):
    links = "\n".join(f"      - {{joint: j{k}, twist: {a!r}, angle: {o!r}}}"
                      for k, (a, o) in enumerate(zip(arcs, offsets)))
    return spec.loads("name: spherical four-bar\nunits: rad\njoints: {j0: {}, j1: {}, j2: {}, "
                      f"j3: {{}}}}\nloops:\n  - name: four-bar\n    links:\n{links}\n", "s.yaml")


@settings(max_examples=40, derandomize=True, deadline=None)
@given(st.lists(st.floats(0.15, 3.0), min_size=4, max_size=4),
       st.lists(st.floats(-3.0, 3.0), min_size=4, max_size=4))
def test_a_spherical_four_bar_s_type_names_the_joints_its_exact_sets_turn_fully(arcs, offsets):
    """The type by the arcs alone (``grashof.turns_fully``) against the solver's exact
    sets, without limits: the joints whose set is the full circle are those the arcs
    say turn fully, and the type follows from the ground pivots j3 and j0."""
    from linkage_cli.geometry.grashof import turns_fully

    solution = solve(spherical_four_bar(arcs, offsets))
    assume(solution.assembles)
    (fb,) = solution.four_bars
    predicted = [turns_fully(fb.lengths, k) for k in range(4)]
    assume(None not in predicted)
    assume(all(min(abs(x - y) for y in (0.0, math.pi)) > 1e-3 for x in fb.lengths))
    full = [s.is_full() for s in (sets_of(solution)[f"j{k}"] for k in range(4))]
    assert full == predicted, (arcs, offsets)
    kind = {0: "double-rocker", 1: "crank-rocker", 2: "double-crank"}[full[0] + full[3]]
    assert fb.spherical and fb.kind == kind


def test_the_shipped_spherical_four_bar_is_a_crank_rocker_and_says_so():
    from .cli.test_surface import run

    out = run("solve", Path(__file__).parents[1] / "mechanisms" / "spherical-four-bar.yaml").output
    assert ("spherical four-bar 'four-bar': crank-rocker by its arcs (20°, 60°, 45°, 70°; "
            "ground rocker-crank); with the limits, the joints that turn fully: crank, elbow"
            ) in out
