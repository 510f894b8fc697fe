"""Immutable unions of closed intervals on the real line and of closed arcs on the circle.

Tolerance policy
----------------
All sets here are *closed*.  Two pieces whose gap is at most ``ATOL`` (1e-9
radians for arcs, the default ``--precision``) touch and are merged; an
intersection of pieces that miss each other by at most ``ATOL`` is the single point between them; membership
allows the same slack.  Differences and complements return the *closure* of
the set-theoretic result (the complement of a closed set is open), so
``A - {point} == A``.  ``ATOL`` is far below any angle a mechanism designer
states and above the rounding error of the closed forms, which is ~1e-15 for
ordinary geometry but grows like 1e-16/side near flat configurations with very
short sides (a side of 1e-7 gives ~1e-9).

Arc convention (the JSON contract): an arc is ``(lo, hi)`` with
``0 <= lo < 2*pi`` and ``lo <= hi <= lo + 2*pi``; an arc through 0 has
``hi > 2*pi``; the full circle is ``((0, 2*pi),)``; an isolated value v is
``(v, v)``.  Arcs are sorted by ``lo``, disjoint and merged where they touch.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator

TAU = 2.0 * math.pi
ATOL = 1e-9


def wrap_angle(x: float) -> float:
    """Return ``x`` modulo 2*pi in ``[0, 2*pi)`` (values within ATOL below 2*pi become 0)."""
    r = math.fmod(x, TAU)
    if r < 0.0:
        r += TAU
    if r >= TAU - ATOL:
        r = 0.0
    return r


def angle_distance(a: float, b: float) -> float:
    """Shortest distance between two angles on the circle, in ``[0, pi]``."""
    d = abs(wrap_angle(a - b))
    return min(d, TAU - d)


def _merge(pieces: Iterable[tuple[float, float]], tol: float) -> tuple[tuple[float, float], ...]:
    """Sort closed intervals and merge those that overlap or touch within ``tol``."""
    ordered = sorted([piece for piece in pieces if piece[1] >= piece[0]])
    if len(ordered) < 2:
        return tuple(ordered)
    merged = [ordered[0]]
    for piece in ordered[1:]:
        last_lo, last_hi = merged[-1]
        if piece[0] <= last_hi + tol:
            if piece[1] > last_hi:
                merged[-1] = (last_lo, piece[1])
        else:
            merged.append(piece)
    return tuple(merged)


def _intersect(
    a: tuple[tuple[float, float], ...], b: tuple[tuple[float, float], ...], tol: float
) -> list[tuple[float, float]]:
    """Pairwise intersection of two sorted interval lists (sweep)."""
    out: list[tuple[float, float]] = []
    i = j = 0
    while i < len(a) and j < len(b):
        lo = max(a[i][0], b[j][0])
        hi = min(a[i][1], b[j][1])
        if hi >= lo:
            out.append((lo, hi))
        elif lo - hi <= tol:
            mid = 0.5 * (lo + hi)
            out.append((mid, mid))
        if a[i][1] < b[j][1]:
            i += 1
        else:
            j += 1
    return out


def _gaps(
    pieces: tuple[tuple[float, float], ...], start: float, stop: float
) -> list[tuple[float, float]]:
    """Closure of ``[start, stop]`` minus the (sorted, disjoint) pieces."""
    out: list[tuple[float, float]] = []
    cursor = start
    for lo, hi in pieces:
        if lo > cursor:
            out.append((cursor, lo))
        cursor = max(cursor, hi)
    if cursor < stop:
        out.append((cursor, stop))
    return out


class IntervalSet:
    """A union of closed intervals of the real line (ends may be +-inf)."""

    __slots__ = ("_pieces",)

    def __init__(self, pieces: Iterable[tuple[float, float]] = (), tol: float = ATOL):
        checked = []
        for lo, hi in pieces:
            lo, hi = float(lo), float(hi)
            if math.isnan(lo) or math.isnan(hi):
                raise ValueError("interval end points must be numbers, got NaN")
            if hi < lo:
                raise ValueError(f"expected lo <= hi, got [{lo}, {hi}]")
            checked.append((lo, hi))
        self._pieces = _merge(checked, tol)

    @classmethod
    def closed(cls, lo: float, hi: float) -> IntervalSet:
        return cls([(lo, hi)])

    @classmethod
    def point(cls, value: float) -> IntervalSet:
        return cls([(value, value)])

    @classmethod
    def empty(cls) -> IntervalSet:
        return _EMPTY_INTERVALS

    @classmethod
    def real_line(cls) -> IntervalSet:
        return _REAL_LINE

    @property
    def intervals(self) -> tuple[tuple[float, float], ...]:
        return self._pieces

    def is_empty(self) -> bool:
        return not self._pieces

    def is_full(self) -> bool:
        return self._pieces == ((-math.inf, math.inf),)

    def union(self, other: IntervalSet) -> IntervalSet:
        return IntervalSet(self._pieces + other._pieces)

    def intersection(self, other: IntervalSet) -> IntervalSet:
        return IntervalSet(_intersect(self._pieces, other._pieces, ATOL))

    def complement(self) -> IntervalSet:
        """Closure of the complement."""
        return IntervalSet(_gaps(self._pieces, -math.inf, math.inf))

    def difference(self, other: IntervalSet) -> IntervalSet:
        """Closure of ``self`` minus ``other``."""
        return self.intersection(other.complement())

    __or__ = union
    __and__ = intersection
    __sub__ = difference
    __invert__ = complement

    def contains(self, x: float, tol: float = ATOL) -> bool:
        return any(lo - tol <= x <= hi + tol for lo, hi in self._pieces)

    __contains__ = contains

    def measure(self) -> float:
        return sum(hi - lo for lo, hi in self._pieces)

    def endpoints(self) -> list[float]:
        """The finite end points, sorted, without repeats."""
        ends = {e for piece in self._pieces for e in piece if math.isfinite(e)}
        return sorted(ends)

    def is_finite_points(self) -> bool:
        """True when the set is a non-empty finite set of isolated values."""
        return bool(self._pieces) and all(hi - lo <= ATOL for lo, hi in self._pieces)

    def shift(self, c: float) -> IntervalSet:
        return IntervalSet((lo + c, hi + c) for lo, hi in self._pieces)

    def scale(self, k: float) -> IntervalSet:
        """The image under ``x -> k*x``."""
        return IntervalSet(sorted((k * lo, k * hi)) for lo, hi in self._pieces)

    def widened(self, by: float) -> IntervalSet:
        """Every interval grown by ``by`` at both ends."""
        return IntervalSet((lo - by, hi + by) for lo, hi in self._pieces)

    def midpoint_of_largest(self) -> float:
        """A value well inside the longest interval: its midpoint, or a unit (or its
        own size) inside the finite end of an unbounded one (0 for the whole line)."""
        lo, hi = max(self._pieces, key=lambda p: p[1] - p[0])
        if math.isinf(lo) and math.isinf(hi):
            return 0.0
        if math.isinf(hi):
            return lo + max(1.0, abs(lo))
        if math.isinf(lo):
            return hi - max(1.0, abs(hi))
        return 0.5 * (lo + hi)

    def distance(self, a: float, b: float) -> float:
        return abs(a - b)

    def __iter__(self) -> Iterator[tuple[float, float]]:
        return iter(self._pieces)

    def __len__(self) -> int:
        return len(self._pieces)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, IntervalSet) and self._pieces == other._pieces

    def __hash__(self) -> int:
        return hash(("IntervalSet", self._pieces))

    def __repr__(self) -> str:
        inner = ", ".join(f"[{lo:.6g}, {hi:.6g}]" for lo, hi in self._pieces)
        return f"IntervalSet({inner})"


class ArcSet:
    """A union of closed arcs of the circle (angles modulo 2*pi), immutable.

    The normalising constructor accepts arcs ``(lo, hi)`` with any real
    ``lo <= hi``, read counter-clockwise from lo; a span of 2*pi or more is
    the full circle.  Equal sets have one representation (see the module
    docstring for the convention and the tolerance policy).
    """

    __slots__ = ("_arcs", "_linear")

    def __init__(self, arcs: Iterable[tuple[float, float]] = (), tol: float = ATOL):
        checked = []
        for lo, hi in arcs:
            lo, hi = float(lo), float(hi)
            if math.isnan(lo) or math.isnan(hi):
                raise ValueError("arc end points must be numbers, got NaN")
            if hi < lo:
                raise ValueError(f"expected lo <= hi for an arc, got [{lo}, {hi}]")
            checked.append((lo, hi))
        self._normalise(checked, tol)

    @classmethod
    def _of_floats(cls, arcs: Iterable[tuple[float, float]]) -> ArcSet:
        """As the constructor, for arcs known to be floats with ``lo <= hi`` (internal:
        skips the checks)."""
        out = object.__new__(cls)
        out._normalise(arcs, ATOL)
        return out

    def _normalise(self, arcs: Iterable[tuple[float, float]], tol: float) -> None:
        linear: list[tuple[float, float]] = []
        full = False
        for lo, hi in arcs:
            if hi - lo >= TAU - tol:
                full = True
                break
            start = wrap_angle(lo)
            stop = start + (hi - lo)
            if stop <= TAU:
                linear.append((start, stop))
            else:
                linear.append((start, TAU))
                linear.append((0.0, stop - TAU))
        if full:
            self._linear: tuple[tuple[float, float], ...] = ((0.0, TAU),)
        else:
            self._linear = _merge(linear, tol)
        self._arcs = self._arcs_from_linear(self._linear, tol)
        if self._arcs == ((0.0, TAU),):
            self._linear = ((0.0, TAU),)

    @staticmethod
    def _arcs_from_linear(
        linear: tuple[tuple[float, float], ...], tol: float
    ) -> tuple[tuple[float, float], ...]:
        if not linear:
            return ()
        first, last = linear[0], linear[-1]
        if first[0] <= tol and last[1] >= TAU - tol:
            if len(linear) == 1:
                return ((0.0, TAU),)
            joined = (last[0], TAU + first[1])
            if joined[1] - joined[0] >= TAU - tol:
                return ((0.0, TAU),)
            return tuple(linear[1:-1]) + (joined,)
        return linear

    @classmethod
    def closed(cls, lo: float, hi: float) -> ArcSet:
        """The arc read counter-clockwise from ``lo`` to ``hi`` (``hi < lo`` wraps through 0)."""
        if hi < lo:
            hi += TAU * math.ceil((lo - hi) / TAU)
        return cls([(lo, hi)])

    @classmethod
    def point(cls, value: float) -> ArcSet:
        return cls([(value, value)])

    @classmethod
    def points(cls, values: Iterable[float]) -> ArcSet:
        return cls((v, v) for v in values)

    @classmethod
    def empty(cls) -> ArcSet:
        return _EMPTY_ARCS

    @classmethod
    def full(cls) -> ArcSet:
        """The full circle (one shared instance: sets are immutable, and the solver asks
        for it tens of times per equation)."""
        return _FULL_CIRCLE

    @property
    def arcs(self) -> tuple[tuple[float, float], ...]:
        """The arcs in the contract convention (see module docstring)."""
        return self._arcs

    def is_empty(self) -> bool:
        return not self._arcs

    def is_full(self) -> bool:
        return self._arcs == ((0.0, TAU),)

    @classmethod
    def _from_linear(cls, pieces: list[tuple[float, float]]) -> ArcSet:
        """From valid pieces of [0, 2*pi] (internal: skips the checks of ``__init__``)."""
        out = object.__new__(cls)
        out._linear = _merge(pieces, ATOL)
        out._arcs = cls._arcs_from_linear(out._linear, ATOL)
        if out._arcs == ((0.0, TAU),):
            out._linear = ((0.0, TAU),)
        return out

    def union(self, other: ArcSet) -> ArcSet:
        return ArcSet._from_linear(list(self._linear + other._linear))

    def intersection(self, other: ArcSet) -> ArcSet:
        if other.is_full():
            return self
        if self.is_full():
            return other
        pieces = _intersect(self._linear, other._linear, ATOL)
        # pieces that touch across 0 / 2*pi: the sweep cannot see them
        return ArcSet._from_linear(pieces + _wrap_touch(self._linear, other._linear))

    def complement(self) -> ArcSet:
        """Closure of the complement."""
        if self.is_full():
            return ArcSet()
        return ArcSet._from_linear(_gaps(self._linear, 0.0, TAU))

    def difference(self, other: ArcSet) -> ArcSet:
        """Closure of ``self`` minus ``other``."""
        return self.intersection(other.complement())

    __or__ = union
    __and__ = intersection
    __sub__ = difference
    __invert__ = complement

    def contains(self, x: float, tol: float = ATOL) -> bool:
        t = wrap_angle(x)
        for lo, hi in self._linear:
            if lo - tol <= t <= hi + tol:
                return True
        if t > TAU - tol or t < tol:  # near 0 from either side
            return self.contains_wrapped_zero(tol)
        return False

    def meets_arc(self, lo: float, hi: float, tol: float = ATOL) -> bool:
        """Whether the arc read counter-clockwise from ``lo`` to ``hi`` (``lo <= hi``)
        comes within ``tol`` of the set (the test ``ArcSet.closed(lo, hi) & self``
        non-empty, without building either)."""
        if not self._linear:
            return False
        if hi - lo >= TAU - tol:
            return True
        start = wrap_angle(lo)
        stop = start + (hi - lo)
        for a, b in self._linear:  # the arc, and its copies a turn before and after
            if (a - tol <= stop and start <= b + tol
                    or a - tol <= stop - TAU and start - TAU <= b + tol
                    or a - tol <= stop + TAU and start + TAU <= b + tol):
                return True
        return False

    def contains_wrapped_zero(self, tol: float) -> bool:
        return any(lo <= tol or hi >= TAU - tol for lo, hi in self._linear)

    __contains__ = contains

    def measure(self) -> float:
        return sum(hi - lo for lo, hi in self._arcs)

    def endpoints(self) -> list[float]:
        """Distinct end points in ``[0, 2*pi)``, sorted (none for the full circle)."""
        if self.is_full():
            return []
        ends = {wrap_angle(e) for arc in self._arcs for e in arc}
        return sorted(ends)

    def is_finite_points(self) -> bool:
        """True when the set is a non-empty finite set of isolated values."""
        return bool(self._arcs) and all(hi - lo <= ATOL for lo, hi in self._arcs)

    def shift(self, c: float) -> ArcSet:
        """The image under ``x -> x + c``."""
        if c == 0.0 or self.is_full():
            return self
        return ArcSet._of_floats([(lo + c, hi + c) for lo, hi in self._arcs])

    def widened(self, by: float) -> ArcSet:
        """Every arc extended by ``by`` at both ends (the full circle when they meet)."""
        return ArcSet((lo - by, hi + by) for lo, hi in self._arcs)

    def negate(self) -> ArcSet:
        """The image under ``x -> -x``."""
        if self.is_full():
            return self
        return ArcSet._of_floats([(-hi, -lo) for lo, hi in self._arcs])

    def affine(self, sign: int, c: float) -> ArcSet:
        """The image under ``x -> sign*x + c`` (sign = +-1)."""
        base = self if sign > 0 else self.negate()
        return base.shift(c)

    def minkowski_sum(self, other: ArcSet) -> ArcSet:
        """``{a + b : a in self, b in other}``."""
        return ArcSet._of_floats(
            [(a_lo + b_lo, a_hi + b_hi) for a_lo, a_hi in self._arcs for b_lo, b_hi in other._arcs]
        )

    def distance(self, a: float, b: float) -> float:
        """Distance of two values on this set's space: along the circle."""
        return angle_distance(a, b)

    def midpoint_of_largest(self) -> float:
        """The midpoint of the longest arc (a value well inside the set)."""
        lo, hi = max(self._arcs, key=lambda arc: arc[1] - arc[0])
        return wrap_angle(0.5 * (lo + hi))

    def __iter__(self) -> Iterator[tuple[float, float]]:
        return iter(self._arcs)

    def __len__(self) -> int:
        return len(self._arcs)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, ArcSet) and self._arcs == other._arcs

    def __hash__(self) -> int:
        return hash(("ArcSet", self._arcs))

    def __repr__(self) -> str:
        inner = ", ".join(f"[{lo:.6g}, {hi:.6g}]" for lo, hi in self._arcs)
        return f"ArcSet({inner})"


def _wrap_touch(
    a: tuple[tuple[float, float], ...], b: tuple[tuple[float, float], ...]
) -> list[tuple[float, float]]:
    """Points where a piece of one set ending at 2*pi meets a piece of the other starting at 0
    (the pieces are sorted and disjoint: only the last can end at 2*pi, the first start at 0)."""
    if not a or not b:
        return []
    a_end, a_start = a[-1][1] >= TAU - ATOL, a[0][0] <= ATOL
    b_end, b_start = b[-1][1] >= TAU - ATOL, b[0][0] <= ATOL
    if (a_end and b_start) or (a_start and b_end):
        return [(0.0, 0.0)]
    return []


_EMPTY_INTERVALS = IntervalSet()
_REAL_LINE = IntervalSet([(-math.inf, math.inf)])
_EMPTY_ARCS = ArcSet()
_FULL_CIRCLE = ArcSet([(0.0, TAU)])
