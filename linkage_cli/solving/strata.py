"""Every stratum of a spherical equation at once, level by level (numpy).

A *stratum* (``feasibility.each_stratum``) is the equation with a subset of its
binding vertices pinned at end points of their limits.  ``propagation`` walks
them one at a time; for the candidates of a projection it needs them all (and
so does a search that proves an equation infeasible), and here each level
(strata with the same number of pinned vertices) is computed in one batch: the
pinnings, the closure test and the exterior ranges of every vertex, and the
pruning test of ``feasibility.may_hold``.  ``Batch.ends`` then gives the
candidate end points of a vertex's projection from all of them at once; an end
of a four-vertex stratum is dropped there when pinning the stratum at it leaves
a rigid triangle none of whose configurations is within the limits (the test
``propagation._extends`` would otherwise make later, one end at a time).
On the 7-joint loop of ``benchmarks/bench_core.py`` this is about half the
solve: 359 strata in 8 ms instead of 30, and 200 candidates instead of 900.

Only spherical equations without slides whose vertices hold one variable each
come here (``applies``), and only rows whose geometry is ordinary: a pinning
whose new side is 0 or pi (``_pin_between_sides`` returns None) or a side
within SIDE_ATOL of pi leaves the batch, and its subtree is walked one stratum
at a time (``subtree``).  The tests are a little more permissive than the
scalar ones (tolerances doubled, rounding of products of sines allowed): a
stratum kept that the scalar walk would drop adds candidates that are tested
like any other, one dropped that it would keep could lose an end point.  So a
rigid triangle's configuration counts as within a limit up to 2*ATOL outside
it (the walk: ATOL); in a feasibility search that decides "feasible", at the
scale of the tolerance policy (docs/method.md, Tolerances).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence

import numpy as np

from ..geometry.arcs import ATOL, TAU, ArcSet, wrap_angle
from ..geometry.equation import SIDE_ATOL, Equation, Vertex
from ..geometry.polygon import CLOSURE_ATOL, HALF_SUM_ATOL

#: how far below 0 a product of sines (``_half_angle_bound``) may round and still
#: count as 0: the batch's sums of sides round differently from ``math.fsum``
PRODUCT_SLACK = 1e-14


def applies(eq: Equation) -> bool:
    """Whether the batch handles ``eq``: spherical, no slides, a variable per vertex,
    four or more vertices, every side shorter than pi."""
    return (not eq.planar and not eq.has_slides and eq.n >= 4
            and all(len(v.terms) == 1 for v in eq.vertices)
            and all(side < math.pi - SIDE_ATOL for side in eq.sides))


def _wrap(x: np.ndarray) -> np.ndarray:
    """``arcs.wrap_angle`` of every entry."""
    r = np.fmod(x, TAU)
    r = np.where(r < 0.0, r + TAU, r)
    return np.where(r >= TAU - ATOL, 0.0, r)


def _sines(h: np.ndarray) -> np.ndarray:
    """sin h, exactly 0 within HALF_SUM_ATOL of 0 or pi (``_half_angle_bound``)."""
    flat = (np.abs(h) <= HALF_SUM_ATOL) | (np.abs(h - math.pi) <= HALF_SUM_ATOL)
    return np.where(flat, 0.0, np.sin(h))


def half_angle_bound(a, b, j):
    """``_half_angle_bound`` of arrays: (m, p)."""
    m = _sines((a + b + j) / 2) * _sines((a + b - j) / 2)
    p = _sines((j + a - b) / 2) * _sines((j - a + b) / 2)
    return m, p


def _closure_ranges(sides: np.ndarray, others: np.ndarray):
    """``closure_range`` of the sides picked by each row of the mask ``others``
    ((m, m): row k picks the sides of the polygon but vertex k's two): (j1, j2),
    each (N, m)."""
    flip = sides > math.pi / 2
    reduced = np.where(flip, math.pi - sides, sides)
    total = reduced @ others.T
    biggest = np.max(np.where(others[None, :, :], reduced[:, None, :], -np.inf), axis=2)
    lo = np.maximum(0.0, biggest - (total - biggest))
    hi = np.minimum(math.pi, total)
    odd = (flip.astype(int) @ others.T.astype(int)) % 2 == 1
    return np.where(odd, math.pi - hi, lo), np.where(odd, math.pi - lo, hi)


def exterior_ranges(sides: np.ndarray):
    """``solution_sets.exterior_range`` of every vertex of every row: (inner, outer, ok),
    each (N, m); ``ok`` false where the vertex's set is empty."""
    n = sides.shape[1]
    k = np.arange(n)
    others = np.ones((n, n), dtype=bool)
    others[k, k] = False
    others[k, (k - 1) % n] = False
    j1, j2 = _closure_ranges(sides, others)
    a, b = sides[:, (k - 1) % n], sides
    m, p = half_angle_bound(a, b, j1)
    ok = m >= -PRODUCT_SLACK
    m = np.maximum(m, 0.0)
    outer = np.where(p > 0.0, 2.0 * np.arctan2(np.sqrt(m), np.sqrt(np.maximum(p, 0.0))), math.pi)
    m, p = half_angle_bound(a, b, j2)
    ok &= p >= -PRODUCT_SLACK
    p = np.maximum(p, 0.0)
    inner = np.where(m > 0.0, 2.0 * np.arctan2(np.sqrt(np.maximum(m, 0.0)), np.sqrt(p)), 0.0)
    ok &= inner <= outer + 2 * ATOL
    return inner, outer, ok


def _closes(sides: np.ndarray) -> np.ndarray:
    """``polygon_closes`` of every row (tolerance doubled)."""
    n = sides.shape[1]
    last = np.zeros((1, n), dtype=bool)
    last[0, : n - 1] = True
    j1, j2 = _closure_ranges(sides, last)
    tol = 2 * CLOSURE_ATOL
    return (j1[:, 0] - tol <= sides[:, -1]) & (sides[:, -1] <= j2[:, 0] + tol)


def _in_magnitudes(angle: np.ndarray, inner: np.ndarray, outer: np.ndarray) -> np.ndarray:
    """Whether angles lie in ``{v : inner <= |v| <= outer}`` (tolerance 2 ATOL)."""
    w = _wrap(angle)
    size = np.minimum(w, TAU - w)
    return (inner - 2 * ATOL <= size) & (size <= outer + 2 * ATOL)


def _meets(limit: ArcSet, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """``limit.meets_arc(lo, hi)`` of arrays (tolerance 2 ATOL)."""
    tol = 2 * ATOL
    start = _wrap(lo)
    stop = start + (hi - lo)
    out = hi - lo >= TAU - tol
    for a, b in limit._linear:
        for turn in (0.0, -TAU, TAU):
            out |= (a - tol <= stop + turn) & (start + turn <= b + tol)
    return out


class _Level:
    """Strata with the same number of pinned vertices: per row the original index
    of the vertex at each place, the sides, the vertices' constants, and the first
    key still to pin; their exterior ranges; for triangles, which of the two
    configurations is within every limit (``fits``)."""

    def __init__(self, ids, sides, consts, start, ranges=None):
        self.ids, self.sides, self.consts, self.start = ids, sides, consts, start
        self.inner, self.outer, self.ok = ranges or exterior_ranges(sides)
        self.fits: tuple[np.ndarray, np.ndarray] | None = None
        self.equations: list[Equation | None] = [None] * len(ids)

    def taken(self, chosen: np.ndarray) -> _Level:
        """The rows ``chosen``."""
        out = _Level(self.ids[chosen], self.sides[chosen], self.consts[chosen],
                     self.start[chosen], (self.inner[chosen], self.outer[chosen],
                                          self.ok[chosen]))
        if self.fits is not None:
            out.fits = (self.fits[0][chosen], self.fits[1][chosen])
        return out


Subtree = Callable[[Equation, tuple[str, int], float, list[str]], Iterable[Equation]]


class Batch:
    """Every stratum of ``eq`` under ``limits`` pinning ``keys`` (the strata
    ``feasibility.each_stratum`` yields, or a superset), level by level.  A row that
    leaves the batch is pinned and walked by ``subtree(parent, slot, angle, keys
    left)``; what that yields is ``walked``."""

    def __init__(self, eq: Equation, limits: Mapping[str, ArcSet], keys: Sequence[str],
                 subtree: Subtree):
        self.eq, self.limits = eq, limits
        self.terms = [v.terms[0] for v in eq.vertices]
        self.signs = np.array([s for _, s in self.terms], dtype=float)
        self.limit_ends = [np.array(limits[q].endpoints()) if q in limits
                           and not limits[q].is_full() else np.empty(0) for q, _ in self.terms]
        index = {q: k for k, (q, _) in enumerate(self.terms)}
        self.key_vertex = [index[q] for q in keys]
        self.walked: list[Equation] = []
        self._vertices: dict[tuple[int, float], Vertex] = {}
        n = eq.n
        level: _Level | None = _Level(np.arange(n)[None, :], np.array([eq.sides]),
                                      np.array([[v.const for v in eq.vertices]]),
                                      np.zeros(1, dtype=int))
        level.equations = [eq]
        self.levels: list[_Level] = []
        while level is not None:
            self.levels.append(level)
            if level.ids.shape[1] == 3:
                break
            level = self._children(level, keys, subtree)

    def equations(self) -> list[Equation]:
        """Every stratum: the batch's, then those walked."""
        return [self.stratum(level, r) for level in self.levels
                for r in range(len(level.ids))] + self.walked

    def stratum(self, level: _Level, r: int) -> Equation:
        """Row r of a level as an equation, its exterior ranges (and a triangle's
        configurations) kept on it as computed here."""
        found = level.equations[r]
        if found is not None:
            return found
        ids = level.ids[r].tolist()
        consts = level.consts[r].tolist()
        inner, outer, ok = (a[r].tolist() for a in (level.inner, level.outer, level.ok))
        built = Equation(tuple([self._vertex(v, c) for v, c in zip(ids, consts)]),
                         tuple(level.sides[r].tolist()), self.eq.rigid_closes)
        built.__dict__["exterior_ranges"] = {k: (i, o) if fine else None for k, (i, o, fine)
                                             in enumerate(zip(inner, outer, ok))}
        if len(ids) == 3:  # solve_triangle: the outer ranges and their mirror image
            ordinary = tuple(wrap_angle(o) for o in outer)
            mirror = tuple(wrap_angle(-o) for o in outer)
            built.__dict__["triangle_configurations"] = (
                [] if not all(ok) else [ordinary] if mirror == ordinary else [ordinary, mirror])
        level.equations[r] = built
        return built

    def _vertex(self, v: int, const: float) -> Vertex:
        found = self._vertices.get((v, const))
        if found is None:
            found = self._vertices[(v, const)] = Vertex((self.terms[v],), const)
        return found

    def ends(self, v: int, box: ArcSet) -> list[tuple[float, tuple | None]]:
        """Candidate end points of the projection onto vertex v from the batch's
        strata that keep it free (``propagation._stratum_ends`` and ``_rigid_ends``),
        in ``eq``'s angle of the vertex and inside ``box``: each with its pending
        test ``(stratum, slot, end, side, wide)``, or None for a value a rigid
        triangle within the limits takes.  An arc's ends are taken before arcs
        that touch are merged: a superset."""
        out: list[tuple[float, tuple | None]] = []
        root = self.eq.vertices[v].const
        for level in self.levels:
            rows, at = np.nonzero(level.ids == v)
            if not len(rows):
                continue
            shift = level.consts[rows, at] - root
            if level.fits is not None:
                for turn, fits in zip((1.0, -1.0), level.fits):
                    values = _wrap(turn * level.outer[rows, at]) - shift
                    inside = fits[rows] & _contains(box, values)
                    out += [(value, None) for value in values[inside].tolist()]
                continue
            end, side, wide, which = _set_ends(level, rows, at)
            values = end - shift[which]
            keep = _contains(box, values)
            if level.ids.shape[1] == 4:
                keep &= self._may_extend(level, rows[which], at[which], end)
            for k in np.nonzero(keep)[0].tolist():
                r = int(rows[which[k]])
                check = (self.stratum(level, r), ("v", int(at[which[k]])), float(end[k]),
                         int(side[k]), bool(wide[k]))
                out.append((float(values[k]), check))
        return out

    def _may_extend(self, level: _Level, rows, places, angles) -> np.ndarray:
        """Whether each end of a four-vertex stratum's set may extend to a solution
        within the limits (``propagation._extends``): pinned there the stratum is a
        rigid triangle, one of whose configurations must be within every limit.
        False only where that surely fails (the batch's tolerances are the wider):
        such an end is no end point of the projection, and needs no pending test."""
        ids, sides, consts, ordinary = _pinned(level, rows, places, angles)
        triangles = _Level(ids, sides, consts, np.zeros(len(ids), dtype=int))
        fits = _triangle_fits(triangles, self.signs, self.limits, self.terms)
        return ~ordinary | (_closes(sides) & (fits[0] | fits[1]))

    def _children(self, level: _Level, keys: Sequence[str], subtree: Subtree
                  ) -> _Level | None:
        """The next level: every row pinned at each end point of the limit of each
        key from its ``start`` on that its set holds, kept where ``may_hold``
        would keep it (rows whose pinning is not ordinary are walked instead)."""
        picked = []  # per key: (rows, places, angles, next keys)
        for i, v in enumerate(self.key_vertex):
            if not len(self.limit_ends[v]):
                continue
            rows = np.nonzero(level.start <= i)[0]
            if not len(rows):
                continue
            places = np.argmax(level.ids[rows] == v, axis=1)
            ends = _wrap(self.signs[v] * self.limit_ends[v][None, :]
                         + level.consts[rows, places][:, None])
            held = (_in_magnitudes(ends, level.inner[rows, places][:, None],
                                   level.outer[rows, places][:, None])
                    & level.ok[rows, places][:, None])
            r, e = np.nonzero(held)
            picked.append((rows[r], places[r], ends[r, e], np.full(len(r), i + 1)))
        if not picked:
            return None
        rows, places, angles, nexts = (np.concatenate(parts) for parts in zip(*picked))
        if not len(rows):
            return None
        ids, sides, consts, ordinary = _pinned(level, rows, places, angles)
        for c in np.nonzero(~ordinary)[0]:
            self.walked += subtree(self.stratum(level, int(rows[c])), ("v", int(places[c])),
                                   float(angles[c]), list(keys[int(nexts[c]):]))
        child = _Level(ids, sides, consts, nexts)
        hold = ordinary & _may_hold_all(child, self.signs, self.limits, self.terms)
        chosen = np.nonzero(hold)[0]
        return child.taken(chosen) if len(chosen) else None


def _pinned(level: _Level, rows, places, angles):
    """Rows of a level with the vertex at ``places`` pinned at ``angles``
    (``equation._pin_between_sides`` of arrays): (ids, sides, constants, ordinary),
    ordinary false where the new side is 0 or pi or a side is within SIDE_ATOL of pi."""
    m = level.ids.shape[1]
    before, after = (places - 1) % m, (places + 1) % m
    a = level.sides[rows, before]
    b = level.sides[rows, places]
    ca, sa, cb, sb = np.cos(a), np.sin(a), np.cos(b), np.sin(b)
    ct, st = np.cos(angles), np.sin(angles)
    m10 = sa * cb + ca * sb * ct
    m20 = sb * st
    sin_p = np.hypot(m10, m20)
    p = np.arctan2(sin_p, ca * cb - sa * sb * ct)
    u = np.arctan2(m20, m10)
    w = np.arctan2(sa * st, ca * sb + sa * cb * ct)
    sides = level.sides[rows].copy()
    consts = level.consts[rows].copy()
    at = np.arange(len(rows))
    sides[at, before] = p
    consts[at, before] = _wrap(consts[at, before] + u)
    consts[at, after] = _wrap(consts[at, after] + w)
    keep = np.ones((len(rows), m), dtype=bool)
    keep[at, places] = False
    count = len(rows)
    sides = sides[keep].reshape(count, m - 1)
    consts = consts[keep].reshape(count, m - 1)
    ids = level.ids[rows][keep].reshape(count, m - 1)
    ordinary = (sin_p > 1e-12) & (p > SIDE_ATOL) & np.all(sides < math.pi - SIDE_ATOL, axis=1)
    return ids, sides, consts, ordinary


def _set_ends(level: _Level, rows, at):
    """The ends of the arcs of ``{inner <= |v| <= outer}`` (``solution_sets._set_of_range``)
    at the given places, as arrays: the end, its side (1 for an arc's low end), whether
    its arc is wider than ATOL, and its index into ``rows``."""
    inner, outer, ok = level.inner[rows, at], level.outer[rows, at], level.ok[rows, at]
    index = np.arange(len(rows))
    around = ok & (inner <= 0.0) & (outer < math.pi)  # one arc about 0
    opposite = ok & (inner > 0.0) & (outer >= math.pi)  # one arc about pi
    two = ok & (inner > 0.0) & (outer < math.pi)
    pieces = [(-outer[around], outer[around], index[around]),
              (inner[opposite], TAU - inner[opposite], index[opposite]),
              (inner[two], outer[two], index[two]), (-outer[two], -inner[two], index[two])]
    ends, sides, wide, which = [], [], [], []
    for lo, hi, at_rows in pieces:
        for end, side in ((lo, 1), (hi, -1)):
            ends.append(end)
            sides.append(np.full(len(at_rows), side))
            wide.append(hi - lo > ATOL)
            which.append(at_rows)
    return tuple(np.concatenate(parts) for parts in (ends, sides, wide, which))


def _may_hold_all(level: _Level, signs, limits, terms) -> np.ndarray:
    """``feasibility.may_hold`` of every row: the polygon closes, and every vertex's
    set meets its limit (for a triangle: one of its two configurations is within
    every limit)."""
    n = level.ids.shape[1]
    hold = _closes(level.sides) & np.all(level.ok, axis=1)
    if n == 3:
        level.fits = _triangle_fits(level, signs, limits, terms)
        return hold & (level.fits[0] | level.fits[1])
    for v, (q, _) in enumerate(terms):
        lim = limits.get(q)
        if lim is None or lim.is_full():
            continue
        rows, k = np.nonzero(level.ids == v)
        d = -signs[v] * level.consts[rows, k]
        inner, outer = level.inner[rows, k], level.outer[rows, k]
        meets = _meets(lim, d - outer, d - inner) | _meets(lim, d + inner, d + outer)
        hold[rows[~meets]] = False
    return hold


def _contains(limit: ArcSet, x: np.ndarray) -> np.ndarray:
    """``limit.contains(x)`` of an array (tolerance 2 ATOL)."""
    tol = 2 * ATOL
    t = _wrap(x)
    out = np.zeros(t.shape, dtype=bool)
    for a, b in limit._linear:
        out |= (a - tol <= t) & (t <= b + tol)
    if limit.contains_wrapped_zero(tol):
        out |= (t > TAU - tol) | (t < tol)
    return out


def _triangle_fits(level: _Level, signs, limits, terms) -> tuple[np.ndarray, np.ndarray]:
    """Per row of a level of rigid triangles, whether each of its two configurations
    (``solve_triangle``: the outer exterior ranges, and their mirror image) is within
    every limit."""
    fits = []
    for turn in (1.0, -1.0):
        angles = _wrap(turn * level.outer)
        ok = level.ok.all(axis=1)
        for v, (q, _) in enumerate(terms):
            lim = limits.get(q)
            if lim is None or lim.is_full():
                continue
            rows, k = np.nonzero(level.ids == v)
            inside = _contains(lim, signs[v] * (angles[rows, k] - level.consts[rows, k]))
            ok[rows[~inside]] = False
        fits.append(ok)
    return fits[0], fits[1]
