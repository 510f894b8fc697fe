"""``linkage solve`` through click's runner, against the contract and closed forms."""

import json
import math
from pathlib import Path

import pytest
from click.testing import CliRunner

from linkage_cli.cli import main

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "mechanisms"
TAU = 2 * math.pi


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


@pytest.mark.parametrize(
    "name, code",
    [("fig4-equation", 0), ("spherical-four-bar", 0), ("all-limited-loop", 0),
     ("unassemblable", 1), ("two-loop-chain", 0), ("paper-fig9-loop", 1)],
)
def test_examples_solve_with_the_expected_exit_code(name, code):
    result = run("solve", EXAMPLES / f"{name}.yaml")
    assert result.exit_code == code, result.output
    assert ("assembles: yes" if code == 0 else "assembles: no") in result.output


def json_of(*args):
    result = run("solve", *args, "--json")
    return result, json.loads(result.output)


def test_json_follows_the_contract():
    result, doc = json_of(EXAMPLES / "fig4-equation.yaml")
    assert result.exit_code == 0
    assert set(doc) == {"name", "file", "assembles", "mobility", "joints", "auxiliary", "witness",
                        "residual", "precision", "seconds", "four_bars",  # additions:
                        "isolated_configurations"}
    assert doc["four_bars"] == []
    assert doc["assembles"] is True and doc["mobility"] == 2 and doc["auxiliary"] == []
    assert doc["residual"] < 1e-9 and doc["precision"] == 1e-9
    for joint in doc["joints"]:
        assert set(joint) == {"name", "type", "limits", "feasible", "full", "exact", "proved"}
        assert joint["limits"] == [[0.0, TAU]]
        arcs = joint["feasible"]
        assert arcs == sorted(arcs)
        for lo, hi in arcs:
            assert 0 <= lo < TAU and lo <= hi <= lo + TAU
        for (_, hi), (lo2, _) in zip(arcs, arcs[1:]):
            assert hi < lo2
        assert joint["full"] == (arcs == [[0.0, TAU]])
    assert set(doc["witness"]) == {"t1", "t2", "t3", "t4", "t5"}


def test_json_of_an_unassemblable_mechanism():
    result, doc = json_of(EXAMPLES / "unassemblable.yaml")
    assert result.exit_code == 1
    assert doc["assembles"] is False and doc["witness"] is None
    assert all(j["feasible"] == [] for j in doc["joints"])


def test_arc_through_zero_in_json():
    _, doc = json_of(EXAMPLES / "all-limited-loop.yaml")
    b = next(j for j in doc["joints"] if j["name"] == "b")
    lo, hi = b["limits"][0]
    assert lo == pytest.approx(math.radians(300)) and hi == pytest.approx(math.radians(80) + TAU)


def four_bar_rocker_range():
    """Rocker-pivot extremes from the cosine law: the diagonal from the wrist to the
    crank pivot is at most crank + coupler (80) and at least coupler - crank (40)."""
    a, b = math.radians(45), math.radians(70)  # rocker link, ground link at the pivot
    out = []
    for diag in (80, 40):
        c = (math.cos(a) * math.cos(b) - math.cos(math.radians(diag))) / (math.sin(a) * math.sin(b))
        out.append(math.degrees(math.acos(c)))
    return sorted(out)


def test_four_bar_against_the_cosine_law():
    lo, hi = four_bar_rocker_range()
    _, doc = json_of(EXAMPLES / "spherical-four-bar.yaml")
    joints = {j["name"]: j for j in doc["joints"]}
    assert joints["crank"]["full"] is True
    ((rlo, rhi),) = joints["rocker"]["feasible"]
    assert math.degrees(rlo) == pytest.approx(lo, abs=1e-9)
    assert math.degrees(rhi) == pytest.approx(hi, abs=1e-9)


def test_fix_narrows_the_other_joints():
    _, free = json_of(EXAMPLES / "spherical-four-bar.yaml")
    result, fixed = json_of(EXAMPLES / "spherical-four-bar.yaml", "--fix", "crank=40")
    assert result.exit_code == 0
    rocker = next(j for j in fixed["joints"] if j["name"] == "rocker")
    assert rocker["feasible"][0][1] - rocker["feasible"][0][0] < 1e-9  # one rocker angle
    assert fixed["witness"]["crank"] == pytest.approx(math.radians(40))
    assert fixed["residual"] < 1e-9
    crank = next(j for j in fixed["joints"] if j["name"] == "crank")
    assert crank["feasible"] == [[pytest.approx(math.radians(40))] * 2]
    assert fixed["mobility"] == 0 and free["mobility"] == 1


def test_fix_outside_the_feasible_set_is_a_no():
    result = run("solve", EXAMPLES / "spherical-four-bar.yaml", "--fix", "rocker=160")
    assert result.exit_code == 1
    assert "rocker cannot be fixed at 160°: its feasible set is [84.11°, 142.1°]" in result.output


def test_fix_usage_errors():
    result = run("solve", EXAMPLES / "spherical-four-bar.yaml", "--fix", "rokcer=100")
    assert result.exit_code == 2
    assert "no joint 'rokcer'" in result.output and "did you mean 'rocker'?" in result.output
    assert run("solve", EXAMPLES / "spherical-four-bar.yaml", "--fix", "rocker").exit_code == 2


def test_units_of_the_table():
    deg = run("solve", EXAMPLES / "spherical-four-bar.yaml").output
    rad = run("solve", EXAMPLES / "spherical-four-bar.yaml", "--units", "rad").output
    assert "84.11°" in deg and "1.468" in rad and "°" not in rad


def test_invalid_files_give_one_message_and_no_traceback(tmp_path):
    cases = {
        "syntax.yaml": "name: x\njoints: {t1: {}\n",
        "empty.yaml": "",
        "key.yaml": "name: x\njoints: {t1: {}}\nloops:\n  - links: [{joint: t1, twst: 1}]\n",
        "bomb.yaml": "a: &a [1]\nb: *a\n",
        "binary.yaml": "\xff\xfe",
    }
    for name, text in cases.items():
        path = tmp_path / name
        path.write_bytes(text.encode("latin-1"))
        result = run("solve", path)
        assert result.exit_code == 2, name
        assert "Traceback" not in result.output
        assert result.output.startswith(f"error: {path}"), result.output
    missing = run("solve", tmp_path / "nope.yaml")
    assert missing.exit_code == 2 and "cannot read the file" in missing.output


def test_names_are_printed_as_text_not_markup(tmp_path):
    path = tmp_path / "markup.yaml"
    path.write_text("name: '[bold red]x[/]'\njoints: {t1: {}, t2: {}, t3: {}}\nloops:\n"
                    "  - links: [{joint: t1, twist: 60}, {joint: t2, twist: 50},"
                    " {joint: t3, twist: 40}]\n")
    result = run("solve", path)
    assert "[bold red]x[/]" in result.output


def test_a_loop_outside_the_exact_method_is_refused_by_name(tmp_path):
    """A loop of eight revolute joints: eight link lengths that no pair of joints lets
    merge."""
    path = tmp_path / "eight.yaml"
    names = [f"t{k}" for k in range(1, 9)]
    links = ", ".join(f"{{joint: {q}, length: {1 + k % 2}, twist: {30 + 20 * k}}}"
                      for k, q in enumerate(names))
    path.write_text("name: eight\njoints: {" + ", ".join(f"{q}: {{}}" for q in names)
                    + "}\nloops:\n  - name: eight\n    links: [" + links + "]\n")
    result = run("solve", path)
    assert result.exit_code == 2
    assert (f"error: {path}: loop 'eight' (line 4) is not triangulable: 8 translations "
            "(lengths and offsets) remain") in result.output  # the file named, once
    assert "length 1 of link 1" in result.output and "length 2 of link 8" in result.output
    assert "eqs." not in result.output  # no equation numbers of a paper the user has not read
    from linkage_cli.show import check

    (annotation,) = check.github_annotations([check.check_file(str(path))])
    assert f"file={path},line=4," in annotation  # the line the message names


def test_a_spatial_loop_with_one_translation_cannot_close(tmp_path):
    path = tmp_path / "spatial.yaml"
    path.write_text("name: s\njoints: {t1: {}, t2: {}, t3: {}}\nloops:\n  - name: arm\n"
                    "    links: [{joint: t1, offset: 1, twist: 60}, {joint: t2, twist: 50},"
                    " {joint: t3, twist: 40}]\n")
    assert run("solve", path).exit_code == 1


@pytest.mark.parametrize("command", [[], ["solve"]])
def test_every_command_has_help_with_an_example(command):
    result = run(*command, "--help")
    assert result.exit_code == 0 and "Example" in result.output


def test_error_messages_are_one_line_however_long(tmp_path):
    deep = tmp_path / ("a-very-long-folder-name-" * 6)
    deep.mkdir()
    path = deep / "bad.yaml"
    path.write_text("name: x\njoints: {t1: {}\n")
    result = run("solve", path)
    assert result.exit_code == 2
    assert result.output.count("\n") == 1 and "(line 3, column 1)" in result.output


def test_fix_works_across_loops():
    """Fixing the first loop's crank fixes the second loop's output (mobility 0)."""
    data = json.loads(run("solve", EXAMPLES / "two-loop-chain.yaml", "--fix", "crank=40", "--json").output)
    assert data["assembles"] and data["mobility"] == 0
    assert data["witness"]["crank"] == pytest.approx(math.radians(40))
    output = next(j for j in data["joints"] if j["name"] == "output")
    assert output["feasible"] and all(hi - lo < 1e-9 for lo, hi in output["feasible"])
    assert data["residual"] < 1e-9
    blocked = run("solve", EXAMPLES / "two-loop-chain.yaml", "--fix", "output=100")
    assert blocked.exit_code == 1
    assert "output cannot be fixed at 100°" in blocked.output


def test_an_enclosure_says_how_tight_its_ends_are():
    """A cycle of loops: JSON gives each arc's reached ends and ``tight_to``; the
    table names the joints whose ends may reach past the truth."""
    result, doc = json_of(EXAMPLES / "planar-stephenson-six-bar.yaml")
    assert result.exit_code == 0
    for entry in doc["joints"]:
        assert not entry["exact"]
        assert len(entry["reached"]) == len(entry["feasible"])
        for (lo, hi), (r_lo, r_hi) in zip(entry["feasible"], entry["reached"]):
            assert lo - 1e-6 <= r_lo <= r_hi <= hi + 1e-6
            assert entry["tight_to"] >= max(r_lo - lo, hi - r_hi) - 1e-12
    loose = {e["name"] for e in doc["joints"] if e["tight_to"] > 1e-6 and not e["full"]}
    table = run("solve", EXAMPLES / "planar-stephenson-six-bar.yaml").output
    assert "may reach past the truth by up to" in table
    line = " ".join(table.split())
    named = line.split("may reach past the truth by up to:")[1]
    assert all(f"{q} " in named for q in loose)
    # a full circle has no ends; nothing outside the table is named
    assert not any(f" {e['name']} " in named for e in doc["joints"] if e["full"])
    six_bar = run("solve", EXAMPLES / "spatial-six-bar.yaml").output
    assert "reach past the truth" not in six_bar and "enclosures" not in six_bar  # exact


def test_fixing_an_isolated_value_of_a_rigid_cycle_says_why_it_cannot_close():
    """Fig. 8 is rigid: t31 takes four isolated values, known to about 1e-7.  A
    value given to eight digits is within that of one, and no configuration is found
    at it; nothing proves there is none either, so the answer is undecided (exit 3),
    with why, instead of printing the set as if the value were outside it.  A value
    outside every enclosure is a proved "no" (exit 1)."""
    result = run("solve", EXAMPLES / "paper-fig8-loop.yaml", "--fix", "t31=2.39913210",
                 "--units", "rad")
    assert result.exit_code == 3
    text = " ".join(result.output.split())
    assert "assembles: undecided" in text
    assert "t31 cannot be fixed at 2.3991, though its feasible set" in text
    assert "rigid there" in text
    elsewhere = run("solve", EXAMPLES / "paper-fig8-loop.yaml", "--fix", "t31=1", "--units", "rad")
    assert elsewhere.exit_code == 1
    assert "t31 cannot be fixed at 1: its feasible set is {2.3991} ∪ {2.8747}" in " ".join(
        elsewhere.output.split())
