"""Figures of the paper's mappings (matplotlib, Agg; imported only to plot).

``plot_succ``: Succ of a cut variable (Figs. 8, 9, 15): the shaded images,
the diagonal, the fixed points marked and labelled.  ``plot_map``: M_AB of
one loop equation (Figs. 4, 6): shaded images, the solution sets S_A and S_B
along the axes, and the image of A's limit.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402

from ..geometry.arcs import TAU, ArcSet  # noqa: E402
from .mappings import SampledMap  # noqa: E402

SHADE = "#4c72b0"
#: SHADE at 55 % over white, opaque: neighbouring columns of the shading overlap,
#: and a translucent colour would draw their overlaps as dark stripes
SHADE_FILL = "#9db1d3"
FIXED = "#d62728"
#: an arc narrower than this is drawn (and labelled) as one value
POINT_WIDTH = 1e-6


def _scale(units: str) -> float:
    return 180.0 / math.pi if units == "deg" else 1.0


def _linear_pieces(arcs) -> list[tuple[float, float]]:
    """Arcs as pieces of [0, 2pi] (an arc through 0 becomes two)."""
    out = []
    for lo, hi in arcs:
        if hi > TAU:
            out += [(lo, TAU), (0.0, hi - TAU)]
        else:
            out.append((lo, hi))
    return out


def _pieces(s, span: tuple[float, float] | None) -> list[tuple[float, float]]:
    """A set as pieces along an axis: an arc set's on [0, 2pi] (``_linear_pieces``), an
    interval set's clipped to ``span`` (a slider's axis; unbounded ends at its edges)."""
    if span is None:
        return _linear_pieces(s.arcs)
    return [(max(lo, span[0]), min(hi, span[1])) for lo, hi in s
            if hi >= span[0] and lo <= span[1]]


def _shade(ax, sampled: SampledMap, k: float, kx: float | None = None,
           span_b: tuple[float, float] | None = None) -> None:
    kx = k if kx is None else kx
    segments, px, py = [], [], []
    for p, image in zip(sampled.grid, sampled.images):
        for lo, hi in _pieces(image, span_b):
            if hi - lo < POINT_WIDTH:
                px.append(p * kx)
                py.append(lo * k)
            else:
                segments.append([(p * kx, lo * k), (p * kx, hi * k)])
    width = max(1.0, 400.0 / max(len(sampled.grid), 1))
    ax.add_collection(LineCollection(segments, colors=SHADE_FILL, linewidths=width))
    if px:
        ax.scatter(px, py, s=3, color=SHADE, linewidths=0, label=None)


def _frame(ax, units: str, xlabel: str, ylabel: str,
           span_x: tuple[float, float] | None = None,
           span_y: tuple[float, float] | None = None) -> float:
    """Axes of angles (0 to a full turn) or, for a slider (``span_*``), of lengths over
    its span; returns the scale of angles (degrees per radian, or 1)."""
    k = _scale(units)
    unit = "deg" if units == "deg" else "rad"
    ticks = np.arange(0, 361, 60) if units == "deg" else np.arange(0, 7, 1)
    for span, set_lim, set_ticks, set_label, name in (
            (span_x, ax.set_xlim, ax.set_xticks, ax.set_xlabel, xlabel),
            (span_y, ax.set_ylim, ax.set_yticks, ax.set_ylabel, ylabel)):
        if span is None:
            set_lim(0, TAU * k)
            set_ticks(ticks)
            set_label(f"{name} ({unit})")
        else:
            set_lim(*span)
            set_label(f"{name} (length)")
    if span_x is None and span_y is None:
        ax.set_aspect("equal")
    ax.grid(True, linewidth=0.3, alpha=0.5)
    return k


def _fmt(v: float, units: str) -> str:
    return f"{math.degrees(v):.2f}°" if units == "deg" else f"{v:.3f}"


def _math(name: str) -> str:
    """A joint name as upright mathtext (its underscores escaped)."""
    return r"\mathrm{" + name.replace("_", r"\_") + "}"


def _save(fig, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_succ(name: str, units: str, sampled: SampledMap, fixed_points: ArcSet,
              path: Path) -> Path:
    """Succ(x) shaded over x, the diagonal, and ``fixed_points`` marked and labelled."""
    x = sampled.horizontal
    fig, ax = plt.subplots(figsize=(7, 7))
    k = _frame(ax, units, x, f"Succ({x})")
    _shade(ax, sampled, k)
    ax.plot([0, TAU * k], [0, TAU * k], color="black", linewidth=0.8, label="diagonal: p = Succ(p)")
    labelled = False
    for lo, hi in _linear_pieces(fixed_points.arcs):
        kw = {"label": "fixed points"} if not labelled else {}
        labelled = True
        if hi - lo < POINT_WIDTH:
            ax.plot([lo * k], [lo * k], "o", color=FIXED, markersize=7, markerfacecolor="none",
                    markeredgewidth=2, **kw)
            ax.annotate(_fmt(lo, units), (lo * k, lo * k), textcoords="offset points",
                        xytext=(8, -14), color=FIXED, fontsize=9)
        else:
            ax.plot([lo * k, hi * k], [lo * k, hi * k], color=FIXED, linewidth=4, **kw)
            for v, dy in ((lo, -14), (hi, 6)):
                ax.annotate(_fmt(v, units), (v * k, v * k), textcoords="offset points",
                            xytext=(8, dy), color=FIXED, fontsize=9)
    count = len(fixed_points)
    ax.set_title(f"{name}\nSucc mapping of {x} ({count} fixed-point "
                 f"{'set' if count == 1 else 'sets'} marked)", fontsize=11)
    ax.legend(loc="upper left", fontsize=8, framealpha=0.9)
    fig.tight_layout()
    return _save(fig, path)


def plot_map(name: str, units: str, sampled: SampledMap, s_a, s_b, limit_a,
             image_of_limit, path: Path, span_a: tuple[float, float] | None = None,
             span_b: tuple[float, float] | None = None) -> Path:
    """M_AB shaded, the reachable sets of A and B along the axes, and the image of A's
    limit (if limited).  A slider's axis is linear over its ``span`` (length units)."""
    a, b = sampled.horizontal, sampled.vertical
    fig, ax = plt.subplots(figsize=(7, 7))
    k = _frame(ax, units, a, b, span_a, span_b)
    kx = 1.0 if span_a is not None else k
    ky = 1.0 if span_b is not None else k
    if image_of_limit is not None:
        for lo, hi in _pieces(limit_a, span_a):
            ax.axvspan(lo * kx, hi * kx, color="#f2c14e", alpha=0.18, label=None)
        first = True
        for lo, hi in _pieces(image_of_limit, span_b):
            ax.axhspan(lo * ky, max(hi, lo + 0.004) * ky, color="#f2c14e", alpha=0.35,
                       label=f"M({a} limit): image of {a}'s limit" if first else None)
            first = False
    _shade(ax, sampled, ky, kx, span_b)
    x0, y0 = ax.get_xlim()[0], ax.get_ylim()[0]
    edge_x = y0 + 0.012 * (ax.get_ylim()[1] - y0)
    edge_y = x0 + 0.012 * (ax.get_xlim()[1] - x0)
    for lo, hi in _pieces(s_a, span_a):
        ax.plot([lo * kx, max(hi, lo + 0.004) * kx], [edge_x, edge_x], color="#2ca02c",
                linewidth=5, solid_capstyle="butt")
    for lo, hi in _pieces(s_b, span_b):
        ax.plot([edge_y, edge_y], [lo * ky, max(hi, lo + 0.004) * ky], color="#2ca02c",
                linewidth=5, solid_capstyle="butt")
    ma, mb = _math(a), _math(b)
    ax.plot([], [], color="#2ca02c", linewidth=5,
            label=f"reachable sets of {a} and {b} under every limit (as solve prints them)")
    ax.plot([], [], color=SHADE_FILL, linewidth=5,
            label=rf"$M_{{{ma}\,{mb}}}({ma})$: the {b} compatible with each {a}")
    ax.set_title(f"{name}\nmapping M from {a} to {b}", fontsize=11)
    ax.legend(loc="upper right", fontsize=8, framealpha=0.9)
    fig.tight_layout()
    return _save(fig, path)
