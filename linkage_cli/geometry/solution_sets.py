"""The closed-form solution set of one vertex of an equation (method notes §3), of one
slide of a planar equation (§8b), and whether an equation closes at all.

With the other vertices free, vertex k between sides a and b takes exactly the
angles at which the diagonal across it, ``cos d = ca cb - sa sb cos v``, lies in the
closure range of the other sides (``polygon.closure_range``): one or two arcs,
from the half-angle form of that law (``polygon.half_angle_bound``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import lru_cache

from . import planar as plane
from .arcs import TAU, ArcSet, IntervalSet
from .equation import SIDE_ATOL, Equation
from .polygon import CLOSURE_ATOL, closure_range, half_angle_bound, polygon_closes


def closes(eq: Equation) -> bool:
    """Whether the equation has a solution (all variables free)."""
    if eq.n == 0:
        return eq.rigid_closes
    if eq.has_slides and eq.n > 0:
        return not slide_set(eq, next(k for k, sl in enumerate(eq.slides) if sl)).is_empty()
    if eq.n == 1:
        return eq.sides[0] == 0.0
    if eq.planar:
        return plane.polygon_closes(eq.sides)
    return polygon_closes(eq.sides)


def vertex_set_from_sides(a: float, b: float, others: Sequence[float],
                          planar: bool = False) -> ArcSet:
    """The set of exterior angles v at a vertex between sides a and b.

    The remaining sides plus the diagonal psi(v) must close: psi in
    ``J = closure_range(others)``.  Since psi decreases in |v| on [0, pi],
    ``psi >= j1`` iff ``|v| <= v(j1)`` and ``psi <= j2`` iff ``|v| >= v(j2)``,
    with ``v(j) = 2 atan2(sqrt(m), sqrt(p))`` (see ``half_angle_bound``, and
    ``planar.half_angle_bound`` for the cosine law in the plane).
    The result is empty, the full circle, an arc centred on 0 or on pi, two
    arcs symmetric about 0, or isolated values.
    """
    if planar:
        j1, j2 = plane.closure_range(others)
        bound = plane.half_angle_bound
    else:
        j1, j2 = closure_range(others)
        bound = half_angle_bound
        if a >= math.pi - SIDE_ATOL or b >= math.pi - SIDE_ATOL:
            return _vertex_set_beside_half_turn(a, b, j1, j2)
    return _vertex_set_from_reach(a, b, j1, j2, bound)


def _exterior_range(a: float, b: float, j1: float, j2: float,
                    bound) -> tuple[float, float] | None:
    """``(inner, outer)``: the angles v whose diagonal across sides (a, b) lies in
    [j1, j2] (j2 may be inf) are those with ``inner <= |v| <= outer``; None when
    there are none."""
    outer = math.pi  # |v| <= outer, from psi >= j1
    m, p = bound(a, b, j1)
    if m < 0.0:
        return None
    if p > 0.0:
        outer = 2.0 * math.atan2(math.sqrt(m), math.sqrt(p))
    inner = 0.0  # |v| >= inner, from psi <= j2
    m, p = bound(a, b, j2) if math.isfinite(j2) else (0.0, 1.0)
    if p < 0.0:
        return None
    if m > 0.0:
        inner = 2.0 * math.atan2(math.sqrt(m), math.sqrt(p))
    if inner > outer:
        return None
    return inner, outer


def _vertex_set_from_reach(a: float, b: float, j1: float, j2: float, bound) -> ArcSet:
    """Angles v whose diagonal across sides (a, b) lies in [j1, j2] (j2 may be inf)."""
    return _set_of_range(_exterior_range(a, b, j1, j2, bound))


def _set_of_range(reach: tuple[float, float] | None) -> ArcSet:
    """``{v : inner <= |v| <= outer}`` for ``reach = (inner, outer)`` (None: empty)."""
    if reach is None:
        return ArcSet.empty()
    inner, outer = reach
    if inner <= 0.0 and outer >= math.pi:
        return ArcSet.full()
    if inner <= 0.0:
        return ArcSet._of_floats([(-outer, outer)])
    if outer >= math.pi:
        return ArcSet._of_floats([(inner, TAU - inner)])
    return ArcSet._of_floats([(inner, outer), (-outer, -inner)])


def _vertex_set_beside_half_turn(a: float, b: float, j1: float, j2: float) -> ArcSet:
    """A spherical side of pi: the diagonal is pi - (other side) whatever v is."""
    if a >= math.pi - SIDE_ATOL and b >= math.pi - SIDE_ATOL:
        psi = 0.0
    elif a >= math.pi - SIDE_ATOL:
        psi = math.pi - b
    else:
        psi = math.pi - a
    ok = j1 - CLOSURE_ATOL <= psi <= j2 + CLOSURE_ATOL
    return ArcSet.full() if ok else ArcSet.empty()


def exterior_range(eq: Equation, k: int) -> tuple[float, float] | None:
    """``(inner, outer)`` with ``S_k = {v : inner <= |v| <= outer}`` for a vertex of a
    spherical equation without slides between two sides shorter than pi (None when
    S_k is empty); the numbers ``vertex_set`` builds its arcs from.  Kept on the
    equation: pruning a stratum asks for them before its sets are built."""
    known = eq.exterior_ranges
    if k in known:
        return known[k]
    sides = eq.sides
    before = (k - 1) % len(sides)
    others = [side for i, side in enumerate(sides) if i != k and i != before]
    j1, j2 = closure_range(others)
    found = known[k] = _exterior_range(sides[before], sides[k], j1, j2, half_angle_bound)
    return found


def vertex_set(eq: Equation, k: int) -> ArcSet:
    """``S`` of the angle of vertex k: every value for which the equation closes."""
    known = eq.vertex_sets
    found = known[k]
    if found is None:
        found = known[k] = _vertex_set(eq, k)
    return found


def _vertex_set(eq: Equation, k: int) -> ArcSet:
    n = eq.n
    if eq.has_slides:
        return _vertex_set_with_slides(eq, k)
    if n == 1:
        return ArcSet.point(0.0) if eq.sides[0] == 0.0 else ArcSet.empty()
    a = eq.sides[k - 1]
    b = eq.sides[k]
    if not eq.planar and a < math.pi - SIDE_ATOL and b < math.pi - SIDE_ATOL:
        return _set_of_range(exterior_range(eq, k))
    others = tuple(eq.sides[i] for i in range(n) if i != k and i != (k - 1) % n)
    return _cached_vertex_set(a, b, others, eq.planar)


@lru_cache(maxsize=1 << 16)
def _cached_vertex_set(a: float, b: float, others: tuple[float, ...], planar: bool) -> ArcSet:
    """``vertex_set_from_sides``, kept: the same sides recur across strata and blocks.
    Only planar equations and sides of pi come here; the other spherical vertices
    build their sets from the exterior ranges kept on the equation (``_vertex_set``)."""
    return vertex_set_from_sides(a, b, others, planar)


def _reach_of_others(eq: Equation, skip: set[int]) -> tuple[float, float]:
    """``planar.chain_reach`` of the sides not in ``skip``."""
    others = [k for k in range(eq.n) if k not in skip]
    lengths = [eq.sides[k] for k in others if eq.slide(k) is None]
    offsets = [eq.slides[k].offset for k in others if eq.slide(k) is not None]
    return plane.chain_reach(lengths, offsets)


def _vertex_set_with_slides(eq: Equation, k: int) -> ArcSet:
    """``S`` of vertex k of a planar polygon with slides (``planar.vertex_beside_slide``).

    With no slide beside the vertex the fixed-side formula applies with the reach
    of the others (unbounded when a slide is among them); between two slides
    every angle is the limit of closing ones (taken as the full circle).
    """
    n = eq.n
    before, after = eq.slide((k - 1) % n), eq.slide(k)
    if n == 1:
        return ArcSet.point(0.0) if abs(after.offset) <= SIDE_ATOL else ArcSet.empty()
    j1, j2 = _reach_of_others(eq, {(k - 1) % n, k})
    if before is not None and after is not None:
        return ArcSet.full()
    if before is not None:
        return ArcSet(plane.vertex_beside_slide(before.offset, eq.sides[k], j2, True))
    if after is not None:
        return ArcSet(plane.vertex_beside_slide(after.offset, eq.sides[k - 1], j2, False))
    return _vertex_set_from_reach(eq.sides[k - 1], eq.sides[k], j1, j2, plane.half_angle_bound)


def slide_set(eq: Equation, k: int) -> IntervalSet:
    """Lengths (``const + sum(s*q)``) slide k takes over all solutions: its chord
    ``sqrt(h^2 + l^2)`` spans what the other sides can (``planar.slide_lengths``)."""
    slide = eq.slides[k]
    if eq.n == 0:
        return IntervalSet.point(0.0) if eq.rigid_closes else IntervalSet.empty()
    if eq.n == 1:
        return IntervalSet.point(0.0) if abs(slide.offset) <= SIDE_ATOL else IntervalSet.empty()
    j1, j2 = _reach_of_others(eq, {k})
    return IntervalSet(plane.slide_lengths(slide.offset, j1, j2))
