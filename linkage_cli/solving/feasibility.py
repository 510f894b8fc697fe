"""Whether one equation has a solution within the joints' limits, and one such solution.

``feasible`` decides it exactly: the *boxes* (each slot's solution set met with its
limit) are empty somewhere, or no limit binds, or a verified configuration within
the limits is found (sampling and descents), or every *stratum* (the binding
limited vertices pinned at ends of their limits, paper §6) is refuted in closed
form.  ``witness`` constructs a solution within the limits (§3's constructive
procedure), polished and verified.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator

from ..geometry.equation import SIDE_ATOL, Equation
from ..geometry.polygon import polygon_closes
from ..geometry.solution_sets import closes, exterior_range, vertex_set
from . import strata
from .limits import (
    Box,
    Limits,
    Slot,
    pin_slot,
    rigid_feasible,
    slot_key,
    slot_limit,
    slot_named,
    slot_set,
    slots,
    split_compound,
    vertex_limit,
)
from .sampling import (
    descend,
    sample_solutions,
)


def slot_boxes(eq: Equation, limits: Limits) -> list[Box] | None:
    """``(S_k, L_k, S_k & L_k)`` of every slot (``slots``), or None when some
    ``S_k & L_k`` is empty."""
    if not closes(eq):
        return None
    boxes = []
    for slot in slots(eq):
        s = slot_set(eq, slot)
        lim = slot_limit(eq, slot, limits)
        both = s if lim.is_full() else s & lim
        if both.is_empty():
            return None
        boxes.append((s, lim, both))
    return boxes


def binding_slots(boxes: list[Box]) -> list[int]:
    """Slots whose limit actually cuts their solution set."""
    return [k for k, (s, lim, both) in enumerate(boxes) if both != s]


def feasible(eq: Equation, limits: Limits, descents: bool = True) -> bool:
    """Whether the equation has a solution with every variable within its limits.

    Exact decision (see module docstring).  With a binding vertex i, a
    solution exists iff the projection onto i meets L_i; that closed set, if
    non-empty, contains one of its boundary points, which is either an end
    point of L_i or an end point of S_i in some stratum.  Each such point is
    pinned and decided recursively (pinned equations have fewer variables).
    Descents (``_evidence``) are tried first at the top only: where they find
    nothing, the pinned equations of the search are at the edges of the limits
    and descents there found nothing either (measured on the 7-joint loop).
    """
    if eq.n == 0:
        return rigid_feasible(eq, limits)
    configurations = eq.triangle_configurations
    if configurations is not None:
        return bool(within_limits(eq, configurations, limits))
    boxes = slot_boxes(eq, limits)
    if boxes is None:
        return False
    binding = binding_slots(boxes)
    if not binding or (descents and len(_evidence(eq, boxes))):
        return True
    if _greedy_proof(eq, limits, boxes):
        return True
    places = slots(eq)
    for k, (_, _, both) in enumerate(boxes):
        if both.is_finite_points():
            return any(feasible(pin_slot(eq, places[k], lo), limits, False) for lo, _ in both)
    i = min(binding, key=lambda k: len(boxes[k][1].endpoints()))
    s_i, lim_i, _ = boxes[i]
    for e in lim_i.endpoints():
        if s_i.contains(e) and feasible(pin_slot(eq, places[i], e), limits, False):
            return True
    key = slot_key(eq, places[i])
    others = [slot_key(eq, places[k]) for k in binding if k != i]
    walked: Iterable[Equation] = each_stratum(eq, limits, others)
    batch = strata_batch(eq, limits, others)
    if batch is not None:
        for _, check in batch.ends(i, boxes[i][2]):
            if check is None:  # a rigid triangle's configuration within every limit
                return True
            stratum, st, end, _, _ = check
            if feasible(pin_slot(stratum, st, end), limits, False):
                return True
        walked = batch.walked
    for stratum in walked:
        si = slot_named(stratum, key)
        if si is None:
            continue
        for c in slot_set(stratum, si).endpoints():
            if slot_limit(stratum, si, limits).contains(c) and feasible(
                pin_slot(stratum, si, c), limits, False
            ):
                return True
    return False


def within_limits(eq: Equation, configurations, limits: Limits) -> list[tuple[float, ...]]:
    """The configurations (vertex angles of ``eq``) whose every angle is within its limit
    (a vertex ``v = s*q + c`` of one variable: ``q = s*(v - c)`` within q's limit)."""
    return [angles for angles in configurations
            if all(_angle_within(eq, k, v, limits) for k, v in enumerate(angles))]


def _angle_within(eq: Equation, k: int, angle: float, limits: Limits) -> bool:
    vertex = eq.vertices[k]
    if len(vertex.terms) != 1:
        return vertex_limit(eq, k, limits).contains(angle)
    ((name, sign),) = vertex.terms
    lim = limits.get(name)
    return lim is None or lim.contains(sign * (angle - vertex.const))


def may_hold(eq: Equation, limits: Limits) -> bool:
    """False when ``eq`` surely has no solution within the limits: a rigid triangle
    none of whose configurations is within them, or some vertex (or slide) whose
    solution set misses its limit (``slot_boxes``, or ``_sets_meet_limits``)."""
    configurations = eq.triangle_configurations
    if configurations is not None:
        return bool(within_limits(eq, configurations, limits))
    if eq.planar or eq.has_slides or any(side >= math.pi - SIDE_ATOL for side in eq.sides):
        return slot_boxes(eq, limits) is not None
    return _sets_meet_limits(eq, limits)


def _sets_meet_limits(eq: Equation, limits: Limits) -> bool:
    """Whether a spherical polygon (no slides, no side of pi) closes and every
    vertex's solution set meets its limit; ``slot_boxes(eq, limits) is not None``
    without building the sets.

    With ``S_k = {inner <= |v| <= outer}`` and the vertex ``v = s*q + c`` of one
    variable, S_k meets ``s*L_q + c`` iff L_q meets ``[d - outer, d - inner]`` or
    ``[d + inner, d + outer]``, ``d = -s*c`` (as ``q = s*(v - c)``).
    """
    if not polygon_closes(eq.sides):
        return False
    for k, vertex in enumerate(eq.vertices):
        reach = exterior_range(eq, k)
        if reach is None:
            return False
        inner, outer = reach
        if len(vertex.terms) != 1:
            if (vertex_set(eq, k) & vertex_limit(eq, k, limits)).is_empty():
                return False
            continue
        ((name, sign),) = vertex.terms
        lim = limits.get(name)
        if lim is None:
            continue
        d = -sign * vertex.const
        if not (lim.meets_arc(d - outer, d - inner) or lim.meets_arc(d + inner, d + outer)):
            return False
    return True


#: fewest vertices for which Gauss-Newton descents are tried (with four they, like
#: samples, cost more than the exact searches they spare: measured on the six-bar
#: and cyclohexane)
DESCENT_VERTICES = 5


def descends(eq: Equation) -> bool:
    """Whether Gauss-Newton descents are tried: spherical equations without slides
    of DESCENT_VERTICES or more vertices (smaller ones rarely profit)."""
    return not eq.planar and not eq.has_slides and eq.n >= DESCENT_VERTICES


def _evidence(eq: Equation, boxes: list[Box]):
    """Verified solutions within the limits tried before the exact decision: Gauss-Newton
    descents (``sampling.descend``) where ``descends``, else none.  (Random samples
    are rarely within every limit: about 1 in 150 in a 7-joint loop.)"""
    if not descends(eq):
        return ()
    return descend(eq.sides, [both for _, _, both in boxes], [lim for _, lim, _ in boxes],
                   enough=1)


def sampled_solutions(eq: Equation, limits: Limits, count: int) -> list[dict[str, float]]:
    """Verified solutions within the limits drawn at random (``sampling``), as the
    variables' values; none for planar equations, slides and fewer than four vertices."""
    boxes = slot_boxes(eq, limits)
    if boxes is None or eq.planar or eq.has_slides or eq.n < 4:
        return []
    rows = sample_solutions(eq.sides, [both for _, _, both in boxes],
                            [lim for _, lim, _ in boxes], count)
    out = []
    for row in rows:
        values: dict[str, float] = {}
        for vertex, angle in zip(eq.vertices, row):
            values.update(split_compound(vertex.terms, float(angle) - vertex.const, limits))
        out.append(values)
    return out


def _greedy_proof(eq: Equation, limits: Limits, boxes) -> bool:
    """True when pinning binding vertices at the middle of their boxes reaches an
    equation whose limits no longer bind (then every solution of it is within
    the limits: a proof of feasibility).  False proves nothing."""
    current = eq
    while True:
        binding = binding_slots(boxes)
        if not binding:
            return True
        k = min(binding, key=lambda i: boxes[i][2].measure())
        current = pin_slot(current, slots(current)[k], boxes[k][2].midpoint_of_largest())
        if current.n == 0:
            return rigid_feasible(current, limits)
        boxes = slot_boxes(current, limits)
        if boxes is None:
            return False


#: fewest vertices for which the strata of the candidates, and of a feasibility
#: search, are built at once (``strata.Batch``) instead of one at a time.  With
#: fewer they are too few to pay for numpy (cyclohexane's solve takes 15 % more
#: instructions when four-vertex equations batch theirs); a search gives up
#: stopping at its first stratum that succeeds, which pays where strata are many
#: (in (ii)'s proofs that a gap is out, 8 ms instead of 11)
BATCH_VERTICES = 6


def strata_batch(eq: Equation, limits: Limits, keys: list[str]) -> strata.Batch | None:
    """``each_stratum`` at once (``strata.Batch``), the rows that leave the batch walked;
    None below BATCH_VERTICES or where the batch does not apply."""
    if eq.n < BATCH_VERTICES or not strata.applies(eq):
        return None
    return strata.Batch(eq, limits, keys, lambda parent, slot, value, rest: (
        pinned_strata(parent, limits, slot, value, rest)))


def each_stratum(eq: Equation, limits: Limits, keys: list[str]) -> Iterator[Equation]:
    """``eq`` and every equation obtained by pinning a subset of the vertices named
    by ``keys`` at end points of their limits, skipping those with no solution
    inside the limits (``may_hold``: their refinements have none either).  A rigid
    triangle is not refined: pinning one of its vertices keeps a subset of its
    configurations and adds no end point."""
    yield eq
    if eq.triangle_configurations is not None:
        return
    for idx, key in enumerate(keys):
        slot = slot_named(eq, key)
        if slot is None:
            continue
        s = slot_set(eq, slot)
        for e in slot_limit(eq, slot, limits).endpoints():
            if s.contains(e):
                yield from pinned_strata(eq, limits, slot, e, keys[idx + 1 :])


def pinned_strata(eq: Equation, limits: Limits, slot: Slot, value: float,
                   keys: list[str]) -> Iterator[Equation]:
    """``each_stratum`` of ``eq`` pinned at ``value``, or none when it surely has no
    solution within the limits."""
    pinned = pin_slot(eq, slot, value)
    if pinned.n == 0:
        if rigid_feasible(pinned, limits):
            yield pinned
    elif may_hold(pinned, limits):
        yield from each_stratum(pinned, limits, keys)
