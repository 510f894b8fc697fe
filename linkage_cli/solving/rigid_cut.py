"""Cycles that fixing the cut makes rigid: configurations, and boxes on intervals.

In the paper's triangulated loops (the spatial six-bar, cyclohexane), Figs. 8
and 9 and two spherical loops sharing two joints, the cut x fixed, the
equations can be taken in an order where each, once the vertices of
variables already fixed are pinned, is a rigid triangle or a two-gon
(``plan``).  Pinning vertex t between sides a and b leaves the side p and
turns its neighbours by u and w,

    cos p = ca cb - sa sb ct,   u = atan2(sb st, sa cb + ca sb ct),
    w = atan2(sa st, ca sb + sa cb ct)

(``equation._pin_between_sides``), and a triangle with sides (a, b, j) has
the exterior angle ``|v|`` between a and b opposite j with

    cos v = (ca cb - cj) / (sa sb)

in two configurations, ``+|v|`` at every vertex or ``-|v|`` at every vertex
(``equation.solve_triangle``); a two-gon ``Rx(v1) Rz(s1) Rx(v2) Rz(s2)``
closes only with ``s1 = s2`` and both angles pi.  A value of x gives at most
two configurations per equation, so the mechanism is a few curves over x.

- ``points``: every configuration at many values of x at once, in numpy
  (the half-angle form of the cosine law, exact at flat triangles:
  ``strata.half_angle_bound``, ``polygon.half_angle_bound`` on arrays; the
  pinning is ``equation._pin_between_sides`` on arrays).
- ``rows``: over a block of x the same formulas on intervals, each result
  widened by ROUNDING, give for each choice of configuration per equation a
  box holding every configuration with x in the block: a *row*.  A row
  whose triangle cannot close, or whose variable misses its domain, is
  dropped.  ``propagate_pieces``: the union of the rows over thin blocks,
  split further at the unions' ends, is an outer enclosure like the union
  of exact propagations over wider blocks (``cycles.union_over_blocks``),
  and tighter: a row follows its curve, where a block's propagation holds
  the box of every variable's range over the block.

Circular intervals are ``(lo, hi)`` arrays with ``lo <= hi``; a width of
2*pi or more is the whole circle.  Constants stay floats (a constant side's
cosine is computed once, not once per row).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..geometry.arcs import ATOL, TAU, ArcSet
from ..geometry.equation import SIDE_ATOL, Equation
from .intervals import CLOSING
from .strata import half_angle_bound


@dataclass(frozen=True)
class Step:
    """One equation of the order: ``inputs`` (its variables already fixed, pinned in
    this order), then the rigid triangle left."""

    equation: Equation
    inputs: tuple[str, ...]


def plan(equations: Sequence[Equation], cut: str) -> list[Step] | None:
    """The order in which the equations are rigid triangles once the variables fixed
    before them are pinned (the cut first), or None when there is none: an equation
    planar, with slides or a vertex of several variables, or one that pinning leaves
    with more or fewer than three vertices."""
    known = {cut}
    todo = list(equations)
    steps: list[Step] = []
    for eq in todo:
        if eq.planar or eq.has_slides or any(len(v.terms) != 1 for v in eq.vertices):
            return None
        if len(set(eq.variables)) != eq.n:
            return None
    while todo:
        for eq in todo:
            inputs = tuple(q for q in eq.variables if q in known)
            if inputs and eq.n - len(inputs) in (2, 3):
                steps.append(Step(eq, inputs))
                known.update(eq.variables)
                todo.remove(eq)
                break
        else:
            return None
    return steps


@dataclass(frozen=True)
class Points:
    """Configurations at values of the cut (``points``): per variable an array of
    values, one per configuration; ``origin[i]`` is the index of configuration i's cut
    value; ``degenerate`` marks the cut values where a pinning is degenerate (a side of
    0 or pi), whose configurations are not these (left to propagation)."""

    values: dict[str, np.ndarray]
    origin: np.ndarray
    degenerate: np.ndarray

    def at(self, i: int) -> list[dict[str, float]] | None:
        """The configurations at the i-th cut value (None where it is degenerate)."""
        if self.degenerate[i]:
            return None
        return [{q: float(v[r]) for q, v in self.values.items()}
                for r in np.flatnonzero(self.origin == i)]

    def each(self, q: str) -> list[np.ndarray | None]:
        """Per cut value, q's values in its configurations (None where it is
        degenerate): ``at`` of every cut value, for one variable."""
        order = np.argsort(self.origin, kind="stable")
        bounds = np.searchsorted(self.origin[order], np.arange(len(self.degenerate) + 1))
        column = self.values[q][order]
        return [None if bad else column[bounds[i]:bounds[i + 1]]
                for i, bad in enumerate(self.degenerate.tolist())]


def points(steps: Sequence[Step], cut: str, xs, domains: Mapping[str, ArcSet]) -> Points:
    """Every configuration with the cut at each value of ``xs`` and every variable in
    its domain, equation by equation, all values at once in numpy: each step's inputs
    pinned (``equation._pin_between_sides``' closed form), then the rigid triangle's
    two configurations (the half-angle form of ``equation.solve_triangle``, exact at
    flat ones) or the two-gon's (both angles pi, when its sides are equal within
    CLOSING)."""
    values = {cut: np.asarray(xs, dtype=float)}
    origin = np.arange(len(xs))
    degenerate = np.zeros(len(xs), dtype=bool)
    for step in steps:
        values, origin, bad = _points_through(step, values, origin, domains)
        degenerate[bad] = True
    keep = ~degenerate[origin] & _within(values[cut], domains[cut])
    return Points({q: v[keep] for q, v in values.items()}, origin[keep], degenerate)


def _points_through(step: Step, values: dict[str, np.ndarray], origin: np.ndarray,
                    domains: Mapping[str, ArcSet]):
    """``_through`` at points: the configurations after one step, and the cut values'
    indices where a pinning was degenerate."""
    rows = len(origin)
    found, margin, gap, bad = step_configurations(step, values, rows)
    keep = margin >= 0.0 if gap is None else np.abs(gap) <= CLOSING
    for name in found:
        keep &= _within(found[name], domains[name])
    kept = np.flatnonzero(keep)
    source = kept % max(rows, 1)  # the configuration each kept one was copied from
    out = {q: v[source] for q, v in values.items()}
    out.update({q: v[kept] for q, v in found.items()})
    return out, origin[source], origin[bad]


def step_configurations(step: Step, values: Mapping[str, np.ndarray], rows: int):
    """One step at each of ``rows`` configurations (``values``: the variables fixed so
    far), whether it closes or not: ``(found, margin, gap, bad)``.  ``found``: the step's
    new variables in the configurations the step makes of each row, the rows once per
    copy (a triangle's ``+|v|`` copy, then its ``-|v|`` one; a two-gon's one), so that
    configuration ``c * rows + r`` is row r's copy c.  ``margin`` (triangles, per
    configuration): the least of the half-angle products m, p of its three vertices, >= 0
    where it closes; its angles are computed from m cut at 0, so that where it does
    not close both copies are the flat triangle nearest (a fold's two branches meet).
    ``gap`` (two-gons, else None): s1 - s2, 0 where it closes (their margin is inf).
    ``bad``: the rows whose pinning is degenerate (a side of 0 or pi)."""
    vertices = [[v.terms[0][0], v.terms[0][1], np.full(rows, v.const)]
                for v in step.equation.vertices]
    sides = [np.full(rows, s) for s in step.equation.sides]
    bad = np.zeros(rows, dtype=bool)
    for q in step.inputs:
        k = next(i for i, v in enumerate(vertices) if v[0] == q)
        before, after = (k - 1) % len(vertices), (k + 1) % len(vertices)
        t = vertices[k][2] + vertices[k][1] * values[q]
        a, b = sides[before], sides[k]
        ca, sa, cb, sb, ct, st = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(t), np.sin(t)
        m10, m20 = sa * cb + ca * sb * ct, sb * st
        sin_p = np.hypot(m10, m20)
        sides[before] = np.arctan2(sin_p, ca * cb - sa * sb * ct)
        bad |= sin_p <= 1e-12
        vertices[before][2] = vertices[before][2] + np.arctan2(m20, m10)
        vertices[after][2] = vertices[after][2] + np.arctan2(sa * st, ca * sb + sa * cb * ct)
        del vertices[k], sides[k]
    bad |= np.any(np.stack(sides) >= np.pi - SIDE_ATOL, axis=0)
    gap = None
    if len(sides) == 3:
        angles, margin = [], np.full(rows, np.inf)
        for k in range(3):
            m, p = half_angle_bound(sides[k - 1], sides[k], sides[(k + 1) % 3])
            margin = np.minimum(margin, np.minimum(m, p))
            v = np.where(p > 0.0, 2.0 * np.arctan2(np.sqrt(np.maximum(m, 0.0)),
                                                 np.sqrt(np.maximum(p, 0.0))), np.pi)
            angles.append(np.concatenate([v, -v]))
        margin = np.concatenate([margin, margin])
    else:
        gap = sides[0] - sides[1]
        margin = np.full(rows, np.inf)
        angles = [np.full(rows, np.pi), np.full(rows, np.pi)]
    copies = 2 if len(sides) == 3 else 1  # both configurations of a triangle
    found = {name: np.remainder(sign * (angle - np.concatenate([const] * copies)), TAU)
             for (name, sign, const), angle in zip(vertices, angles)}
    return found, margin, gap, bad


def _within(v: np.ndarray, domain: ArcSet) -> np.ndarray:
    """Which angles lie in the domain (within ATOL, as ``ArcSet.contains``)."""
    if domain.is_full():
        return np.ones(len(v), dtype=bool)
    inside = np.zeros(len(v), dtype=bool)
    for lo, hi in domain.arcs:
        d = np.remainder(v - lo, TAU)
        inside |= (d <= hi - lo + ATOL) | (d >= TAU - ATOL)
    return inside


@dataclass
class BranchValues:
    """Every branch at values of the cut: per variable a (B, n) array, and the margin,
    the two-gon's gap (or None) and the degenerate pinnings, each (B, n)."""

    values: dict[str, np.ndarray]
    margin: np.ndarray
    gap: np.ndarray | None
    bad: np.ndarray


def branch_values(steps: Sequence[Step], cut: str, xs) -> BranchValues:
    """Every branch's configuration at each value of ``xs``, closing or not."""
    xs = np.asarray(xs, dtype=float)
    n = len(xs)
    values = {cut: xs}
    margin, bad, gap = np.full(n, np.inf), np.zeros(n, dtype=bool), None
    rows, count = n, 1  # count: the branches so far
    for step in steps:
        found, m, g, b = step_configurations(step, values, rows)
        copies = 1 if g is not None else 2  # a two-gon's one configuration, a triangle's two
        values = {q: np.tile(v, copies) for q, v in values.items()}
        values.update(found)
        margin = np.minimum(np.tile(margin, copies), m)
        bad = np.tile(bad, copies) | np.tile(b, copies)
        if g is not None:  # a two-gon: one copy of the rows
            gap = g
        elif gap is not None:
            gap = np.tile(gap, copies)
        rows *= copies
        count *= copies
    shape = (count, n)
    return BranchValues({q: v.reshape(shape) for q, v in values.items()}, margin.reshape(shape),
                 gap.reshape(shape) if gap is not None else None, bad.reshape(shape))
