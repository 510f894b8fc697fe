"""Loader: every error class gives one exact message naming file, line and column."""

import math
import time
from pathlib import Path

import pytest

from linkage_cli.geometry.arcs import TAU
from linkage_cli.mechanism.errors import MechanismFileError
from linkage_cli.mechanism.spec import load, loads

GOOD = """\
name: demo
units: deg
joints:
  t1: {}
  t2: {limits: [300, 60]}
  t3: {limits: [0, 90]}
loops:
  - links:
      - {joint: t1, twist: 50}
      - {joint: -t2, angle: 180, twist: 70}
      - {joint: t3, twist: 60}
"""


def error_of(text, file="m.yaml"):
    with pytest.raises(MechanismFileError) as info:
        loads(text, file)
    return str(info.value)


def test_good_file_loads_in_radians():
    mech = loads(GOOD, "m.yaml")
    assert [j.name for j in mech.joints] == ["t1", "t2", "t3"]
    t2 = mech.joint("t2")
    assert t2.limits.contains(math.radians(330)) and t2.limits.contains(math.radians(30))
    assert not t2.limits.contains(math.radians(90))
    (loop,) = mech.loops
    assert loop.name == "loop1"
    rx = [f for f in loop.factors if f.kind == "Rx" and f.joint == "t2"][0]
    assert rx.sign == -1 and rx.const == pytest.approx(math.pi)


def test_expressions_and_full_circle_limits():
    mech = loads(GOOD.replace("[0, 90]", "[0, 2*180]").replace("units: deg", "units: deg"), "m")
    assert mech.joint("t3").limits.is_full()
    rad = loads(GOOD.replace("units: deg", "units: rad").replace("twist: 50", "twist: 2*pi/3")
                .replace("[300, 60]", "[5, 1]").replace("[0, 90]", "[0, 1]")
                .replace("angle: 180", "angle: pi"), "m")
    f = [f for f in rad.loops[0].factors if f.kind == "Rz"][0]
    assert f.const == pytest.approx(2 * math.pi / 3)


def test_unknown_key_with_suggestion():
    text = GOOD.replace("{joint: t3, twist: 60}", "{joint: t3, twsit: 60}")
    assert error_of(text) == (
        "m.yaml: unknown key 'twsit' in loops[0].links[2] (line 11, column 21): "
        "did you mean 'twist'?"
    )


def test_undeclared_joint_with_suggestion():
    text = GOOD.replace("{joint: t3, twist: 60}", "{joint: t4, twist: 60}")
    assert error_of(text) == (
        "m.yaml: undeclared joint 't4' in loops[0].links[2].joint (line 11, column 17): "
        "did you mean 't3'?"
    )


def test_unused_joint():
    text = GOOD.replace("  t3: {limits: [0, 90]}\n", "  t3: {limits: [0, 90]}\n  t9: {}\n")
    assert error_of(text) == (
        "m.yaml: joint 't9' is declared but no loop uses it in joints (line 7, column 3): "
        "remove it or use it in a loop"
    )


def test_joint_used_twice_in_a_loop():
    text = GOOD.replace("{joint: t3, twist: 60}", "{joint: t1, twist: 60}")
    assert "joint 't1' used twice in one loop in loops[0].links[2].joint (line 11" in error_of(text)


def test_wrong_types():
    assert error_of(GOOD.replace("twist: 50", "twist: [50]")) == (
        "m.yaml: expected a number, found a list in loops[0].links[0].twist (line 9, column 28)"
    )
    assert "expected a mapping, found a list in joints" in error_of(
        "name: x\njoints: [t1, t2]\nloops: []\n")
    assert "expected true or false, found text 'maybe' in expect.assembles" in error_of(
        GOOD + "expect: {assembles: maybe}\n")


def test_malformed_expressions_are_not_evaluated():
    msg = error_of(GOOD.replace("twist: 50", "twist: __import__('os')"))
    assert msg.startswith("m.yaml: invalid number \"__import__('os')\" in loops[0].links[0].twist")
    assert "unexpected character" in msg
    assert "unknown name 'os' in 'os' (only 'pi' is known)" in error_of(
        GOOD.replace("twist: 50", "twist: os"))
    assert "unexpected character '^'" in error_of(GOOD.replace("twist: 50", "twist: 2^3"))
    assert "division by zero" in error_of(GOOD.replace("twist: 50", "twist: 1/0"))
    assert "expected a number" in error_of(GOOD.replace("twist: 50", "twist: 2*"))


def test_limits_given_wrongly():
    assert error_of(GOOD.replace("[0, 90]", "[0, 90, 180]")) == (
        "m.yaml: expected [lo, hi] (two numbers), found 3 items in joints.t3.limits "
        "(line 6, column 16)"
    )
    assert "expected a list, found a number '90'" in error_of(GOOD.replace("[0, 90]", "90"))
    text = GOOD.replace("t3: {limits: [0, 90]}", "t3: {type: prismatic, limits: [2, 1]}")
    assert "expected lo <= hi for a prismatic range" in error_of(text)


def test_yaml_syntax_error_has_line_and_column():
    msg = error_of("name: x\njoints: {t1: {}\nloops: []\n")
    assert msg.startswith("m.yaml: YAML syntax error: ")
    assert "(line 3, column" in msg


def test_empty_file_and_missing_keys():
    assert error_of("") == (
        "m.yaml: the file is empty: expected a mapping with 'name', 'joints' and 'loops'"
    )
    assert error_of("name: x\n") == (
        "m.yaml: missing key 'joints' in the file (line 1, column 1): "
        "a mechanism needs 'name', 'joints' and 'loops'"
    )


def test_loop_with_no_joints():
    text = GOOD + "  - links:\n      - {twist: 30}\n"
    assert "the loop has no joints in loops[1] (line 12" in error_of(text)


def test_equation_form_errors():
    base = "name: e\nunits: rad\njoints: {t1: {}, t2: {}, t3: {}}\nloops:\n  - equation: \"{}\"\n"
    ok = "Rx(t1) Rz(1) Rx(t2) Rz(1.2) Rx(t3) Rz(0.9) = I"
    assert loads(base.replace("{}\"", ok + "\"", 1), "e")
    msg = error_of(base.replace("{}\"", "Rx(t1) Rq(1) Rx(t2) Rx(t3)\"", 1))
    assert "invalid equation in loops[0].equation (line 5, column 15): expected Rx(...)" in msg
    msg = error_of(base.replace("{}\"", "Rx(t1) Rz(t2) Rx(t3)\"", 1))
    assert "joint 't2' inside Rz(...)" in msg
    msg = error_of(base.replace("{}\"", "Rx(t1 * 2) Rz(1) Rx(t2) Rx(t3)\"", 1))
    assert "expected '+' or '-' after 't1'" in msg


def test_unknown_units_and_joint_type():
    assert "unknown units 'grad' in units (line 2, column 8): expected 'deg' or 'rad'" in error_of(
        GOOD.replace("units: deg", "units: grad"))
    assert "did you mean 'revolute'?" in error_of(
        GOOD.replace("t1: {}", "t1: {type: revolut}"))


def test_pi_in_a_degree_file_warns():
    mech = loads(GOOD.replace("twist: 50", "twist: pi/2"), "m.yaml")
    assert any("'pi' in an angle of a degree file" in w for w in mech.warnings)


def test_expect_block_is_parsed_and_validated():
    mech = loads(GOOD + "expect:\n  assembles: true\n  joints:\n    t1: {full: true}\n"
                 "    t2: {covers: [350, 10], reaches: 0}\n  witness: true\n", "m")
    e = mech.expect
    assert e.assembles is True and e.witness is True
    kinds = [(x.joint, x.kind) for x in e.joints]
    assert kinds == [("t1", "full"), ("t2", "covers"), ("t2", "reaches")]
    assert e.joints[1].value.contains(0.0) and e.joints[1].line == 16
    assert "did you mean 't1'?" in error_of(GOOD + "expect:\n  joints:\n    t11: {full: true}\n")
    assert "did you mean 'covers'?" in error_of(GOOD + "expect:\n  joints:\n    t1: {cover: [1, 2]}\n")


@pytest.mark.parametrize(
    "text, expected",
    [
        ("a: &x [1, 2]\nb: *x\n", "YAML anchors and aliases are not allowed"),
        ("name: !!python/object/apply:os.system ['echo hi']\n", "YAML tag"),
        ("x: " + "[" * 200 + "]" * 200 + "\n", "nesting deeper than 32 levels"),
    ],
)
def test_abusive_yaml_is_refused(text, expected):
    assert expected in error_of(text)


def test_alias_bomb_is_refused_quickly():
    bomb = "a: &a [x, x]\n" + "".join(
        f"{chr(98 + i)}: &{chr(98 + i)} [*{chr(97 + i)}, *{chr(97 + i)}]\n" for i in range(20))
    start = time.perf_counter()
    assert "aliases are not allowed" in error_of(bomb)
    assert time.perf_counter() - start < 1.0


def test_huge_file_is_refused(tmp_path):
    big = tmp_path / "big.yaml"
    big.write_text("# " + "x" * (2 << 20))
    with pytest.raises(MechanismFileError, match="larger than"):
        load(big)


def test_links_and_equation_forms_agree():
    from linkage_cli.solving.solver import solve

    links = loads(GOOD, "links")
    eq = loads(GOOD.replace(
        """  - links:
      - {joint: t1, twist: 50}
      - {joint: -t2, angle: 180, twist: 70}
      - {joint: t3, twist: 60}
""", '  - equation: "Rx(t1) Rz(50) Rx(-t2 + 180) Rz(70) Rx(t3) Rz(60) = I"\n'), "eq")
    a, b = solve(links), solve(eq)
    for ra, rb in zip(a.joints, b.joints):
        assert ra.feasible == rb.feasible
    assert a.assembles == b.assembles and a.mobility == b.mobility
    assert TAU > 0


UNION_AND_FORBIDDEN = """\
name: four-bar with a collision window
units: deg
joints:
  crank: {}
  elbow: {forbidden: [200, 220]}
  wrist: {}
  rocker: {limits: [[80, 100], [120, 150]], forbidden: [[90, 95]]}
loops:
  - name: four-bar
    links:
      - {joint: crank, twist: 20}
      - {joint: elbow, twist: 60}
      - {joint: wrist, twist: 45}
      - {joint: rocker, twist: 70}
"""


def test_limits_may_be_a_union_and_forbidden_arcs_are_removed():
    from linkage_cli.geometry.arcs import ArcSet

    m = loads(UNION_AND_FORBIDDEN)
    rocker = {j.name: j for j in m.joints}["rocker"].limits
    r = math.radians
    assert rocker == ArcSet([(r(80), r(90)), (r(95), r(100)), (r(120), r(150))])
    elbow = {j.name: j for j in m.joints}["elbow"].limits
    assert elbow == ArcSet([(r(220), r(200) + TAU)])


def test_the_sets_respect_a_union_and_a_forbidden_window_least_squares_agrees():
    """Every configuration least squares closes within the limits lies in the sets,
    none of whose values is in a forbidden window; and the windows' edges bound them."""
    import numpy as np

    from linkage_cli.solving.solver import solve

    from .oracles.mechanism import solutions

    m = loads(UNION_AND_FORBIDDEN)
    solution = solve(m)
    sets = {r.joint.name: r.feasible for r in solution.joints}
    r = math.radians
    assert not sets["rocker"].contains(r(92.5)) and not sets["elbow"].contains(r(210))
    assert sets["rocker"].contains(r(97.5)) and sets["rocker"].contains(r(130))
    found = solutions(m, np.random.default_rng(5), starts=40)
    assert len(found) > 10
    for config in found:
        for q, v in config.items():
            assert sets[q].contains(v, 1e-7), (q, v, sets[q])


def test_a_union_with_a_stray_number_is_refused_with_its_place():
    with pytest.raises(MechanismFileError) as err:
        loads("name: x\njoints:\n  a: {limits: [[0, 1], 2]}\nloops:\n"
              "  - links: [{joint: a, twist: 30}]\n")
    assert "expected a list, found a number '2' in joints.a.limits[1] (line 3" in str(err.value)


def test_libyaml_and_pyyaml_read_every_shipped_file_alike():
    """The fast parser gives the node tree PyYAML's own gives: values, tags and the
    line and column of every node (the lines every message names)."""
    import yaml

    from linkage_cli.mechanism.spec import compose

    def walk(node):
        yield node.tag, node.start_mark.line, node.start_mark.column
        children = node.value if isinstance(node.value, list) else []
        for child in children:
            yield from (pair for part in (child if isinstance(child, tuple) else (child,))
                        for pair in walk(part))
        if not children:
            yield node.value

    for path in sorted((Path(__file__).parents[1] / "mechanisms").glob("*.yaml")):
        text = path.read_text()
        fast = compose(text, str(path))
        assert list(walk(fast)) == list(walk(compose(text, str(path), yaml.SafeLoader)))


def test_a_syntax_error_gets_pyyaml_s_wording_whichever_parser_read_it():
    message = error_of("name: x\njoints:\n\ta: 1\n")
    assert "found character '\\t' that cannot start any token" in message
    assert "line 3, column 1" in message
