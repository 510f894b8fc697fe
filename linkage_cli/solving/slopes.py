"""Every branch over cells of the cut, on intervals with their slopes: mean-value boxes.

``cut_rows.rows`` bounds each configuration over a cell [x - r, x + r] of the
cut by evaluating the closed forms on intervals (the natural extension): near an
extremum of a joint it overestimates by about the cell's width times the joint's
rate, so proving an end to a tolerance t takes cells of width t.  Here each
quantity carries, besides its interval N over the cell, an interval D holding its
derivative in x over the cell (the same closed forms differentiated, on
intervals: forward mode).  The mean-value theorem then bounds the branch's value
over the cell by

    q(X) in q(x) + D * [-r, r]

whose overestimation is about r^2 times the second derivative: proving an end to
1e-9 takes cells of about 1e-5 near it.  q(x) at the cell's middle is the floating
closed form (``rigid_cut.branch_values``), taken to MIDDLE.  Where a derivative is
unbounded (a triangle flat somewhere in the cell, a pinned side of 0 or pi, an
angle of a point near the origin) the box is N alone.

The branches are kept apart (not filtered, as ``cut_rows.rows`` does): row
``b * n + i`` is branch b over cell i, as in ``rigid_cut.branch_values``.  A row is
*dead* where its triangles cannot close or a joint's box misses its limits.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from ..geometry.arcs import TAU, ArcSet
from . import intervals, rigid_cut
from .intervals import CLOSING, ROUNDING, Pair

#: the floating closed form at a cell's middle, trusted to this (radians)
MIDDLE = 1e-12
#: a denominator below this makes a derivative unbounded
SMALL = 1e-12

Dual = tuple[Pair, Pair]  # (the value's interval, its derivative's)
UNBOUNDED = (-math.inf, math.inf)


def _finite(lo, hi) -> Pair:
    """An interval with NaN bounds (0 times infinity) made unbounded, widened by
    ROUNDING times 1 + its size."""
    lo = np.where(np.isnan(lo), -np.inf, lo)
    hi = np.where(np.isnan(hi), np.inf, hi)
    return lo - ROUNDING * (1.0 + np.abs(lo)), hi + ROUNDING * (1.0 + np.abs(hi))


def _times(a: Pair, b: Pair) -> Pair:
    """The product of two intervals (any sizes, unbounded allowed)."""
    with np.errstate(invalid="ignore"):
        p = [np.asarray(a[i] * b[j], dtype=float) for i in (0, 1) for j in (0, 1)]
    lo = np.minimum(np.minimum(p[0], p[1]), np.minimum(p[2], p[3]))
    hi = np.maximum(np.maximum(p[0], p[1]), np.maximum(p[2], p[3]))
    bad = np.isnan(p[0]) | np.isnan(p[1]) | np.isnan(p[2]) | np.isnan(p[3])
    return _finite(np.where(bad, -np.inf, lo), np.where(bad, np.inf, hi))


def _plus(a: Pair, b: Pair) -> Pair:
    with np.errstate(invalid="ignore"):
        return _finite(np.asarray(a[0] + b[0], dtype=float), np.asarray(a[1] + b[1], dtype=float))


def _neg(a: Pair) -> Pair:
    return (-a[1], -a[0])


def _over_positive(n: Pair, d_low, d_high) -> Pair:
    """n / d for every d in [d_low, d_high], d_low > 0 (unbounded where d_low <= SMALL)."""
    safe = d_low > SMALL
    low = np.where(safe, d_low, 1.0)
    high = np.where(safe, d_high, 1.0)
    lo, hi = _times(n, (1.0 / high, 1.0 / low))
    return np.where(safe, lo, -np.inf), np.where(safe, hi, np.inf)


def add(a: Dual, b: Dual) -> Dual:
    return intervals.add(a[0], b[0]), _plus(a[1], b[1])


def sub(a: Dual, b: Dual) -> Dual:
    return intervals.sub(a[0], b[0]), _plus(a[1], _neg(b[1]))


def mul(a: Dual, b: Dual) -> Dual:
    """a * b of sines, cosines and their products (the value's rule: ``intervals.mul``)."""
    return intervals.mul(a[0], b[0]), _plus(_times(a[1], b[0]), _times(a[0], b[1]))


def cos_sin(a: Dual) -> tuple[Dual, Dual]:
    """cos a and sin a: (cos)' = -sin a', (sin)' = cos a'."""
    c, s = intervals.cos_sin(a[0])
    return (c, _times(_neg(s), a[1])), (s, _times(c, a[1]))


def _unit_sines(c: Pair):
    """The least and greatest of sqrt(1 - c^2) over c's interval cut to [-1, 1]."""
    lo, hi = np.clip(np.asarray(c[0]), -1.0, 1.0), np.clip(np.asarray(c[1]), -1.0, 1.0)
    far = np.maximum(-lo, hi)
    near = np.maximum(np.maximum(lo, -hi), 0.0)
    return (np.sqrt(np.maximum((1.0 - far) * (1.0 + far), 0.0)),
            np.sqrt(np.maximum((1.0 - near) * (1.0 + near), 0.0)))


def acos(c: Dual) -> tuple[Dual, np.ndarray]:
    """acos c, (acos)' = -c' / sqrt(1 - c^2), and which rows may close (|c| <= 1)."""
    value, closes = intervals.acos(c[0])
    return (value, _over_positive(_neg(c[1]), *_unit_sines(c[0]))), closes


def side_of_cosine(c: Dual) -> tuple[Dual, Dual]:
    """(cos p, sin p) of the side p in [0, pi] with cosine c: (sin p)' = -c c' / sin p."""
    side = intervals.Side.of_cosine(c[0])
    slope = _over_positive(_neg(_times(c[0], c[1])), *_unit_sines(c[0]))
    return (side.cos, c[1]), (side.sin, slope)


def atan2(y: Dual, x: Dual) -> Dual:
    """The angle of (x, y): (atan2)' = (x y' - y x') / (x^2 + y^2), unbounded where the
    box may come near the origin."""
    value = intervals.atan2(y[0], x[0])
    (xlo, xhi), (ylo, yhi) = (tuple(np.asarray(b, dtype=float) for b in p) for p in (x[0], y[0]))
    dx = np.maximum(np.maximum(xlo, -xhi), 0.0)  # the least |x| over the box
    dy = np.maximum(np.maximum(ylo, -yhi), 0.0)
    fx = np.maximum(np.abs(xlo), np.abs(xhi))  # the greatest
    fy = np.maximum(np.abs(ylo), np.abs(yhi))
    numerator = _plus(_times(x[0], y[1]), _neg(_times(y[0], x[1])))
    return value, _over_positive(numerator, dx * dx + dy * dy, fx * fx + fy * fy)


def divide_positive(n: Dual, d: Dual) -> Dual:
    """n / d for d > 0: (n / d)' = (n' d - n d') / d^2."""
    value = intervals.div_positive(n[0], d[0])
    numerator = _plus(_times(n[1], d[0]), _neg(_times(n[0], d[1])))
    low = np.maximum(np.asarray(d[0][0], dtype=float), 0.0)
    high = np.asarray(d[0][1], dtype=float)
    return value, _over_positive(numerator, low * low, high * high)


def _constant(v: float) -> Dual:
    return (v, v), (0.0, 0.0)


def _each_row(b, n: int) -> np.ndarray:
    return np.broadcast_to(np.asarray(b, dtype=float), (n,))


def _tile(d: Dual, copies: int, n: int) -> Dual:
    """A dual of n rows (or a constant) repeated for ``copies`` copies of the rows."""
    (a, b), (c, e) = d
    return ((np.tile(_each_row(a, n), copies), np.tile(_each_row(b, n), copies)),
            (np.tile(_each_row(c, n), copies), np.tile(_each_row(e, n), copies)))


def _mirrored(a: Dual, n: int) -> Dual:
    """The rows of ``+a`` then those of ``-a`` (a triangle's two copies)."""
    (lo, hi), (dlo, dhi) = a
    lo, hi, dlo, dhi = (_each_row(b, n) for b in (lo, hi, dlo, dhi))
    return ((np.concatenate([lo, -hi]), np.concatenate([hi, -lo])),
            (np.concatenate([dlo, -dhi]), np.concatenate([dhi, -dlo])))


def boxes(steps: Sequence[rigid_cut.Step], cut: str, lo: np.ndarray, hi: np.ndarray,
          limits: Mapping[str, ArcSet]) -> tuple[dict[str, Pair], np.ndarray]:
    """Every branch over the cells [lo, hi]: per variable its box (the mean-value form
    cut by the natural interval, the module docstring), rows ``b * n + i``; and which
    rows are alive (may close, every box meeting its limits)."""
    n = rows = len(lo)
    duals: dict[str, Dual] = {cut: ((lo, hi), (np.ones(n), np.ones(n)))}
    alive = np.ones(n, dtype=bool)
    for step in steps:
        found, closes = _step(step, duals, rows)
        copies = len(closes) // rows
        duals = {q: _tile(d, copies, rows) for q, d in duals.items()}
        alive = np.tile(alive, copies) & closes
        rows *= copies
        duals.update(found)
    at_middle = _middles(steps, cut, 0.5 * (lo + hi))
    radius = np.tile(0.5 * (hi - lo), rows // n)
    out = {cut: (np.tile(lo, rows // n), np.tile(hi, rows // n))}
    for q, (value, slope) in duals.items():
        if q == cut:
            continue
        out[q] = _mean_value(value, slope, at_middle[q], radius)
        alive &= intervals.clip(out[q], limits[q])[1]
    return out, alive


def _middles(steps, cut: str, middle: np.ndarray) -> dict[str, np.ndarray]:
    """Every branch's floating closed form at the cells' middles, rows ``b * n + i``."""
    e = rigid_cut.branch_values(steps, cut, middle)
    return {q: v.ravel() for q, v in e.values.items()}


def _mean_value(value: Pair, slope: Pair, at_middle: np.ndarray, radius: np.ndarray) -> Pair:
    """q(X) within q(m) +- (MIDDLE + r * max|D|), cut by the natural interval N (both
    hold it: the middle's value lifted next to N's middle)."""
    lo, hi = (_each_row(b, len(radius)) for b in value)
    reach = MIDDLE + radius * np.maximum(np.abs(slope[0]), np.abs(slope[1]))
    wide = hi - lo >= TAU
    centre = np.where(wide, at_middle, 0.5 * (lo + hi))
    lifted = centre + np.remainder(at_middle - centre + math.pi, TAU) - math.pi
    m_lo, m_hi = lifted - reach, lifted + reach
    new_lo = np.where(wide, m_lo, np.maximum(lo, m_lo))
    new_hi = np.where(wide, m_hi, np.minimum(hi, m_hi))
    keep = np.isfinite(reach) & (new_lo <= new_hi)
    return np.where(keep, new_lo, lo), np.where(keep, new_hi, hi)


def _side_of_angle(a: float):
    """A constant side: (cos, sin, its angle), derivatives 0."""
    c, s = intervals.cos_sin((a, a))
    return (c, (0.0, 0.0)), (s, (0.0, 0.0)), (a, a)


def _step(step: rigid_cut.Step, duals: Mapping[str, Dual], n: int):
    """One step on every row: each input pinned (``intervals.pin``'s formulas), then
    the triangle's two copies (``+|v|`` rows, then ``-|v|``) or the two-gon's one; the
    new variables' duals and which rows may close."""
    vertices = [[v.terms[0][0], v.terms[0][1], _constant(v.const)] for v in step.equation.vertices]
    sides = [_side_of_angle(s) for s in step.equation.sides]
    for q in step.inputs:
        k = next(i for i, v in enumerate(vertices) if v[0] == q)
        _, sign, const = vertices[k]
        value = duals[q] if sign > 0 else (_neg(duals[q][0]), _neg(duals[q][1]))
        before, after = (k - 1) % len(vertices), (k + 1) % len(vertices)
        (ca, sa, _), (cb, sb, _) = sides[before], sides[k]
        ct, st = cos_sin(add(const, value))
        cp = sub(mul(ca, cb), mul(mul(sa, sb), ct))
        u = atan2(mul(sb, st), add(mul(sa, cb), mul(mul(ca, sb), ct)))
        w = atan2(mul(sa, st), add(mul(ca, sb), mul(mul(sa, cb), ct)))
        vertices[before][2] = add(vertices[before][2], u)
        vertices[after][2] = add(vertices[after][2], w)
        cos_p, sin_p = side_of_cosine(cp)
        sides[before] = (cos_p, sin_p, None)
        del vertices[k], sides[k]
    if len(sides) == 3:
        closes = np.ones(n, dtype=bool)
        angles = []
        for k in range(3):
            (ca, sa, _), (cb, sb, _), (cj, _, _) = sides[k - 1], sides[k], sides[(k + 1) % 3]
            angle, ok = acos(divide_positive(sub(mul(ca, cb), cj), mul(sa, sb)))
            closes &= np.broadcast_to(ok, (n,))
            angles.append(_mirrored(angle, n))
        copies, closes = 2, np.concatenate([closes, closes])
    else:
        copies, (angles, closes) = 1, _two_gon(sides, n)
    found = {}
    for (name, sign, const), angle in zip(vertices, angles):
        q = sub(angle, _tile(const, copies, n))
        found[name] = q if sign > 0 else (_neg(q[0]), _neg(q[1]))
    return found, closes


def _two_gon(sides, n: int):
    """A two-gon's angles (both pi, or the whole circle where a side may be 0 or pi:
    ``intervals.two_gon``) and which rows may close (its sides equal)."""
    a, b = (s[2] if s[2] is not None else intervals.acos(s[0][0])[0] for s in sides)
    a, b = tuple(_each_row(v, n) for v in a), tuple(_each_row(v, n) for v in b)
    closes = (a[0] <= b[1] + CLOSING) & (b[0] <= a[1] + CLOSING)
    free = (np.minimum(a[0], b[0]) <= ROUNDING) | (np.maximum(a[1], b[1]) >= math.pi - ROUNDING)
    value = (np.where(free, 0.0, math.pi), np.where(free, TAU, math.pi))
    slope = (np.where(free, -np.inf, 0.0), np.where(free, np.inf, 0.0))
    return [(value, slope), (value, slope)], closes
