"""Exact projections of one rotation equation under joint limits (method notes §4).

Limits are arc sets on the equation's variables.  The angle of a vertex
``v = sum(s*q) + c`` is limited to the Minkowski sum of ``s*L_q``, shifted by c.

The key property (paper §6, Fig. 5): no local extremum of a variable over the
solution set lies inside the range given by its solution set.  Hence every
end point of the projection onto a vertex, with every limit respected, is an
end point of that vertex's solution set in an equation obtained by pinning
some subset of the *binding* limited vertices at end points of their limits
(a *stratum*) whose configuration there lies within all limits.
``project_vertex`` collects those candidates and decides each gap between
consecutive candidates: known to be in when a stratum strictly inside the
other limits continues into it, else by testing its midpoint with the exact
decision procedure ``feasible``.

A planar equation may also have a *slide* (a side of variable length, method
notes §8b).  Its variable is treated like a vertex's: a *slot* of the
equation with a solution set (an interval set of lengths instead of an arc
set of angles), a limit, and pinning; strata pin binding slides too.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from ..geometry import equation as equation_module
from ..geometry.arcs import ATOL, TAU, ArcSet, IntervalSet, wrap_angle
from ..geometry.equation import (
    SIDE_ATOL,
    Equation,
    closes,
    exterior_range,
    polygon_closes,
    slide_set,
    vertex_set,
)
from . import strata
from .polish import polish
from .sampling import (
    DESCENT_STARTS,
    descend,
    descend_within,
    sample_solutions,
    start_pieces,
)

Limits = Mapping[str, ArcSet | IntervalSet]
Slot = tuple[str, int]  # ("v", k): the angle of vertex k; ("s", k): the length of slide k
PointSet = ArcSet | IntervalSet


def slots(eq: Equation) -> list[Slot]:
    """The equation's variable places: its vertices, then its slides."""
    if eq.n == 0:
        return []
    return [("v", k) for k in range(eq.n)] + [("s", k) for k, sl in enumerate(eq.slides) if sl]


def _key(eq: Equation, slot: Slot) -> str:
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


def _boxes(eq: Equation, limits: Limits) -> list[Box] | None:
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


def _binding(boxes: list[Box]) -> list[int]:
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
        return bool(_within_limits(eq, configurations, limits))
    boxes = _boxes(eq, limits)
    if boxes is None:
        return False
    binding = _binding(boxes)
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
    key = _key(eq, places[i])
    others = [_key(eq, places[k]) for k in binding if k != i]
    walked: Iterable[Equation] = _strata(eq, limits, others)
    batch = _batch(eq, limits, others)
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


def _within_limits(eq: Equation, configurations, limits: Limits) -> list[tuple[float, ...]]:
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


def _may_hold(eq: Equation, limits: Limits) -> bool:
    """False when ``eq`` surely has no solution within the limits: a rigid triangle
    none of whose configurations is within them, or some vertex (or slide) whose
    solution set misses its limit (``_boxes``, or ``_sets_meet_limits``)."""
    configurations = eq.triangle_configurations
    if configurations is not None:
        return bool(_within_limits(eq, configurations, limits))
    if eq.planar or eq.has_slides or any(side >= math.pi - SIDE_ATOL for side in eq.sides):
        return _boxes(eq, limits) is not None
    return _sets_meet_limits(eq, limits)


def _sets_meet_limits(eq: Equation, limits: Limits) -> bool:
    """Whether a spherical polygon (no slides, no side of pi) closes and every
    vertex's solution set meets its limit; ``_boxes(eq, limits) is not None``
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


def _descends(eq: Equation) -> bool:
    """Whether Gauss-Newton descents are tried: spherical equations without slides
    of DESCENT_VERTICES or more vertices (smaller ones rarely profit)."""
    return not eq.planar and not eq.has_slides and eq.n >= DESCENT_VERTICES


def _evidence(eq: Equation, boxes: list[Box]):
    """Verified solutions within the limits tried before the exact decision: Gauss-Newton
    descents (``sampling.descend``) where ``_descends``, else none.  (Random samples
    are rarely within every limit: about 1 in 150 in a 7-joint loop.)"""
    if not _descends(eq):
        return ()
    return descend(eq.sides, [both for _, _, both in boxes], [lim for _, lim, _ in boxes],
                   enough=1)


def sampled_solutions(eq: Equation, limits: Limits, count: int) -> list[dict[str, float]]:
    """Verified solutions within the limits drawn at random (``sampling``), as the
    variables' values; none for planar equations, slides and fewer than four vertices."""
    boxes = _boxes(eq, limits)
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
        binding = _binding(boxes)
        if not binding:
            return True
        k = min(binding, key=lambda i: boxes[i][2].measure())
        current = pin_slot(current, slots(current)[k], boxes[k][2].midpoint_of_largest())
        if current.n == 0:
            return rigid_feasible(current, limits)
        boxes = _boxes(current, limits)
        if boxes is None:
            return False


#: fewest vertices for which the strata of the candidates, and of a feasibility
#: search, are built at once (``strata.Batch``) instead of one at a time.  With
#: fewer they are too few to pay for numpy (cyclohexane's solve takes 15 % more
#: instructions when four-vertex equations batch theirs); a search gives up
#: stopping at its first stratum that succeeds, which pays where strata are many
#: (in (ii)'s proofs that a gap is out, 8 ms instead of 11)
BATCH_VERTICES = 6


def _batch(eq: Equation, limits: Limits, keys: list[str]) -> strata.Batch | None:
    """``_strata`` at once (``strata.Batch``), the rows that leave the batch walked;
    None below BATCH_VERTICES or where the batch does not apply."""
    if eq.n < BATCH_VERTICES or not strata.applies(eq):
        return None
    return strata.Batch(eq, limits, keys, lambda parent, slot, value, rest: (
        _pinned_strata(parent, limits, slot, value, rest)))


def _strata(eq: Equation, limits: Limits, keys: list[str]) -> Iterator[Equation]:
    """``eq`` and every equation obtained by pinning a subset of the vertices named
    by ``keys`` at end points of their limits, skipping those with no solution
    inside the limits (``_may_hold``: their refinements have none either).  A rigid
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
                yield from _pinned_strata(eq, limits, slot, e, keys[idx + 1 :])


def _pinned_strata(eq: Equation, limits: Limits, slot: Slot, value: float,
                   keys: list[str]) -> Iterator[Equation]:
    """``_strata`` of ``eq`` pinned at ``value``, or none when it surely has no
    solution within the limits."""
    pinned = pin_slot(eq, slot, value)
    if pinned.n == 0:
        if rigid_feasible(pinned, limits):
            yield pinned
    elif _may_hold(pinned, limits):
        yield from _strata(pinned, limits, keys)


#: how far inside its other limits a stratum's configuration must be to open a gap
INTERIOR_MARGIN = 1e-7


@dataclass
class Candidate:
    """A candidate end point of a projection, and whether the gap after or before
    it is known to belong to the projection (a stratum continues into it).

    ``pending``: stratum ends at this angle not yet tried (``_try_pending``):
    the candidate is needed only if one of them extends within the limits.
    Empty for a candidate that is kept as it is.

    ``low``/``high``: where candidates within 4*ATOL were merged into this one
    (``_dedupe``), the first and last of them (None: ``angle``).  What lies between
    is not decided; a projection that holds the candidate holds all of it.

    ``aimed_after``: descents were aimed at the gap after it once the pending
    candidates were settled (``_open_settled_gaps``): its test need not try them."""

    angle: float
    opens_after: bool = False
    opens_before: bool = False
    pending: list[tuple[Equation, Slot, float, int, bool]] = field(default_factory=list)
    low: float | None = None
    high: float | None = None
    aimed_after: bool = False

    @property
    def lowest(self) -> float:
        return self.angle if self.low is None else self.low

    @property
    def highest(self) -> float:
        return self.angle if self.high is None else self.high


def _candidates(eq: Equation, limits: Limits) -> list[list[Candidate]]:
    """Candidate end points of the projection onto every vertex (angles in ``eq``).

    For vertex k: the end points of its limit, and every end point of its
    solution set in a stratum (not pinning k) whose configuration there lies
    within all limits.  Every true end point of the projection is one of these.
    The strata are enumerated once for all vertices.

    Whether a stratum's end extends within the limits is left ``pending`` (in
    equations without slides; with slides it is tested at once): a superset of the
    candidates splits the projection just as well, and most ends turn out to
    lie between gaps that are in (opened by verified solutions, or tested),
    where they need no test at all (``_settle_pending``).
    """
    boxes = _boxes(eq, limits)
    assert boxes is not None
    places = slots(eq)
    lazy = not eq.has_slides
    out = [[Candidate(e) for e in lim.endpoints()] for _, lim, _ in boxes]
    names = [_key(eq, slot) for slot in places]
    keys = [names[i] for i in _binding(boxes)]
    walked: Iterable[Equation] = _strata(eq, limits, keys)
    batch = _batch(eq, limits, keys)
    if batch is not None:  # in numpy, but the rows that leave the batch
        for k, (_, _, box) in enumerate(boxes):
            out[k] += [Candidate(a, pending=[] if check is None else [check])
                       for a, check in batch.ends(k, box)]
        walked = batch.walked
    for stratum in walked:
        configurations = stratum.triangle_configurations
        inside = None if configurations is None else _within_limits(stratum, configurations, limits)
        for k, slot in enumerate(places):
            st = slot_named(stratum, names[k])
            if st is None:
                continue
            if inside is not None and _single(eq, slot, stratum, st):
                out[k].extend(_rigid_ends(eq, slot, stratum, st, inside, boxes[k][2]))
            else:
                out[k].extend(_stratum_ends(eq, slot, stratum, st, limits, boxes[k][2], lazy))
    found = [_dedupe(c, circular=slot[0] == "v") for c, slot in zip(out, places)]
    if _descends(eq) and eq.n >= AIMED_VERTICES:
        aimed = _aimed_descents(eq, boxes, found)
        for k, cands in enumerate(found):
            _open_sampled_gaps(cands, aimed[:, k])
    return found


#: fewest vertices for which descents are aimed at the gaps of the candidates: with
#: five they cost more than the tests they spare (the spatial six-bar's solve takes
#: a third more instructions with them), with seven they halve the solve
AIMED_VERTICES = 6
#: descents aimed at each gap that no stratum opened (a solution found opens a gap
#: of every vertex, so one each does as well as two, and costs half)
AIMED_STARTS = 1


def _aimed_descents(eq: Equation, boxes: list[Box], found: list[list[Candidate]]) -> np.ndarray:
    """Verified solutions within the limits, AIMED_STARTS per gap of the candidates
    not yet open (``_descents_at``)."""
    aims = [(k, mid) for k, cands in enumerate(found)
            for _, mid in _closed_gaps(cands, boxes[k][2], None)]
    return _descents_at(eq, boxes, aims, AIMED_STARTS, 0)


def _closed_gaps(cands: list[Candidate], box: PointSet, known: ArcSet | None
                 ) -> list[tuple[int, float]]:
    """(index of the candidate before, middle) of every gap of sorted circular
    candidates that is inside the box and not known to be in."""
    out = []
    for idx, c in enumerate(cands):
        after, nxt = _next_end(cands, idx)
        mid = 0.5 * (c.angle + nxt)
        if nxt - c.angle > 4 * ATOL and box.contains(mid) and not _known_in(
                c, after, nxt, box, known):
            out.append((idx, mid))
    return out


def _descents_at(eq: Equation, boxes: list[Box], aims: list[tuple[int, float]], starts: int,
                 seed: int) -> np.ndarray:
    """Verified solutions within the limits: Gauss-Newton descents
    (``sampling.descend_within``), ``starts`` per aim (vertex, angle) with that vertex
    pinned at that angle, all in one batch."""
    if not aims:
        return np.empty((0, eq.n))
    rng = np.random.default_rng(seed)
    lo, hi = start_pieces([both for _, _, both in boxes], starts * len(aims), rng)
    rows = np.arange(len(lo))
    vertex = np.repeat([k for k, _ in aims], starts)
    lo[rows, vertex] = hi[rows, vertex] = np.repeat([mid for _, mid in aims], starts)
    return descend_within(eq.sides, lo, hi, [lim for _, lim, _ in boxes], rng)


def _known_in(c: Candidate, after: Candidate, nxt: float, box: PointSet,
              known: ArcSet | None) -> bool:
    """Whether the gap from ``c`` to ``after`` (at angle ``nxt``) is in without a
    test: opened by a stratum or a verified solution, or spared by ``known``."""
    opened = (c.opens_after or after.opens_before) and box.contains(0.5 * (c.angle + nxt))
    return opened or (known is not None and _holds(known, c.angle, nxt))


def _next_end(cands: list[Candidate], idx: int) -> tuple[Candidate, float]:
    """The candidate after ``idx`` (circularly) and its angle, past the one at ``idx``."""
    m = len(cands)
    after = cands[(idx + 1) % m]
    return after, after.angle + (TAU if idx + 1 == m else 0.0)


def _open_sampled_gaps(cands: list[Candidate], values: np.ndarray) -> None:
    """Open every gap of sorted circular candidates that strictly holds one of
    ``values`` (a vertex's angles in solutions within the limits): it is in the
    projection."""
    if not cands:
        return
    angles = np.array([c.angle for c in cands])
    t = np.mod(values, TAU)
    idx = np.searchsorted(angles, t, side="right") - 1  # -1: the gap across 0 from the last
    lo = np.where(idx < 0, angles[-1] - TAU, angles[np.maximum(idx, 0)])
    nxt = np.where(idx + 1 < len(angles), angles[np.minimum(idx + 1, len(angles) - 1)],
                   angles[0] + TAU)
    inside = (lo + 4 * ATOL < t) & (t < nxt - 4 * ATOL)
    for i in set(idx[inside].tolist()):
        cands[i].opens_after = True


def _stratum_ends(eq: Equation, slot: Slot, stratum: Equation, st: Slot, limits: Limits,
                  box: PointSet, lazy: bool = False) -> list[Candidate]:
    """End points of slot ``st``'s solution set in a stratum, mapped to ``slot`` of ``eq``.

    Only those inside the slot's box (S & L of the unpinned equation) can bound
    its projection; the others are dropped.
    """
    kind, k = slot
    kt = st[1]
    if kind == "s":
        shift = stratum.slides[kt].const - eq.slides[k].const
        return _ends_in_box(slide_set(stratum, kt), stratum, st, shift, limits, box)
    vertex = eq.vertices[k]
    merged = stratum.vertices[kt]
    shift = merged.const - vertex.const
    own = set(vertex.variables)
    extra = [(q, s) for q, s in merged.terms if q not in own]
    arcs = vertex_set(stratum, kt).arcs
    if extra:  # merged with other vertices: their limits shift the ends
        rest = ArcSet.point(0.0)
        for q, s in extra:
            rest = rest.minkowski_sum(limits.get(q, ArcSet.full()).affine(s, 0.0))
        ends = {e for arc in arcs for e in arc}
        return [Candidate(e - shift - r) for e in ends for r in rest.endpoints()]
    return _ends_in_box(vertex_set(stratum, kt), stratum, st, shift, limits, box, lazy)


def _single(eq: Equation, slot: Slot, stratum: Equation, st: Slot) -> bool:
    """Whether the stratum's vertex ``st`` holds the variables of vertex ``slot`` of
    ``eq`` and no other (pinning merged no vertex into it)."""
    return (slot[0] == "v" and st[0] == "v"
            and len(stratum.vertices[st[1]].terms) == len(eq.vertices[slot[1]].terms))


def _rigid_ends(eq: Equation, slot: Slot, stratum: Equation, st: Slot,
                inside: list[tuple[float, ...]], box: ArcSet) -> list[Candidate]:
    """The angles of vertex ``st`` of a rigid triangle stratum in its configurations
    within the limits (``inside``), mapped to vertex ``slot`` of ``eq``: values the
    projection takes, so they need no test."""
    shift = stratum.vertices[st[1]].const - eq.vertices[slot[1]].const
    return [Candidate(angles[st[1]] - shift) for angles in inside
            if box.contains(angles[st[1]] - shift)]


def _ends_in_box(pieces: PointSet, stratum: Equation, st: Slot, shift: float,
                 limits: Limits, box: PointSet, lazy: bool = False) -> list[Candidate]:
    """The finite end points of a stratum's solution set of slot ``st`` (shifted into
    the unpinned equation) that lie in ``box`` and extend to a solution within the
    limits; a piece continuing strictly inside the limits opens the gap beside it.
    ``lazy``: every end in the box, its test left pending."""
    out = []
    for lo, hi in pieces:
        if hi - lo >= TAU and st[0] == "v":
            continue
        for end, side in ((lo, 1), (hi, -1)):
            if math.isinf(end) or not box.contains(end - shift):
                continue
            check = (stratum, st, end, side, hi - lo > ATOL)
            if lazy:
                out.append(Candidate(end - shift, pending=[check]))
                continue
            c = Candidate(end - shift)
            if _extends(c, check, limits):
                out.append(c)
    return out


def _extends(c: Candidate, check, limits: Limits) -> bool:
    """Whether a stratum's end (``check``) extends to a solution within the limits;
    if its piece continues strictly inside them, it opens ``c``'s gap on that side."""
    stratum, st, end, side, wide = check
    pinned = pin_slot(stratum, st, end)
    if not feasible(pinned, limits):
        return False
    if wide and _strictly_inside(pinned, limits):
        if side > 0:
            c.opens_after = True
        else:
            c.opens_before = True
    return True


def _try_pending(c: Candidate, limits: Limits) -> bool:
    """Try ``c``'s pending stratum ends (``_extends``): whether it is needed."""
    checks, c.pending = c.pending, []
    results = [_extends(c, check, limits) for check in checks]
    return any(results)


def _settle_pending(cands: list[Candidate], box: PointSet, limits: Limits,
                    known: ArcSet | None) -> None:
    """Drop (in place) the pending candidates that are not needed, as far as it matters.

    A pending candidate between two gaps that are open (or spared by ``known``)
    lies inside the projection whether it is an end point or not: it stays,
    untried.  One beside a gap still closed is tried; if none of its stratum
    ends extends within the limits it is no end point of the projection and
    goes, its two gaps becoming one (open if either was).  Repeated until no
    candidate beside a closed gap is pending.
    """
    while True:
        if not cands:
            return
        opened = [_known_in(c, *_next_end(cands, idx), box, known) for idx, c in enumerate(cands)]
        drop = [idx for idx, c in enumerate(cands)
                if c.pending and not (opened[idx] and opened[idx - 1])
                and not _try_pending(c, limits)]
        if not drop:
            return
        cands[:] = _without(cands, set(drop))  # in place: shared by a compound vertex's joints


def _without(cands: list[Candidate], gone: set[int]) -> list[Candidate]:
    """The circular candidates but those at ``gone``; a gap that merges an open one
    is open (it is marked after the kept candidate before it)."""
    kept: list[Candidate] = []
    wraps = False  # an open gap among drops before the first kept candidate
    for idx, c in enumerate(cands):
        if idx not in gone:
            kept.append(c)
        elif c.opens_after or c.opens_before:
            if kept:
                kept[-1].opens_after = True
            else:
                wraps = True
    if wraps and kept:
        kept[-1].opens_after = True
    return kept


def _strictly_inside(eq: Equation, limits: Limits) -> bool:
    """Every solution of ``eq`` lies at least INTERIOR_MARGIN inside every limit."""
    if eq.n == 0:
        return rigid_feasible(eq, limits)
    for slot in slots(eq):
        lim = slot_limit(eq, slot, limits)
        if lim.is_full():
            continue
        inner = type(lim)((lo + INTERIOR_MARGIN, hi - INTERIOR_MARGIN) for lo, hi in lim
                          if hi - lo > 2 * INTERIOR_MARGIN)
        s = slot_set(eq, slot)
        if (s & inner) != s:
            return False
    return True


def _dedupe(cands: list[Candidate], circular: bool = True) -> list[Candidate]:
    """Sort (by angle, wrapped, when ``circular``) and merge candidates within 4*ATOL
    of the first of them (their gap knowledge too), keeping the span they cover
    (``Candidate.low``/``high``): a projection that thin cannot be decided, and
    collapsing it onto one end lost values (through a fold, 1e-7 of another joint)."""
    place = wrap_angle if circular else float
    ordered = sorted(cands, key=lambda c: place(c.angle))
    out: list[Candidate] = []
    for c in ordered:
        a = place(c.angle)
        if out and a - out[-1].angle <= 4 * ATOL:
            _absorb(out[-1], c)
            out[-1].high = a
        else:
            out.append(Candidate(a, c.opens_after, c.opens_before, list(c.pending)))
    if circular and len(out) > 1 and out[0].angle + TAU - out[-1].angle <= 4 * ATOL:
        last = out.pop()
        _absorb(out[0], last)
        out[0].low = last.angle - TAU
    return out


def _absorb(kept: Candidate, other: Candidate) -> None:
    """Merge ``other`` (at the same place) into ``kept``: its gap knowledge, and its
    pending tests (none when either is kept as it is)."""
    kept.opens_after |= other.opens_after
    kept.opens_before |= other.opens_before
    kept.pending = kept.pending + other.pending if kept.pending and other.pending else []


def project_vertex(eq: Equation, limits: Limits, k: int,
                   candidates: list[list[Candidate]] | None = None) -> ArcSet:
    """Exact set of angles of vertex k over all solutions within the limits."""
    return project_slot(eq, limits, ("v", k), candidates)


def project_slot(eq: Equation, limits: Limits, slot: Slot,
                 candidates: list[list[Candidate]] | None = None,
                 known: ArcSet | None = None) -> PointSet:
    """Exact set of values of a slot (a vertex's angle, a slide's length) over all
    solutions within the limits.

    ``candidates`` (from ``_candidates``) may be passed to share them between slots.
    ``known`` (angles of a vertex) is a set the caller unites the result with
    anyway: a gap inside it is taken as in without a test, so the result S' is
    only guaranteed to satisfy ``S <= S' <= S | known``.
    """
    boxes = _boxes(eq, limits)
    circular = slot[0] == "v"
    if boxes is None:
        return ArcSet.empty() if circular else IntervalSet.empty()
    index = slots(eq).index(slot)
    box = boxes[index][2]
    binding = _binding(boxes)
    if not binding or binding == [index]:
        return box
    cands = (candidates or _candidates(eq, limits))[index]

    def ok(t: float, descents: bool = True) -> bool:
        return box.contains(t) and feasible(pin_slot(eq, slot, t), limits, descents)

    if not circular:
        return _project_line(cands, ok)
    _settle_pending(cands, box, limits, known)
    if not cands:
        return box if ok(0.0) else ArcSet.empty()
    # gaps first (known from a stratum that continues into them, else tested):
    # the projection is closed, so the end points of a gap that is in belong to
    # it; only a candidate between two gaps that are out needs a test of its own
    gaps = []
    for idx, c in enumerate(cands):
        after, nxt = _next_end(cands, idx)
        gaps.append(nxt - c.angle > 4 * ATOL
                    and (_known_in(c, after, nxt, box, known)
                         or ok(0.5 * (c.angle + nxt), descents=not c.aimed_after)))
    pieces: list[tuple[float, float]] = []
    for idx, c in enumerate(cands):
        after, nxt = _next_end(cands, idx)
        if gaps[idx]:  # with the spans of merged candidates at both ends
            pieces.append((c.lowest, nxt + (after.highest - after.angle)))
        elif not gaps[idx - 1] and (ok(c.angle) or (c.high is not None and ok(c.high))):
            pieces.append((c.lowest, c.highest))
    return ArcSet(pieces)


def _project_line(cands: list[Candidate], ok) -> IntervalSet:
    """The projection onto a slide's length from its sorted candidates: each gap
    between them (and the two rays beyond) is in or out as a whole."""
    if not cands:
        return IntervalSet.real_line() if ok(0.0) else IntervalSet.empty()
    ends = [-math.inf] + [c.angle for c in cands] + [math.inf]
    spans = [-math.inf] + [c.highest for c in cands] + [math.inf]  # merged candidates' spans
    width = max(1.0, ends[-2] - ends[1])
    gaps = []
    for lo, hi in zip(ends, ends[1:]):
        if math.isinf(lo):
            probe = hi - width
        elif math.isinf(hi):
            probe = lo + width
        else:
            probe = 0.5 * (lo + hi)
        gaps.append(hi - lo > 4 * ATOL and ok(probe))
    pieces = []
    for idx, lo in enumerate(ends[:-1]):
        if gaps[idx]:
            pieces.append((lo, spans[idx + 1]))
        elif idx > 0 and not gaps[idx - 1] and (ok(lo) or (spans[idx] > lo and ok(spans[idx]))):
            pieces.append((lo, spans[idx]))
    return IntervalSet(pieces)


def _holds(arcs: ArcSet, lo: float, hi: float) -> bool:
    """Whether one arc of ``arcs`` contains the whole arc [lo, hi]."""
    return any((lo - a) % TAU + (hi - lo) <= b - a for a, b in arcs.arcs)


def project(eq: Equation, limits: Limits, variable: str,
            candidates: list[list[Candidate]] | None = None,
            known: ArcSet | None = None) -> PointSet:
    """Exact set of values of ``variable`` over all solutions within the limits
    (with ``known``, see ``project_slot``: exact where it is not)."""
    k = eq.slide_of(variable)
    if k is not None:  # length = c + sign*q
        slide = eq.slides[k]
        ((_, sign),) = slide.terms
        lengths = project_slot(eq, limits, ("s", k), candidates)
        own = limits.get(variable, IntervalSet.real_line())
        return lengths.shift(-slide.const).scale(sign) & own
    k = eq.vertex_of(variable)
    vertex = eq.vertices[k]
    (sign,) = [s for q, s in vertex.terms if q == variable]
    angles = project_slot(eq, limits, ("v", k), candidates, _spare(eq, variable, known))
    own = limits.get(variable, ArcSet.full())
    rest = ArcSet.point(0.0)
    for q, s in vertex.terms:
        if q != variable:
            rest = rest.minkowski_sum(limits.get(q, ArcSet.full()).affine(s, 0.0))
    # v = sign*q + rest + c  =>  q = sign*(v - c - rest)
    values = angles.shift(-vertex.const).minkowski_sum(rest.negate()).affine(sign, 0.0)
    return values & own


def _spare(eq: Equation, variable: str, known: ArcSet | None) -> ArcSet | None:
    """``known`` (values of a variable) as angles of its vertex, when the vertex holds
    that variable only (``project_slot``'s ``known``)."""
    vertex = eq.vertices[eq.vertex_of(variable)]
    if known is None or len(vertex.terms) != 1:
        return None
    ((_, sign),) = vertex.terms
    return known.affine(sign, vertex.const)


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
#: limits narrower than this are widened for the rough configuration of that fallback
NARROW = 1e-6


def _construct(eq: Equation, limits: Limits) -> dict[str, float] | None:
    """One solution within the limits (§3's constructive procedure), or None.

    Vertices are fixed one at a time.  While some limit binds, the most
    constrained binding vertex goes to the middle of its box if the exact
    decision says that it, and values INTERIOR_MARGIN to either side, still
    extend to a solution (a value on the edge of the projection leaves an
    ill-conditioned, isolated rest), else to the middle of the longest arc of
    its exact projection.  Once no limit binds, any value of a
    solution set extends to a solution.  So the procedure never backtracks.
    """
    values: dict[str, float] = {}
    current = eq
    for k in [k for k, sl in enumerate(eq.slides) if sl]:  # slides first, while vertices remain
        if current.n == 0:
            break
        lengths = project_slot(current, limits, ("s", k))
        if lengths.is_empty():
            return None
        length = lengths.midpoint_of_largest()
        slide = current.slides[k]
        ((q, sign),) = slide.terms
        values[q] = sign * (length - slide.const)
        current = current.pin_slide(k, length)
    while current.n > 0:
        boxes = _boxes(current, limits)
        if boxes is None:
            return None
        binding = _binding(boxes)
        if binding:
            k = min(binding, key=lambda i: boxes[i][2].measure())
            angle = boxes[k][2].midpoint_of_largest()
            if not all(feasible(current.pin_vertex(k, angle + d), limits)
                       for d in (0.0, -INTERIOR_MARGIN, INTERIOR_MARGIN)):
                allowed = project_vertex(current, limits, k)
                if allowed.is_empty():
                    return None
                angle = allowed.midpoint_of_largest()
        else:
            k = 0
            free = boxes[0][0]
            angle = GENERIC_ANGLE if free.is_full() else free.midpoint_of_largest()
        vertex = current.vertices[k]
        values.update(split_compound(vertex.terms, angle - vertex.const, limits))
        current = current.pin_vertex(k, angle)
    return values if current.rigid_closes else None


def clear_caches() -> None:
    """Empty the core's module-level caches (closed-form vertex sets of planar
    equations and sides of pi, turned limits, sums of limits): a solve after it runs
    as in a fresh process (benchmarks)."""
    equation_module._cached_vertex_set.cache_clear()
    _turned.cache_clear()
    _signed_sum.cache_clear()


def solve_all(eq: Equation, limits: Limits) -> dict[str, ArcSet]:
    """Projection onto every variable of the equation."""
    return solve_some(eq, limits, eq.variables)


def solve_some(eq: Equation, limits: Limits, variables,
               known: Mapping[str, ArcSet] | None = None) -> dict[str, ArcSet]:
    """Projection onto each of ``variables`` (of the equation); ``known``: per
    variable, a set the caller unites the projection with (``project_slot``)."""
    if not variables:
        return {}
    boxes = _boxes(eq, limits)
    if boxes is None:
        return {q: ArcSet.empty() for q in variables}
    candidates = _candidates(eq, limits) if _binding(boxes) else None
    known = known or {}
    if candidates is not None and _descends(eq) and eq.n >= AIMED_VERTICES:
        _open_settled_gaps(eq, boxes, candidates, limits, {
            eq.vertex_of(q): _spare(eq, q, known.get(q)) for q in variables})
    return {q: project(eq, limits, q, candidates, known.get(q)) for q in variables}


#: descents aimed at each gap still closed once the pending candidates are settled:
#: as many as the feasibility test they spare would try
SETTLED_STARTS = DESCENT_STARTS


def _open_settled_gaps(eq: Equation, boxes: list[Box], candidates: list[list[Candidate]],
                       limits: Limits, spares: Mapping[int, ArcSet | None]) -> None:
    """Settle the pending candidates of the vertices in ``spares`` (``_settle_pending``),
    then open the gaps left closed that descents aimed at them (SETTLED_STARTS each,
    in one batch) find a solution in: each would otherwise be a feasibility test of
    its own, with its own descents first."""
    aims = []
    for k, spare in spares.items():
        cands = candidates[k]
        _settle_pending(cands, boxes[k][2], limits, spare)
        for idx, mid in _closed_gaps(cands, boxes[k][2], spare):
            aims.append((k, mid))
            cands[idx].aimed_after = True
    found = _descents_at(eq, boxes, aims, SETTLED_STARTS, 1)
    for k, cands in enumerate(candidates):
        _open_sampled_gaps(cands, found[:, k])
