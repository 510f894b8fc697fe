"""Pictures of mechanisms (matplotlib, Agg; imported only by ``linkage draw``).

A spherical loop is drawn on a translucent unit sphere: joint axes as labelled
points (with their values), links as great-circle arcs (the polygon traced by
the x axis round the loop).  A planar mechanism is drawn in its plane: links
as bars, revolute joints as labelled pins, a slider's stretch as a dashed
guide with its block.  A spatial loop is drawn in 3-D: the links as bars
through the frame origins (offsets along the joint axes, lengths along the
common normals), each joint axis as a short grey line through its joint, each
slider as a dashed stroke over its bar, labels outwards of the drawing's centre.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import patheffects  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402
from PIL import Image  # noqa: E402

from ..mechanism.model import Mechanism  # noqa: E402
from ..mechanism.reduction import is_planar  # noqa: E402
from .bodies import bodies  # noqa: E402
from .labels import annotate_3d  # noqa: E402
from .motion import (  # noqa: E402
    joint_axes,
    loop_frames,
    planar_placements,
    planar_points,
    polygon,
    spatial_points,
)
from .report import shown_angle  # noqa: E402

LINK_COLOURS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"]
GROUND = "#555555"
#: the ground's bars: short ticks along one side, as textbooks hatch the frame
GROUND_HATCH = patheffects.withTickedStroke(angle=135, spacing=6, length=0.6, linewidth=1)


def _value_text(mechanism: Mechanism, name: str, value: float) -> str:
    """A joint's value as its ``display`` shows it (``report.shown_angle``)."""
    joint = mechanism.joint(name)
    value = shown_angle(value, joint)
    if joint.revolute and mechanism.units == "deg":
        return f"{name} = {math.degrees(value):.1f}°"
    return f"{name} = {value:.3f}"


#: the gid of what stays the same in every frame of a sweep (the sphere)
SCENERY = "scenery"


def _sphere(ax) -> None:
    """The translucent unit sphere and its axes, once per axes (scenery of a sweep)."""
    if any(a.get_gid() == SCENERY for a in ax.collections):
        return
    u, v = np.mgrid[0 : 2 * np.pi : 25j, 0 : np.pi : 13j]
    ax.plot_surface(np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v),
                    color="#bcd4e6", alpha=0.18, linewidth=0, shade=False, gid=SCENERY)
    ax.plot_wireframe(np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v),
                      color="#8aa9c1", linewidth=0.2, alpha=0.5, rstride=3, cstride=3,
                      gid=SCENERY)
    ax.set_box_aspect((1, 1, 1))
    for setter in (ax.set_xlim, ax.set_ylim, ax.set_zlim):
        setter(-1.05, 1.05)
    for setter in (ax.set_xticks, ax.set_yticks, ax.set_zticks):
        setter([-1, 0, 1])
    ax.set_xlabel("x (unit sphere)")
    ax.set_ylabel("y")
    ax.set_zlabel("z")


def facing(mechanism: Mechanism, values: Mapping[str, float]) -> tuple[float, float]:
    """(elevation, azimuth) in degrees looking at the mechanism's polygons from outside."""
    frames = loop_frames(mechanism, values)
    c = np.vstack([polygon(loop, values) @ r.T for loop, r in zip(mechanism.loops, frames)]).mean(axis=0)
    if np.linalg.norm(c) < 1e-6:
        return 22.0, 35.0
    c = c / np.linalg.norm(c)
    elevation = math.degrees(math.asin(max(-1.0, min(1.0, c[2])))) * 0.8 + 10
    # never edge-on: below about 20 degrees the sphere's box is seen from its side, flat
    return (min(max(elevation, MIN_ELEVATION), 90.0 - MIN_ELEVATION),
            math.degrees(math.atan2(c[1], c[0])))


#: the lowest (and 90 less the highest) camera elevation of a spherical drawing, degrees
MIN_ELEVATION = 20.0


def _draw_loops(ax, mechanism: Mechanism, values: Mapping[str, float], labels: bool = True,
                view: tuple[float, float] | None = None, axes_text: bool = True) -> None:
    ax.computed_zorder = False  # the translucent sphere behind, the loops and dots on top
    _sphere(ax)
    ax.view_init(*(view or facing(mechanism, values)))
    if not axes_text:
        for setter in (ax.set_xticklabels, ax.set_yticklabels, ax.set_zticklabels):
            setter([])
        for label in (ax.set_xlabel, ax.set_ylabel, ax.set_zlabel):
            label("")
    drawn: set[str] = set()
    points, texts = [], []
    for i, (loop, frame) in enumerate(zip(mechanism.loops, loop_frames(mechanism, values))):
        pts = polygon(loop, values) @ frame.T
        colour = LINK_COLOURS[i % len(LINK_COLOURS)]
        ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], color=colour, linewidth=2.5, label=loop.name,
                zorder=3)
        for name, axis in joint_axes(loop, values):
            axis = frame @ axis
            if name in drawn:  # a joint shared by several loops is drawn once
                continue
            drawn.add(name)
            ax.plot([0, axis[0]], [0, axis[1]], [0, axis[2]], color="#555555", linewidth=0.6)
            points.append(axis)
            texts.append(_value_text(mechanism, name, values[name]))
    if points:  # the joints' dots in one artist (one scatter each was a third of a frame)
        ax.plot(*np.array(points).T, linestyle="none", marker="o", markersize=5.5,
                color="black", zorder=4)
    if labels:  # outwards of the sphere, moved on the screen off each other (``labels``)
        annotate_3d(ax, points, texts, points)


def planar(mechanism: Mechanism) -> bool:
    return all(is_planar(loop) for loop in mechanism.loops)


def _planar_layout(mechanism: Mechanism, values: Mapping[str, float]):
    """Per loop: its joints and links placed in the common plane."""
    out = []
    for loop, (r, t) in zip(mechanism.loops, planar_placements(mechanism, values)):
        joints, links = planar_points(loop, values)
        out.append((loop, [(q, r @ p + t) for q, p in joints],
                    [(r @ a + t, r @ b + t, slider, k) for a, b, slider, k in links]))
    return out


def planar_extent(mechanism: Mechanism, configurations) -> tuple[float, float, float, float]:
    """(ymin, ymax, zmin, zmax) over the configurations, with a margin (one frame for a sweep)."""
    pts = [p for values in configurations for _, joints, links in _planar_layout(mechanism, values)
           for p in [p for _, p in joints] + [e for a, b, _, _ in links for e in (a, b)]]
    arr = np.array(pts)
    lo, hi = arr.min(axis=0), arr.max(axis=0)
    pad = 0.12 * max(float(np.max(hi - lo)), 1e-9)
    return lo[0] - pad, hi[0] + pad, lo[1] - pad, hi[1] + pad


def _draw_planar(ax, mechanism: Mechanism, values: Mapping[str, float], labels: bool = True,
                 extent=None, axes_text: bool = True) -> None:
    """Links as bars in their loop's colour; the ground (``bodies``) as a grey bar
    hatched on one side, its pivots on grey triangles; a body of three joints or more
    as a filled polygon (hatched for the ground); a slide as a dashed guide with its
    block."""
    layout = _planar_layout(mechanism, values)
    pieces = bodies(mechanism)
    on_ground = set(pieces[0].links)
    where = {q: p for _, joints, _ in layout for q, p in reversed(joints)}
    for body in pieces:
        corners = [where[q] for q in body.joints if q in where]
        if len(corners) >= 3:
            first = body.links[0][0]
            ax.add_patch(Polygon(_around(corners), closed=True, zorder=1, **(
                {"facecolor": "#d9d9d9", "edgecolor": GROUND, "hatch": "///", "linewidth": 1}
                if body.ground else
                {"facecolor": LINK_COLOURS[first % len(LINK_COLOURS)], "alpha": 0.22,
                 "edgecolor": "none"})))
    drawn: set[str] = set()
    for i, (loop, joints, links) in enumerate(layout):
        colour = LINK_COLOURS[i % len(LINK_COLOURS)]
        for k, (a, b, slider, link) in enumerate(links):
            grounded = (i, link) in on_ground
            style = ({"linestyle": "--", "linewidth": 1.5, "color": GROUND if grounded else colour}
                     if slider else
                     {"linewidth": 2.5, "color": GROUND, "path_effects": [GROUND_HATCH]}
                     if grounded else {"linewidth": 4, "color": colour})
            ax.plot([a[0], b[0]], [a[1], b[1]], solid_capstyle="round",
                    label=loop.name if k == 0 and len(layout) > 1 else None, **style)
            if slider:
                ax.plot(*a, marker="s", markersize=13, color=colour, alpha=0.6)
                if labels:
                    mid = 0.5 * (a + b)
                    ax.annotate(_value_text(mechanism, slider, values[slider]), mid, fontsize=8,
                                xytext=(4, -12), textcoords="offset points", color="#333333")
        for name, p in joints:
            if name in drawn:  # a joint shared by several loops is drawn once
                continue
            drawn.add(name)
            if name in pieces[0].joints:
                ax.plot(*p, marker="^", markersize=16, color=GROUND, alpha=0.55, zorder=4)
            ax.plot(*p, marker="o", markersize=7, markerfacecolor="white",
                    markeredgecolor="black", markeredgewidth=1.5, zorder=5)
            if labels:
                ax.annotate(_value_text(mechanism, name, values[name]), p, fontsize=8,
                            xytext=(6, 6), textcoords="offset points",
                            bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "none", "pad": 1})
    ax.plot([], [], linewidth=2.5, color=GROUND, path_effects=[GROUND_HATCH], label="ground")
    ax.set_aspect("equal")
    if extent is not None:
        ax.set_xlim(extent[0], extent[1])
        ax.set_ylim(extent[2], extent[3])
    if axes_text:
        ax.set_xlabel("y (length units of the file)")
        ax.set_ylabel("z (length units of the file)")
        ax.grid(alpha=0.3)
    else:
        ax.set_xticks([])
        ax.set_yticks([])


def _around(points: list[np.ndarray]) -> np.ndarray:
    """The points in order of their angle about their centroid (a polygon that does
    not cross itself when they are its corners)."""
    pts = np.array(points)
    d = pts - pts.mean(axis=0)
    return pts[np.argsort(np.arctan2(d[:, 1], d[:, 0]))]


def spatial(mechanism: Mechanism) -> bool:
    return not planar(mechanism) and not all(loop.spherical for loop in mechanism.loops)


def spatial_extent(mechanism: Mechanism, configurations) -> tuple[np.ndarray, float]:
    """(centre, half width) of a cube holding every bar of the configurations."""
    pts = np.vstack([spatial_points(loop, values)[1] for values in configurations
                     for loop in mechanism.loops])
    return pts.mean(axis=0), 0.6 * max(float(np.ptp(pts, axis=0).max()), 1e-9)


def _draw_spatial(ax, mechanism: Mechanism, values: Mapping[str, float], labels: bool = True,
                  view: tuple[float, float] | None = None, axes_text: bool = True,
                  extent: tuple[np.ndarray, float] | None = None) -> None:
    """Bars through the frame origins, revolute axes as grey strokes, sliders as
    dashed strokes over their bars.  A label leans outwards of the drawing's centre
    (``_outwards``) and is moved on the screen off the others (``labels``); joints at
    one point (no offset or length between them) share one label."""
    drawn: set[str] = set()
    layouts = [spatial_points(loop, values) for loop in mechanism.loops]
    every = np.vstack([path for _, path, _ in layouts])
    centre = every.mean(axis=0)
    span = max(float(np.ptp(every, axis=0).max()), 1e-9)
    places: list[tuple[np.ndarray, np.ndarray, list[str]]] = []  # (point, direction, texts)
    for i, (loop, (joints, path, sliders)) in enumerate(zip(mechanism.loops, layouts)):
        colour = LINK_COLOURS[i % len(LINK_COLOURS)]
        ax.plot(path[:, 0], path[:, 1], path[:, 2], color=colour, linewidth=3, label=loop.name)
        size = 0.12 * max(float(np.ptp(path, axis=0).max()), 1e-9)
        for name, p, axis in joints:
            if name in drawn:
                continue
            drawn.add(name)
            ends = np.array([p - size * axis, p + size * axis])
            ax.plot(ends[:, 0], ends[:, 1], ends[:, 2], color="#555555", linewidth=1.2)
            ax.plot(*p[:, None], linestyle="none", marker="o", markersize=5, color="black")
            _add_label(places, p, axis, _value_text(mechanism, name, values[name]), span)
        for name, a, b in sliders:
            if name in drawn:
                continue
            drawn.add(name)
            ax.plot(*np.array([a, b]).T, color="white", linewidth=1.5, linestyle="--")
            _add_label(places, 0.5 * (a + b), b - a, _value_text(mechanism, name, values[name]),
                       span)
    middle, half = extent or spatial_extent(mechanism, [values])
    for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), middle):
        setter(c - half, c + half)
    ax.set_box_aspect((1, 1, 1))
    if view:
        ax.view_init(*view)
    if labels:  # outwards of the drawing's centre, moved on the screen off each other
        annotate_3d(ax, [p for p, _, _ in places], [", ".join(t) for _, _, t in places],
                    [_outwards(p, direction, centre, span) for p, direction, _ in places])
    if axes_text:
        ax.set_xlabel("x (length units)")
        ax.set_ylabel("y")
        ax.set_zlabel("z")
    else:
        for setter in (ax.set_xticklabels, ax.set_yticklabels, ax.set_zticklabels):
            setter([])


def _add_label(places: list, p: np.ndarray, direction: np.ndarray, text: str,
               span: float) -> None:
    """Add ``text`` at point p, or to the label already at p (within 1e-6 of the span)."""
    for q, _, texts in places:
        if np.linalg.norm(q - p) <= 1e-6 * span:
            texts.append(text)
            return
    places.append((p, direction, [text]))


def _outwards(p: np.ndarray, direction: np.ndarray, centre: np.ndarray,
              span: float) -> np.ndarray:
    """The way a label of point p leans: outwards from the drawing's centre, or along
    ``direction`` (a joint's axis or a slider's stroke) when p is at the centre."""
    out = p - centre
    return direction if np.linalg.norm(out) <= 1e-3 * span else out


def _panel(fig, rows, cols, k, mechanism):
    return fig.add_subplot(rows, cols, k, **({} if planar(mechanism) else {"projection": "3d"}))


def _draw(ax, mechanism, values, labels=True, view=None, axes_text=True, extent=None):
    if planar(mechanism):
        _draw_planar(ax, mechanism, values, labels, extent, axes_text)
    elif spatial(mechanism):
        _draw_spatial(ax, mechanism, values, labels, view, axes_text, extent)
    else:
        _draw_loops(ax, mechanism, values, labels, view, axes_text)


def _save(fig, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def draw_configuration(mechanism: Mechanism, values: Mapping[str, float], path: Path,
                       subtitle: str) -> Path:
    """One closing configuration, on the unit sphere or in the plane (PNG, SVG or PDF
    by the suffix)."""
    fig = plt.figure(figsize=(7, 6.5))
    ax = _panel(fig, 1, 1, 1, mechanism)
    _draw(ax, mechanism, values)
    ax.set_title(f"{mechanism.name}\n{subtitle}", fontsize=11)
    if len(mechanism.loops) > 1 or planar(mechanism):
        ax.legend(loc="best", fontsize=8)
    return _save(fig, path)


def draw_at_limits(mechanism: Mechanism, items, path: Path, reached: bool = False) -> Path:
    """Small multiples: one panel per end point of each joint's reachable set; with
    ``reached``, per end of an enclosure the verified value nearest it."""
    count = max(1, len(items))
    cols = min(4, count)
    rows = math.ceil(count / cols)
    fig = plt.figure(figsize=(3.6 * cols, 3.6 * rows + 0.6))
    configurations = [v for _, _, v in items]
    extent = (planar_extent(mechanism, configurations) if planar(mechanism) and items
              else spatial_extent(mechanism, configurations) if spatial(mechanism) and items
              else None)
    for k, (name, end, values) in enumerate(items):
        ax = _panel(fig, rows, cols, k + 1, mechanism)
        _draw(ax, mechanism, values, labels=False, axes_text=False, extent=extent)
        where = "at the verified value" if reached else "at the end point"
        ax.set_title(f"{where} {_value_text(mechanism, name, end)}", fontsize=9)
    what = ("the verified values nearest the ends of every joint's enclosure" if reached
            else "the ends of every joint's range")
    fig.suptitle(f"{mechanism.name}: configurations at {what}", fontsize=11)
    return _save(fig, path)


def _drawn(ax) -> list:
    """What ``_draw`` put in the axes (lines, collections, patches, texts) but the
    scenery, in the order the axes draw it (by zorder)."""
    found = [a for a in [*ax.lines, *ax.collections, *ax.patches, *ax.texts, *ax.images]
             if a.get_gid() != SCENERY]
    return sorted(found, key=lambda a: a.get_zorder())


def _blit(fig, ax, background) -> Image.Image:
    """One frame on the background (the figure without the mechanism and the title): the
    axes, ticks and scenery are rendered once for a whole sweep, each frame draws only
    the mechanism and its title (a 3-D axes' panes and ticks were 60 of its 75 ms)."""
    fig.canvas.restore_region(background)
    for artist in _drawn(ax):
        if hasattr(artist, "do_3d_projection"):
            artist.do_3d_projection()
        ax.draw_artist(artist)
    ax.draw_artist(ax.title)
    return Image.fromarray(np.asarray(fig.canvas.buffer_rgba())).convert(
        "P", palette=Image.Palette.ADAPTIVE)


def sweep_camera(mechanism: Mechanism, frames: list[dict[str, float]]):
    """(view, extent): one camera (or one planar extent) for every frame of a sweep."""
    flat = planar(mechanism)
    view = None if flat else (22.0, 35.0) if spatial(mechanism) else facing(
        mechanism, frames[len(frames) // 2])
    extent = (planar_extent(mechanism, frames) if flat
              else spatial_extent(mechanism, frames) if spatial(mechanism) else None)
    return view, extent


def draw_sweep(mechanism: Mechanism, joint: str, frames: list[dict[str, float]],
               path: Path) -> Path:
    """An animation (GIF) of the sweep, or a strip of frames when the path is a PNG
    or no GIF writer is available (then the suffix becomes ``.png``)."""
    from matplotlib import animation

    view, extent = sweep_camera(mechanism, frames)
    if path.suffix.lower() == ".gif" and animation.PillowWriter.isAvailable():
        fig = plt.figure(figsize=(6, 5.6), dpi=80)
        ax = _panel(fig, 1, 1, 1, mechanism)
        images, background = [], None
        for k, frame in enumerate(frames):  # each frame drawn once (an animation draws twice)
            for artist in _drawn(ax):
                artist.remove()
            _draw(ax, mechanism, frame, view=view, extent=extent)
            ax.set_title(f"{mechanism.name}\nsweep of {_value_text(mechanism, joint, frame[joint])}"
                         f"  (frame {k + 1}/{len(frames)})", fontsize=10)
            if background is None:  # the axes and scenery alone, rendered once
                hidden = _drawn(ax)
                for artist in hidden:
                    artist.set_visible(False)
                ax.title.set_alpha(0.0)  # placed as every frame's is (unseen, not invisible)
                fig.canvas.draw()
                background = fig.canvas.copy_from_bbox(fig.bbox)
                ax.title.set_alpha(None)
                for artist in hidden:
                    artist.set_visible(True)
            images.append(_blit(fig, ax, background))
        plt.close(fig)
        path.parent.mkdir(parents=True, exist_ok=True)
        images[0].save(path, save_all=True, append_images=images[1:], duration=1000 // 12,
                       loop=0)
        return path
    path = path.with_suffix(".png")
    picks = np.linspace(0, len(frames) - 1, min(8, len(frames))).round().astype(int)
    cols = min(4, len(picks))
    rows = math.ceil(len(picks) / cols)
    fig = plt.figure(figsize=(3.4 * cols, 3.4 * rows + 0.5))
    for i, k in enumerate(picks):
        ax = _panel(fig, rows, cols, i + 1, mechanism)
        _draw(ax, mechanism, frames[k], labels=False, view=view, axes_text=False, extent=extent)
        ax.set_title(_value_text(mechanism, joint, frames[k][joint]), fontsize=9)
    fig.suptitle(f"{mechanism.name}: sweep of {joint}", fontsize=11)
    return _save(fig, path)
