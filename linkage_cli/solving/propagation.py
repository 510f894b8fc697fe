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

The module is one algorithm: candidates (``_candidates``), the gaps between them
(``_settle_pending``, ``_open_sampled_gaps``) and the projection they give
(``project_slot``).  Its parts share the ``Candidate`` records and make sense only
together, which is why it runs a little over 500 lines; the decision procedure
(``feasibility``), the slots' limits (``limits``) and the constructive witness
(``witness``) live beside it.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np

from ..geometry.arcs import ATOL, TAU, ArcSet, IntervalSet, wrap_angle
from ..geometry.equation import Equation
from ..geometry.solution_sets import slide_set, vertex_set
from .feasibility import (
    binding_slots,
    descends,
    each_stratum,
    feasible,
    slot_boxes,
    strata_batch,
    within_limits,
)
from .limits import (
    Box,
    Limits,
    PointSet,
    Slot,
    pin_slot,
    rigid_feasible,
    slot_key,
    slot_limit,
    slot_named,
    slot_set,
    slots,
)
from .sampling import (
    DESCENT_STARTS,
    descend_within,
    start_pieces,
)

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
    boxes = slot_boxes(eq, limits)
    assert boxes is not None
    places = slots(eq)
    lazy = not eq.has_slides
    out = [[Candidate(e) for e in lim.endpoints()] for _, lim, _ in boxes]
    names = [slot_key(eq, slot) for slot in places]
    keys = [names[i] for i in binding_slots(boxes)]
    walked: Iterable[Equation] = each_stratum(eq, limits, keys)
    batch = strata_batch(eq, limits, keys)
    if batch is not None:  # in numpy, but the rows that leave the batch
        for k, (_, _, box) in enumerate(boxes):
            out[k] += [Candidate(a, pending=[] if check is None else [check])
                       for a, check in batch.ends(k, box)]
        walked = batch.walked
    for stratum in walked:
        configurations = stratum.triangle_configurations
        inside = None if configurations is None else within_limits(stratum, configurations, limits)
        for k, slot in enumerate(places):
            st = slot_named(stratum, names[k])
            if st is None:
                continue
            if inside is not None and _single(eq, slot, stratum, st):
                out[k].extend(_rigid_ends(eq, slot, stratum, st, inside, boxes[k][2]))
            else:
                out[k].extend(_stratum_ends(eq, slot, stratum, st, limits, boxes[k][2], lazy))
    found = [_dedupe(c, circular=slot[0] == "v") for c, slot in zip(out, places)]
    if descends(eq) and eq.n >= AIMED_VERTICES:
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
    boxes = slot_boxes(eq, limits)
    circular = slot[0] == "v"
    if boxes is None:
        return ArcSet.empty() if circular else IntervalSet.empty()
    index = slots(eq).index(slot)
    box = boxes[index][2]
    binding = binding_slots(boxes)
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


def solve_all(eq: Equation, limits: Limits) -> dict[str, ArcSet]:
    """Projection onto every variable of the equation."""
    return solve_some(eq, limits, eq.variables)


def solve_some(eq: Equation, limits: Limits, variables,
               known: Mapping[str, ArcSet] | None = None) -> dict[str, ArcSet]:
    """Projection onto each of ``variables`` (of the equation); ``known``: per
    variable, a set the caller unites the projection with (``project_slot``)."""
    if not variables:
        return {}
    boxes = slot_boxes(eq, limits)
    if boxes is None:
        return {q: ArcSet.empty() for q in variables}
    candidates = _candidates(eq, limits) if binding_slots(boxes) else None
    known = known or {}
    if candidates is not None and descends(eq) and eq.n >= AIMED_VERTICES:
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
