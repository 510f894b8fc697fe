"""The slots of one equation (its vertices' angles and its slides' lengths) and their
limits under the joints' limits.

The angle of a vertex ``v = sum(s*q) + c`` is limited to the Minkowski sum of
``s*L_q``, shifted by c (``vertex_limit``); a slide's length likewise
(``slide_limit``).  A *slot* is ``("v", k)`` or ``("s", k)``.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import lru_cache

from ..geometry import solution_sets
from ..geometry.arcs import ArcSet, IntervalSet, wrap_angle
from ..geometry.equation import Equation
from ..geometry.solution_sets import slide_set, vertex_set

Limits = Mapping[str, ArcSet | IntervalSet]
Slot = tuple[str, int]  # ("v", k): the angle of vertex k; ("s", k): the length of slide k
PointSet = ArcSet | IntervalSet


def slots(eq: Equation) -> list[Slot]:
    """The equation's variable places: its vertices, then its slides."""
    if eq.n == 0:
        return []
    return [("v", k) for k in range(eq.n)] + [("s", k) for k, sl in enumerate(eq.slides) if sl]


def slot_key(eq: Equation, slot: Slot) -> str:
    """A variable of the slot: it names the slot across pinnings."""
    kind, k = slot
    return (eq.vertices[k] if kind == "v" else eq.slides[k]).variables[0]


def slot_named(eq: Equation, key: str) -> Slot | None:
    if eq.n == 0:
        return None
    if eq.slides:
        k = eq.slide_of(key)
        if k is not None:
            return ("s", k)
    k = eq.vertex_index.get(key)
    return None if k is None else ("v", k)


def slot_set(eq: Equation, slot: Slot) -> PointSet:
    kind, k = slot
    return vertex_set(eq, k) if kind == "v" else slide_set(eq, k)


def slot_limit(eq: Equation, slot: Slot, limits: Limits) -> PointSet:
    kind, k = slot
    return vertex_limit(eq, k, limits) if kind == "v" else slide_limit(eq, k, limits)


def pin_slot(eq: Equation, slot: Slot, value: float) -> Equation:
    kind, k = slot
    return eq.pin_vertex(k, value) if kind == "v" else eq.pin_slide(k, value)


def slide_limit(eq: Equation, k: int, limits: Limits) -> IntervalSet:
    """Limit of the length of slide k: ``c + s * L_q``."""
    slide = eq.slides[k]
    ((name, sign),) = slide.terms
    lim = limits.get(name)
    if lim is None or lim.is_full():
        return IntervalSet.real_line()
    return lim.scale(sign).shift(slide.const)


def arc_limited(eq: Equation, limits: Limits) -> int:
    """How many of the equation's variables are limited to arcs (neither the full circle
    nor fixed values): the limits whose strata a projection would enumerate."""
    return sum(1 for q in eq.variables
               if not limits[q].is_full() and not limits[q].is_finite_points())


def rigid_feasible(eq: Equation, limits: Limits) -> bool:
    """Whether an equation without vertices closes within the limits (a slide left
    in it must then have length 0)."""
    if not eq.rigid_closes:
        return False
    return all(slide_limit(eq, k, limits).contains(0.0) for k, sl in enumerate(eq.slides) if sl)


def vertex_limit(eq: Equation, k: int, limits: Limits) -> ArcSet:
    """Limit of the angle of vertex k: ``c + sum(s * L_q)`` (Minkowski sum)."""
    vertex = eq.vertices[k]
    if len(vertex.terms) == 1:  # most vertices: one variable's limit, turned
        ((name, sign),) = vertex.terms
        lim = limits.get(name)
        if lim is None or lim.is_full():
            return ArcSet.full()
        return _turned(lim, sign, vertex.const)
    signed = []
    for name, sign in vertex.terms:
        lim = limits.get(name)
        if lim is None or lim.is_full():
            return ArcSet.full()
        signed.append((sign, lim))
    return _signed_sum(tuple(signed)).shift(vertex.const)


@lru_cache(maxsize=1 << 14)
def _turned(lim: ArcSet, sign: int, const: float) -> ArcSet:
    """``sign * L + const`` (cached: a vertex keeps its constant in most strata)."""
    return lim.affine(sign, const)


@lru_cache(maxsize=4096)
def _signed_sum(signed: tuple[tuple[int, ArcSet], ...]) -> ArcSet:
    """``sum(s * L)`` over (s, L) pairs (cached: the same vertices recur across strata)."""
    total = ArcSet.point(0.0)
    for sign, lim in signed:
        total = total.minkowski_sum(lim.affine(sign, 0.0))
    return total


Box = tuple[PointSet, PointSet, PointSet]  # (S_k, L_k, S_k & L_k)


def split_compound(terms, total: float, limits: Limits) -> dict[str, float]:
    """Values of the variables of a compound vertex with ``sum(s*q) = total``, within limits."""
    values: dict[str, float] = {}
    remaining = total
    for idx, (q, s) in enumerate(terms):
        rest = ArcSet.point(0.0)
        for q2, s2 in terms[idx + 1 :]:
            rest = rest.minkowski_sum(limits.get(q2, ArcSet.full()).affine(s2, 0.0))
        own = limits.get(q, ArcSet.full())
        if idx == len(terms) - 1:
            value = wrap_angle(s * remaining)
        else:
            allowed = own & rest.negate().shift(remaining).affine(s, 0.0)
            value = allowed.midpoint_of_largest()
        values[q] = value
        remaining -= s * value
    return values


def clear_caches() -> None:
    """Empty the core's module-level caches (closed-form vertex sets of planar
    equations and sides of pi, turned limits, sums of limits): a solve after it runs
    as in a fresh process (benchmarks)."""
    solution_sets._cached_vertex_set.cache_clear()
    _turned.cache_clear()
    _signed_sum.cache_clear()


