"""Spherical polygons by their sides: when they close (method notes §2, Theorem 1), and
the half-angle form of the cosine law for the diagonal across a vertex (§3).
Functions of the sides alone, shared by the equations' closure test, their vertex
sets and the closed forms of a rigid cut."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

#: slack of the closure inequalities (radians)
CLOSURE_ATOL = 1e-12
#: half-sums of sides this close to 0 or pi are exactly 0 or pi: half the closure slack, so
#: that a polygon the closure test accepts as (just) closing gets non-empty vertex sets
HALF_SUM_ATOL = CLOSURE_ATOL / 2


def closure_range(sides: Iterable[float]) -> tuple[float, float]:
    """Range ``[j1, j2]`` of the arc that closes a polygon with the given sides.

    Sides s_i in [0, pi] are reduced (``s -> pi - s`` for ``s > pi/2``, k of
    them); eq. 15 bounds the reduced closing side by
    ``phiM - sum(others) <= phi <= sum(phi_i)`` (clipped to [0, pi]); an odd k
    maps the range back through ``pi - phi``.  No sides: the range is [0, 0].
    """
    reduced = []
    flips = 0
    for s in sides:
        if s > math.pi / 2:
            reduced.append(math.pi - s)
            flips += 1
        else:
            reduced.append(s)
    if not reduced:
        return 0.0, 0.0
    total = math.fsum(reduced)
    biggest = max(reduced)
    lo = max(0.0, biggest - (total - biggest))
    hi = min(math.pi, total)
    if flips % 2:
        return math.pi - hi, math.pi - lo
    return lo, hi


def polygon_closes(sides: Sequence[float], tol: float = CLOSURE_ATOL) -> bool:
    """Whether sides in [0, pi] close into a spherical polygon (Theorem 1)."""
    if not sides:
        return True
    lo, hi = closure_range(sides[:-1])
    return lo - tol <= sides[-1] <= hi + tol


def half_angle_bound(a: float, b: float, j: float) -> tuple[float, float]:
    """``(m, p)`` with ``1 - cos v = 2m/(sin a sin b)``, ``1 + cos v = 2p/(sin a sin b)``.

    Here v is the exterior angle at which the diagonal ``psi(v)`` of the
    triangle (a, b) equals j (cosine law ``cos psi = cos a cos b - sin a sin b
    cos v``).  Products of sines instead of ``acos`` keep flat configurations
    exact: ``m = sin((a+b+j)/2) sin((a+b-j)/2)``,
    ``p = sin((j+a-b)/2) sin((j-a+b)/2)``; note ``m + p = sin a sin b``.
    Each half-sum h of sides in [0, pi] that is within HALF_SUM_ATOL of 0 or pi
    (up to the rounding of the sum) has sine exactly 0: this keeps flat
    configurations exact.  (Written out: this runs for every vertex of every stratum.)
    """
    pi, tol, sin = math.pi, HALF_SUM_ATOL, math.sin
    h = (a + b + j) / 2
    s1 = 0.0 if -tol <= h <= tol or -tol <= h - pi <= tol else sin(h)
    h = (a + b - j) / 2
    s2 = 0.0 if -tol <= h <= tol or -tol <= h - pi <= tol else sin(h)
    h = (j + a - b) / 2
    s3 = 0.0 if -tol <= h <= tol or -tol <= h - pi <= tol else sin(h)
    h = (j - a + b) / 2
    s4 = 0.0 if -tol <= h <= tol or -tol <= h - pi <= tol else sin(h)
    return s1 * s2, s3 * s4


