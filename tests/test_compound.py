"""Ball (spherical) and universal joints in the file format (``mechanism.compound``):
their revolutes, a cone limit, per-axis stops, the idle spin of a rod between two ball
joints, and every misuse refused with its line."""

import math

import numpy as np
import pytest

from linkage_cli.mechanism.closure import loop_matrix
from linkage_cli.mechanism.spec import loads

from .examples import EXAMPLES
from .oracles.matrices import transform
from .test_spec import error_of

RSSR = (EXAMPLES / "rssr.yaml").read_text()
RSUR = (EXAMPLES / "rsur.yaml").read_text()


def test_a_ball_joint_is_three_revolutes_and_its_cone_limits_the_second():
    mech = loads(RSSR, "rssr.yaml")
    names = [j.name for j in mech.joints]
    assert names == ["crank", "ball1_1", "ball1_2", "ball1_3", "ball2_2", "ball2_3", "rocker"]
    cone = mech.joint("ball1_2")
    assert cone.limits.contains(math.radians(149.9)) and cone.limits.contains(math.radians(-149.9))
    assert not cone.limits.contains(math.radians(151)) and cone.display == "signed"


def test_the_ball_joints_revolutes_turn_about_x_then_y_then_x():
    """The loop product against the RSUR written out with the oracles' own matrices
    (a true Ry): ball Rx(q1) Ry(q2) Rx(q3), universal joint Rx(u) Ry(v); and the stem's
    angle from the socket's axis is |q2|."""
    mech = loads(RSUR, "rsur.yaml")
    rng = np.random.default_rng(0)
    for _ in range(5):
        q = {j.name: rng.uniform(0, 2 * math.pi) for j in mech.joints}
        chain = [("Rx", q["crank"]), ("Tz", 1.0), ("Rz", math.pi / 2),
                 ("Rx", q["ball_1"]), ("Ry", q["ball_2"]), ("Rx", q["ball_3"]), ("Tz", 3.0),
                 ("Rx", q["cross_1"]), ("Ry", q["cross_2"]), ("Tz", 2.0), ("Rz", math.pi / 2),
                 ("Rx", q["rocker"]), ("Tx", 1.5), ("Tz", 2.5), ("Rz", math.radians(60))]
        expected = np.eye(4)
        for kind, arg in chain:
            expected = expected @ transform(kind, arg)
        assert np.allclose(loop_matrix(mech.loops[0], q), expected, atol=1e-12)
        stem = (transform("Rx", q["ball_1"]) @ transform("Ry", q["ball_2"])
                @ transform("Rx", q["ball_3"]))[:3, 0]
        assert math.isclose(math.acos(np.clip(stem[0], -1, 1)),
                            abs(math.remainder(q["ball_2"], 2 * math.pi)), abs_tol=1e-9)


def test_a_rod_between_two_ball_joints_holds_its_idle_spin():
    mech = loads(RSSR, "rssr.yaml")
    assert "ball2_1" not in [j.name for j in mech.joints]
    (note,) = mech.notes
    assert "idle motion, not counted in the mobility" in note and "ball2_1" in note


def test_a_universal_joint_has_two_revolutes_with_their_own_stops():
    mech = loads(RSUR, "rsur.yaml")
    assert mech.joint("cross_1").limits.is_full()
    assert mech.joint("cross_2").limits.contains(math.radians(90))
    assert not mech.joint("cross_2").limits.contains(math.radians(150))
    assert not mech.notes  # the universal joint stops the spin itself


@pytest.mark.parametrize("change, problem", [
    ("ball: {type: spherical}", None),
    ("ball: {type: spherical, limits: [0, 10]}", "'limits' of a spherical joint is given per axis"),
    ("ball: {type: spherical, display: signed}", "'display' of a spherical joint is given per axis"),
    ("ball: {type: universal}", None),
    ("ball: {type: universal, cone: 30}", "'cone' applies to spherical joints only"),
    ("ball: {type: spherical, cone: 0}", "a cone must be more than 0 and at most 180"),
    ("ball: {type: spherical, axes: [{}, {}, {}, {}]}", "a spherical joint has 3 axes, found 4"),
    ("ball: {type: spherical, axes: [{limits: [0, 10], twist: 3}]}", "unknown key 'twist'"),
    ("ball: {type: sphercal}", "unknown joint type 'sphercal'"),
    ("ball: {cone: 30}", "'cone' applies to spherical and universal joints only"),
])
def test_ball_and_universal_joint_misuse_is_refused_with_its_line(change, problem):
    text = RSUR.replace("ball: {type: spherical}", change)
    if problem is None:
        loads(text, "m.yaml")
        return
    message = error_of(text)
    assert problem in message and "m.yaml" in message and "line" in message


def test_a_reversed_ball_joint_and_one_in_an_equation_are_refused():
    assert "a spherical joint cannot be reversed" in error_of(
        RSUR.replace("{joint: ball, length: 3.0}", "{joint: -ball, length: 3.0}"))
    text = ("name: e\njoints: {b: {type: spherical}}\nloops:\n"
            "  - equation: \"Rx(b) Rz(90)\"\n")
    assert "spherical joint 'b' in an equation" in error_of(text)


def test_a_name_taken_by_a_compound_joints_revolute_is_refused():
    text = RSUR.replace("  rocker: {}", "  rocker: {}\n  ball_1: {}")
    assert "joint 'ball_1' is declared twice" in error_of(text)


def test_the_idle_spin_cannot_be_limited():
    text = RSSR.replace("ball2: {type: spherical}",
                        "ball2: {type: spherical, axes: [{limits: [0, 10]}]}")
    assert "is the idle spin of a rod between two ball joints" in error_of(text)


def test_the_shipped_rssr_moves_once_its_rods_spin_is_held():
    """Eight revolutes less the held spin: one degree of freedom, every set tested
    (the axes meet), the cone respected by every verified configuration."""
    from .examples import solved

    mech, solution = solved("rssr")
    assert solution.assembles and solution.mobility == 1 and solution.tested
    cone = mech.joint("ball1_2").limits
    assert cone.contains(solution.witness["ball1_2"])
    sets = {r.joint.name: r.feasible for r in solution.joints}
    ((lo, hi),) = sets["rocker"].arcs  # its stops, reached at both ends
    ((want_lo, want_hi),) = mech.joint("rocker").limits.arcs
    assert abs(lo - want_lo) < 1e-9 and abs(hi - want_hi) < 1e-9


@pytest.mark.slow
@pytest.mark.parametrize("name", ["rssr", "rsur"])
def test_every_set_of_the_shipped_rssr_and_rsur_against_least_squares(name):
    from .examples import solved
    from .test_mobile_loop import check_joint

    mech, solution = solved(name)
    for r in solution.joints:
        check_joint(mech, solution, r.joint.name, starts=10, rng=np.random.default_rng(0))
