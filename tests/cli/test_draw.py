"""``linkage draw``: files are valid pictures, every drawn configuration closes, sweeps are continuous."""

import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from linkage_cli.cli import main
from linkage_cli.geometry.arcs import angle_distance
from linkage_cli.mechanism import spec
from linkage_cli.mechanism.closure import residual
from linkage_cli.show import motion
from linkage_cli.solving.solver import solve

EXAMPLES = Path(__file__).resolve().parents[2] / "mechanisms"
FOUR_BAR = EXAMPLES / "spherical-four-bar.yaml"


def run(*args):
    return CliRunner().invoke(main, ["draw", *map(str, args)], catch_exceptions=False)


def assert_picture(path: Path):
    data = path.read_bytes()
    if path.suffix == ".png":
        import matplotlib.image

        assert data[:8] == b"\x89PNG\r\n\x1a\n"
        pixels = matplotlib.image.imread(path)
        assert pixels.shape[0] > 300 and pixels.shape[1] > 300
        assert pixels[..., :3].std() > 0.05  # not blank
    elif path.suffix == ".svg":
        assert b"<svg" in data[:2000] and len(data) > 20_000
    elif path.suffix == ".pdf":
        assert data[:5] == b"%PDF-" and len(data) > 5_000
    elif path.suffix == ".gif":
        from PIL import Image

        assert Image.open(path).n_frames > 10


@pytest.mark.parametrize("suffix", [".png", ".svg", ".pdf"])
def test_configuration_pictures(tmp_path, suffix):
    out = tmp_path / f"four-bar{suffix}"
    result = run(FOUR_BAR, "-o", out)
    assert result.exit_code == 0 and result.output.strip() == str(out)
    assert_picture(out)


def test_fix_selects_the_configuration_and_a_no_is_exit_1(tmp_path):
    out = tmp_path / "fixed.png"
    assert run(FOUR_BAR, "--fix", "crank=40", "-o", out).exit_code == 0
    assert_picture(out)
    result = run(FOUR_BAR, "--fix", "rocker=160", "-o", tmp_path / "no.png")
    assert result.exit_code == 1 and "cannot be assembled" in result.output
    assert not (tmp_path / "no.png").exists()


def test_sweep_frames_close_are_continuous_and_span_the_range():
    mech = spec.load(FOUR_BAR)
    sol = solve(mech)
    rocker = next(r.feasible for r in sol.joints if r.joint.name == "rocker")
    frames = motion.sweep(mech, "rocker", sol.witness, rocker, frames=48)
    assert len(frames) == 48
    assert max(residual(mech, f) for f in frames) < 1e-9  # loop transforms multiplied out
    assert motion.largest_step(frames) < 0.4
    values = [f["rocker"] for f in frames]
    (lo, hi), = rocker.arcs
    assert min(values) == pytest.approx(lo, abs=1e-6) and max(values) == pytest.approx(hi, abs=1e-6)
    assert all(np.diff(values) > 0)  # one branch, driven one way
    limits = {j.name: j.limits for j in mech.joints}
    assert all(limits[q].contains(v) for f in frames for q, v in f.items())


def test_full_rotation_sweep_goes_round_once():
    mech = spec.load(FOUR_BAR)
    sol = solve(mech)
    crank = next(r.feasible for r in sol.joints if r.joint.name == "crank")
    frames = motion.sweep(mech, "crank", sol.witness, crank, frames=36)
    assert len(frames) == 36
    assert max(residual(mech, f) for f in frames) < 1e-9
    assert motion.largest_step(frames) < 0.4
    travelled = sum(angle_distance(a["crank"], b["crank"]) for a, b in zip(frames, frames[1:]))
    assert travelled == pytest.approx(2 * math.pi, abs=0.2)


def test_sweep_animation_and_strip(tmp_path):
    from PIL import Image

    gif = tmp_path / "sweep.gif"
    assert run(FOUR_BAR, "--sweep", "rocker", "--frames", "12", "-o", gif).exit_code == 0
    assert Image.open(gif).n_frames == 12
    assert_picture(gif)
    strip = tmp_path / "sweep.png"
    assert run(FOUR_BAR, "--sweep", "rocker", "--frames", "12", "-o", strip).exit_code == 0
    assert_picture(strip)
    assert run(FOUR_BAR, "--sweep", "rokcer").exit_code == 2


def test_at_limits_configurations_close_at_the_end_points(tmp_path):
    mech = spec.load(FOUR_BAR)
    sol = solve(mech)
    items = motion.at_limits(mech, sol)
    assert {name for name, _, _ in items} == {"wrist", "rocker"}
    for name, end, values in items:
        assert residual(mech, values) < 1e-9
        assert angle_distance(values[name], end) < 1e-9
    out = tmp_path / "limits.png"
    assert run(FOUR_BAR, "--at-limits", "-o", out).exit_code == 0
    assert_picture(out)


def test_unassemblable_and_invalid(tmp_path):
    assert run(EXAMPLES / "unassemblable.yaml", "-o", tmp_path / "x.png").exit_code == 1
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\n")
    result = run(bad)
    assert result.exit_code == 2 and "missing key 'joints'" in result.output


def test_a_joint_shared_by_two_loops_is_drawn_at_one_place(tmp_path):
    chain = EXAMPLES / "two-loop-chain.yaml"
    mech = spec.load(chain)
    sol = solve(mech)
    frames = motion.loop_frames(mech, sol.witness)
    where = [dict(motion.joint_axes(loop, sol.witness)) for loop in mech.loops]
    first, second = (r @ axes["rocker"] for r, axes in zip(frames, where))
    assert np.allclose(first, second, atol=1e-12)
    for r in frames:
        assert np.allclose(r @ r.T, np.eye(3), atol=1e-12)
    path = tmp_path / "chain.png"
    assert run(chain, "-o", path).exit_code == 0
    assert_picture(path)


@pytest.mark.parametrize("name", ["planar-slider-crank", "planar-watt-six-bar",
                                  "planar-stephenson-six-bar"])
def test_planar_mechanisms_are_drawn_in_their_plane(tmp_path, name):
    """A 2-D picture; joints shared by two loops are placed at one point."""
    from linkage_cli.show import draw

    from ..examples import solved

    mech, solution = solved(name)
    witness = solution.witness
    assert_picture(draw.draw_configuration(mech, witness, tmp_path / f"{name}.png", "witness"))
    assert residual(mech, witness) < 1e-9
    placed = {}
    for loop, (r, t) in zip(mech.loops, motion.planar_placements(mech, witness)):
        joints, _ = motion.planar_points(loop, witness)
        for q, p in joints:
            placed.setdefault(q, []).append(r @ p + t)
    for q, points in placed.items():
        assert all(np.allclose(p, points[0], atol=1e-9) for p in points), q


@pytest.mark.parametrize("name, ground, ternary", [
    ("planar-stephenson-six-bar", {"o1", "o2", "o4"}, [{"a", "b", "c"}]),
    ("planar-watt-six-bar", {"crank", "rocker", "output"}, [{"wrist", "rocker", "elbow2"}]),
    ("planar-crank-rocker", {"rocker", "crank"}, []),
])
def test_bodies_are_the_ones_the_files_describe(name, ground, ternary):
    """The ground and the ternary links named in each file's description; every link
    of every loop is on exactly one body."""
    from linkage_cli.show.bodies import bodies

    mech = spec.load(EXAMPLES / f"{name}.yaml")
    pieces = bodies(mech)
    assert pieces[0].ground and set(pieces[0].joints) == ground
    assert not any(b.ground for b in pieces[1:])
    assert [set(b.joints) for b in pieces[1:] if len(b.joints) >= 3] == ternary
    links = sorted(link for b in pieces for link in b.links)
    assert links == sorted((i, k) for i, loop in enumerate(mech.loops)
                           for k in range(len(loop.joints)))


def test_a_planar_picture_hatches_the_ground_and_fills_ternary_links():
    """The Stephenson six-bar: the ground (three pivots) a hatched polygon, the coupler
    (a, b, c) a filled one, both through their joints' places; the ground's bars carry
    the hatch stroke and the legend names the ground."""
    import matplotlib.pyplot as plt

    from linkage_cli.show import draw

    from ..examples import solved

    mech, solution = solved("planar-stephenson-six-bar")
    ax = plt.figure().add_subplot()
    draw._draw_planar(ax, mech, solution.witness)
    polygons = [p for p in ax.patches if isinstance(p, plt.Polygon)]
    assert sorted(bool(p.get_hatch()) for p in polygons) == [False, True]
    where = {q: p for loop, (r, t) in zip(mech.loops, motion.planar_placements(
        mech, solution.witness)) for q, p in ((q, r @ p + t) for q, p in
                                               motion.planar_points(loop, solution.witness)[0])}
    for polygon in polygons:
        corners = {"o1", "o2", "o4"} if polygon.get_hatch() else {"a", "b", "c"}
        vertices = polygon.get_xy()[:3]
        assert all(any(np.allclose(v, where[q], atol=1e-9) for v in vertices) for q in corners)
    hatched = [line for line in ax.lines if line.get_path_effects()]
    assert len(hatched) == 3  # o2-o1 and o4-o2, and the legend's sample
    assert "ground" in [line.get_label() for line in ax.lines]
    plt.close("all")


def test_a_planar_sweep_keeps_the_stroke_unwrapped():
    """Sweeping the crank of a slider-crank: the slider's values stay lengths."""
    mech = spec.load(EXAMPLES / "planar-slider-crank.yaml")
    solution = solve(mech)
    reachable = next(r.feasible for r in solution.joints if r.joint.name == "crank")
    frames = motion.sweep(mech, "crank", solution.witness, reachable, 16)
    assert len(frames) > 8
    for f in frames:
        assert residual(mech, f) < 1e-9 and 2.5 - 1e-9 <= f["stroke"] <= 3.9 + 1e-9
    assert motion.largest_step(frames) < 0.5


def test_a_spatial_loop_is_drawn_as_bars_and_axes(tmp_path):
    """Cyclohexane (a triangulated loop): 3-D bars through the atoms, closing."""
    from linkage_cli.show import draw

    from ..examples import solved

    mech, solution = solved("cyclohexane")
    out = draw.draw_configuration(mech, solution.witness, tmp_path / "ring.png", "witness")
    assert_picture(out)
    joints, path, _ = motion.spatial_points(mech.loops[0], solution.witness)
    assert residual(mech, solution.witness) < 1e-9
    assert np.allclose(path[0], path[-1], atol=1e-9)  # the bars close
    bonds = np.linalg.norm(np.diff(path, axis=0), axis=1)
    assert np.allclose(bonds, 1.526)


def test_draw_of_a_planar_file_from_the_command_line(tmp_path):
    out = tmp_path / "slider.svg"
    result = run(EXAMPLES / "planar-slider-crank.yaml", "-o", out, "--fix", "crank=60")
    assert result.exit_code == 0 and result.output.strip() == str(out)
    assert_picture(out)


def test_a_spatial_drawing_labels_sliders_and_shares_labels_of_coincident_joints():
    """The sliders of the three-slider loop are strokes as long as their translation,
    each labelled with its value; the six-bar's t7 and t1 (no offset or length between
    them) share one label, and every other joint has its own."""
    import matplotlib.pyplot as plt

    from linkage_cli.show import draw

    from ..examples import solved

    mech, solution = solved("spatial-three-sliders")
    loop = mech.loops[0]
    _, _, sliders = motion.spatial_points(loop, solution.witness)
    assert sorted(name for name, _, _ in sliders) == ["x", "y", "z"]
    for name, a, b in sliders:
        (f,) = [f for f in loop.factors if f.joint == name]
        assert np.linalg.norm(b - a) == pytest.approx(abs(f.const + f.sign * solution.witness[name]))
    ax = plt.figure().add_subplot(projection="3d")
    draw._draw_spatial(ax, mech, solution.witness)
    texts = [t.get_text() for t in ax.texts]
    for name in "xyz":
        assert sum(t.startswith(f"{name} = ") for t in texts) == 1, texts
    plt.close("all")

    mech, solution = solved("spatial-six-bar")
    ax = plt.figure().add_subplot(projection="3d")
    draw._draw_spatial(ax, mech, solution.witness)
    texts = [t.get_text() for t in ax.texts]
    plt.close("all")
    assert len(texts) == 6 and any("t1 = " in t and "t7 = " in t for t in texts), texts


def test_a_sweep_of_a_joint_that_cannot_move_is_one_frame_and_says_so(tmp_path):
    """The limited gantry is rigid (mobility 0): sweeping its slider draws the one
    configuration and tells the user why, instead of frames that do not move."""
    pytest.importorskip("PIL")
    out = tmp_path / "gantry.gif"
    result = run(EXAMPLES / "spatial-gantry-stroke.yaml", "--sweep", "x", "-o", out)
    assert result.exit_code == 0, result.output
    assert "x cannot move" in result.stderr and "isolated" in result.stderr
    from PIL import Image

    assert Image.open(out).n_frames == 1


def test_a_sweep_of_a_mobility_two_loop_moves_and_holds_the_fixed_joints():
    import math

    mech = spec.load(EXAMPLES / "all-limited-loop.yaml")
    free = solve(mech)
    assert free.mobility == 2
    (a_set,) = [r.feasible for r in free.joints if r.joint.name == "a"]
    frames = motion.sweep(mech, "a", free.witness, a_set, frames=24)
    assert len(frames) > 10 and motion.largest_step(frames) < 0.5
    b = free.witness["b"]
    held = solve(mech, fix={"b": b})
    (a_held,) = [r.feasible for r in held.joints if r.joint.name == "a"]
    frames = motion.sweep(mech, "a", held.witness, a_held, frames=24, held={"b": b})
    assert len(frames) > 5
    for frame in frames:
        assert abs(math.remainder(frame["b"] - b, math.tau)) < 1e-12
        assert residual(mech, frame) < 1e-9
        assert all(j.limits.contains(frame[j.name]) for j in mech.joints)


@pytest.mark.parametrize("name", ["spatial-six-bar", "spatial-gantry-stroke", "all-limited-loop",
                                  "fig4-equation", "spherical-four-bar", "cyclohexane"])
def test_labels_of_a_3d_picture_overlap_nothing_when_rendered(tmp_path, name):
    """Rendered by matplotlib, no label's box meets another's or covers a joint's dot
    (boxes measured by the renderer, not by the placement's own estimate)."""
    import matplotlib.pyplot as plt

    from linkage_cli.show import draw

    from ..examples import solved

    mech, solution = solved(name)
    fig = plt.figure(figsize=(7, 6.5))
    ax = draw._panel(fig, 1, 1, 1, mech)
    draw._draw(ax, mech, solution.witness)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    boxes = [t.get_bbox_patch().get_window_extent(renderer) for t in ax.texts]
    assert len(boxes) >= 3
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            assert a.x1 <= b.x0 + 1 or b.x1 <= a.x0 + 1 or a.y1 <= b.y0 + 1 or b.y1 <= a.y0 + 1
    for t in ax.texts:  # the anchors are the joints: no box covers another label's joint
        x2, y2 = t.xy
        dot = ax.transData.transform((x2, y2))
        others = [b for b, u in zip(boxes, ax.texts) if u is not t]
        assert not any(b.x0 + 2 < dot[0] < b.x1 - 2 and b.y0 + 2 < dot[1] < b.y1 - 2
                       for b in others)
    plt.close(fig)


@pytest.mark.parametrize("name, joint", [("spherical-four-bar", "rocker"),
                                         ("planar-crank-rocker", "crank"),
                                         ("spatial-gantry-stroke", "r1")])
def test_a_blitted_gif_frame_is_the_frame_drawn_whole(tmp_path, name, joint):
    """Each GIF frame is drawn on a background rendered once; it must look like the
    same frame rendered from scratch by matplotlib (colours within the GIF palette's
    rounding, almost every pixel alike).  The title keeps the first frame's place
    (a whole render moves it a few pixels when a label comes near the top), so its
    band is only checked to hold text."""
    import matplotlib.pyplot as plt
    from PIL import Image

    from linkage_cli.show import draw

    from ..examples import solved

    mech, solution = solved(name)
    reachable = next(r.feasible for r in solution.joints if r.joint.name == joint)
    frames = motion.sweep(mech, joint, solution.witness, reachable, 4)
    gif = draw.draw_sweep(mech, joint, frames, tmp_path / "s.gif")
    view, extent = draw.sweep_camera(mech, frames)
    movie = Image.open(gif)
    for k in (0, len(frames) - 1):
        fig = plt.figure(figsize=(6, 5.6), dpi=80)
        ax = draw._panel(fig, 1, 1, 1, mech)
        draw._draw(ax, mech, frames[k], view=view, extent=extent)
        ax.set_title(f"{mech.name}\nsweep of {draw._value_text(mech, joint, frames[k][joint])}"
                     f"  (frame {k + 1}/{len(frames)})", fontsize=10)
        fig.canvas.draw()
        whole = np.asarray(fig.canvas.buffer_rgba())[:, :, :3].astype(int)
        plt.close(fig)
        movie.seek(k)
        blitted = np.asarray(movie.convert("RGB")).astype(int)
        band = 90  # the title's rows, at 80 dpi
        differs = np.abs(whole - blitted).max(axis=2)[band:] > 40
        assert differs.mean() < 0.005, (k, differs.mean())
        assert blitted[:band].min() < 100  # the title is there


def test_labels_show_angles_as_the_joints_display_says():
    """cycloheptane's torsions are ``display: signed``: 300° is labelled -60°; a joint
    shown positive keeps 300°."""
    from linkage_cli.show.draw import _value_text

    signed = spec.load(EXAMPLES / "cycloheptane.yaml")
    assert _value_text(signed, "w1", math.radians(300)) == "w1 = -60.0°"
    positive = spec.load(EXAMPLES / "spatial-7r-loop.yaml")
    assert _value_text(positive, "q1", math.radians(300)) == "q1 = 300.0°"
