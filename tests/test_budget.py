"""The work budget: a solve that would grow past it stops cleanly, undecided (exit 3),
naming what grew, within its seconds and below its memory ceiling; and the generated
family it is tested on is right where it is small (against least squares)."""

from __future__ import annotations

import json
import resource
import subprocess
import sys
import time

import numpy as np
import pytest

from benchmarks.families import four_bar_chain, four_bar_ring, limited_loop
from linkage_cli.mechanism import spec
from linkage_cli.solving.solver import solve

from .oracles.mechanism import closure_residual, solutions


def _run(*args: str) -> tuple[subprocess.CompletedProcess, float, int]:
    """``linkage`` in a subprocess: its result, wall seconds and the peak resident memory
    of the children so far (bytes, ``resource.getrusage``)."""
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", "from linkage_cli.cli import main; main()", *args],
                          capture_output=True,
                          text=True, timeout=120)
    seconds = time.perf_counter() - start
    return done, seconds, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024


def test_a_twenty_joint_limited_loop_is_solved_within_its_budget_and_ceiling(tmp_path):
    """Its 2^20 strata are not enumerated: every set is bracketed and proved exact
    (``many_limits``), well within the budget and the memory ceiling."""
    path = tmp_path / "loop20.yaml"
    path.write_text(limited_loop(20, 1))
    done, seconds, peak = _run("solve", str(path), "--budget", "4", "--memory", "1", "--json")
    assert done.returncode == 0, done.stderr
    assert seconds < 4 + 4  # the budget, and the interpreter's start and exit
    assert peak < 2**30
    doc = json.loads(done.stdout)
    assert doc["assembles"] and all(j["exact"] for j in doc["joints"])
    mechanism = spec.load(path)
    assert closure_residual(mechanism, doc["witness"]) < 1e-9


def test_a_ring_of_four_bars_past_its_budget_stops_naming_the_stage(tmp_path):
    """A ring of 7 four-bars (2^7 isolated configurations, exact sets in about 7 s) stops
    cleanly, undecided, within its budget and memory ceiling."""
    path = tmp_path / "ring.yaml"
    path.write_text(four_bar_ring(7))
    done, seconds, peak = _run("solve", str(path), "--budget", "2", "--memory", "1")
    assert done.returncode == 3, done.stderr
    assert seconds < 2 + 4
    assert peak < 2**30
    assert f"undecided: {path}: the work budget of 2 s was spent while " in done.stderr
    assert "Traceback" not in done.stderr


def test_a_spent_budget_in_json_gives_no_answer_and_the_limits(tmp_path):
    path = tmp_path / "ring.yaml"
    path.write_text(four_bar_ring(7))
    done, _, _ = _run("solve", str(path), "--budget", "0.5", "--json")
    assert done.returncode == 3
    doc = json.loads(done.stdout)
    assert doc["assembles"] is None and "work budget of 0.5 s" in doc["undecided"]
    mechanism = spec.load(path)
    for entry, joint in zip(doc["joints"], mechanism.joints):
        assert entry["feasible"] == [list(arc) for arc in joint.limits.arcs]
        assert entry["exact"] is False


def test_check_fails_a_file_past_its_budget_alone(tmp_path):
    (tmp_path / "heavy.yaml").write_text(four_bar_ring(7))
    (tmp_path / "chain.yaml").write_text(four_bar_chain(2))
    done, _, _ = _run("check", str(tmp_path), "--budget", "0.5", "--jobs", "2")
    assert done.returncode == 1
    assert "1 passed, 1 failed" in done.stdout
    assert "undecided: the work budget of 0.5 s was spent while" in done.stdout


@pytest.mark.parametrize("n", [5, 6, 7])
def test_small_limited_loops_agree_with_least_squares(n):
    """Every configuration least squares closes within the limits lies in the sets, and
    the witness closes the loop by the oracle's own matrices."""
    mechanism = spec.loads(limited_loop(n, 3))
    solution = solve(mechanism)
    assert solution.assembles
    assert closure_residual(mechanism, solution.witness) < 1e-9
    sets = {r.joint.name: r.feasible for r in solution.joints}
    found = solutions(mechanism, np.random.default_rng(n), starts=30)
    assert found
    for config in found:
        for q, v in config.items():
            assert sets[q].contains(v, 1e-7), (q, v, sets[q])


def test_progress_shows_the_stage_on_a_terminal_only(monkeypatch):
    import io

    from rich.console import Console

    from linkage_cli.solving import budget

    monkeypatch.setattr(budget, "PROGRESS_AFTER", 0.05)
    for terminal in (True, False):
        stream = io.StringIO()
        console = Console(file=stream, force_terminal=terminal, width=100)
        with budget.limited(None, None), budget.progress(console):
            budget.stage("propagating loop 'L' (line 3): 9 joints, 9 limited")
            time.sleep(0.5)
        shown = stream.getvalue()
        assert ("propagating loop 'L' (line 3): 9 joints, 9 limited (0 s)" in shown) == terminal
        assert shown == "" or terminal
