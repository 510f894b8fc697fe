"""Figures of a sweep (matplotlib, Agg; imported only to plot).

One column of the results over the parameters: a line over one parameter, a heat
map over two (a scatter plot where the variants were drawn at random).  Where more
parameters vary than the plot has axes, each point shows the largest value over
the others (for a true/false column: true when some choice of the others gives
true), and the feasible region is where some choice of the others meets the
condition.  Variants in error are grey.  ``--where``'s feasible region is marked:
shaded spans on a line plot, a hatched region with a black outline on a heat map,
ringed points on a scatter plot.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection, PatchCollection  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402
from matplotlib.patches import Patch, Rectangle  # noqa: E402

from ..mechanism.errors import UsageError  # noqa: E402
from .query import Condition  # noqa: E402

FEASIBLE = "#2ca02c"
ERROR_GREY = "#bbbbbb"
BOOLEAN_MAP = ListedColormap(["#d9d9d9", "#4c72b0"])


def unit(manifest: dict, column: str) -> str:
    """The unit of a column or parameter, for axis labels."""
    angle = "°" if manifest["units"] == "deg" else "rad"
    last = column.rsplit(".", 1)[-1].split("[")[0]
    if column.startswith("joints."):
        joint = column.split(".")[1]
        return angle if manifest["joint_types"].get(joint) == "revolute" else "length"
    if last in ("twist", "angle"):
        return angle
    if last in ("length", "offset"):
        return "length"
    if last == "span":
        joint = column.rsplit(".", 1)[0]
        return angle if manifest["joint_types"].get(joint) == "revolute" else "length"
    return {"mobility": "degrees of freedom", "seconds": "s"}.get(last, "")


def _label(manifest: dict, column: str) -> str:
    u = unit(manifest, column)
    return f"{column} ({u})" if u else column


def _values(table, column: str) -> np.ndarray:
    """A column as floats (true 1, false 0, empty NaN)."""
    return np.array([np.nan if v is None else float(v) for v in table.column(column).to_pylist()])


def plot_column(manifest: dict, table, column: str, path: Path, where: str | None = None,
                x: str | None = None, y: str | None = None) -> Path:
    """Write the figure of ``column`` (see the module's docstring); PNG, SVG or PDF by
    ``path``'s suffix."""
    names = table.column_names
    paths = [p["path"] for p in manifest["parameters"]]
    if column not in names:
        from ..mechanism import spec

        hint = spec.suggest(column, names)
        raise UsageError(f"no column {column!r} in the sweep" + (f": {hint}" if hint else ""))
    axes = [a for a in (x, y) if a]
    for a in axes:
        if a not in paths:
            raise UsageError(f"--x/--y {a!r} is not a parameter of the sweep "
                             f"(parameters: {', '.join(paths)})")
    if not axes:
        if len(paths) > 2:
            raise UsageError(f"{len(paths)} parameters vary: choose the axes with --x (and --y)")
        axes = paths
    rows = table.to_pylist()
    feasible = None
    if where:
        condition = Condition(where, names)
        feasible = np.array([condition.holds(r) for r in rows], dtype=float)
    boolean = str(table.schema.field(column).type) == "bool"
    values = _values(table, column)
    title = f"{manifest['name']}: {column}"
    others = [p for p in paths if p not in axes]
    if others:
        title += ("\n(true where some " if boolean else "\n(the largest over ") + \
            ", ".join(others) + (" gives true)" if boolean else ")")
    fig, ax = plt.subplots(figsize=(7.5, 5.2))
    if len(axes) == 1:
        _line(ax, manifest, table, axes[0], column, values, feasible, boolean)
        ax.set_title(f"{title} over {axes[0]}", fontsize=10)
    elif manifest["samples"]:
        _scatter(fig, ax, manifest, table, axes, column, values, feasible, boolean)
        ax.set_title(f"{title} over {axes[0]} and {axes[1]}", fontsize=10)
    else:
        _heat(fig, ax, manifest, table, axes, column, values, feasible, boolean)
        ax.set_title(f"{title} over {axes[0]} and {axes[1]}", fontsize=10)
    if where:
        fig.text(0.01, 0.01, f"feasible: {where}", fontsize=8, color=FEASIBLE)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _reduce(keys: list[tuple], values: np.ndarray, extra: np.ndarray | None):
    """Per distinct key: the largest value (NaN if all are NaN) and whether any extra holds."""
    out: dict[tuple, list] = {}
    for k, v, f in zip(keys, values, extra if extra is not None else np.zeros(len(keys))):
        best = out.setdefault(k, [np.nan, 0.0])
        if not np.isnan(v) and (np.isnan(best[0]) or v > best[0]):
            best[0] = v
        best[1] = max(best[1], f)
    return out


def _line(ax, manifest, table, x: str, column: str, values, feasible, boolean: bool) -> None:
    xs = _values(table, x)
    reduced = _reduce([(v,) for v in xs], values, feasible)
    order = sorted(reduced)
    px = np.array([k[0] for k in order])
    py = np.array([reduced[k][0] for k in order])
    ok = np.array([reduced[k][1] for k in order]) > 0
    ax.plot(px, py, "-o", color="#4c72b0", markersize=3, linewidth=1.4, label=column)
    bad = np.isnan(py)
    if bad.any():
        ax.plot(px[bad], np.zeros(bad.sum()), "x", color=ERROR_GREY, label="error")
    if feasible is not None:
        step = np.min(np.diff(px)) / 2 if len(px) > 1 else 0.5
        for i, good in enumerate(ok):
            if good:
                ax.axvspan(px[i] - step, px[i] + step, color=FEASIBLE, alpha=0.18, linewidth=0)
        ax.plot([], [], "s", color=FEASIBLE, alpha=0.4, label="feasible")
    if boolean:
        ax.set_yticks([0, 1], ["false", "true"])
    ax.set_xlabel(_label(manifest, x))
    ax.set_ylabel(_label(manifest, column))
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)


def _grid(table, axes):
    xs, ys = _values(table, axes[0]), _values(table, axes[1])
    return xs, ys, np.unique(xs), np.unique(ys)


def _heat(fig, ax, manifest, table, axes, column, values, feasible, boolean) -> None:
    xs, ys, ux, uy = _grid(table, axes)
    reduced = _reduce(list(zip(xs, ys)), values, feasible)
    image = np.full((len(uy), len(ux)), np.nan)
    mask = np.zeros_like(image)
    col = {v: i for i, v in enumerate(ux)}
    row = {v: i for i, v in enumerate(uy)}
    for (a, b), (v, f) in reduced.items():
        image[row[b], col[a]] = v
        mask[row[b], col[a]] = f
    cmap = (BOOLEAN_MAP if boolean else plt.get_cmap("viridis")).with_extremes(bad=ERROR_GREY)
    mesh = ax.pcolormesh(_edges(ux), _edges(uy), np.ma.masked_invalid(image), cmap=cmap,
                         shading="flat", vmin=0 if boolean else None, vmax=1 if boolean else None)
    bar = fig.colorbar(mesh, ax=ax)
    bar.set_label(_label(manifest, column))
    if boolean:
        bar.set_ticks([0.25, 0.75], labels=["false", "true"])
    handles = []
    if feasible is not None and mask.any():
        _outline(ax, _edges(ux), _edges(uy), mask > 0)
        handles.append(Patch(facecolor="none", edgecolor="black", hatch="//", label="feasible"))
    if np.isnan(image).any():
        handles.append(Patch(facecolor=ERROR_GREY, label="error"))
    if handles:
        ax.legend(handles=handles, loc="upper right", fontsize=8)
    ax.set_xlabel(_label(manifest, axes[0]))
    ax.set_ylabel(_label(manifest, axes[1]))


def _outline(ax, xe: np.ndarray, ye: np.ndarray, inside: np.ndarray) -> None:
    """Hatch the cells where ``inside`` (rows y, columns x) and draw the border between
    them and the others (cell edges, not an interpolated contour)."""
    cells = [Rectangle((xe[j], ye[i]), xe[j + 1] - xe[j], ye[i + 1] - ye[i])
             for i, j in zip(*np.nonzero(inside))]
    ax.add_collection(PatchCollection(cells, facecolor="none", edgecolor="black", hatch="//",
                                      linewidth=0))
    padded = np.pad(inside, 1)
    segments = []
    for i, j in zip(*np.nonzero(padded[1:, 1:-1] != padded[:-1, 1:-1])):  # horizontal edges
        segments.append([(xe[j], ye[i]), (xe[j + 1], ye[i])])
    for i, j in zip(*np.nonzero(padded[1:-1, 1:] != padded[1:-1, :-1])):  # vertical edges
        segments.append([(xe[j], ye[i]), (xe[j], ye[i + 1])])
    ax.add_collection(LineCollection(segments, colors="black", linewidths=1.6))


def _edges(centres: np.ndarray) -> np.ndarray:
    """Cell edges around sorted centres (half way between neighbours)."""
    if len(centres) == 1:
        return np.array([centres[0] - 0.5, centres[0] + 0.5])
    middle = (centres[1:] + centres[:-1]) / 2
    return np.concatenate([[2 * centres[0] - middle[0]], middle, [2 * centres[-1] - middle[-1]]])


def _scatter(fig, ax, manifest, table, axes, column, values, feasible, boolean) -> None:
    xs, ys = _values(table, axes[0]), _values(table, axes[1])
    bad = np.isnan(values)
    cmap = BOOLEAN_MAP if boolean else "viridis"
    points = ax.scatter(xs[~bad], ys[~bad], c=values[~bad], cmap=cmap, s=18,
                        vmin=0 if boolean else None, vmax=1 if boolean else None)
    bar = fig.colorbar(points, ax=ax)
    bar.set_label(_label(manifest, column))
    if boolean:
        bar.set_ticks([0.25, 0.75], labels=["false", "true"])
    if bad.any():
        ax.scatter(xs[bad], ys[bad], marker="x", color=ERROR_GREY, s=18, label="error")
    if feasible is not None:
        good = feasible > 0
        ax.scatter(xs[good], ys[good], s=46, facecolors="none", edgecolors="black",
                   linewidths=1.0, label="feasible")
    if bad.any() or feasible is not None:
        ax.legend(loc="upper right", fontsize=8)
    ax.set_xlabel(_label(manifest, axes[0]))
    ax.set_ylabel(_label(manifest, axes[1]))
