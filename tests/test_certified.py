"""Verdicts are proved or say that they are not: no false "cannot be assembled",
``check`` judging enclosures only by what they prove, tolerances relative to the
mechanism's length scale, and inputs no double carries refused at load time."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from click.testing import CliRunner

from linkage_cli.cli import main
from linkage_cli.geometry.arcs import IntervalSet
from linkage_cli.mechanism import spec
from linkage_cli.mechanism.errors import MechanismFileError
from linkage_cli.show import check
from linkage_cli.solving import graph
from linkage_cli.solving.solver import solve

from .examples import EXAMPLES
from .oracles.mechanism import closure_residual


def four_bar_chain(n: int) -> str:
    """n copies of the shipped spherical four-bar, each loop's rocker the next loop's
    crank, no limits: every crank angle assembles."""
    joints = [f"  s{i}: {{}}" for i in range(n + 1)]
    joints += [f"  {k}{i}: {{}}" for i in range(n) for k in "ew"]
    loops = [f"""  - name: L{i}
    links:
      - {{joint: s{i}, twist: 20}}
      - {{joint: e{i}, twist: 60}}
      - {{joint: w{i}, twist: 45}}
      - {{joint: s{i + 1}, twist: 70}}""" for i in range(n)]
    return (f"name: chain of {n} four-bars\nunits: deg\njoints:\n" + "\n".join(joints)
            + "\nloops:\n" + "\n".join(loops) + "\n")


def test_a_chain_of_eleven_four_bars_assembles_with_a_verified_witness():
    """It used to give every joint the empty set and exit 1: the witness search gave
    up on the last joint's 1709 arcs and that was read as a proof."""
    mech = spec.loads(four_bar_chain(11), "chain.yaml")
    solution = solve(mech)
    assert solution.assembles and not solution.undecided
    assert closure_residual(mech, solution.witness) < 1e-12  # the oracles' own matrices
    assert solution.joints[0].feasible.is_full()  # s0 is a crank: it turns fully
    last = next(r.feasible for r in solution.joints if r.joint.name == "s11")
    # really fragmented (2^11 arcs): merged into a flagged outer enclosure, not dropped
    # (tests/test_growth.py checks such enclosures against least squares)
    assert len(last) == graph.CHAIN_MAX_ARCS and solution.merged["s11"] > 0
    assert not any(r.exact for r in solution.joints)


def test_no_witness_and_no_proof_is_undecided_exit_3(monkeypatch, tmp_path):
    """Where no configuration is found and nothing proves there is none, the answer is
    'undecided' (exit 3), with the sets as outer enclosures, never 'no'."""
    from linkage_cli.solving import cycles, graph

    monkeypatch.setattr(graph, "tree_witness", lambda *a, **k: None)
    monkeypatch.setattr(cycles, "mechanism_witness", lambda *a, **k: None)
    path = tmp_path / "chain.yaml"
    path.write_text(four_bar_chain(2))
    result = CliRunner().invoke(main, ["solve", str(path)])
    assert result.exit_code == 3
    assert "undecided" in result.output
    result = CliRunner().invoke(main, ["solve", str(path), "--json"])
    assert result.exit_code == 3
    doc = __import__("json").loads(result.stdout)
    assert doc["assembles"] is None and doc["undecided"]
    assert all(j["feasible"] and not j["exact"] for j in doc["joints"])
    path.write_text(four_bar_chain(2) + "expect:\n  assembles: false\n")
    (verdict,) = check.check_file(str(path)).assertions
    assert not verdict.passed and verdict.measured.startswith("undecided")


STEPHENSON_III = """\
name: planar Stephenson III six-bar with an output stop
units: deg
joints: {O2: {}, A: {}, B: {}, O4: {}, C: {}, D: {}, O6: {limits: [60, 200]}}
loops:
  - name: four-bar
    links:
      - {joint: O2, length: 1.2}
      - {joint: A, length: 3.5}
      - {joint: B, length: 3}
      - {joint: O4, length: 4}
  - name: dyad
    links:
      - {joint: O2, angle: 251.56505117707798, length: 1.2}
      - {joint: A, angle: 40, length: 2}
      - {joint: C, length: 3}
      - {joint: D, length: 2.5}
      - {joint: O6, length: 3.1622776601683795}
"""


def _circle_meet(p, r, q, s):
    d = q - p
    dist = math.hypot(*d)
    a = (r * r - s * s + dist * dist) / (2 * dist)
    h2 = r * r - a * a
    if h2 < 0:
        return []
    perp = np.array([-d[1], d[0]]) / dist
    mid = p + a * d / dist
    return [mid + math.sqrt(h2) * perp, mid - math.sqrt(h2) * perp]


def stephenson_output_values(samples: int) -> np.ndarray:
    """The output O6's values (degrees, within its stops) over a crank turn, by circle
    intersections: the ground pivots at (0, 0), (4, 0) and (-1, 3); the coupler point C
    2 from A at 40 degrees from AB; O6's value the exterior angle D -> O6 -> O2."""
    o4, o6 = np.array([4.0, 0.0]), np.array([-1.0, 3.0])
    turn = np.array([[math.cos(math.radians(40)), -math.sin(math.radians(40))],
                     [math.sin(math.radians(40)), math.cos(math.radians(40))]])
    values = []
    for crank in np.linspace(0.0, 2 * math.pi, samples):
        a = 1.2 * np.array([-math.cos(crank), -math.sin(crank)])
        for b in _circle_meet(a, 3.5, o4, 3.0):
            c = a + 2.0 * turn @ ((b - a) / 3.5)
            for d in _circle_meet(c, 3.0, o6, 2.5):
                ground, dyad = -o6, o6 - d
                out = math.atan2(ground[1], ground[0]) - math.atan2(dyad[1], dyad[0])
                values.append(math.degrees(out) % 360.0)
    values = np.array(values)
    return np.sort(values[(values >= 60.0) & (values <= 200.0)])


@pytest.fixture(scope="module")
def stephenson(tmp_path_factory):
    path = tmp_path_factory.mktemp("stephenson") / "st3.yaml"
    path.write_text(STEPHENSON_III)
    return path


def test_the_stephenson_output_has_a_hole_the_oracle_sees(stephenson):
    values = stephenson_output_values(40001)
    gaps = np.diff(values)
    k = int(np.argmax(gaps))
    assert values[k] == pytest.approx(148.37, abs=0.01)
    assert values[k + 1] == pytest.approx(151.32, abs=0.01)
    # the solve's set holds every value the oracle reaches (an outer enclosure at least)
    mech = spec.load(stephenson)
    o6 = next(r.feasible for r in solve(mech).joints if r.joint.name == "O6")
    assert all(o6.contains(math.radians(v), 1e-9) for v in values[::50])


@pytest.mark.parametrize("claim, passes", [
    ("reaches: 150", False),          # inside the hole: proved impossible by --fix O6=150
    ("covers: [140, 160]", False),    # across the hole
    ("reaches: 100", True),           # a verified configuration
    ("within: [60, 200]", True),      # the enclosure lies inside
    ("within: [60, 190]", False),     # verified configurations reach 200
])
def test_check_judges_the_stephenson_enclosure_by_proofs(stephenson, tmp_path, claim, passes):
    path = tmp_path / "claim.yaml"
    path.write_text(STEPHENSON_III + f"expect:\n  joints:\n    O6: {{{claim}}}\n")
    result = check.check_file(str(path))
    (joint,) = [a for a in result.assertions if a.name.startswith("joints.")]
    assert joint.passed is passes, joint.measured
    if claim == "reaches: 150":
        assert "proved" in joint.measured


def test_full_on_an_enclosure_is_undecided_not_failed_as_false(stephenson, tmp_path):
    """Without the stop O6 turns fully; an enclosure cannot certify it, and says so."""
    path = tmp_path / "full.yaml"
    path.write_text(STEPHENSON_III.replace("O6: {limits: [60, 200]}", "O6: {}")
                    + "expect:\n  joints:\n    O2: {full: true}\n")
    (joint,) = check.check_file(str(path)).assertions
    assert not joint.passed and joint.measured.startswith(check.UNDECIDED)


@pytest.mark.parametrize("entry, what", [
    ("{joint: b, length: 1e12}", "less than 1/1e+09 of the largest"),
    ("{joint: b, length: 3, twist: 1e20}", "more than 1000 turns"),
    ("{joint: b, length: 1e400}", "is not a finite number"),
])
def test_numbers_no_double_carries_are_refused_with_their_line(entry, what):
    text = f"""name: bad
units: deg
joints: {{a: {{}}, b: {{}}, c: {{}}, d: {{}}}}
loops:
  - links:
      - {{joint: a, length: 1}}
      - {entry}
      - {{joint: c, length: 3}}
      - {{joint: d, length: 2}}
"""
    with pytest.raises(MechanismFileError) as info:
        spec.loads(text, "bad.yaml")
    assert what in str(info.value) and "line " in str(info.value)


def scaled(mech, k: float):
    """The mechanism with every length, offset and slider limit multiplied by k."""
    loops = tuple(replace(loop, factors=tuple(
        replace(f, const=f.const * k) if f.kind[0] == "T" else f for f in loop.factors))
        for loop in mech.loops)
    joints = tuple(j if j.revolute else replace(j, limits=_scaled_interval(j.limits, k))
                   for j in mech.joints)
    return replace(mech, loops=loops, joints=joints)


def _scaled_interval(s: IntervalSet, k: float) -> IntervalSet:
    return IntervalSet((lo * k, hi * k) for lo, hi in s)


SCALED = ["planar-crank-rocker", "planar-slider-crank", "planar-watt-six-bar",
          "spatial-three-sliders", "spatial-gantry-stroke", "spatial-six-bar"]


@pytest.mark.parametrize("name", SCALED)
@pytest.mark.parametrize("k", [1e-6, 1e6])
def test_scaled_examples_give_the_same_sets_mobility_and_verdicts(name, k):
    mech = spec.load(EXAMPLES / f"{name}.yaml")
    base, other = solve(mech), solve(scaled(mech, k))
    assert other.assembles == base.assembles and other.mobility == base.mobility
    assert not other.undecided
    for a, b in zip(base.joints, other.joints):
        assert len(a.feasible) == len(b.feasible), a.joint.name
        unit = 1.0 if a.joint.revolute else k
        for (lo, hi), (lo2, hi2) in zip(a.feasible, b.feasible):
            for x, y in ((lo, lo2), (hi, hi2)):
                if math.isfinite(x):
                    assert y / unit == pytest.approx(x, abs=1e-7), a.joint.name
