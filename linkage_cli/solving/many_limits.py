"""One equation with many limited vertices: each projection bracketed, without strata.

The exact projection (``propagation``) enumerates strata, every subset of the binding
limited vertices pinned at ends of their limits: 2^n of them, a million for a loop of
20 joints every one limited.  Here each projection P_k (the values of vertex k's
variable that extend to a solution within every limit L) is bracketed instead:

- **outer** ``O_k = L_k & S_k``, S_k the variable's solution set without limits (closed
  form, ``project(eq, {}, k)``); where that is not yet proved tight, also cut by the
  projections with only two limits, ``L_i`` and ``L_k`` (``solve_some``, four strata
  each).  Dropping limits only widens a projection, so ``P_k`` is inside every one.
- **inner** ``I_k``: from a verified configuration c, free k and FREED others (those
  with the most room to their limits), pin the rest at c's values.  The pinned
  equation has FREED + 1 vertices; its exact projection onto k under their limits is
  reachable, every value of it (a solution of the pinned equation within those limits
  is, with c's pinned values, a solution of the whole within every limit).  From a
  configuration at each end of ``I_k`` inside ``O_k`` (the pinned equation's witness
  there) the same is done with other vertices freed: a continuation, at most
  ATTEMPTS configurations per variable.

``I_k <= P_k <= O_k``: where ``I_k`` covers ``O_k``, ``P_k = O_k`` exactly (proved);
elsewhere ``O_k`` is an outer enclosure whose arcs hold the verified values of
``I_k``.  The cost is polynomial: per variable, ATTEMPTS small projections and at
most n - 1 two-limit ones.  On the 20-joint loop of ``benchmarks/families.py`` every
set is proved in about 0.3 s, where the strata would take hours; on 10 joints in
0.06 s instead of 0.6 s, which is why the solver tries it first from 8 limits on
(``solver.BRACKET_FROM``).
"""

from __future__ import annotations

import math
import random
from collections.abc import Mapping
from dataclasses import dataclass

from ..geometry.arcs import ATOL, ArcSet
from ..geometry.equation import Equation
from . import box_exclusion, budget
from .feasibility import sampled_solutions
from .limits import arc_limited
from .polish import ACCEPT, polish
from .propagation import project, solve_some
from .witness import witness

#: vertices freed beside the projected one: three leave the pinned equation one degree
#: of freedom, as the projection needs
FREED = 3
#: configurations the continuation starts from, per variable
ATTEMPTS = 16
#: verified configurations drawn to start from
STARTS = 64


@dataclass(frozen=True)
class Bracket:
    """Each variable's outer enclosure, the variables proved exact (inner covers outer),
    the verified inner sets, and the verified configurations met (the first: the witness)."""

    outer: dict[str, ArcSet]
    proved: frozenset[str]
    inner: dict[str, ArcSet]
    configurations: tuple[dict[str, float], ...]


def applies(eq: Equation) -> bool:
    """Whether ``eq`` can be bracketed: no slides, and a variable of its own per vertex."""
    return (not eq.has_slides and all(len(v.terms) == 1 for v in eq.vertices)
            and len(set(eq.variables)) == eq.n)


def bracket(eq: Equation, limits: Mapping[str, ArcSet]) -> Bracket | None:
    """Every variable's projection bracketed (module docstring).  When no verified
    configuration within the limits is found to start from, the outer sets alone: if
    one is empty the equation has no solution within the limits (a proof: every set
    empty, ``configurations`` empty); else None (nothing is proved)."""
    if any(limits[q].is_empty() for q in eq.variables):
        return _nothing(eq.variables)
    fixed = {q: limits[q].arcs[0][0] for q in eq.variables
             if limits[q].is_finite_points() and len(limits[q]) == 1}
    free_eq = eq.pin(fixed) if fixed else eq
    names = list(free_eq.variables)
    lim = {q: limits[q] for q in names}
    budget.stage(f"bracketing an equation of {len(names)} vertices, {arc_limited(eq, limits)} "
                 "limited: verified configurations")
    starts = _starts(free_eq, lim)
    outer = {q: lim[q] & project(free_eq, {}, q) for q in names}
    if not starts:
        return _empty(free_eq, lim, outer, eq.variables)
    inner: dict[str, ArcSet] = {}
    met: list[dict[str, float]] = list(starts)
    for done, k in enumerate(names):
        budget.stage(f"bracketing an equation of {len(names)} vertices: inner set of {k} "
                     f"({done + 1} of {len(names)})")
        inner[k] = _inner(free_eq, lim, k, outer[k], starts, met)
    for done, k in enumerate(names):
        if not _covers(inner[k], outer[k]):
            budget.stage(f"bracketing an equation of {len(names)} vertices: outer set of {k} "
                         f"({done + 1} of {len(names)})")
            outer[k] = _tightened(free_eq, outer, k)
    proved = frozenset(q for q in names if _covers(inner[q], outer[q]))
    point = {q: ArcSet.point(v) for q, v in fixed.items()}
    configs = tuple({**fixed, **c} for c in met)
    return Bracket({**outer, **point}, proved | frozenset(fixed), {**inner, **point}, configs)


def _empty(eq: Equation, limits: Mapping[str, ArcSet], outer: dict[str, ArcSet],
           variables) -> Bracket | None:
    """The proof that ``eq`` has no solution within the limits: the loop product bounded
    away from closing over the box of limits (``box_exclusion``), or an outer set (cut by
    the two-limit projections) empty; else None."""
    if box_exclusion.excluded(eq, limits):
        return _nothing(variables)
    for q in eq.variables:
        if not outer[q].is_empty():
            outer[q] = _tightened(eq, outer, q)
        if outer[q].is_empty():
            return _nothing(variables)
    return None


def _nothing(variables) -> Bracket:
    """The bracket of an equation proved to have no solution within the limits."""
    nothing = {v: ArcSet.empty() for v in variables}
    return Bracket(nothing, frozenset(variables), nothing, ())


def _covers(inner: ArcSet, outer: ArcSet) -> bool:
    """Whether the inner set holds the outer one: what the outer has beyond it is at most
    slivers of ATOL against it (rounding at a shared end), never an isolated value."""
    return all(hi - lo <= ATOL and inner.contains(lo, 2 * ATOL) and inner.contains(hi, 2 * ATOL)
               for lo, hi in outer.difference(inner).arcs)


def _starts(eq: Equation, limits: Mapping[str, ArcSet]) -> list[dict[str, float]]:
    """Verified configurations within the limits: closed-form samples (spherical), else
    Gauss-Newton from the middle of the limits and from seeded random points in them."""
    found = [c for c in sampled_solutions(eq, limits, STARTS) if _verified(eq, limits, c)]
    if found:
        return found
    rng = random.Random(0)
    for attempt in range(STARTS // 4):
        start = {q: _point_in(limits[q], rng, middle=attempt == 0) for q in eq.variables}
        c = polish([eq], start, {}, limits)
        if c is not None and _verified(eq, limits, c):
            return [c]
    return []


def _point_in(arcs: ArcSet, rng: random.Random, middle: bool) -> float:
    lo, hi = max(arcs.arcs, key=lambda a: a[1] - a[0]) if not arcs.is_full() else (0.0, 2 * math.pi)
    return 0.5 * (lo + hi) if middle else rng.uniform(lo, hi)


def _verified(eq: Equation, limits: Mapping[str, ArcSet], c: Mapping[str, float]) -> bool:
    """The configuration closes the equation (to polish's ACCEPT) within every limit."""
    return eq.residual(c) < ACCEPT and all(limits[q].contains(c[q]) for q in eq.variables)


def _room(limits: ArcSet, value: float) -> float:
    """How far ``value`` is from the nearest end of its arc of ``limits``."""
    if limits.is_full():
        return math.inf
    return min((min(value - lo, hi - value) for lo, hi in limits.arcs
                if ArcSet.closed(lo, hi).contains(value)), default=0.0)


def _inner(eq: Equation, limits: Mapping[str, ArcSet], k: str, outer: ArcSet,
           starts: list[dict[str, float]], met: list[dict[str, float]]) -> ArcSet:
    """The continuation of the module docstring for variable k: the union of the exact
    projections onto k of pinned equations, each freeing k and FREED or more others.
    It goes on from the configurations at the inner set's ends first, then from the
    starts whose k lies outside it (another arc of the projection)."""
    covered = ArcSet.empty()
    at_ends: list[dict[str, float]] = []
    samples = list(starts)
    ends_tried: list[float] = []
    aimed: list[float] = []  # gaps' middles Gauss-Newton was aimed at
    attempts = 0
    while attempts < ATTEMPTS and not _covers(covered, outer):
        if at_ends:
            c = at_ends.pop(0)
        else:
            c = next((s for s in samples if not covered.contains(s[k])), None)
            if c is not None:
                samples.remove(c)
            else:
                c = _across_gap(eq, limits, k, outer.difference(covered), met, aimed)
                if c is None:
                    break
        attempts += 1
        others = sorted((q for q in eq.variables if q != k),
                        key=lambda q: (-_room(limits[q], c[q]), q))
        for freed in _choices(others):
            pinned = eq.pin({q: c[q] for q in others if q not in freed})
            sub = {q: limits[q] for q in (k, *freed)}
            grown = covered | solve_some(pinned, sub, [k])[k]
            if grown == covered:
                continue
            covered = grown
            for end in covered.endpoints():
                if _is_end_of(outer, end) or any(
                        abs(math.remainder(end - e, 2 * math.pi)) <= ATOL for e in ends_tried):
                    continue
                ends_tried.append(end)
                found = _configuration_at(pinned, sub, k, end, c)
                if found is not None and _verified(eq, limits, found):
                    met.append(found)
                    at_ends.append(found)
            break
    return covered


def _across_gap(eq: Equation, limits: Mapping[str, ArcSet], k: str, gaps: ArcSet,
                met: list[dict[str, float]], aimed: list[float]) -> dict[str, float] | None:
    """A verified configuration with k in a gap of the inner set (its middle; the widest
    gaps first, each once), by Gauss-Newton from the configuration met nearest it: where
    every freed choice folds short of the truth (other joints at their limits: a
    corner), the continuation goes on from there.  None when no gap gives one."""
    for lo, hi in sorted(gaps.arcs, key=lambda a: a[0] - a[1]):
        target = 0.5 * (lo + hi)
        if any(abs(target - t) <= ATOL for t in aimed):
            continue
        aimed.append(target)
        start = min(met, key=lambda c: abs(math.remainder(c[k] - target, 2 * math.pi)))
        found = polish([eq], start, {k: target}, limits)
        if found is not None and _verified(eq, limits, found):
            met.append(found)
            return found
    return None


def _choices(others: list[str]) -> list[list[str]]:
    """The vertices to free, in turn, until one grows the inner set: the FREED with the most
    room, the next FREED, the FREED + 1 with the most room (a pinned equation of two
    degrees of freedom reaches past folds of one), and every other one of the first 2 FREED."""
    picks = [others[:FREED], others[FREED:2 * FREED], others[:FREED + 1],
             others[:2 * FREED:2]]
    return [p for i, p in enumerate(picks) if len(p) >= FREED and p not in picks[:i]]


def _is_end_of(arcs: ArcSet, x: float) -> bool:
    return any(abs(math.remainder(x - e, 2 * math.pi)) <= ATOL for e in arcs.endpoints())


def _configuration_at(pinned: Equation, sub: Mapping[str, ArcSet], k: str, value: float,
                      c: Mapping[str, float]) -> dict[str, float] | None:
    """A configuration of the pinned equation with k at ``value`` within ``sub``, completed
    by c's pinned values; None where the construction fails (rounding at a fold)."""
    rest = {q: lim for q, lim in sub.items() if q != k}
    found = witness(pinned.pin({k: value}), rest)
    return None if found is None else {**c, **found, k: value}


def _tightened(eq: Equation, outer: Mapping[str, ArcSet], k: str) -> ArcSet:
    """k's outer set cut by its projections with one other limit at a time (each under
    the others' outer sets, themselves enclosures)."""
    tight = outer[k]
    for i in eq.variables:
        if i == k or outer[i].is_full():
            continue
        tight = tight & solve_some(eq, {i: outer[i], k: tight}, [k])[k]
        if tight.is_empty():
            break
    return tight
