"""Cycles that fixing the cut makes rigid: enclosures from closed forms on intervals.

In the paper's triangulated loops (the spatial six-bar, cyclohexane) the cut
x fixed, the equations can be taken in an order where each, once the
vertices of variables already fixed are pinned, is a rigid triangle (§3):
pinning vertex t between sides a and b leaves the side p and turns its
neighbours by u and w,

    cos p = ca cb - sa sb ct,   u = atan2(sb st, sa cb + ca sb ct),
    w = atan2(sa st, ca sb + sa cb ct)

(``equation._pin_between_sides``), and a triangle with sides (a, b, j) has
the exterior angle ``|v|`` between a and b opposite j with

    cos v = (ca cb - cj) / (sa sb)

in two configurations, ``+|v|`` at every vertex or ``-|v|`` at every vertex
(``equation.solve_triangle``).  A value of x gives at most two configurations
per equation, so the mechanism is a few curves over x.

Over a block of x the same formulas evaluated on intervals (``_Interval``
arithmetic, each result widened by ROUNDING) give, for each choice of
configuration per equation, a box holding every configuration with x in the
block: a *row*.  A row whose triangle cannot close, or whose variable misses
its domain, is dropped.  The union of the rows over thin blocks is an outer
enclosure like the union of exact propagations over wider blocks
(``graph._union_over_blocks``), and tighter: a row follows its curve, where a
block's propagation holds the box of every variable's range over the block.

Circular intervals are ``(lo, hi)`` arrays with ``lo <= hi``; a width of
2*pi or more is the whole circle.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from .arcs import ATOL, TAU, ArcSet
from .equation import Equation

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


def _widen(lo: np.ndarray, hi: np.ndarray) -> Pair:
    return lo - ROUNDING * (1.0 + np.abs(lo)), hi + ROUNDING * (1.0 + np.abs(hi))


def _add(a: Pair, b: Pair) -> Pair:
    return _widen(a[0] + b[0], a[1] + b[1])


def _sub(a: Pair, b: Pair) -> Pair:
    return _widen(a[0] - b[1], a[1] - b[0])


def _mul(a: Pair, b: Pair) -> Pair:
    products = np.stack([a[0] * b[0], a[0] * b[1], a[1] * b[0], a[1] * b[1]])
    return _widen(products.min(axis=0), products.max(axis=0))


def _cos(a: Pair) -> Pair:
    """The exact image of the circular interval under cos (widened)."""
    lo, hi = a
    ends = np.stack([np.cos(lo), np.cos(hi)])
    has_max = np.floor(hi / TAU) >= np.ceil(lo / TAU)  # some 2*pi*k inside
    has_min = np.floor((hi - np.pi) / TAU) >= np.ceil((lo - np.pi) / TAU)
    top = np.where(has_max, 1.0, ends.max(axis=0))
    bottom = np.where(has_min, -1.0, ends.min(axis=0))
    return _widen(bottom, top)


def _sin(a: Pair) -> Pair:
    return _cos((a[0] - np.pi / 2, a[1] - np.pi / 2))


def _acos(c: Pair) -> tuple[Pair, np.ndarray]:
    """``acos`` of the cosines in [-1, 1] (an interval of [0, pi]), and which rows have
    any (within CLOSING)."""
    lo, hi = c
    closes = (lo <= 1.0 + CLOSING) & (hi >= -1.0 - CLOSING)
    return _widen(np.arccos(np.clip(hi, -1.0, 1.0)), np.arccos(np.clip(lo, -1.0, 1.0))), closes


def _div_positive(n: Pair, d: Pair) -> Pair:
    """``n / d`` for denominators d >= 0; unbounded where d may be 0."""
    safe = d[0] > ROUNDING
    dlo = np.where(safe, d[0], 1.0)
    quotients = np.stack([n[0] / dlo, n[0] / d[1], n[1] / dlo, n[1] / d[1]])
    lo, hi = _widen(quotients.min(axis=0), quotients.max(axis=0))
    return np.where(safe, lo, -np.inf), np.where(safe, hi, np.inf)


def _atan2(y: Pair, x: Pair) -> Pair:
    """The angles of the points of the box ``x * y`` (the whole circle when it holds the
    origin): spanned by its corners, which lie within half a turn of each other."""
    corners = np.stack([np.arctan2(y[0], x[0]), np.arctan2(y[0], x[1]),
                        np.arctan2(y[1], x[0]), np.arctan2(y[1], x[1])])
    offsets = np.remainder(corners - corners[0] + np.pi, TAU) - np.pi
    lo, hi = _widen(corners[0] + offsets.min(axis=0), corners[0] + offsets.max(axis=0))
    origin = (x[0] <= ROUNDING) & (x[1] >= -ROUNDING) & (y[0] <= ROUNDING) & (y[1] >= -ROUNDING)
    return np.where(origin, 0.0, lo), np.where(origin, TAU, hi)


def _pin(a: Pair, b: Pair, t: Pair) -> tuple[Pair, Pair, Pair]:
    """``(p, u, w)`` of pinning a vertex at angles t between sides a and b (the module
    docstring's formulas, on intervals)."""
    ca, sa, cb, sb, ct, st = _cos(a), _sin(a), _cos(b), _sin(b), _cos(t), _sin(t)
    p, _ = _acos(_sub(_mul(ca, cb), _mul(_mul(sa, sb), ct)))
    u = _atan2(_mul(sb, st), _add(_mul(sa, cb), _mul(_mul(ca, sb), ct)))
    w = _atan2(_mul(sa, st), _add(_mul(ca, sb), _mul(_mul(sa, cb), ct)))
    return p, u, w


def _exterior(a: Pair, b: Pair, j: Pair) -> tuple[Pair, np.ndarray]:
    """``|v|`` of a triangle between sides a and b opposite j (the cosine law on
    intervals), and which rows close."""
    ca, sa, cb, sb = _cos(a), _sin(a), _cos(b), _sin(b)
    return _acos(_div_positive(_sub(_mul(ca, cb), _cos(j)), _mul(sa, sb)))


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
    vertices = [[v.terms[0][0], v.terms[0][1], (np.full(rows, v.const), np.full(rows, v.const))]
                for v in step.equation.vertices]
    sides = [(np.full(rows, s), np.full(rows, s)) for s in step.equation.sides]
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
    angles, closes = _triangle(sides) if len(sides) == 3 else _two_gon(sides)
    copies = len(angles[0][0]) // rows
    out = {q: (np.tile(lo, copies), np.tile(hi, copies)) for q, (lo, hi) in values.items()}
    keep = closes
    for (name, sign, const), angle in zip(vertices, angles):
        q = _sub(angle, (np.tile(const[0], copies), np.tile(const[1], copies)))
        if sign < 0:
            q = (-q[1], -q[0])
        out[name], meets = _clip(q, domains[name])
        keep &= meets
    return {q: (lo[keep], hi[keep]) for q, (lo, hi) in out.items()}, np.tile(origin, copies)[keep]


def _triangle(sides: list[Pair]) -> tuple[list[Pair], np.ndarray]:
    """The exterior angles of a rigid triangle in its two configurations (the rows
    twice: ``+|v|`` at every vertex, then ``-|v|``), and which rows close."""
    closes = np.ones(len(sides[0][0]), dtype=bool)
    angles = []
    for k in range(3):
        (lo, hi), ok = _exterior(sides[k - 1], sides[k], sides[(k + 1) % 3])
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


def rows(steps: Sequence[Step], cut: str, blocks: Pair,
         domains: Mapping[str, ArcSet]) -> tuple[dict[str, Pair], np.ndarray]:
    """Every row over the blocks of the cut (``(lo, hi)`` arrays): per variable its
    intervals, and the index of each row's block."""
    values = {cut: blocks}
    origin = np.arange(len(blocks[0]))
    for step in steps:
        values, origin = _through(step, values, origin, domains)
    return values, origin


def union_arcs(lo: np.ndarray, hi: np.ndarray) -> ArcSet:
    """The union of circular intervals as an arc set (merged in numpy first)."""
    if not len(lo):
        return ArcSet.empty()
    if np.any(hi - lo >= TAU):
        return ArcSet.full()
    start = np.remainder(lo, TAU)
    stop = start + (hi - lo)
    order = np.argsort(start)
    start, stop = start[order], np.maximum.accumulate(stop[order])
    breaks = np.flatnonzero(start[1:] > stop[:-1] + ATOL) + 1
    firsts = np.concatenate([[0], breaks])
    lasts = np.concatenate([breaks - 1, [len(start) - 1]])
    return ArcSet(zip(start[firsts].tolist(), stop[lasts].tolist()))


def propagate_pieces(steps: Sequence[Step], cut: str, domains: Mapping[str, ArcSet],
                     pieces: Sequence[ArcSet], blocks_per_piece: int,
                     limits: Mapping[str, ArcSet]) -> list[dict[str, ArcSet] | None]:
    """Per piece of the cut (one arc each), the union of its rows over
    ``blocks_per_piece`` blocks, each variable's intervals cut by ``limits`` (None where
    no row is left): what ``graph._propagate_blocks`` gives, from thinner blocks."""
    ends = np.array([piece.arcs[0] for piece in pieces])
    steps_of = np.linspace(0.0, 1.0, blocks_per_piece + 1)
    lo = ends[:, :1] + (ends[:, 1:] - ends[:, :1]) * steps_of[:-1]
    hi = ends[:, :1] + (ends[:, 1:] - ends[:, :1]) * steps_of[1:]
    values, origin = rows(steps, cut, (lo.ravel(), hi.ravel()), limits)
    piece_of = origin // blocks_per_piece
    order = np.argsort(piece_of, kind="stable")
    bounds = np.searchsorted(piece_of[order], np.arange(len(pieces) + 1))
    out: list[dict[str, ArcSet] | None] = []
    for k in range(len(pieces)):
        at = order[bounds[k]:bounds[k + 1]]
        if not len(at):
            out.append(None)
            continue
        found = {q: union_arcs(qlo[at], qhi[at]) & domains[q] for q, (qlo, qhi) in values.items()}
        found.update({q: d for q, d in domains.items() if q not in found})
        out.append(found)
    return out
