"""One solution of an equation within the joints' limits: §3's constructive procedure.

Vertices are fixed one at a time, each at a value its exact projection under the
limits holds (``propagation.project_vertex``), so that the rest can still close; the
configuration is polished onto exact closure and accepted only when verified.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from itertools import islice

from ..geometry.arcs import ATOL, ArcSet
from ..geometry.equation import Equation
from .feasibility import binding_slots, feasible, slot_boxes
from .limits import Limits, split_compound
from .polish import polish
from .preference import preferred
from .propagation import INTERIOR_MARGIN, project_slot, project_vertex


def witness(eq: Equation, limits: Limits) -> dict[str, float] | None:
    """One solution within the limits, or None.

    When the exact construction fails and some limits are single values (fixed
    joints, or a value asked for) or arcs narrower than NARROW, a value that
    close to a flat (singular) configuration or an isolated solution is only
    known to rounding.  Then a rough solution is built
    with those values widened by a growing room (POLISH_ROOMS, starting at ATOL,
    the membership tolerance of arc sets) and polished by Gauss-Newton onto the
    exact values (for a narrow arc, its value nearest the rough one: hypothesis
    found an end point whose 8e-9 band the rough solutions all left); it is
    accepted only when it closes within every limit.  With
    no narrow limit, all limits are widened so (wider limits can still touch
    at an isolated configuration, where the construction meets rounding too).
    """
    found = _construct(eq, limits)
    if found is not None:
        return found
    narrow = {q: lim for q, lim in limits.items() if lim.measure() < NARROW}
    # without narrow limits, limits that touch at an isolated configuration: widen them all
    widen = narrow or {q: lim for q, lim in limits.items() if not lim.is_full()}
    for room in POLISH_ROOMS:
        rough = _construct(eq, {**limits, **{q: lim.widened(room) for q, lim in widen.items()}})
        if rough is None:
            continue
        targets = {q: _nearest(lim, rough[q]) for q, lim in narrow.items()}
        polished = polish([eq], rough, targets, limits)
        if polished is not None and all(lim.contains(polished[q]) for q, lim in limits.items()):
            return polished
    return None


def _nearest(lim: ArcSet, value: float) -> float:
    """The value of ``lim`` nearest ``value``: itself when inside, else an end point."""
    if lim.contains(value, 0.0):
        return value
    return min(lim.endpoints(), key=lambda e: lim.distance(e, value))


#: how far from asked-for values the rough configurations of the polishing fallback may be
POLISH_ROOMS = (ATOL, 1e-6, 1e-4, 1e-2)
#: the value a vertex free to turn fully takes in a witness: not 0 or pi, where
#: symmetric designs (parallelograms, equal sides) are flat and singular
GENERIC_ANGLE = 1.0
#: the values ``_constructions`` tries for such a vertex, GENERIC_ANGLE first
GENERIC_ANGLES = [GENERIC_ANGLE + k * math.pi / 2 for k in range(4)]
#: limits narrower than this are widened for the rough configuration of that fallback
NARROW = 1e-6


def _construct(eq: Equation, limits: Limits) -> dict[str, float] | None:
    """One solution within the limits (§3's constructive procedure), or None: the
    first of ``_constructions``."""
    return next(_constructions(eq, limits), None)


def _constructions(eq: Equation, limits: Limits) -> Iterator[dict[str, float]]:
    """Solutions within the limits by §3's constructive procedure, the first as it has
    always been built, then the other assembly branches (``_free_choices``).

    Vertices are fixed one at a time.  While some limit binds, the most
    constrained binding vertex goes to the middle of its box if the exact
    decision says that it, and values INTERIOR_MARGIN to either side, still
    extend to a solution (a value on the edge of the projection leaves an
    ill-conditioned, isolated rest), else to the middle of the longest arc of
    its exact projection.  Once no limit binds, any value of a
    solution set extends to a solution.  So no branch ever backtracks.
    """
    values: dict[str, float] = {}
    current = eq
    for k in [k for k, sl in enumerate(eq.slides) if sl]:  # slides first, while vertices remain
        if current.n == 0:
            break
        lengths = project_slot(current, limits, ("s", k))
        if lengths.is_empty():
            return
        length = lengths.midpoint_of_largest()
        slide = current.slides[k]
        ((q, sign),) = slide.terms
        values[q] = sign * (length - slide.const)
        current = current.pin_slide(k, length)
    yield from _vertices(current, limits, values)


def _vertices(current: Equation, limits: Limits, values: dict[str, float]
              ) -> Iterator[dict[str, float]]:
    if current.n == 0:
        if current.rigid_closes:
            yield values
        return
    boxes = slot_boxes(current, limits)
    if boxes is None:
        return
    binding = binding_slots(boxes)
    if binding:
        k = min(binding, key=lambda i: boxes[i][2].measure())
        angle = boxes[k][2].midpoint_of_largest()
        if not all(feasible(current.pin_vertex(k, angle + d), limits)
                   for d in (0.0, -INTERIOR_MARGIN, INTERIOR_MARGIN)):
            allowed = project_vertex(current, limits, k)
            if allowed.is_empty():
                return
            angle = allowed.midpoint_of_largest()
        angles = [angle]
    else:
        k = 0
        free = boxes[0][0]
        angles = GENERIC_ANGLES if free.is_full() else _free_choices(free)
    vertex = current.vertices[k]
    for angle in angles:
        yield from _vertices(current.pin_vertex(k, angle), limits, {
            **values, **split_compound(vertex.terms, angle - vertex.const, limits)})


#: at most this many arcs of a free vertex's set are tried (by ``_constructions``)
BRANCHES = 3


def _free_choices(free: ArcSet) -> list[float]:
    """Values of a vertex no limit binds: the middle of each arc of its set, longest
    first (the isolated values of a triangle's vertex are its two assembly branches),
    then the quarters and eighths of those arcs (a symmetric arc's middle can be
    another joint's fold, and a non-Grashof four-bar is crossed over most of its arc)."""
    arcs = sorted(free, key=lambda arc: arc[0] - arc[1])[:BRANCHES]  # longest first, stable
    middles = [0.5 * (lo + hi) for lo, hi in arcs]
    return middles + [lo + f * (hi - lo) for f in FRACTIONS for lo, hi in arcs if hi > lo]


#: where in an arc ``_free_choices`` tries values after its middle
FRACTIONS = (0.25, 0.75, 0.125, 0.375, 0.625, 0.875)


def preferred_witness(eq: Equation, limits: Limits) -> dict[str, float] | None:
    """Among the first CANDIDATES constructions, the one ``preference.preferred`` takes
    (uncrossed, away from folds and limits); else ``witness``."""
    found = preferred(islice(_constructions(eq, limits), CANDIDATES), [eq], limits)
    return found if found is not None else witness(eq, limits)


#: constructions compared by ``preferred_witness``
CANDIDATES = 16
