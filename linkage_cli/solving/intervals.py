"""Circular intervals on arrays, rounded outwards: the cosine law and the pinning of a
vertex of ``rigid_cut`` evaluated on intervals of the cut, one row per array entry.

An interval is a ``(lo, hi)`` pair of arrays (``Pair``) with ``lo <= hi``; a width of
2*pi or more is the whole circle.  Every result is widened by ROUNDING times one plus
its magnitude (``widen``), far above the rounding of the few operations behind it and
far below the sets' tolerance.  Constants stay floats: a constant side's cosine is
computed once, not once per row.  ``Side`` holds a side's cosine and sine intervals;
``pin`` is ``equation._pin_between_sides`` and ``triangle`` is
``equation.solve_triangle`` on intervals; ``clip`` meets an interval with a domain.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..geometry.arcs import ATOL, TAU, ArcSet

#: every interval result is widened by this much (times 1 + its magnitude): far
#: above the rounding of one operation on numbers of order 1, far below ATOL
ROUNDING = 1e-13
#: a cosine this far beyond +-1 still counts as closing (the closure tests' slack)
CLOSING = 1e-12

Pair = tuple[np.ndarray, np.ndarray]


def widen(lo, hi, size: float | None = None) -> Pair:
    """The interval widened by ROUNDING times 1 + its ends' size, or times 1 + ``size``
    where the result is known to be no larger (two operations instead of eight)."""
    if size is not None:
        return lo - ROUNDING * (1.0 + size), hi + ROUNDING * (1.0 + size)
    return lo - ROUNDING * (1.0 + abs(lo)), hi + ROUNDING * (1.0 + abs(hi))


def add(a: Pair, b: Pair, size: float | None = None) -> Pair:
    """``a + b``; ``size``: a bound on the sum's size, if known (``widen``)."""
    return widen(a[0] + b[0], a[1] + b[1], size)


def sub(a: Pair, b: Pair, size: float | None = None) -> Pair:
    """``a - b``; ``size``: a bound on the difference's size, if known (``widen``)."""
    return widen(a[0] - b[1], a[1] - b[0], size)


def mul(a: Pair, b: Pair) -> Pair:
    """``a * b`` of sines, cosines and their products (each at most 1 in size)."""
    if isinstance(a[0], float):
        return scaled(a, b)
    if isinstance(b[0], float):
        return scaled(b, a)
    return widen(*hull(a[0] * b[0], a[0] * b[1], a[1] * b[0], a[1] * b[1]), 1.0)


def scaled(c: tuple[float, float], b: Pair) -> Pair:
    """``c * b`` for an interval of floats c (a constant's cosine or sine, known to
    rounding): ``m * b`` for its middle m, widened by its half-width h (as ``|b| <= 1``,
    taking m for any value of c errs by at most h) and by the product's rounding."""
    m, h = 0.5 * (c[0] + c[1]), 0.5 * (c[1] - c[0])
    lo, hi = (m * b[0], m * b[1]) if m >= 0.0 else (m * b[1], m * b[0])
    return lo - (h + 2 * ROUNDING), hi + (h + 2 * ROUNDING)


def hull(*values) -> Pair:
    """The least and the greatest of the values, element by element (floats stay floats:
    a constant side's terms are computed once, not once per row)."""
    if all(isinstance(v, float) for v in values):
        return min(values), max(values)
    return (np.minimum(np.minimum(values[0], values[1]), np.minimum(values[2], values[3])),
            np.maximum(np.maximum(values[0], values[1]), np.maximum(values[2], values[3])))


def cos_sin(a: Pair) -> tuple[Pair, Pair]:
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


def acos(c: Pair) -> tuple[Pair, np.ndarray]:
    """``acos`` of the cosines in [-1, 1] (an interval of [0, pi], widened by 5*ROUNDING:
    ``widen`` of such angles), and which rows have any (within CLOSING)."""
    lo, hi = c
    closes = (lo <= 1.0 + CLOSING) & (hi >= -1.0 - CLOSING)
    return (np.arccos(np.clip(hi, -1.0, 1.0)) - 5 * ROUNDING,
            np.arccos(np.clip(lo, -1.0, 1.0)) + 5 * ROUNDING), closes


def div_positive(n: Pair, d: Pair) -> Pair:
    """``n / d`` for denominators d >= 0; unbounded where d may be 0."""
    safe = d[0] > ROUNDING
    dlo = np.where(safe, d[0], 1.0)
    lo, hi = widen(*hull(n[0] / dlo, n[0] / d[1], n[1] / dlo, n[1] / d[1]))
    return np.where(safe, lo, -np.inf), np.where(safe, hi, np.inf)


def atan2(y: Pair, x: Pair) -> Pair:
    """The angles of the points of the box ``x * y`` (the whole circle when it holds the
    origin): spanned by its corners, which lie within half a turn of each other (within
    2*pi of 0, widened by 8*ROUNDING: ``widen`` of such angles)."""
    first = np.arctan2(y[0], x[0])
    offsets = [np.remainder(np.arctan2(yy, xx) - first + np.pi, TAU) - np.pi
               for yy, xx in ((y[0], x[1]), (y[1], x[0]), (y[1], x[1]))]
    low, high = hull(0.0, *offsets)
    lo, hi = first + low - 8 * ROUNDING, first + high + 8 * ROUNDING
    origin = (x[0] <= ROUNDING) & (x[1] >= -ROUNDING) & (y[0] <= ROUNDING) & (y[1] >= -ROUNDING)
    return np.where(origin, 0.0, lo), np.where(origin, TAU, hi)


@dataclass(frozen=True)
class Side:
    """A side as the rows know it: the intervals of its cosine and sine, and of the
    angle itself where it is a constant (a pinned side's is ``acos`` of its cosine, asked
    for by two-gons only: the cosine law and pinning need cos and sin only)."""

    cos: Pair
    sin: Pair
    angle: Pair | None = None

    @staticmethod
    def of_angles(a: Pair) -> Side:
        cos, sin = cos_sin(a)
        return Side(cos, sin, a)

    @staticmethod
    def of_cosine(c: Pair) -> Side:
        """The side p in [0, pi] with cos p in c: cos p is c cut to [-1, 1], and
        ``sin p = sqrt((1 - m)(1 + m))`` (exact near +-1, where ``1 - m*m`` cancels) is
        least at the m of c farthest from 0 and greatest at the nearest (1 where c holds
        0); widened by 2*ROUNDING, as sines are."""
        lo, hi = np.clip(c[0], -1.0, 1.0), np.clip(c[1], -1.0, 1.0)
        far = np.maximum(-lo, hi)
        near = np.maximum(np.maximum(lo, -hi), 0.0)
        return Side((lo, hi), (np.sqrt((1.0 - far) * (1.0 + far)) - 2 * ROUNDING,
                                np.sqrt((1.0 - near) * (1.0 + near)) + 2 * ROUNDING))

    def angles(self) -> Pair:
        return self.angle if self.angle is not None else acos(self.cos)[0]


def pin(a: Side, b: Side, t: Pair) -> tuple[Side, Pair, Pair]:
    """``(p, u, w)`` of pinning a vertex at angles t between sides a and b (the module
    docstring's formulas, on intervals)."""
    ca, sa, cb, sb = a.cos, a.sin, b.cos, b.sin
    ct, st = cos_sin(t)
    p = Side.of_cosine(sub(mul(ca, cb), mul(mul(sa, sb), ct), 2.0))
    u = atan2(mul(sb, st), add(mul(sa, cb), mul(mul(ca, sb), ct), 2.0))
    w = atan2(mul(sa, st), add(mul(ca, sb), mul(mul(sa, cb), ct), 2.0))
    return p, u, w


def exterior(ca: Pair, sa: Pair, cb: Pair, sb: Pair, cj: Pair) -> tuple[Pair, np.ndarray]:
    """``|v|`` of a triangle between sides a and b opposite j (the cosine law on
    intervals, from the sides' cosines and sines), and which rows close."""
    return acos(div_positive(sub(mul(ca, cb), cj, 2.0), mul(sa, sb)))


def clip(q: Pair, domain: ArcSet) -> tuple[Pair, np.ndarray]:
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


def each_row(value, rows: int) -> np.ndarray:
    """A float or an array of the rows' values, as an array of the rows' values."""
    return np.broadcast_to(np.asarray(value, dtype=float), (rows,))


def triangle(sides: list[Side], rows: int) -> tuple[list[Pair], np.ndarray]:
    """The exterior angles of a rigid triangle in its two configurations (the rows
    twice: ``+|v|`` at every vertex, then ``-|v|``), and which rows close."""
    closes = np.ones(rows, dtype=bool)
    angles = []
    for k in range(3):
        a, b, j = sides[k - 1], sides[k], sides[(k + 1) % 3]
        (lo, hi), ok = exterior(a.cos, a.sin, b.cos, b.sin, j.cos)
        lo, hi = each_row(lo, rows), each_row(hi, rows)
        angles.append((np.concatenate([lo, -hi]), np.concatenate([hi, -lo])))
        closes &= ok
    return angles, np.concatenate([closes, closes])


def two_gon(sides: list[Pair]) -> tuple[list[Pair], np.ndarray]:
    """``Rx(v1) Rz(s1) Rx(v2) Rz(s2) = I`` closes only with ``s1 = s2`` and
    ``v1 = v2 = pi`` (it must fix the x axis: ``cos s1 cos s2 - sin s1 sin s2 cos v2 = 1``),
    unless a side is 0 or pi, where the angles are free (the whole circle)."""
    (alo, ahi), (blo, bhi) = sides
    closes = (alo <= bhi + CLOSING) & (blo <= ahi + CLOSING)
    free = (np.minimum(alo, blo) <= ROUNDING) | (np.maximum(ahi, bhi) >= np.pi - ROUNDING)
    lo, hi = np.where(free, 0.0, np.pi), np.where(free, TAU, np.pi)
    return [widen(lo, hi), widen(lo, hi)], closes


