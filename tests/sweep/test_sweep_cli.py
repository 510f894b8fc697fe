"""``linkage sweep`` and ``plot-sweep`` end to end: the table's columns and rows, the
selection, resumption, variants that fail alone, and Grashof's theorem as the oracle
of the ``full`` columns over a swept four-bar family."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import pyarrow.csv as pcsv
import pyarrow.parquet as pq
import pytest
from click.testing import CliRunner

from linkage_cli.cli import main

CRANK_ROCKER = "mechanisms/planar-crank-rocker.yaml"
COUPLER = "loops[0].links[1].length"
ROCKER = "loops[0].links[3].length"

FREE_FOUR_BAR = """\
name: free planar four-bar
joints:
  a: {}
  b: {}
  c: {}
  d: {}
loops:
  - name: four-bar
    links:
      - {joint: a, length: 1.3}
      - {joint: b, length: 3.7}
      - {joint: c, length: 2.9}
      - {joint: d, length: 4.1}
"""


def sweep(*args: str):
    return CliRunner().invoke(main, ["sweep", *args])


def rows(out: Path) -> list[dict]:
    return pq.read_table(out / "results.parquet").to_pylist()


def test_a_grid_sweep_writes_one_row_a_variant_with_the_documented_columns(tmp_path):
    out = tmp_path / "s"
    result = sweep(CRANK_ROCKER, "--vary", f"{COUPLER}=4..5:3", "--vary", f"{ROCKER}=3..4:2",
                   "--out", str(out), "--jobs", "2")
    assert result.exit_code == 0, result.output
    table = pq.read_table(out / "results.parquet")
    joints = ["crank", "elbow", "wrist", "rocker"]
    assert table.column_names == ["variant", COUPLER, ROCKER, "assembles", "mobility", "error",
                                  *[f"{j}.{f}" for j in joints
                                    for f in ("full", "span", "arcs", "exact", "proved")], "seconds"]
    got = table.to_pylist()
    assert [(r[COUPLER], r[ROCKER]) for r in got] == [
        (a, b) for a in (4.0, 4.5, 5.0) for b in (3.0, 4.0)]
    assert [r["variant"] for r in got] == list(range(6))
    with open(out / "results.csv", newline="") as f:
        csv_rows = list(csv.DictReader(f))
    assert list(csv_rows[0]) == table.column_names and len(csv_rows) == 6
    assert [float(r[ROCKER]) for r in csv_rows] == [r[ROCKER] for r in got]
    assert [r["crank.arcs"] for r in csv_rows] == [r["crank.arcs"] for r in got]
    assert "6 variants" in result.output and "wrote" in result.output


def test_a_row_says_what_solve_says_of_the_same_variant(tmp_path):
    out = tmp_path / "s"
    assert sweep(CRANK_ROCKER, "--vary", f"{COUPLER}=4.5..4.5:1", "--out", str(out)).exit_code == 0
    (row,) = rows(out)
    solved = json.loads(CliRunner().invoke(main, ["solve", CRANK_ROCKER, "--json"]).output)
    assert row["assembles"] is solved["assembles"] and row["mobility"] == solved["mobility"]
    assert row["error"] == ""
    for joint in solved["joints"]:
        name = joint["name"]
        degrees = [[math.degrees(lo), math.degrees(hi)] for lo, hi in joint["feasible"]]
        arcs = json.loads(row[f"{name}.arcs"])
        assert len(arcs) == len(degrees)
        for got, want in zip(arcs, degrees):
            assert got == pytest.approx(want, abs=1e-9)
        assert row[f"{name}.span"] == pytest.approx(sum(hi - lo for lo, hi in degrees), abs=1e-9)
        assert row[f"{name}.full"] is joint["full"] and row[f"{name}.exact"] is joint["exact"]


def _grashof_full(lengths: list[float]) -> list[bool]:
    """Grashof: joint i (between links i-1 and i) turns fully iff s + l <= p + q and one of
    its two links is the shortest."""
    s, longest = min(lengths), max(lengths)
    grashof = s + longest <= sum(lengths) - s - longest
    n = len(lengths)
    return [grashof and min(lengths[i - 1], lengths[i]) == s for i in range(n)]


def test_the_full_columns_obey_grashofs_theorem_over_a_swept_four_bar(tmp_path):
    file = tmp_path / "four-bar.yaml"
    file.write_text(FREE_FOUR_BAR)
    out = tmp_path / "s"
    # the first and third lengths over ranges that cross s + l = p + q and change which link
    # is the shortest; the grid's steps keep every variant off the equality and off ties
    result = sweep(str(file), "--vary", "loops[0].links[0].length=0.55..5.05:10",
                   "--vary", "loops[0].links[2].length=0.6..5.1:7", "--out", str(out))
    assert result.exit_code == 0, result.output
    got = rows(out)
    kinds = set()
    for r in got:
        lengths = [r["loops[0].links[0].length"], 3.7, r["loops[0].links[2].length"], 4.1]
        s, longest = min(lengths), max(lengths)
        assert abs(2 * (s + longest) - sum(lengths)) > 1e-3 and len(set(lengths)) == 4
        assert r["error"] == "" and r["assembles"] is True
        full = [r[f"{q}.full"] for q in "abcd"]
        assert full == _grashof_full(lengths), (lengths, full)
        kinds.add(tuple(full))
    assert len(kinds) >= 4  # the family holds crank-rockers, double cranks and non-Grashof


def test_where_prints_the_variants_that_meet_it_best_first_and_writes_them(tmp_path):
    out = tmp_path / "s"
    result = sweep(CRANK_ROCKER, "--vary", f"{COUPLER}=3..6:7", "--vary", f"{ROCKER}=3..5:5",
                   "--out", str(out), "--where", "rocker.span >= 60 and crank.full")
    assert result.exit_code == 0, result.output
    selected = pcsv.read_csv(out / "selected.csv").to_pylist()
    everything = rows(out)
    meeting = [r for r in everything if r["rocker.span"] >= 60 and r["crank.full"]]
    assert 0 < len(selected) == len(meeting) < len(everything)
    spans = [r["rocker.span"] for r in selected]
    assert spans == sorted(spans, reverse=True)
    assert f"{len(meeting)} of {len(everything)} variants meet" in result.output
    assert "best first by rocker.span" in result.output


@pytest.mark.parametrize("args, message", [
    (["--vary", "loops[0].links[9].length=1..2:3"], "has no item [9] (4 items)"),
    (["--vary", "loops[0].links[1].lenght=1..2:3"], "did you mean 'length'?"),
    (["--vary", "joints.rocker=1..2:3"], "not a number"),
    (["--vary", "loops[0].links[1].length=1..2"], "expected the number of values"),
    (["--vary", "loops[0].links[1].length=1..2:3", "--samples", "5"], "without :N"),
    (["--vary", "loops[0].links[1].length=1..2:3", "--where", "rocker.spam > 1"],
     "no column 'rocker.spam'"),
    (["--vary", "loops[0].links[1].length=1..2:3", "--where", "__import__('os')"],
     "is not allowed"),
    (["--vary", "loops[0].links[1].length=1..2:3", "--plot", "rocker.spam"], "no such column"),
])
def test_usage_errors_exit_2_with_one_line_naming_the_problem(tmp_path, args, message):
    result = sweep(CRANK_ROCKER, *args, "--out", str(tmp_path / "s"))
    assert result.exit_code == 2, result.output
    assert message in result.stderr and "Traceback" not in result.stderr


def test_an_invalid_file_exits_2_naming_its_line(tmp_path):
    file = tmp_path / "bad.yaml"
    file.write_text(FREE_FOUR_BAR.replace("length: 1.3", "lenght: 1.3"))
    result = sweep(str(file), "--vary", "loops[0].links[1].length=1..2:2", "--out",
                   str(tmp_path / "s"))
    assert result.exit_code == 2 and "(line 10, column 20)" in result.stderr


def test_a_variant_that_makes_the_file_invalid_is_a_row_with_its_error(tmp_path):
    out = tmp_path / "s"
    result = sweep(CRANK_ROCKER, "--vary", "loops[0].links[0].length=1e-13..1.5:2", "--out",
                   str(out))
    assert result.exit_code == 0, result.output
    bad, good = rows(out)
    assert "length 1e-13" in bad["error"] and "(line 16, column 32)" in bad["error"]
    assert bad["assembles"] is None and bad["crank.full"] is None
    assert good["error"] == "" and good["assembles"] is True


def test_a_variant_over_its_budget_is_an_undecided_row(tmp_path):
    out = tmp_path / "s"
    result = sweep("mechanisms/spatial-six-bar.yaml", "--vary", "loops[0].links[0].twist=10..20:2",
                   "--out", str(out), "--budget", "0.001")
    assert result.exit_code == 0, result.output
    for row in rows(out):
        assert row["error"].startswith("undecided: ") and "work budget of 0.001 s" in row["error"]
        assert row["assembles"] is None


def test_a_rerun_goes_on_from_the_chunks_done_and_refuses_another_sweep(tmp_path):
    out = tmp_path / "s"
    args = [CRANK_ROCKER, "--vary", f"{COUPLER}=3..6:8", "--out", str(out), "--chunk", "2"]
    assert sweep(*args).exit_code == 0
    first = rows(out)
    chunks = sorted((out / "chunks").glob("*.parquet"))
    assert len(chunks) == 4
    chunks[1].unlink()
    (out / "results.parquet").unlink()
    again = sweep(*args, "--jobs", "1")  # other jobs (and so another memory share): the same sweep
    assert again.exit_code == 0 and "2 solved" in again.output
    assert "6 from an earlier run" in again.output
    strip = [{k: v for k, v in r.items() if k != "seconds"} for r in first]
    assert [{k: v for k, v in r.items() if k != "seconds"} for r in rows(out)] == strip
    other = sweep(CRANK_ROCKER, "--vary", f"{COUPLER}=3..6:9", "--out", str(out))
    assert other.exit_code == 2 and "holds another sweep" in other.stderr


def test_samples_draw_a_latin_hypercube_from_the_seed(tmp_path):
    out = tmp_path / "s"
    args = [CRANK_ROCKER, "--vary", f"{COUPLER}=4..5", "--vary", f"{ROCKER}=3..4",
            "--samples", "10", "--seed", "7"]
    assert sweep(*args, "--out", str(out)).exit_code == 0
    got = rows(out)
    for path, low in ((COUPLER, 4.0), (ROCKER, 3.0)):
        strata = sorted(int((r[path] - low) * 10) for r in got)
        assert strata == list(range(10))
    assert sweep(*args, "--out", str(tmp_path / "t")).exit_code == 0
    assert [r[COUPLER] for r in rows(tmp_path / "t")] == [r[COUPLER] for r in got]


def test_plot_sweep_draws_a_heat_map_a_line_and_refuses_what_it_cannot(tmp_path):
    out = tmp_path / "s"
    assert sweep(CRANK_ROCKER, "--vary", f"{COUPLER}=3..6:4", "--vary", f"{ROCKER}=3..5:3",
                 "--out", str(out), "--plot", "rocker.span").exit_code == 0
    assert (out / "rocker.span.png").stat().st_size > 10_000
    runner = CliRunner()
    for target in ("heat.svg", "heat.pdf"):
        done = runner.invoke(main, ["plot-sweep", str(out), "crank.full", "-o",
                                    str(tmp_path / target), "--where", "crank.full"])
        assert done.exit_code == 0, done.output
        assert (tmp_path / target).stat().st_size > 1000
    line = runner.invoke(main, ["plot-sweep", str(out), "rocker.span", "--x", COUPLER,
                                "-o", str(tmp_path / "line.png")])
    assert line.exit_code == 0 and (tmp_path / "line.png").exists()
    for column, args, message in (
            ("rocker.span", ["-o", str(tmp_path / "x.txt")], "expected a .png, .svg or .pdf"),
            ("rocker.span", ["--x", "nothing"], "not a parameter"),
            ("rocker.spam", [], "did you mean 'rocker.span'?")):
        done = runner.invoke(main, ["plot-sweep", str(out), column, *args])
        assert done.exit_code == 2 and message in done.stderr


def test_a_limit_and_a_spherical_twist_can_be_swept(tmp_path):
    out = tmp_path / "limit"
    assert sweep(CRANK_ROCKER, "--vary", "joints.rocker.limits[1]=100..180:5", "--out",
                 str(out)).exit_code == 0
    for row in rows(out):
        top = row["joints.rocker.limits[1]"]
        ((lo, hi),) = json.loads(row["rocker.arcs"])
        assert hi <= top + 1e-9 and row["rocker.span"] == pytest.approx(hi - lo)
    spans = [r["rocker.span"] for r in rows(out)]
    assert spans == sorted(spans) and spans[0] < spans[-1]  # a higher stop, a wider swing
    out = tmp_path / "twist"
    assert sweep("mechanisms/spherical-four-bar.yaml", "--vary",
                 "loops[0].links[1].twist=50..70:3", "--out", str(out)).exit_code == 0
    assert [r["assembles"] for r in rows(out)] == [True, True, True]
    assert len({r["wrist.span"] for r in rows(out)}) == 3
