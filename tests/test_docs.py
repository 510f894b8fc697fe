"""The examples in the user docs load and solve as the docs say."""

import math
import re
from pathlib import Path

from linkage_cli.mechanism.spec import loads
from linkage_cli.solving.solver import solve

DOCS = Path(__file__).resolve().parents[1] / "docs"


def yaml_blocks():
    text = (DOCS / "mechanism-format.md").read_text()
    return re.findall(r"```yaml\n(.*?)```", text, re.S)


def test_complete_examples_load_and_solve():
    complete = [b for b in yaml_blocks() if b.startswith("name:")]
    assert len(complete) == 4
    for block in complete:
        assert solve(loads(block, "doc")).assembles


def test_fragments_load_inside_the_first_example():
    blocks = yaml_blocks()
    first = blocks[0]
    (joints,) = [b for b in blocks if b.startswith("joints:") and "t1:" in b]
    (expect,) = [b for b in blocks if b.startswith("expect:")]
    mech = loads(first + expect, "doc")
    assert mech.expect.assembles and len(mech.expect.joints) == 4
    lines = [ln.split(":")[0].strip() for ln in joints.splitlines()[1:]]
    loop = "loops:\n  - links:\n" + "".join(
        f"      - {{joint: {q}, twist: 40}}\n" for q in lines if not q.startswith("p"))
    loop += "      - {joint: p1, length: 1}\n"
    mech = loads("name: j\n" + joints + loop, "doc")
    assert mech.joint("t4").limits.is_full() and mech.joint("t3").limits.contains(0.0)


def test_the_ball_and_universal_joint_fragment_names_their_revolutes():
    (joints,) = [b for b in yaml_blocks() if "type: spherical" in b]
    loop = ("loops:\n  - links:\n      - {joint: ball, offset: 1}\n"
            "      - {joint: socket, length: 2, twist: 90}\n"
            "      - {joint: cross, length: 1, twist: 40}\n")
    mech = loads("name: j\n" + joints + loop, "doc")
    assert [j.name for j in mech.joints] == ["ball_1", "ball_2", "ball_3", "socket_2",
                                            "socket_3", "cross_1", "cross_2"]
    assert mech.notes  # the rod from ball to socket spins idly: socket_1 is held
    assert mech.joint("socket_2").limits.contains(math.radians(-29.9))
    assert not mech.joint("cross_2").limits.contains(math.radians(31))


def test_the_planar_slider_fragment_is_a_slider_crank():
    (fragment,) = [b for b in yaml_blocks() if "slide: length" in b]
    text = ("name: s\nunits: deg\njoints: {crank: {}, rod: {}, pin: {}, stroke: {type: prismatic}}"
            "\nloops:\n  - links:\n" + fragment)
    sets = {r.joint.name: r.feasible for r in solve(loads(text, "doc")).joints}
    assert sets["crank"].is_full() and len(sets["stroke"]) == 2


def test_the_textbook_four_bar_reads_back_the_textbooks_rocker_angles():
    """theta4 = 2 atan2(-B +- sqrt(B^2 - 4AC), 2A) (Freudenstein's closed form, as in
    Norton's Design of Machinery) at theta2 = 60 degrees, against the documented file."""
    import math

    (block,) = [b for b in yaml_blocks() if b.startswith("name: textbook")]
    a, b, c, d = 1.5, 4.5, 3.5, 4.0
    t2 = math.radians(60)
    k1, k2, k3 = d / a, d / c, (a * a - b * b + c * c + d * d) / (2 * a * c)
    big_a = math.cos(t2) - k1 - k2 * math.cos(t2) + k3
    big_b = -2 * math.sin(t2)
    big_c = k1 - (k2 + 1) * math.cos(t2) + k3
    root = math.sqrt(big_b**2 - 4 * big_a * big_c)
    expected = sorted(2 * math.atan2(-big_b + s * root, 2 * big_a) % math.tau for s in (-1, 1))
    solution = solve(loads(block, "doc"), fix={"theta2": t2})
    (theta4,) = [r.feasible for r in solution.joints if r.joint.name == "theta4"]
    got = sorted(lo for lo, _ in theta4.arcs)
    assert theta4.is_finite_points() and len(got) == 2
    assert all(abs(g - e) < 1e-9 for g, e in zip(got, expected))
