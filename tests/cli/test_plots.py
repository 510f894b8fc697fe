"""``plot-succ``, ``plot-map`` and ``solve --plots``: files, contents, and the
sampled mappings against configurations found independently."""

import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from linkage_cli.cli import main
from linkage_cli.geometry.arcs import ArcSet
from linkage_cli.mechanism import spec
from linkage_cli.mechanism.reduction import loop_equation
from linkage_cli.show.mappings import equation_mapping, succ_mapping
from linkage_cli.solving.solver import solve

from ..oracles.mechanism import solutions
from ..oracles.spherical import RawFactor, sample_configurations
from .test_draw import assert_picture

ROOT = Path(__file__).resolve().parents[2]
FIG8 = ROOT / "mechanisms" / "paper-fig8-loop.yaml"
FIG4 = ROOT / "mechanisms" / "fig4-equation.yaml"
FOUR_BAR = ROOT / "mechanisms" / "spherical-four-bar.yaml"


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


@pytest.fixture(scope="module")
def fig8_solution():
    return solve(spec.load(FIG8))


@pytest.mark.parametrize("suffix", [".png", ".svg", ".pdf"])
def test_plot_succ_writes_the_figure(tmp_path, suffix, monkeypatch, fig8_solution):
    from linkage_cli.show import figures  # matplotlib only where a test plots

    monkeypatch.setattr(figures, "solve", lambda mechanism: fig8_solution)
    path = tmp_path / f"succ{suffix}"
    result = run("plot-succ", FIG8, "--samples", "90", "-o", path)
    assert result.exit_code == 0, result.output
    assert "cut variable: t12" in result.output and str(path) in result.output
    assert_picture(path)


def test_the_fixed_points_drawn_are_the_computed_ones(tmp_path, monkeypatch, fig8_solution):
    from linkage_cli.show import figures, plots

    drawn = []
    original = plots._save

    def keep(fig, path):
        ax = fig.axes[0]
        drawn.extend(tuple(line.get_xydata()[0]) for line in ax.get_lines()
                     if line.get_marker() == "o")
        assert "Succ(t12)" in ax.get_ylabel() and "(rad)" in ax.get_xlabel()
        assert "Fig. 8" in ax.get_title() and "t12" in ax.get_title()
        return original(fig, path)

    monkeypatch.setattr(plots, "_save", keep)
    mechanism = spec.load(FIG8)
    figures.succ_plot(mechanism, tmp_path / "s.png", samples=60, solution=fig8_solution)
    computed = next(r.feasible for r in fig8_solution.joints if r.joint.name == "t12")
    assert len(drawn) == len(computed) == 4
    for (x, y), (lo, _) in zip(sorted(drawn), computed.arcs):
        assert x == pytest.approx(lo, abs=1e-6) and y == pytest.approx(lo, abs=1e-6)


def test_succ_contains_every_fixed_point_the_oracle_finds():
    mechanism = spec.load(FIG8)
    equations = [loop_equation(loop) for loop in mechanism.loops]
    limits = {j.name: j.limits for j in mechanism.joints}
    found = solutions(mechanism, np.random.default_rng(2), starts=12)
    assert found
    points = [config["t12"] for config in found]
    sampled = succ_mapping(equations, limits, "t12", at=points)
    for p, image in zip(points, sampled.images):
        assert image.contains(p, 1e-6), (p, image)


def test_equation_mapping_contains_sampled_configurations():
    mechanism = spec.load(FIG4)
    (loop,) = mechanism.loops
    eq = loop_equation(loop)
    raw = [RawFactor(f.kind[1].lower(), f.const, f.joint, f.sign) for f in loop.factors]
    sampled = equation_mapping(eq, {}, "t1", "t5", samples=4)
    assert len(sampled.images) == 4
    from linkage_cli.solving.propagation import project

    for config in sample_configurations(raw, np.random.default_rng(5), 40):
        image = project(eq, {"t1": ArcSet.point(config["t1"])}, "t5")
        assert image.contains(config["t5"], 1e-7)


def test_plot_map_and_its_errors(tmp_path):
    path = tmp_path / "map.png"
    assert run("plot-map", FIG4, "--from", "t1", "--to", "t5", "--samples", "60", "-o", path).exit_code == 0
    assert_picture(path)
    limited = tmp_path / "limited.png"
    assert run("plot-map", FOUR_BAR, "--from", "rocker", "--to", "crank", "--samples", "60",
               "-o", limited).exit_code == 0
    assert_picture(limited)
    bad = run("plot-map", FIG4, "--from", "t1", "--to", "nope")
    assert bad.exit_code == 2 and "--to: no joint 'nope'" in bad.output
    apart = run("plot-map", FIG4.parent / "two-loop-chain.yaml", "--from", "crank", "--to", "output")
    assert apart.exit_code == 2 and "no loop holds both" in apart.output


def test_plot_succ_refuses_a_mechanism_without_a_loop_of_equations():
    result = run("plot-succ", FOUR_BAR)
    assert result.exit_code == 2
    assert "no loop of rotation equations" in result.output


def test_solve_plots_writes_the_maps_and_keeps_json_clean(tmp_path):
    result = CliRunner().invoke(main, ["solve", str(FOUR_BAR), "--json", "--plots", str(tmp_path)],
                                catch_exceptions=False)
    assert result.exit_code == 0
    written = sorted(tmp_path.iterdir())
    assert [p.name for p in written] == ["spherical-four-bar-map-crank-elbow.png"]
    assert_picture(written[0])


def test_solve_without_plots_does_not_import_matplotlib():
    import subprocess

    code = ("import sys; from click.testing import CliRunner; from linkage_cli.cli import main; "
            f"CliRunner().invoke(main, ['solve', {str(FOUR_BAR)!r}]); "
            "print('matplotlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_plot_succ_refuses_a_cut_that_is_not_shared():
    result = run("plot-succ", FIG8, "--var", "v1")
    assert result.exit_code == 2
    assert "--var v1 is not a joint shared by the loops (shared: t12, t23, t31)" in result.output


def test_a_map_of_a_loop_with_too_many_limits_is_refused_with_its_line(tmp_path):
    """Each of its samples would enumerate 2^19 strata: refused at once (exit 2), naming
    the loop, its line and what solve still gives; nothing written, no traceback."""
    from benchmarks.families import limited_loop

    path = tmp_path / "loop20.yaml"
    path.write_text(limited_loop(20, 0))
    out = tmp_path / "map.png"
    result = CliRunner().invoke(main, ["plot-map", str(path), "--from", "q0", "--to", "q1",
                                       "-o", str(out)])
    assert result.exit_code == 2
    assert "loop 'L' (line 25) has 19 limited joints besides q0" in result.output
    assert "Traceback" not in result.output and not out.exists()


def test_a_succ_plot_of_a_cycle_holding_a_loop_with_too_many_limits_is_refused(tmp_path):
    """A 12-joint all-limited loop sharing two joints with a four-bar: each sample of the
    Succ plot would propagate through 2^12 strata, so it is refused at once (exit 2)."""
    from benchmarks.families import limited_loop

    text = limited_loop(12, 0).replace("loops:", "  x: {}\n  y: {}\nloops:", 1)
    text += ("  - name: side\n    links:\n      - {joint: q0, twist: 30}\n"
             "      - {joint: x, twist: 50}\n      - {joint: q1, twist: 40}\n"
             "      - {joint: y, twist: 60}\n")
    path = tmp_path / "cycle.yaml"
    path.write_text(text)
    out = tmp_path / "succ.png"
    result = CliRunner().invoke(main, ["plot-succ", str(path), "-o", str(out)])
    assert result.exit_code == 2
    assert "loop 'L' (line 19) has 12 limited joints" in result.output
    assert "Traceback" not in result.output and not out.exists()
