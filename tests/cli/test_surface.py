"""The surface a user touches: no traceback, no silent reinterpretation of options,
output to a pipe that never wraps, Unicode names."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
from click.testing import CliRunner

from linkage_cli.cli import main
from linkage_cli.mechanism import spec

from ..examples import EXAMPLES

FOUR_BAR = EXAMPLES / "spherical-four-bar.yaml"


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def test_solve_plots_of_a_spatial_loop_skip_the_map_with_a_note(tmp_path):
    result = run("solve", EXAMPLES / "spatial-six-bar.yaml", "--plots", tmp_path)
    assert result.exit_code == 0, result.output  # the solve's verdict: it assembles
    assert "Traceback" not in result.output
    assert "note: no M map of loop 'main'" in result.output
    assert list(tmp_path.glob("*-succ-*.png"))


def test_plot_map_of_a_typo_is_a_clear_error():
    result = run("plot-map", EXAMPLES / "planar-slider-crank.yaml", "--from", "crank", "--to",
                 "strok")
    assert result.exit_code == 2 and "did you mean 'stroke'?" in result.output
    assert result.exception is None or isinstance(result.exception, SystemExit)


@pytest.mark.parametrize("a, b", [("crank", "stroke"), ("stroke", "crank")])
def test_plot_map_draws_a_slider_on_a_linear_axis(tmp_path, monkeypatch, a, b):
    from linkage_cli.show import figures, plots

    seen = {}
    real = plots.plot_map

    def keep(*args, **kwargs):
        seen["spans"] = args[8:10]
        seen["sampled"] = args[2]
        return real(*args, **kwargs)

    monkeypatch.setattr(figures, "plot_map", keep)
    out = tmp_path / "m.png"
    result = run("plot-map", EXAMPLES / "planar-slider-crank.yaml", "--from", a, "--to", b,
                 "--samples", "40", "-o", out)
    assert result.exit_code == 0, result.output
    assert out.stat().st_size > 10_000
    span = seen["spans"][0] if a == "stroke" else seen["spans"][1]
    assert span[0] < 2.5 and span[1] > 3.9  # around the stroke's limits [2.5, 3.9]
    grid = seen["sampled"].grid
    if a == "stroke":  # the grid runs over lengths, not angles
        assert grid[0] == span[0] and grid[-1] == span[1]


@pytest.mark.parametrize("args, message", [
    (("-o", "x.txt"), "a picture is written as .png or .svg or .pdf"),
    (("-o", "x.jpg"), "a picture is written as .png or .svg or .pdf"),
    (("-o", "/nonexistent-dir/x.png"), "the folder /nonexistent-dir does not exist"),
    (("--sweep", "rocker", "-o", "four.svg"), "an animation (--sweep) is written as .gif or .png"),
    (("--sweep", "rocker", "--at-limits"), "choose one"),
    (("--sweep", "rockr"), "did you mean 'rocker'?"),
])
def test_draw_refuses_what_it_would_misread(args, message, tmp_path):
    result = run("draw", FOUR_BAR, *args)
    assert result.exit_code == 2
    assert message in " ".join(result.output.split())
    assert not (tmp_path / "nonexistent-dir").exists()


@pytest.mark.parametrize("args, message", [
    (("--json", "--units", "deg"), "always in radians"),
    (("--precision", "0"), "--precision"),
    (("--precision", "-1"), "--precision"),
    (("--precision", "10"), "--precision"),
    (("--precision", "1e-12"), "--precision"),
    (("--fix", "crank=10", "--fix", "crank=20"), "crank is fixed twice"),
])
def test_solve_options_are_validated(args, message):
    result = run("solve", FOUR_BAR, *args)
    assert result.exit_code == 2 and message in result.output


def test_output_to_a_pipe_is_not_wrapped():
    """Piped (CI logs, ``| less``): every row of the table is one line, however long."""
    env = {k: v for k, v in os.environ.items() if k != "COLUMNS"}
    done = subprocess.run([sys.executable, "-c", "from linkage_cli.cli import main; main()",
                           "solve", str(EXAMPLES / "planar-stephenson-six-bar.yaml")],
                          capture_output=True, text=True, env=env)
    rows = [line for line in done.stdout.splitlines() if line.startswith("│ ")]
    assert [line.split("│")[1].strip() for line in rows] == ["o1", "a", "b", "o2", "c", "d", "o4"]


GREEK = """\
name: four-bar with Greek and Cyrillic names
units: deg
joints: {θ2: {}, φ: {}, ψ: {}, кривошип: {limits: [80, 150]}}
loops:
  - equation: "Rx(θ2) Rz(20) Rx(φ) Rz(60) Rx(ψ) Rz(45) Rx(кривошип) Rz(70)"
"""


def test_unicode_joint_names_are_accepted_and_written_as_utf8(tmp_path):
    path = tmp_path / "greek.yaml"
    path.write_text(GREEK, encoding="utf-8")
    assert [j.name for j in spec.load(path).joints] == ["θ2", "φ", "ψ", "кривошип"]
    result = run("solve", path, "--json")
    assert result.exit_code == 0
    assert '"name": "кривошип"' in result.stdout  # UTF-8, not \u escapes
    doc = json.loads(result.stdout)
    assert doc["witness"]["θ2"] is not None


def _four_bar_with(limits: str, units: str = "deg") -> str:
    text = FOUR_BAR.read_text().split("expect:")[0]
    return text.replace("rocker: {limits: [80, 150]}", f"rocker: {{limits: {limits}}}").replace(
        "units: deg", f"units: {units}")


@pytest.mark.parametrize("limits, units, warned", [
    ("[80, 150]", "rad", "spans 70 rad (more than a full turn): the joint is read as unlimited"),
    ("[-400, 400]", "deg", "spans 800° (more than a full turn)"),
    ("[150, 80]", "deg", "is reversed: read as the 290° arc"),
    ("[1.4, 2.6]", "deg", "its values look like radians"),
    ("[300, 60]", "deg", None),   # an arc through 0 of 120°: as meant
    ("[0, 360]", "deg", None),    # the documented full circle
    ("[80, 150]", "deg", None),
])
def test_limits_likely_misread_are_warned_with_their_line(limits, units, warned):
    mech = spec.loads(_four_bar_with(limits, units), "m.yaml")
    if warned is None:
        assert not mech.warnings
    else:
        (warning,) = mech.warnings
        assert warned in warning and "(line 13)" in warning


def test_fix_with_pi_in_a_degree_file_warns():
    result = run("solve", FOUR_BAR, "--fix", "crank=pi/4")
    assert "'pi' in a degree value means 3.14159 degrees" in result.output


def test_the_span_is_given_per_arc_and_isolated_values_span_nothing():
    """The six-bar's t4 swings 1.4248 rad on each of two arcs (not 2.85 in all), said
    once under the table; Fig. 8's isolated values span 0."""
    from linkage_cli.show.report import SEPARATE_ARCS

    table = run("solve", EXAMPLES / "spatial-six-bar.yaml").output
    (t4,) = [line for line in table.splitlines() if line.startswith("│ t4 ")]
    assert "│ 1.4248 + 1.4248" in t4
    assert table.count(SEPARATE_ARCS) == 1
    fig8 = run("solve", EXAMPLES / "paper-fig8-loop.yaml").output
    (t31,) = [line for line in fig8.splitlines() if line.startswith("│ t31 ")]
    assert "│ 0 " in t31 and "isolated values" in t31
    assert SEPARATE_ARCS not in fig8
    four_bar = run("solve", EXAMPLES / "spherical-four-bar.yaml").output
    assert SEPARATE_ARCS not in four_bar


def test_no_shipped_example_warns_and_an_expect_arc_through_0_is_not_a_misread_limit():
    for path in sorted(EXAMPLES.glob("*.yaml")):
        assert not spec.load(path).warnings, path


def test_a_radian_table_says_its_unit_once():
    table = run("solve", EXAMPLES / "spherical-four-bar.yaml", "--units", "rad").output
    assert table.count("angles in radians") == 1
    assert "angles in radians" not in run("solve", EXAMPLES / "spherical-four-bar.yaml").output
    slider = run("solve", EXAMPLES / "planar-slider-crank.yaml", "--units", "rad").output
    assert "angles in radians (slider values in the file's length unit)" in slider


def test_solve_takes_several_files_and_standard_input(tmp_path):
    """Each file's table under its name, an invalid one fails alone; the exit code is the
    first of 2, 3, 1 that a file gives; --json gives a list; - reads standard input."""
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\njoints:\n  a: {limits: [[0, 1], 2]}\nloops:\n"
                   "  - links: [{joint: a, twist: 30}]\n")
    four_bar, no = EXAMPLES / "spherical-four-bar.yaml", EXAMPLES / "unassemblable.yaml"
    result = run("solve", four_bar, no)
    assert result.exit_code == 1
    assert str(four_bar) in result.output and "assembles: yes" in result.output
    assert "assembles: no" in result.output
    assert run("solve", four_bar, bad, no).exit_code == 2
    doc = json.loads(run("solve", four_bar, no, "--json").output)
    assert [d["assembles"] for d in doc] == [True, False]
    with_bad = run("solve", bad, four_bar, "--json")
    docs = json.loads(with_bad.stdout)
    assert docs[0]["file"] == str(bad) and "line 3" in docs[0]["error"]
    assert docs[1]["assembles"] is True
    single = json.loads(run("solve", four_bar, "--json").output)
    assert isinstance(single, dict)  # one file: one document, as before
    piped = CliRunner().invoke(main, ["solve", "-"], input=four_bar.read_text())
    assert piped.exit_code == 0 and "assembles: yes" in piped.output
    assert run("solve", four_bar, no, "--fix", "crank=10").exit_code == 2


def test_a_joint_that_does_not_turn_fully_is_a_partial_rotation_and_grashof_is_by_lengths():
    out = run("solve", EXAMPLES / "planar-crank-rocker.yaml").output
    kinds = [line.split("│")[6].strip() for line in out.splitlines() if line.startswith("│")]
    assert kinds == ["full rotation", "full rotation", "partial rotation", "partial rotation"]
    assert ("crank-rocker by its lengths (s + l = 6 < p + q = 7.5, ground rocker-crank); "
            "with the limits, the joints that turn fully: crank, elbow") in out
    blocked = run("solve", EXAMPLES / "planar-crank-rocker.yaml", "--fix", "rocker=10").output
    assert "assembles: no" in blocked and "four-bar '" not in blocked


def test_plot_map_bars_are_the_sets_solve_prints(tmp_path, monkeypatch):
    from linkage_cli.show import figures
    from linkage_cli.solving.solver import solve

    seen = {}

    def keep(name, units, sampled, s_a, s_b, *rest):
        seen.update(a=s_a, b=s_b)
        return rest[-1]

    monkeypatch.setattr(figures, "plot_map", keep)
    mechanism = spec.load(EXAMPLES / "planar-crank-rocker.yaml")
    figures.map_plot(mechanism, "crank", "rocker", tmp_path / "m.png", samples=36)
    sets = {r.joint.name: r.feasible for r in solve(mechanism).joints}
    assert seen["a"] == sets["crank"] and seen["b"] == sets["rocker"]
    assert seen["b"].arcs[0][1] < 2.4  # the stop [0, 180] keeps one branch: 73.9°..133.4°


def _set_column(output: str) -> list[str]:
    return [line.split("│")[4].strip() for line in output.splitlines() if line.startswith("│")]


def test_signed_angles_are_shown_from_minus_180_to_180_by_file_or_by_range(tmp_path):
    cyclohexane = _set_column(run("solve", EXAMPLES / "cyclohexane.yaml").output)
    assert cyclohexane == ["[-70.56°, 70.56°]"] * 6  # the file says display: signed
    positive = run("solve", EXAMPLES / "cyclohexane.yaml", "--range", "positive").output
    assert _set_column(positive) == ["[289.4°, 70.56°]"] * 6
    signed = run("solve", EXAMPLES / "planar-crank-rocker.yaml", "--range", "signed").output
    assert _set_column(signed)[2:] == ["[94.1°, 146.4°]", "[73.93°, 133.4°]"]
    wrapped = tmp_path / "w.yaml"
    wrapped.write_text("name: w\njoints: {a: {limits: [150, 250], display: signed}}\n"
                       "loops: [{equation: Rx(a) Rz(0)}]\n")
    shown = run("solve", wrapped).output
    assert "[150°, -110°]" in shown  # read counter-clockwise through 180°
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: b\njoints: {a: {display: negative}}\nloops: [{equation: Rx(a) Rz(0)}]\n")
    result = run("solve", bad)
    assert result.exit_code == 2 and "unknown display 'negative'" in result.stderr
    assert "expected 'positive' (0 to 360°) or 'signed' (-180 to 180°)" in result.stderr
    json_doc = json.loads(run("solve", EXAMPLES / "cyclohexane.yaml", "--json").output)
    assert all(0 <= lo < 6.3 for j in json_doc["joints"] for lo, _ in j["feasible"])
