"""Spatial loops that triangulation cannot reduce, solved whole (``solving.general_loop``):
six revolute joints, against a multistart least-squares search written in the tests."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from linkage_cli.cli import main
from linkage_cli.mechanism import spec
from linkage_cli.mechanism.errors import UnsupportedMechanism
from linkage_cli.solving.solver import solve

from .examples import solved
from .oracles.mechanism import closure_residual, solutions

TAU = 2 * math.pi


def six_r(links, limits=None, units="deg"):
    """A loop of six revolute joints t1..t6 with the given (offset, length, twist)."""
    limits = limits or {}
    joints = ", ".join(f"t{k + 1}: {{limits: {list(limits[k + 1])}}}" if k + 1 in limits
                       else f"t{k + 1}: {{}}" for k in range(6))
    entries = "\n".join(f"      - {{joint: t{k + 1}, offset: {d!r}, length: {a!r}, twist: {al!r}}}"
                        for k, (d, a, al) in enumerate(links))
    return spec.loads(f"name: 6R\nunits: {units}\njoints: {{{joints}}}\nloops:\n  - name: ring\n"
                      f"    links:\n{entries}\n", "6r.yaml")


def distance(a, b, names):
    return max(abs(math.remainder(a[q] - b[q], TAU)) for q in names)


def assert_matches_multistart(mechanism, solution, starts, seed=0):
    """Every isolated configuration closes (the oracle's own products), each joint's set
    is its values in them, and the multistart search finds no configuration inside the
    limits that is not among them."""
    names = [j.name for j in mechanism.joints]
    for c in solution.isolated:
        assert closure_residual(mechanism, c) < 1e-10 * mechanism.length_scale
    sets = {r.joint.name: r.feasible for r in solution.joints}
    for q in names:
        assert sets[q].is_finite_points() or not solution.isolated
        assert all(sets[q].contains(c[q], 1e-12) for c in solution.isolated)
        assert len(sets[q]) <= len(solution.isolated)
    for found in solutions(mechanism, np.random.default_rng(seed), starts):
        assert any(distance(found, c, names) < 1e-7 for c in solution.isolated), found


def test_the_shipped_6r_loop_against_least_squares():
    mech, solution = solved("spatial-6r-loop")
    assert solution.assembles and solution.mobility == 0 and len(solution.isolated) == 5
    assert all(r.exact for r in solution.joints)
    assert_matches_multistart(mech, solution, starts=100)


@pytest.mark.parametrize("seed", range(2))
def test_random_6r_loops_against_least_squares(seed):
    rng = np.random.default_rng(seed)
    links = [(float(rng.uniform(-1.5, 1.5)), float(rng.uniform(0.3, 2.0)),
              float(rng.uniform(20, 160))) for _ in range(6)]
    mech = six_r(links)
    solution = solve(mech)
    assert len(solution.isolated) % 2 == 0
    assert_matches_multistart(mech, solution, starts=60, seed=seed)


def test_limits_keep_the_configurations_inside_them():
    """The same loop with and without stops: the stopped solve's configurations are
    exactly the unstopped ones inside the stops."""
    mech, stopped = solved("spatial-6r-loop")
    text = Path(mech.file).read_text().replace("t1: {limits: [100, 250]}", "t1: {}")
    unstopped = solve(spec.loads(text.replace("t4: {limits: [0, 215]}", "t4: {}"), "free.yaml"))
    inside = [c for c in unstopped.isolated if 100 <= math.degrees(c["t1"]) <= 250
              and math.degrees(c["t4"]) <= 215]
    assert len(unstopped.isolated) == 10 and len(inside) == len(stopped.isolated)
    names = [f"t{k}" for k in range(1, 7)]
    assert all(any(distance(c, d, names) < 1e-9 for d in inside) for c in stopped.isolated)


def test_fixing_a_joint_at_an_assembly_mode_s_value_selects_that_mode():
    mech, solution = solved("spatial-6r-loop")
    mode = solution.isolated[2]
    fixed = solve(mech, fix={"t1": mode["t1"]})
    assert fixed.assembles and len(fixed.isolated) == 1
    assert distance(fixed.witness, mode, list(mode)) < 1e-9
    assert not solve(mech, fix={"t1": mode["t1"] + 1e-3}).assembles


def test_eight_revolute_joints_are_refused_with_the_loop_and_its_line():
    links = "\n".join(f"      - {{joint: t{k}, offset: 0.{k}, length: 1.{k}, twist: {40 + 10 * k}}}"
                      for k in range(1, 9))
    mech = spec.loads("name: 8R\nunits: deg\njoints: {" + ", ".join(f"t{k}: {{}}" for k in
                                                                     range(1, 9))
                      + "}\nloops:\n  - name: eight\n    links:\n" + links + "\n", "8r.yaml")
    with pytest.raises(UnsupportedMechanism) as info:
        solve(mech)
    assert "loop 'eight' (line 5) is not triangulable" in str(info.value)
    assert "eight or more joints" in str(info.value)


def test_the_command_line_reports_the_modes_and_skips_plots_with_a_note(tmp_path):
    path = solved("spatial-6r-loop")[0].file
    out = CliRunner().invoke(main, ["solve", path, "--plots", str(tmp_path)])
    assert out.exit_code == 0 and "Traceback" not in out.output
    assert "5 assembly mode(s), each a closing configuration (rigid: mobility 0)" in out.output
    assert "solved whole" in out.output
    doc = json.loads(CliRunner().invoke(main, ["solve", path, "--json"]).output)
    assert len(doc["isolated_configurations"]) == 5 and doc["mobility"] == 0
    succ = CliRunner().invoke(main, ["plot-succ", path, "-o", str(tmp_path / "s.png")])
    assert succ.exit_code == 2 and "solved whole" in succ.output
