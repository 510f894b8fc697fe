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
  ``strata.half_angle_bound``, ``equation._half_angle_bound`` on arrays; the
  pinning is ``equation._pin_between_sides`` on arrays).
- ``rows``: over a block of x the same formulas on intervals, each result
  widened by ROUNDING, give for each choice of configuration per equation a
  box holding every configuration with x in the block: a *row*.  A row
  whose triangle cannot close, or whose variable misses its domain, is
  dropped.  ``propagate_pieces``: the union of the rows over thin blocks,
  split further at the unions' ends, is an outer enclosure like the union
  of exact propagations over wider blocks (``graph.union_over_blocks``),
  and tighter: a row follows its curve, where a block's propagation holds
  the box of every variable's range over the block.

Circular intervals are ``(lo, hi)`` arrays with ``lo <= hi``; a width of
2*pi or more is the whole circle.  Constants stay floats (a constant side's
cosine is computed once, not once per row).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..geometry.arcs import ATOL, TAU, ArcSet
from ..geometry.equation import SIDE_ATOL, Equation
from .strata import half_angle_bound

#: every interval result is widened by this much (times 1 + its magnitude): far
#: above the rounding of one operation on numbers of order 1, far below ATOL
ROUNDING = 1e-13
#: a cosine this far beyond +-1 still counts as closing (the closure tests' slack)
CLOSING = 1e-12

Pair = tuple[np.ndarray, np.ndarray]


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


def _widen(lo, hi, size: float | None = None) -> Pair:
    """The interval widened by ROUNDING times 1 + its ends' size, or times 1 + ``size``
    where the result is known to be no larger (two operations instead of eight)."""
    if size is not None:
        return lo - ROUNDING * (1.0 + size), hi + ROUNDING * (1.0 + size)
    return lo - ROUNDING * (1.0 + abs(lo)), hi + ROUNDING * (1.0 + abs(hi))


def _add(a: Pair, b: Pair, size: float | None = None) -> Pair:
    """``a + b``; ``size``: a bound on the sum's size, if known (``_widen``)."""
    return _widen(a[0] + b[0], a[1] + b[1], size)


def _sub(a: Pair, b: Pair, size: float | None = None) -> Pair:
    """``a - b``; ``size``: a bound on the difference's size, if known (``_widen``)."""
    return _widen(a[0] - b[1], a[1] - b[0], size)


def _mul(a: Pair, b: Pair) -> Pair:
    """``a * b`` of sines, cosines and their products (each at most 1 in size)."""
    if isinstance(a[0], float):
        return _scaled(a, b)
    if isinstance(b[0], float):
        return _scaled(b, a)
    return _widen(*_hull(a[0] * b[0], a[0] * b[1], a[1] * b[0], a[1] * b[1]), 1.0)


def _scaled(c: tuple[float, float], b: Pair) -> Pair:
    """``c * b`` for an interval of floats c (a constant's cosine or sine, known to
    rounding): ``m * b`` for its middle m, widened by its half-width h (as ``|b| <= 1``,
    taking m for any value of c errs by at most h) and by the product's rounding."""
    m, h = 0.5 * (c[0] + c[1]), 0.5 * (c[1] - c[0])
    lo, hi = (m * b[0], m * b[1]) if m >= 0.0 else (m * b[1], m * b[0])
    return lo - (h + 2 * ROUNDING), hi + (h + 2 * ROUNDING)


def _hull(*values) -> Pair:
    """The least and the greatest of the values, element by element (floats stay floats:
    a constant side's terms are computed once, not once per row)."""
    if all(isinstance(v, float) for v in values):
        return min(values), max(values)
    return (np.minimum(np.minimum(values[0], values[1]), np.minimum(values[2], values[3])),
            np.maximum(np.maximum(values[0], values[1]), np.maximum(values[2], values[3])))


def _cos_sin(a: Pair) -> tuple[Pair, Pair]:
    """The exact images of the circular interval under cos and under sin (widened by
    2*ROUNDING: they lie in [-1, 1]).  Each is its ends' hull, or reaches +-1 where the
    interval holds a multiple k*pi/2 at which it peaks (k = 0, 1, 2, 3 mod 4 for cos's
    1, sin's 1, cos's -1, sin's -1): those in [lo, hi] run from ceil(lo / (pi/2)) to
    floor(hi / (pi/2)).  A constant gives floats."""
    lo, hi = a
    if isinstance(lo, float) and lo == hi:
        c, s = math.cos(lo), math.sin(lo)
        return (c - 2 * ROUNDING, c + 2 * ROUNDING), (s - 2 * ROUNDING, s + 2 * ROUNDING)
    first = np.ceil(lo / QUARTER)
    span = np.floor(hi / QUARTER) - first

    def peaks(k: float) -> np.ndarray:
        return np.remainder(k - first, 4.0) <= span

    pairs = []
    for f, top, bottom in ((np.cos, 0.0, 2.0), (np.sin, 1.0, 3.0)):
        at_lo, at_hi = f(lo), f(hi)
        pairs.append((np.where(peaks(bottom), -1.0, np.minimum(at_lo, at_hi)) - 2 * ROUNDING,
                      np.where(peaks(top), 1.0, np.maximum(at_lo, at_hi)) + 2 * ROUNDING))
    return pairs[0], pairs[1]


#: a quarter turn
QUARTER = 0.5 * np.pi


def _acos(c: Pair) -> tuple[Pair, np.ndarray]:
    """``acos`` of the cosines in [-1, 1] (an interval of [0, pi], widened by 5*ROUNDING:
    ``_widen`` of such angles), and which rows have any (within CLOSING)."""
    lo, hi = c
    closes = (lo <= 1.0 + CLOSING) & (hi >= -1.0 - CLOSING)
    return (np.arccos(np.clip(hi, -1.0, 1.0)) - 5 * ROUNDING,
            np.arccos(np.clip(lo, -1.0, 1.0)) + 5 * ROUNDING), closes


def _div_positive(n: Pair, d: Pair) -> Pair:
    """``n / d`` for denominators d >= 0; unbounded where d may be 0."""
    safe = d[0] > ROUNDING
    dlo = np.where(safe, d[0], 1.0)
    lo, hi = _widen(*_hull(n[0] / dlo, n[0] / d[1], n[1] / dlo, n[1] / d[1]))
    return np.where(safe, lo, -np.inf), np.where(safe, hi, np.inf)


def _atan2(y: Pair, x: Pair) -> Pair:
    """The angles of the points of the box ``x * y`` (the whole circle when it holds the
    origin): spanned by its corners, which lie within half a turn of each other (within
    2*pi of 0, widened by 8*ROUNDING: ``_widen`` of such angles)."""
    first = np.arctan2(y[0], x[0])
    offsets = [np.remainder(np.arctan2(yy, xx) - first + np.pi, TAU) - np.pi
               for yy, xx in ((y[0], x[1]), (y[1], x[0]), (y[1], x[1]))]
    low, high = _hull(0.0, *offsets)
    lo, hi = first + low - 8 * ROUNDING, first + high + 8 * ROUNDING
    origin = (x[0] <= ROUNDING) & (x[1] >= -ROUNDING) & (y[0] <= ROUNDING) & (y[1] >= -ROUNDING)
    return np.where(origin, 0.0, lo), np.where(origin, TAU, hi)


@dataclass(frozen=True)
class _Side:
    """A side as the rows know it: the intervals of its cosine and sine, and of the
    angle itself where it is a constant (a pinned side's is ``acos`` of its cosine, asked
    for by two-gons only: the cosine law and pinning need cos and sin only)."""

    cos: Pair
    sin: Pair
    angle: Pair | None = None

    @staticmethod
    def of_angles(a: Pair) -> _Side:
        cos, sin = _cos_sin(a)
        return _Side(cos, sin, a)

    @staticmethod
    def of_cosine(c: Pair) -> _Side:
        """The side p in [0, pi] with cos p in c: cos p is c cut to [-1, 1], and
        ``sin p = sqrt((1 - m)(1 + m))`` (exact near +-1, where ``1 - m*m`` cancels) is
        least at the m of c farthest from 0 and greatest at the nearest (1 where c holds
        0); widened by 2*ROUNDING, as sines are."""
        lo, hi = np.clip(c[0], -1.0, 1.0), np.clip(c[1], -1.0, 1.0)
        far = np.maximum(-lo, hi)
        near = np.maximum(np.maximum(lo, -hi), 0.0)
        return _Side((lo, hi), (np.sqrt((1.0 - far) * (1.0 + far)) - 2 * ROUNDING,
                                np.sqrt((1.0 - near) * (1.0 + near)) + 2 * ROUNDING))

    def angles(self) -> Pair:
        return self.angle if self.angle is not None else _acos(self.cos)[0]


def _pin(a: _Side, b: _Side, t: Pair) -> tuple[_Side, Pair, Pair]:
    """``(p, u, w)`` of pinning a vertex at angles t between sides a and b (the module
    docstring's formulas, on intervals)."""
    ca, sa, cb, sb = a.cos, a.sin, b.cos, b.sin
    ct, st = _cos_sin(t)
    p = _Side.of_cosine(_sub(_mul(ca, cb), _mul(_mul(sa, sb), ct), 2.0))
    u = _atan2(_mul(sb, st), _add(_mul(sa, cb), _mul(_mul(ca, sb), ct), 2.0))
    w = _atan2(_mul(sa, st), _add(_mul(ca, sb), _mul(_mul(sa, cb), ct), 2.0))
    return p, u, w


def _exterior(ca: Pair, sa: Pair, cb: Pair, sb: Pair, cj: Pair) -> tuple[Pair, np.ndarray]:
    """``|v|`` of a triangle between sides a and b opposite j (the cosine law on
    intervals, from the sides' cosines and sines), and which rows close."""
    return _acos(_div_positive(_sub(_mul(ca, cb), cj, 2.0), _mul(sa, sb)))


def _clip(q: Pair, domain: ArcSet) -> tuple[Pair, np.ndarray]:
    """The circular hull of each row's interval cut by the domain, and which rows meet
    it (within ATOL).  Rows of the whole circle stay whole."""
    lo, hi = q
    if domain.is_full():
        return q, np.ones(len(lo), dtype=bool)
    width = hi - lo
    start = np.full(len(lo), np.inf)
    stop = np.full(len(lo), -np.inf)
    for a, b in domain.arcs:
        offset = np.remainder(a - lo, TAU)
        for shift in (offset, offset - TAU):  # the arc, and once round
            first = np.maximum(shift, 0.0)
            last = np.minimum(shift + (b - a), width)
            meets = first <= last + ATOL  # touching within ATOL: the span between
            start = np.where(meets, np.minimum(start, np.minimum(first, last).clip(0.0)), start)
            stop = np.where(meets, np.maximum(stop, np.maximum(first, last).clip(None, width)), stop)
    whole = width >= TAU
    meets = whole | (start <= stop)
    return (np.where(whole, lo, lo + start), np.where(whole, hi, lo + stop)), meets


def _through(step: Step, values: dict[str, Pair], origin: np.ndarray,
             domains: Mapping[str, ArcSet]) -> tuple[dict[str, Pair], np.ndarray]:
    """The rows after one step: each row's inputs pinned, then its triangle in both
    configurations (twice the rows), those that close and meet the domains kept."""
    rows = len(origin)
    if not rows:
        return values, origin
    # constants stay floats until a pinning mixes them with the rows' arrays
    vertices = [[v.terms[0][0], v.terms[0][1], (v.const, v.const)] for v in step.equation.vertices]
    sides = [_Side.of_angles((s, s)) for s in step.equation.sides]
    for q in step.inputs:
        k = next(i for i, v in enumerate(vertices) if v[0] == q)
        _, sign, const = vertices[k]
        value = values[q] if sign > 0 else (-values[q][1], -values[q][0])
        before, after = (k - 1) % len(vertices), (k + 1) % len(vertices)
        p, u, w = _pin(sides[before], sides[k], _add(const, value))
        vertices[before][2] = _add(vertices[before][2], u)
        vertices[after][2] = _add(vertices[after][2], w)
        sides[before] = p
        del vertices[k], sides[k]
    angles, closes = (_triangle(sides, rows) if len(sides) == 3 else
                      _two_gon([tuple(_each_row(v, rows) for v in s.angles()) for s in sides]))
    copies = len(angles[0][0]) // rows
    keep = closes
    found = {}
    for (name, sign, const), angle in zip(vertices, angles):
        q = _sub(angle, tuple(c if isinstance(c, float) else np.concatenate([c] * copies)
                              for c in const))
        if sign < 0:
            q = (-q[1], -q[0])
        found[name], meets = _clip(q, domains[name])
        keep &= meets
    kept = np.flatnonzero(keep)
    source = kept % rows  # the row each kept one was copied from
    out = {q: (lo[source], hi[source]) for q, (lo, hi) in values.items()}
    out.update({q: (lo[kept], hi[kept]) for q, (lo, hi) in found.items()})
    return out, origin[source]


def _each_row(value, rows: int) -> np.ndarray:
    """A float or an array of the rows' values, as an array of the rows' values."""
    return np.broadcast_to(np.asarray(value, dtype=float), (rows,))


def _triangle(sides: list[_Side], rows: int) -> tuple[list[Pair], np.ndarray]:
    """The exterior angles of a rigid triangle in its two configurations (the rows
    twice: ``+|v|`` at every vertex, then ``-|v|``), and which rows close."""
    closes = np.ones(rows, dtype=bool)
    angles = []
    for k in range(3):
        a, b, j = sides[k - 1], sides[k], sides[(k + 1) % 3]
        (lo, hi), ok = _exterior(a.cos, a.sin, b.cos, b.sin, j.cos)
        lo, hi = _each_row(lo, rows), _each_row(hi, rows)
        angles.append((np.concatenate([lo, -hi]), np.concatenate([hi, -lo])))
        closes &= ok
    return angles, np.concatenate([closes, closes])


def _two_gon(sides: list[Pair]) -> tuple[list[Pair], np.ndarray]:
    """``Rx(v1) Rz(s1) Rx(v2) Rz(s2) = I`` closes only with ``s1 = s2`` and
    ``v1 = v2 = pi`` (it must fix the x axis: ``cos s1 cos s2 - sin s1 sin s2 cos v2 = 1``),
    unless a side is 0 or pi, where the angles are free (the whole circle)."""
    (alo, ahi), (blo, bhi) = sides
    closes = (alo <= bhi + CLOSING) & (blo <= ahi + CLOSING)
    free = (np.minimum(alo, blo) <= ROUNDING) | (np.maximum(ahi, bhi) >= np.pi - ROUNDING)
    lo, hi = np.where(free, 0.0, np.pi), np.where(free, TAU, np.pi)
    return [_widen(lo, hi), _widen(lo, hi)], closes


def rows(steps: Sequence[Step], cut: str, blocks: Pair, domains: Mapping[str, ArcSet],
         thin: float = 0.0) -> tuple[dict[str, Pair], np.ndarray]:
    """Every row over the blocks of the cut (``(lo, hi)`` arrays): per variable its
    intervals, and the index of each row's block.  A block narrower than ``thin`` is
    evaluated widened by it on both sides, as ``graph._narrow`` widens domains thinner
    than ``graph.TINY``: at isolated solutions the closed forms are known only to about
    sqrt(eps), and a row over a thinner block is more precise than the model (Fig. 8's
    isolated fixed points were lost in blocks of 1e-12).  A row's cut is still its
    block: the blocks cover the cut."""
    lo, hi = blocks
    pad = np.where(hi - lo < thin, thin, 0.0)
    values = {cut: (lo - pad, hi + pad)}
    origin = np.arange(len(lo))
    for step in steps:
        values, origin = _through(step, values, origin, domains)
    values[cut] = (lo[origin], hi[origin])
    return values, origin


def distinct(indices: np.ndarray) -> np.ndarray:
    """The distinct non-negative integers, ascending (``np.unique`` would import
    ``numpy.ma``: 17 ms in a fresh process)."""
    return np.flatnonzero(np.bincount(indices))


def union_arcs(lo: np.ndarray, hi: np.ndarray) -> ArcSet:
    """The union of circular intervals as an arc set (merged in numpy first)."""
    if not len(lo):
        return ArcSet.empty()
    return ArcSet(_unions_by_piece(lo, hi, np.zeros(len(lo), dtype=int))[0])


#: rounds in which the blocks of the rows at an end of a union are split (``_split_at_ends``)
SPLIT_ROUNDS = 3
#: parts such a block is split into
SPLIT = 8


def _blocks(lo: np.ndarray, hi: np.ndarray, parts: int) -> Pair:
    """Each block [lo, hi] cut into ``parts`` equal blocks, in order."""
    fractions = np.linspace(0.0, 1.0, parts + 1)
    width = (hi - lo)[:, None]
    return ((lo[:, None] + width * fractions[:-1]).ravel(),
            (lo[:, None] + width * fractions[1:]).ravel())


def _at_ends(values: dict[str, Pair], cut: str, limits: Mapping[str, ArcSet],
             before: list[ArcSet] | None) -> tuple[np.ndarray, list[ArcSet]]:
    """Indices of the rows to split: per end of each variable's union (but the cut's, and
    ends of its limit, where thinner blocks cannot help), the ENDS_SPLIT widest rows in
    that variable that reach it (many rows can share an end that a domain's end sets
    elsewhere in the chain: splitting them all would multiply them for nothing); and
    the unions.  ``before``: the unions of the round before, whose arcs the rows now
    narrow (``_narrowed``), or None to merge the rows afresh."""
    names = [q for q in values if q != cut]
    unions = (_unions_of_each(values, names) if before is None else
              [_narrowed(values[q], union) for q, union in zip(names, before)])
    chosen: list[np.ndarray] = []
    for q, union in zip(names, unions):
        if union.is_full() or union.is_empty():
            continue
        lo, hi = values[q]
        limit = limits[q]
        for v, ends in ((lo, [a for a, _ in union]), (hi, [b for _, b in union])):
            placed = np.remainder(v, TAU)  # once per side: the ends' tests are differences
            for e in ends:
                if not limit.is_full() and any(abs(math.remainder(e - f, TAU)) <= ATOL
                                               for f in limit.endpoints()):
                    continue
                apart = np.abs(placed - e % TAU)  # within ATOL on the circle: either way
                at = np.flatnonzero((apart <= ATOL) | (apart >= TAU - ATOL))
                chosen.append(at[np.argsort(lo[at] - hi[at])][:ENDS_SPLIT])
    return np.concatenate(chosen) if chosen else np.array([], dtype=int), unions


def _narrowed(rows_of_q: Pair, union: ArcSet) -> ArcSet:
    """Each arc of a union of rows narrowed to the hull of the rows now inside it, once
    some rows were replaced by those of parts of their blocks (which lie inside theirs):
    the new union's ends, but for a gap that would open inside an arc (not looked for:
    this only chooses rows to split)."""
    if union.is_full() or union.is_empty():
        return union
    lo, hi = rows_of_q
    arcs = []
    for a, b in union:
        placed = a + np.remainder(lo - a + ATOL, TAU) - ATOL
        inside = placed <= b + ATOL
        if inside.any():
            arcs.append((float(placed[inside].min()), float((placed + (hi - lo))[inside].max())))
    return ArcSet(arcs)


def _unions_of_each(values: dict[str, Pair], names: Sequence[str]) -> list[ArcSet]:
    """``union_arcs`` of each named variable's rows, all in one ``_unions_by_piece``."""
    if not names or not len(values[names[0]][0]):
        return [ArcSet.empty() for _ in names]
    rows = len(values[names[0]][0])
    merged = _unions_by_piece(np.concatenate([values[q][0] for q in names]),
                              np.concatenate([values[q][1] for q in names]),
                              np.repeat(np.arange(len(names)), rows))
    return [ArcSet(merged[k]) for k in range(len(names))]


#: rows split per end of a union in a round (``_at_ends``)
ENDS_SPLIT = 2


def _split_at_ends(steps: Sequence[Step], cut: str, lo: np.ndarray, hi: np.ndarray,
                   limits: Mapping[str, ArcSet], thin: float) -> tuple[dict[str, Pair], np.ndarray]:
    """The rows over the blocks [lo, hi] and the index of each row's block, where the
    blocks of the rows that reach an end of a variable's union are replaced, SPLIT_ROUNDS
    times, by the rows of their SPLIT parts (branch and bound on the ends: a row
    overestimates by about its block's width, much more at a fold, where an angle goes
    as the square root of the cosine, and a row that a limit cuts keeps its other
    variables' whole intervals).  ``thin``: see ``rows``."""
    leaf_lo, leaf_hi, leaf_block = lo, hi, np.arange(len(lo))
    values, origin = rows(steps, cut, (lo, hi), limits, thin)
    unions = None
    for _ in range(SPLIT_ROUNDS):
        if not len(origin):
            break
        at, unions = _at_ends(values, cut, limits, unions)
        split = distinct(origin[at])
        if not len(split):
            break
        stay = ~np.isin(origin, split)
        sub_lo, sub_hi = _blocks(leaf_lo[split], leaf_hi[split], SPLIT)
        first = len(leaf_lo)
        leaf_lo, leaf_hi = np.concatenate([leaf_lo, sub_lo]), np.concatenate([leaf_hi, sub_hi])
        leaf_block = np.concatenate([leaf_block, np.repeat(leaf_block[split], SPLIT)])
        more, more_origin = rows(steps, cut, (sub_lo, sub_hi), limits, thin)
        values = {q: (np.concatenate([v[0][stay], more[q][0]]),
                      np.concatenate([v[1][stay], more[q][1]])) for q, v in values.items()}
        origin = np.concatenate([origin[stay], more_origin + first])
    return values, leaf_block[origin]


def propagate_pieces(steps: Sequence[Step], cut: str, domains: Mapping[str, ArcSet],
                     pieces: Sequence[ArcSet], blocks_per_piece: int,
                     limits: Mapping[str, ArcSet], thin: float) -> PieceRows:
    """The rows of each piece of the cut (one arc each) over ``blocks_per_piece`` blocks
    (split further where they reach an end, ``_split_at_ends``), each variable's
    intervals cut by ``limits``: per piece, the union of its rows (``PieceRows.at``),
    what ``graph._propagate_blocks`` gives, from thinner blocks (but not thinner than
    ``thin``, see ``rows``); and every variable's union over all pieces at once
    (``PieceRows.union``)."""
    ends = np.array([piece.arcs[0] for piece in pieces])
    lo, hi = _blocks(ends[:, 0], ends[:, 1], blocks_per_piece)
    values, origin = _split_at_ends(steps, cut, lo, hi, limits, thin)
    return PieceRows(cut, list(pieces), domains, values, origin // blocks_per_piece)


class PieceRows:
    """The rows of ``propagate_pieces`` and the piece of each.  ``union`` merges each
    variable's rows over all pieces in one sort; a piece's domains (``at``) are merged
    only when asked for (``graph.excluded`` revisits a few)."""

    def __init__(self, cut: str, pieces: list[ArcSet], domains: Mapping[str, ArcSet],
                 values: dict[str, Pair], piece_of: np.ndarray):
        self.cut, self.pieces, self.domains = cut, pieces, domains
        self.names = [q for q in values if q != cut]
        self.values, self.piece_of = values, piece_of
        self.held = np.bincount(piece_of, minlength=len(pieces)) > 0
        self._at: dict[int, _PieceDomains] = {}

    def union(self) -> dict[str, ArcSet]:
        """Each variable's union over the pieces that hold rows (the cut's: those pieces
        cut by its domain, as the scan decided it), the others' domains as given."""
        merged = _unions_of_each(self.values, self.names)
        held = [piece for piece, kept in zip(self.pieces, self.held.tolist()) if kept]
        cut_arcs = [arc for piece in held for arc in piece.arcs]
        return {**self.domains, **dict(zip(self.names, merged)),
                self.cut: ArcSet(cut_arcs) & self.domains[self.cut]}

    def at(self, k: int) -> Mapping[str, ArcSet] | None:
        """Piece k's domains (each variable's rows in it merged when first read), or None
        where no row is left."""
        if not self.held[k]:
            return None
        return self._at.setdefault(k, _PieceDomains(self, k))


class _PieceDomains(Mapping):
    """One piece's domains from ``PieceRows``: the cut's is the piece cut by its domain,
    a variable's with rows is their union (``union_arcs``), the others' as given."""

    def __init__(self, rows: PieceRows, k: int):
        self._rows, self._k = rows, k
        self._found: dict[str, ArcSet] = {}

    def __getitem__(self, q: str) -> ArcSet:
        rows = self._rows
        if q not in self._found:
            if q == rows.cut:
                self._found[q] = rows.pieces[self._k] & rows.domains[q]
            elif q in rows.values:
                mine = rows.piece_of == self._k
                lo, hi = rows.values[q]
                self._found[q] = union_arcs(lo[mine], hi[mine])
            else:
                self._found[q] = rows.domains[q]
        return self._found[q]

    def __iter__(self):
        return iter(self._rows.domains)

    def __len__(self) -> int:
        return len(self._rows.domains)


def _unions_by_piece(lo: np.ndarray, hi: np.ndarray, piece: np.ndarray
                     ) -> dict[int, list[tuple[float, float]]]:
    """``union_arcs`` of the rows of each piece, all pieces in one pass: rows sorted by
    piece, then by start (one key: each piece's starts raised by GROUP times its index;
    starts below 2*pi), and a running maximum of the ends that cannot carry from one
    piece into the next (the ends raised alike: below 4*pi).  The rounding of the
    shift and back, two spacings of the largest shifted end, is given back outwards
    with 1e-13 more; an arc starts at the least start of its rows (rounding may swap
    two rows whose starts differ by less than a spacing)."""
    if not len(lo):
        return {}
    start = np.remainder(lo, TAU)
    stop = start + np.minimum(hi - lo, TAU)
    shift = GROUP * piece
    order = np.argsort(start + shift)
    piece, start, stop, shift = piece[order], start[order], stop[order], shift[order]
    slack = 1e-13 + 2.0 * float(np.spacing(GROUP * (float(piece.max()) + 1.0)))
    reach = np.maximum(np.maximum.accumulate(stop + shift) - shift + slack, stop)
    new = np.ones(len(start), dtype=bool)
    new[1:] = (piece[1:] != piece[:-1]) | (start[1:] > reach[:-1] + ATOL)
    firsts = np.flatnonzero(new)
    lasts = np.concatenate([firsts[1:] - 1, [len(start) - 1]])
    lows = np.minimum.reduceat(start, firsts)
    out: dict[int, list[tuple[float, float]]] = {}
    for k, a, b in zip(piece[firsts].tolist(), lows.tolist(),
                       np.minimum(reach[lasts], lows + TAU).tolist()):
        out.setdefault(k, []).append((a, b))
    return out


#: the shift between pieces in ``_unions_by_piece`` (above the 4*pi an end can reach)
GROUP = 16.0
