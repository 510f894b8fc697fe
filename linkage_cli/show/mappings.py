"""The paper's mappings, sampled for plotting (no matplotlib here).

- Succ (§8, Figs. 8, 9, 15): for a loop of rotation equations cut at x,
  Succ(p) is the set of values x reaches after propagating x = p once round
  the cycle.  The cut variable is renamed in the last equation that holds it
  (x'), which leaves the graph without that cycle; Succ(p) is the projection
  onto x' with x pinned at p.  Fixed points are the p with p in Succ(p).
- M_AB (§6, Figs. 4 and 6): within one loop equation, the set of values of B
  compatible with A = a, given every other joint's limits.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..geometry.arcs import TAU, ArcSet, IntervalSet
from ..geometry.equation import Equation
from ..solving import cycles, graph
from ..solving.propagation import project


@dataclass(frozen=True)
class SampledMap:
    """``images[k]`` is the set of the vertical variable for ``grid[k]`` of the horizontal one."""

    horizontal: str
    vertical: str
    grid: np.ndarray
    images: tuple[ArcSet | IntervalSet, ...]


def succ_mapping(equations: Sequence[Equation], limits: Mapping[str, ArcSet], x: str,
                 samples: int = 720, precision: float = 1e-9,
                 at: Sequence[float] | None = None) -> SampledMap:
    """Succ of the cut variable ``x`` at ``samples`` points of the circle (or at ``at``)."""
    if x not in graph.shared_variables(equations):
        raise ValueError(f"{x} is not shared by two equations")
    split, copy = cycles.split_at(equations, x)
    wanted = graph.shared_variables(split) | {copy}
    grid = np.asarray(at, dtype=float) if at is not None else np.linspace(0.0, TAU, samples,
                                                                          endpoint=False)
    images = []
    for p in grid:
        domains = {**limits, x: limits[x] & ArcSet.point(float(p)), copy: limits[x]}
        narrowed = graph.propagate(split, domains, precision, only=wanted)
        images.append(narrowed[copy] if narrowed is not None else ArcSet.empty())
    return SampledMap(x, x, grid, tuple(images))


def equation_mapping(eq: Equation, limits: Mapping[str, ArcSet | IntervalSet], a: str, b: str,
                     samples: int = 360, span: tuple[float, float] | None = None) -> SampledMap:
    """M_ab of one equation at ``samples`` points of a's circle, or of ``span`` (lo, hi)
    when a is a slider (other joints' limits hold)."""
    if span is None:
        grid, point = np.linspace(0.0, TAU, samples, endpoint=False), ArcSet.point
    else:
        grid, point = np.linspace(span[0], span[1], samples), IntervalSet.point
    others = {q: lim for q, lim in limits.items() if q != a and q in eq.variables}
    images = tuple(project(eq, {**others, a: point(float(p))}, b) for p in grid)
    return SampledMap(a, b, grid, images)


def cycle_cut(equations: Sequence[Equation]) -> str | None:
    """The solver's cut variable of the first cycle, or None when there is no cycle."""
    cuts = cycles.cut_variables(equations)
    return cuts[0] if cuts else None
