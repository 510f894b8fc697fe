"""Labels of a 3-D picture placed on the screen, so that none covers another or a joint.

A label's anchor (a joint's point) is projected to the screen (pixels), and the
label's box is tried at points round it: first along its preferred direction (out
of the drawing's centre), then turned by 45 degrees at a time either way, at three
distances.  The first place whose box meets no label placed before and no joint's
dot wins; where every place is taken, the one overlapping least.  The label is then
an annotation at its anchor, offset in points, with a thin leader line from the
label's centre (its box hides the inner part; clipping the line to the box cost a
fifth of a sweep's frame).
Text boxes are measured from the font size (a character 0.6 em wide, a line 1.4
em high), which is all the separation needs.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

#: distances from the anchor tried, in label heights
DISTANCES = (1.3, 2.2, 3.4)
#: turns from the preferred direction tried, in degrees (either way)
TURNS = (0, 45, -45, 90, -90, 135, -135, 180)
#: a joint's dot, as a half width in pixels kept clear of labels
DOT = 5.0


def box_size(text: str, fontsize: float, dpi: float) -> tuple[float, float]:
    """(width, height) of a one-line label in pixels, padding included."""
    em = fontsize * dpi / 72.0
    return 0.6 * em * len(text) + 4, 1.4 * em + 4


def _overlap(a: tuple[float, float, float, float], b: tuple[float, float, float, float]) -> float:
    """Area shared by two boxes (x0, y0, x1, y1)."""
    w = min(a[2], b[2]) - max(a[0], b[0])
    h = min(a[3], b[3]) - max(a[1], b[1])
    return max(w, 0.0) * max(h, 0.0)


def place(anchors: np.ndarray, sizes: Sequence[tuple[float, float]],
          directions: np.ndarray) -> list[tuple[float, float]]:
    """Each label's centre offset from its anchor (pixels), in the order given:
    ``anchors`` (N x 2 pixels), the boxes' ``sizes`` and preferred ``directions``
    (N x 2, need not be unit; zero means straight up)."""
    dots = [(x - DOT, y - DOT, x + DOT, y + DOT) for x, y in anchors]
    placed: list[tuple[float, float, float, float]] = []
    offsets = []
    for (ax_, ay), (w, h), d in zip(anchors, sizes, directions):
        base = math.atan2(d[1], d[0]) if np.hypot(*d) > 1e-9 else math.pi / 2
        best, best_cost = None, math.inf
        for r in DISTANCES:
            for turn in TURNS:
                t = base + math.radians(turn)
                # the box's centre far enough along t that its edge, not its centre, is r h away
                reach = r * h + 0.5 * (abs(math.cos(t)) * w + abs(math.sin(t)) * h) - 0.5 * h
                cx, cy = ax_ + reach * math.cos(t), ay + reach * math.sin(t)
                box = (cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2)
                cost = sum(_overlap(box, other) for other in placed + dots)
                if cost < best_cost:
                    best, best_cost = (cx, cy, box), cost
                if cost == 0.0:
                    break
            if best_cost == 0.0:
                break
        cx, cy, box = best
        placed.append(box)
        offsets.append((cx - ax_, cy - ay))
    return offsets


def annotate_3d(ax, points: Sequence[np.ndarray], texts: Sequence[str],
                directions: Sequence[np.ndarray], fontsize: float = 8) -> None:
    """Label 3-D points of ``ax`` (its view and limits already set) without overlaps:
    ``directions`` are the preferred ones in 3-D (projected to the screen here)."""
    from mpl_toolkits.mplot3d import proj3d

    if not points:
        return
    ax.apply_aspect()
    proj = ax.get_proj()
    dpi = ax.figure.dpi

    def screen(p):
        x2, y2, _ = proj3d.proj_transform(*p, proj)
        return (x2, y2), ax.transData.transform((x2, y2))

    flat = [screen(p) for p in points]
    anchors = np.array([pixel for _, pixel in flat])
    ahead = np.array([screen(p + 1e-3 * d)[1] for p, d in zip(points, directions)])
    offsets = place(anchors, [box_size(t, fontsize, dpi) for t in texts], ahead - anchors)
    for ((x2, y2), _), text, (dx, dy) in zip(flat, texts, offsets):
        ax.annotate(text, (x2, y2), xytext=(dx * 72.0 / dpi, dy * 72.0 / dpi),
                    textcoords="offset points", fontsize=fontsize, ha="center", va="center",
                    bbox={"facecolor": "white", "alpha": 0.85, "edgecolor": "none", "pad": 1},
                    arrowprops={"arrowstyle": "-", "color": "#888888", "linewidth": 0.6,
                                "patchA": None, "shrinkA": 0, "shrinkB": 3})
