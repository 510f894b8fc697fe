"""``linkage check`` over a temporary folder of good, failing, invalid and unassemblable files."""

import json
import sys
from xml.etree import ElementTree

import pytest
from click.testing import CliRunner

from linkage_cli.cli import main

FOUR_BAR = """\
name: four-bar
units: deg
joints: {crank: {}, elbow: {}, wrist: {}, rocker: {limits: [80, 150]}}
loops:
  - links:
      - {joint: crank, twist: 20}
      - {joint: elbow, twist: 60}
      - {joint: wrist, twist: 45}
      - {joint: rocker, twist: 70}
"""
GOOD = FOUR_BAR + """expect:
  assembles: true
  joints:
    crank: {full: true}
    rocker: {covers: [85, 142], within: [84, 143], reaches: 100}
  witness: true
"""
FAILING = FOUR_BAR + """expect:
  assembles: true
  joints:
    rocker: {covers: [80, 142]}
    wrist: {full: true}
"""
NO_EXPECT = FOUR_BAR
INVALID = "name: bad\njoints: {t1: {}}\nloops:\n  - links: [{joint: t1, twsit: 3}]\n"
UNASSEMBLABLE = """\
name: too short
units: deg
joints: {p: {}, q: {}, r: {}, s: {}}
loops:
  - links: [{joint: p, twist: 10}, {joint: q, twist: 15}, {joint: r, twist: 20}, {joint: s, twist: 90}]
"""
SLOW = """\
name: seven joints, all limited
units: rad
joints:
  t1: {limits: [0.5, 3.0]}
  t2: {limits: [4.0, 7.0]}
  t3: {limits: [0.3, 2.5]}
  t4: {limits: [2.0, 4.5]}
  t5: {limits: [5.0, 7.5]}
  t6: {limits: [1.0, 3.5]}
  t7: {limits: [3.0, 5.5]}
loops:
  - equation: "Rx(t1) Rz(0.9) Rx(t2) Rz(1.2) Rx(t3) Rz(0.7) Rx(t4) Rz(1.4)
      Rx(t5) Rz(0.8) Rx(t6) Rz(1.1) Rx(t7) Rz(1.0)"
"""


@pytest.fixture
def designs(tmp_path):
    (tmp_path / "sub").mkdir()
    files = {"good.yaml": GOOD, "failing.yaml": FAILING, "sub/plain.yml": NO_EXPECT,
             "invalid.yaml": INVALID, "unassemblable.yaml": UNASSEMBLABLE}
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    (tmp_path / "notes.txt").write_text("not a mechanism")
    return tmp_path


def run(*args, env=None):
    return CliRunner().invoke(main, ["check", *map(str, args)], catch_exceptions=False, env=env)


def results_of(*args):
    result = run(*args, "--json")
    return result, json.loads(result.output)


def by_name(doc):
    return {f["file"].rsplit("/", 1)[-1]: f for f in doc["files"]}


def test_exit_codes(designs):
    assert run(designs / "good.yaml").exit_code == 0
    assert run(designs / "good.yaml", designs / "sub").exit_code == 0
    assert run(designs).exit_code == 1
    empty = designs / "empty"
    empty.mkdir()
    result = run(empty)
    assert result.exit_code == 2 and "no mechanism files" in result.output
    assert run(designs / "missing").exit_code == 2


def test_json_counts_and_assertions(designs):
    result, doc = results_of(designs, "--jobs", "2")
    assert result.exit_code == 1
    assert doc["passed"] == 2 and doc["failed"] == 3
    files = by_name(doc)
    assert set(files) == {"good.yaml", "failing.yaml", "plain.yml", "invalid.yaml",
                          "unassemblable.yaml"}
    good = files["good.yaml"]
    assert good["passed"] and [a["name"] for a in good["assertions"]] == [
        "assembles", "joints.crank.full", "joints.rocker.covers", "joints.rocker.within",
        "joints.rocker.reaches", "witness"]
    failing = {a["name"]: a for a in files["failing.yaml"]["assertions"]}
    covers = failing["joints.rocker.covers"]
    assert not covers["passed"] and covers["line"] == 13
    assert covers["expected"] == "covers [80°, 142°]" and covers["measured"] == "[84.11°, 142.1°]"
    # the same as numbers, in radians: the asked set, and the measured set with its kind
    import math

    (want_lo, want_hi), = covers["expected_value"]
    assert (want_lo, want_hi) == pytest.approx((math.radians(80), math.radians(142)))
    (lo, hi), = covers["measured_value"]["feasible"]
    assert math.degrees(lo) == pytest.approx(84.11, abs=0.01)
    assert math.degrees(hi) == pytest.approx(142.1, abs=0.05)
    assert covers["measured_value"]["exact"] is True
    assert failing["assembles"]["expected_value"] is True
    assert failing["assembles"]["measured_value"] is True
    assert not failing["joints.wrist.full"]["passed"]
    assert failing["assembles"]["passed"]
    assert files["plain.yml"]["passed"]  # no expect: parses and assembles
    invalid = files["invalid.yaml"]
    assert not invalid["passed"] and "unknown key 'twsit'" in invalid["error"]
    assert invalid["line"] == 4
    unassemblable = files["unassemblable.yaml"]
    assert not unassemblable["passed"]
    assert unassemblable["assertions"][0]["measured"] == "false"


def test_results_do_not_depend_on_jobs(designs):
    _, one = results_of(designs, "--jobs", "1")
    _, two = results_of(designs, "--jobs", "2")
    for doc in (one, two):
        for f in doc["files"]:
            f.pop("seconds")
        doc.pop("seconds")
    assert one == two


def test_junit_xml_is_valid_and_complete(designs, tmp_path):
    report = tmp_path / "out" / "junit.xml"
    report.parent.mkdir()
    run(designs, "--junit", report)
    root = ElementTree.parse(report).getroot()
    assert root.tag == "testsuites"
    suites = {s.get("name").rsplit("/", 1)[-1]: s for s in root.findall("testsuite")}
    assert len(suites) == 5
    failing = suites["failing.yaml"]
    assert failing.get("failures") == "2" and failing.get("tests") == "3"
    failures = [c for c in failing.findall("testcase") if c.find("failure") is not None]
    assert {c.get("name") for c in failures} == {"joints.rocker.covers", "joints.wrist.full"}
    message = failures[0].find("failure").get("message")
    assert "expected" in message and "measured" in message
    invalid = suites["invalid.yaml"]
    assert invalid.get("errors") == "1" and invalid.find("testcase/error") is not None
    assert all(c.find("failure") is None for c in suites["good.yaml"].findall("testcase"))


def test_github_annotations_point_at_the_failing_lines(designs):
    plain = run(designs)
    assert "::error" not in plain.output
    result = run(designs, env={"GITHUB_ACTIONS": "true"})
    lines = [ln for ln in result.output.splitlines() if ln.startswith("::error")]
    failing = str(designs / "failing.yaml")
    assert f"::error file={failing},line=13,title=joints.rocker.covers::" in "\n".join(lines)
    assert any(ln.startswith(f"::error file={failing},line=14,title=joints.wrist.full::")
               for ln in lines)
    invalid = str(designs / "invalid.yaml")
    (line,) = [ln for ln in lines if f"file={invalid},line=4," in ln]
    assert invalid not in line.split("::")[-1]  # the file is the annotation's, not repeated
    assert len(lines) == 4
    # under the file's header its error is not prefixed with its name again
    text = plain.output.splitlines()
    assert text.count(invalid) == 1 and not any(ln.startswith(f"  {invalid}:") for ln in text)


def test_a_slow_file_times_out_alone(designs):
    (designs / "slow.yaml").write_text(SLOW)
    result, doc = results_of(designs / "slow.yaml", designs / "good.yaml", "--timeout", "0.05",
                             "--jobs", "1")
    files = by_name(doc)
    assert files["slow.yaml"]["error"] == "timed out after 0.05 s"
    assert files["good.yaml"]["passed"]
    assert result.exit_code == 1


def test_table_and_failure_blocks(designs):
    output = run(designs).output
    assert "FAILED" in output and "2 passed, 3 failed" in output
    assert "line 13: joints.rocker.covers" in output
    assert "expected: covers [80°, 142°]" in output and "measured: [84.11°, 142.1°]" in output


def test_check_does_not_import_matplotlib(designs):
    run(designs / "good.yaml")
    assert "matplotlib" not in sys.modules


def test_check_help_has_an_example():
    result = CliRunner().invoke(main, ["check", "--help"])
    assert result.exit_code == 0 and "Example" in result.output


def test_exact_sets_over_a_cycle_decide_covers_and_reaches(tmp_path):
    """In the two loops sharing two joints, f's set over the rigid cut is exact:
    least squares closes configurations at 215° and 292° but none at 212°.  So
    ``covers: [215, 292]`` passes (an enclosure could not pass it), ``reaches: 212``
    fails as proved false, ``covers: [213, 292]`` too, and the shipped file passes."""
    import math
    from pathlib import Path

    import numpy as np

    from linkage_cli.mechanism import spec
    from linkage_cli.show.check import UNDECIDED, check_file

    from ..oracles.mechanism import solutions

    source = Path(__file__).resolve().parents[2] / "mechanisms" / "two-loops-sharing-two-joints.yaml"
    text = source.read_text()
    assert "reaches: 250" in text
    for claim, passes in (("covers: [215, 292]", True), ("reaches: 212", False),
                          ("covers: [213, 292]", False)):
        wrong = tmp_path / "wrong.yaml"
        wrong.write_text(text.replace("reaches: 250", claim))
        result = check_file(str(wrong))
        failed = [a for a in result.assertions if not a.passed]
        assert [a.name for a in failed] == ([] if passes else [f"joints.f.{claim.split(':')[0]}"])
        assert not any(a.measured.startswith(UNDECIDED) for a in failed)
    assert check_file(str(source)).passed
    mech = spec.load(source)
    rng = np.random.default_rng(7)
    for degrees, closes in ((215, True), (292, True), (212, False)):
        found = [solutions(mech, rng, starts=1, fixed={"f": math.radians(degrees)}, tol=1e-9)
                 for _ in range(20)]
        assert any(found) == closes


def test_a_worker_that_dies_or_overruns_is_replaced_and_its_file_fails_alone(designs,
                                                                             monkeypatch):
    import os
    import signal

    from benchmarks.families import four_bar_ring
    from linkage_cli.show import check as batch

    (designs / "slow.yaml").write_text(four_bar_ring(7))  # about 7 s
    real = batch.check_file

    def dies_on_bad(path, *args):
        if path.endswith("crash.yaml"):
            os.kill(os.getpid(), signal.SIGKILL)
        return real(path, *args)

    (designs / "crash.yaml").write_text((designs / "good.yaml").read_text())
    monkeypatch.setattr(batch, "check_file", dies_on_bad)
    files = [designs / n for n in ("crash.yaml", "good.yaml", "slow.yaml", "good.yaml",
                                   "crash.yaml", "good.yaml")]
    results = batch.run_checks(files, jobs=1, timeout=1.0)
    assert [r.file for r in results] == [str(f) for f in files]
    assert [r.error for r in results] == ["the checking process died", "",
                                          "timed out after 1 s", "",
                                          "the checking process died", ""]
    assert [r.passed for r in results] == [False, True, False, True, False, True]


def test_a_tested_set_decides_only_what_verified_configurations_prove(tmp_path):
    """The shipped 7R's sets come from sweeps (tested, not proved), all claims in one
    file.  q1's set is [73.65, 140.7] within stops [40, 160]: ``within`` and ``covers``
    that an exact set would pass cannot be decided; ``reaches 60`` fails as proved
    (fixing q1 there leaves a 6R, solved exactly); q2 ``within [0, 10]`` fails as proved
    (the witness has 115.9); q6 ``reaches 100`` passes by fixing, q5 ``reaches 145``
    too.  Least squares agrees on q6 = 100 and q1 = 60."""
    import math
    from pathlib import Path

    import numpy as np

    from linkage_cli.mechanism import spec
    from linkage_cli.show.check import UNDECIDED, check_file

    from ..oracles.mechanism import solutions

    source = Path(__file__).resolve().parents[2] / "mechanisms" / "spatial-7r-loop.yaml"
    text = source.read_text()
    shipped = "    q1: {reaches: 100}\n    q4: {reaches: 0}\n    q5: {reaches: 145}\n"
    assert shipped in text
    claims = tmp_path / "claims.yaml"
    claims.write_text(text.replace(shipped, "    q1: {within: [73, 141], covers: [80, 130], "
                                            "reaches: 60}\n    q5: {reaches: 145}\n"
                                            "    q2: {within: [0, 10]}\n    q6: {reaches: 100}\n"))
    verdicts = {a.name: "pass" if a.passed else
                "undecided" if a.measured.startswith(UNDECIDED) else "fail"
                for a in check_file(str(claims)).assertions if a.name.startswith("joints.")}
    assert verdicts == {"joints.q1.within": "undecided", "joints.q1.covers": "undecided",
                        "joints.q1.reaches": "fail", "joints.q5.reaches": "pass",
                        "joints.q2.within": "fail", "joints.q6.reaches": "pass"}
    mech = spec.load(source)
    rng = np.random.default_rng(3)
    assert solutions(mech, rng, starts=12, fixed={"q6": math.radians(100)}, tol=1e-10)
    assert not solutions(mech, rng, starts=12, fixed={"q1": math.radians(60)}, tol=1e-10)
