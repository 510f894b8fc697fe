"""Bounded growth: sets that fragment for real are merged into outer enclosures (flagged,
with the number merged), never carried as 2^N pieces and never cut short."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from benchmarks.families import four_bar_chain, four_bar_ring
from linkage_cli.geometry.arcs import ArcSet
from linkage_cli.mechanism import spec
from linkage_cli.show.report import solution_json
from linkage_cli.solving import graph
from linkage_cli.solving.solver import solve

from .oracles.mechanism import closure_residual, solutions


def test_a_fragmenting_chain_is_merged_into_flagged_enclosures():
    """A chain of 7 four-bars: the later joints' sets double per loop (2^k arcs), so they
    are merged down to CHAIN_MAX_ARCS; every configuration least squares closes lies in
    them, the witness closes by the oracle's own matrices, and every set says it is an
    enclosure (the JSON gives the gaps merged per joint)."""
    mechanism = spec.loads(four_bar_chain(7))
    solution = solve(mechanism)
    assert solution.assembles and not solution.cyclic
    assert closure_residual(mechanism, solution.witness) < 1e-9
    assert solution.merged and all(n > 0 for n in solution.merged.values())
    assert all(not r.exact for r in solution.joints)
    assert all(len(r.feasible) <= graph.CHAIN_MAX_ARCS for r in solution.joints)
    sets = {r.joint.name: r.feasible for r in solution.joints}
    found = solutions(mechanism, np.random.default_rng(7), starts=6)
    assert found
    for config in found:
        for q, v in config.items():
            assert sets[q].contains(v, 1e-7), (q, v)
    doc = solution_json(solution)
    merged = {j["name"]: j["merged"] for j in doc["joints"] if "merged" in j}
    assert merged == solution.merged


def test_a_short_chain_stays_exact():
    solution = solve(spec.loads(four_bar_chain(3)))
    assert solution.assembles and not solution.merged
    assert all(r.exact for r in solution.joints)


def test_a_coarse_precision_merges_closer_arcs():
    """``--precision`` is also the widest gap a fragmented set may lose: at 0.01 rad no two
    arcs of any set are closer than that."""
    solution = solve(spec.loads(four_bar_chain(5)), precision=0.01)
    assert solution.merged
    for r in solution.joints:
        arcs = r.feasible.arcs
        assert all(b[0] - a[1] >= 0.01 for a, b in zip(arcs, arcs[1:])), r.joint.name


@st.composite
def _arc_sets(draw):
    cuts = sorted(draw(st.lists(st.floats(0.0, 2 * math.pi - 1e-3), min_size=2, max_size=160,
                                unique=True)))
    return ArcSet(list(zip(cuts[::2], cuts[1::2])))


@settings(max_examples=60, deadline=None, derandomize=True)
@given(_arc_sets(), st.sampled_from([0.0, 1e-3, 0.05]))
def test_coarsening_keeps_every_arc_and_bounds_the_count(domain, gap):
    """The merged set holds every point of the original, has at most the bound's arcs
    (unless gaps alone force fewer), and no two of its arcs are closer than ``gap``."""
    merged = graph._coarsened(domain, graph.CHAIN_MAX_ARCS, gap)
    assert len(merged) <= max(graph.CHAIN_MAX_ARCS, 1)
    for lo, hi in domain.arcs:
        for x in (lo, 0.5 * (lo + hi), hi):
            assert merged.contains(x)
    arcs = merged.arcs
    assert all(b[0] - a[1] >= gap for a, b in zip(arcs, arcs[1:]))
    assert merged.measure() >= domain.measure() - 1e-12


def test_merged_sets_reach_the_json_and_the_report():
    from rich.console import Console

    from linkage_cli.show.report import solution_table

    solution = solve(spec.loads(four_bar_chain(7)))
    console = Console(width=200, record=True, emoji=False)
    console.print(solution_table(solution, "deg"))
    text = console.export_text()
    assert "not exact: the sets fragment" in text and "outer enclosure" in text
    json.dumps(solution_json(solution))


@pytest.mark.parametrize("n", [9, 14])
def test_a_ring_with_too_many_branches_gives_enclosures_and_a_verified_configuration(n):
    """A ring of n four-bars is rigid in up to 2^n isolated configurations over 2^(n-1)
    branches of its cut: past ``many_branches.MOST_BRANCHES`` the sets are the
    propagation's enclosures (exact false, said under the table), and the witness, one
    root of a branch's closure (searched on every branch at once for 9, on branches
    drawn at random for 14), closes by the oracle's own matrices.  Least squares finds
    no configuration outside the enclosures."""
    from linkage_cli.solving import many_branches

    mechanism = spec.loads(four_bar_ring(n))
    solution = solve(mechanism)
    assert solution.assembles and solution.mobility == 0
    assert f"{2 ** (n - 1)} branches" in solution.enclosed and not solution.cyclic
    assert 2 ** (n - 1) > many_branches.MOST_BRANCHES
    assert closure_residual(mechanism, solution.witness) < 1e-9
    assert not any(r.exact for r in solution.joints)
    sets = {r.joint.name: r.feasible for r in solution.joints}
    for config in solutions(mechanism, np.random.default_rng(n), starts=4):
        for q, v in config.items():
            assert sets[q].contains(v, 1e-7), (q, v)


def test_a_ring_within_the_branches_stays_exact():
    """Six four-bars in a ring: 32 branches, 2^6 isolated values per joint, exact."""
    solution = solve(spec.loads(four_bar_ring(6)))
    assert solution.assembles and not solution.enclosed
    assert all(r.exact and len(r.feasible) == 64 for r in solution.joints)


@pytest.mark.parametrize("name", ["spatial-six-bar", "cyclohexane"])
def test_the_coarse_path_holds_the_exact_sets_and_verifies_its_witness(name, monkeypatch):
    """With the branch limit lowered to nothing, the shipped six-bar (three triangles: the
    witness from the cut's closed-form configurations) and cyclohexane (a two-gon: a root
    of its gap) take the coarse path: their enclosures hold the exact sets, and the
    witness closes by the oracle's own matrices."""
    from linkage_cli.solving import many_branches

    from .examples import solved

    mechanism, solution = solved(name)
    exact = {r.joint.name: r.feasible for r in solution.joints}
    monkeypatch.setattr(many_branches, "MOST_BRANCHES", 0)
    coarse = solve(mechanism)
    assert coarse.assembles and coarse.enclosed
    assert closure_residual(mechanism, coarse.witness) < 1e-9
    for r in coarse.joints:
        assert exact[r.joint.name].difference(r.feasible).measure() < 1e-9, r.joint.name


def test_a_blocking_fix_in_a_fragmenting_chain_is_named_with_an_enclosure():
    """A value outside s3's set in a chain of 12 four-bars: s3 is named, and as the
    chain's sets were merged the set given is said to be an enclosure ("lies within")."""
    from linkage_cli.show.report import blocked_message

    mechanism = spec.loads(four_bar_chain(12))
    solution = solve(mechanism, {"s3": math.radians(100.0)})
    assert not solution.assembles and solution.blocked_by[0] == "s3"
    assert not solution.blocked_by[1].contains(math.radians(100.0))
    assert solution.merged
    assert "its feasible set lies within" in blocked_message(solution, "deg")
