"""Cycles of equations: cuts, and the enclosures and witnesses found across them
(method notes §6-§7).

With a cycle, the fixed point of ``graph.propagate`` can stay wider than the
truth (stable intervals, paper Figs. 10-12).  ``refine`` fixes a cut variable
(which leaves no cycle, so a value is decided exactly), scans its domain, and
removes a piece only when propagation proves it empty (widened by PROOF_MARGIN);
undecided pieces are bisected down to the precision.  ``union_over_blocks``
unites exact propagations over blocks of the cut; ``mechanism_witness`` finds a
closing configuration by fixing cut values.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace

import numpy as np

from ..geometry.arcs import TAU, ArcSet
from ..geometry.equation import Equation, Vertex
from ..mechanism.errors import UnsupportedMechanism
from . import cut_rows, rigid_cut
from .forked import halves
from .graph import TINY, Domains, _isolated, _private_variables, is_acyclic, propagate, shared_variables
from .polish import polish
from .witness import preferred_witness


def mechanism_witness(equations: Sequence[Equation], domains: Mapping[str, ArcSet],
                      precision: float = 1e-9, budget: int = 64,
                      limits: Mapping[str, ArcSet] | None = None) -> dict[str, float] | None:
    """One configuration closing every equation with every variable in its domain.

    Shared variables are fixed one at a time (middle of the longest arc first,
    then other trial points) with propagation after each choice, backtracking
    when a domain empties; then each equation is closed on its own (§3) under
    ``limits`` (the joints' own limits; default the domains) for the variables
    it does not share: their propagated domains add nothing exact, only rounding
    (by the construction ``witness.preferred_witness`` takes).
    """
    cuts = cut_variables(equations)
    shared_set = shared_variables(equations)
    shared = cuts + sorted(shared_set - set(cuts))
    own = limits if limits is not None else domains
    tries = [budget]

    def extend(doms: Domains, todo: list[str]) -> dict[str, float] | None:
        if not todo:
            values: dict[str, float] = {}
            for eq in equations:
                found = preferred_witness(eq, {q: doms[q] if q in shared_set else own[q]
                                               for q in eq.variables})
                if found is None:
                    return None
                values.update(found)
            return values
        q, rest = todo[0], todo[1:]
        for point in _trial_points(doms[q]):
            if tries[0] <= 0:
                return None
            tries[0] -= 1
            narrowed = propagate(equations, {**doms, q: ArcSet.point(point)}, precision)
            if narrowed is not None:
                found = extend(narrowed, rest)
                if found is not None:
                    return found
        return None

    if cuts and all(_isolated(domains[x]) for x in cuts):
        # isolated values of the cut variables: exact fixing would fight rounding
        return _witness_across_cuts(equations, domains, cuts, precision)
    found = extend(dict(domains), shared)
    if found is None and cuts:
        found = _witness_across_cuts(equations, domains, cuts, precision)
    if found is not None and len(equations) > 1 and max(eq.residual(found) for eq in equations) > 1e-13:
        # shared values fixed to rounding: one Gauss-Newton pass over every equation
        polished = polish(list(equations), found, {q: v for q, v in found.items()
                                                    if domains[q].is_finite_points()}, own)
        if polished is not None and all(own[q].contains(v) for q, v in polished.items()):
            found = polished
    return found


#: how far apart the two copies of a cut variable may be in a rough configuration
CUT_ROOM = 1e-6


def _witness_across_cuts(equations, domains, cuts, precision) -> dict[str, float] | None:
    """A witness where the cycles close only at isolated values (rounding defeats
    fixing them exactly): each cut variable is split into two copies, one per
    side of the cut, allowed CUT_ROOM apart, and every domain is widened by as
    much; the acyclic rough configuration is then polished onto the real
    equations (fixed joints held) and must lie in the real domains.  Each arc
    of the first cut is tried in turn, the longest first."""
    first, *others = cuts
    for lo, hi in sorted(domains[first].arcs, key=lambda arc: arc[0] - arc[1]):
        found = _witness_across_cuts_at(equations, domains, {first: 0.5 * (lo + hi)}, others,
                                        precision)
        if found is not None:
            return found
    return None


def _witness_across_cuts_at(equations, domains, at: Mapping[str, float], others,
                            precision) -> dict[str, float] | None:
    """``_witness_across_cuts`` with the first cut at the value in ``at``."""
    split = list(equations)
    doms = {q: d.widened(CUT_ROOM) for q, d in domains.items()}
    for x in [*at, *others]:
        split, copy = split_at(split, x)
        p = at.get(x, domains[x].midpoint_of_largest())
        doms[x] = ArcSet.point(p)
        doms[copy] = ArcSet.closed(p - CUT_ROOM, p + CUT_ROOM)
    narrowed = propagate(split, doms, precision)
    if narrowed is None:
        return None
    rough = mechanism_witness(split, narrowed, precision, budget=16)
    if rough is None:
        if not all(_isolated(narrowed[q]) for q in domains):
            return None
        # an isolated solution: every domain is within ISOLATED of it
        rough = {q: narrowed[q].midpoint_of_largest() for q in domains}
    start = {q: v for q, v in rough.items() if not q.endswith("'")}
    room = {q: d.widened(PROOF_MARGIN) for q, d in domains.items()}
    fixed = {q: d.arcs[0][0] for q, d in domains.items()
             if len(d) == 1 and d.arcs[0][0] == d.arcs[0][1]}  # fixed joints stay put
    polished = polish(list(equations), start, fixed, room)
    if polished is None or not all(room[q].contains(v) for q, v in polished.items()):
        return None
    return polished


def split_at(equations: Sequence[Equation], x: str) -> tuple[list[Equation], str]:
    """The equations with shared variable x renamed x' in the last one holding it
    (the cycle through x is cut there), and the copy's name."""
    last = max(i for i, eq in enumerate(equations) if x in eq.variables)
    copy = x + "'"
    out = list(equations)
    vertices = tuple(Vertex(tuple((copy if q == x else q, s) for q, s in v.terms), v.const)
                     for v in out[last].vertices)
    out[last] = replace(out[last], vertices=vertices)
    return out, copy


def _trial_points(domain: ArcSet) -> list[float]:
    """Middles of the arcs (longest first), then their quarter points and ends."""
    arcs = sorted(domain.arcs, key=lambda a: a[0] - a[1])
    points = [0.5 * (lo + hi) for lo, hi in arcs]
    points += [lo + f * (hi - lo) for lo, hi in arcs for f in (0.25, 0.75)]
    points += [e for lo, hi in arcs for e in (lo, hi)]
    return [p % TAU for p in points]


def cut_variables(equations: Sequence[Equation]) -> list[str]:
    """Shared revolute variables whose fixing leaves the graph without a cycle (greedy:
    the variable in the most equations first).  Sliders are never cut (the scan
    is over the circle)."""
    cuts: list[str] = []
    remaining = list(equations)
    sliders = {q for eq in equations for sl in eq.slides if sl for q in sl.variables}
    while not is_acyclic(remaining):
        shared = shared_variables(remaining) - sliders
        if not shared:
            raise UnsupportedMechanism("loops share only sliders in a cycle: this version cuts "
                                       "cycles of loops at revolute joints")
        best = max(sorted(shared), key=lambda q: sum(q in eq.variables for eq in remaining))
        cuts.append(best)
        remaining = [eq.pin({best: 0.0}) if best in eq.variables else eq for eq in remaining]
    return cuts


def closes_at(equations: Sequence[Equation], domains: Mapping[str, ArcSet], q: str,
              value: float, precision: float = 1e-9) -> dict[str, float] | None:
    """A whole-mechanism configuration with ``q`` at ``value``, or None."""
    pinned = {**domains, q: ArcSet.point(value)}
    if propagate(equations, pinned, precision, only=shared_variables(equations)) is None:
        return None
    narrowed = propagate(equations, pinned, precision)
    if narrowed is None:
        return None
    return mechanism_witness(equations, narrowed, precision, budget=16)


def _decides(equations, domains, x: str, value: float, precision: float, exact: bool,
             own=None, trace: list[Domains] | None = None) -> bool:
    """Whether the mechanism closes with x at ``value``.  With x the only cut
    (``exact``), the rest is acyclic and propagation decides exactly (the shared
    variables' exact domains there are appended to ``trace``); else a witness is
    asked for (a sound yes; a no may be wrong, and only guides splitting:
    nothing is removed without a propagation proof)."""
    if not exact:
        return closes_at(equations, domains, x, value, precision) is not None
    narrowed = shared_domains_at(equations, domains, x, value, precision, own)
    if narrowed is not None and trace is not None:
        trace.append(narrowed)
    return narrowed is not None


def _cut_values_closing(equations, domains, x: str, values: Sequence[float], precision: float,
                        own, steps) -> list[Domains | None]:
    """Per value, whether the mechanism closes there, where x leaves the equations rigid
    (``steps``): the configurations there in closed form (``rigid_cut.points``, all at
    once) decide, and give only x's value to trace (``reach`` builds configurations in
    the same closed forms); where a pinning is degenerate, propagation decides and
    gives the shared variables' exact domains (``shared_domains_at``).  None where it
    does not close."""
    found = rigid_cut.points(steps, x, values, _with_own_limits(equations, domains, own))
    configurations = np.bincount(found.origin, minlength=len(values))  # at each value
    return [shared_domains_at(equations, domains, x, value, precision, own) if bad
            else {x: ArcSet.point(value)} if closes else None
            for value, bad, closes in zip(values, found.degenerate.tolist(),
                                          configurations.tolist())]


def _with_own_limits(equations, domains: Mapping[str, ArcSet], own=None) -> Domains:
    """The domains, but the joints' own limits (``own``) for variables of one equation
    only, as ``propagate`` takes them with ``own_limits``."""
    private = _private_variables(equations) if own is not None else set()
    return {q: own[q] if q in private else d for q, d in domains.items()}


def shared_domains_at(equations, domains, x: str, value: float, precision: float,
                      own=None) -> Domains | None:
    """The shared variables' domains with x pinned at ``value`` (exact when x is the
    only cut: the rest is acyclic), or None when the mechanism does not close there."""
    pinned = {**domains, x: ArcSet.point(value)}
    return propagate(equations, pinned, precision, only=shared_variables(equations),
                     own_limits=own)


#: the widest block of the cut in ``refine``'s union over blocks
BLOCK = TAU / 90


def refine(equations: Sequence[Equation], domains: Domains, precision: float = 1e-9,
           samples: int = 180, block: float = BLOCK,
           own_limits: Mapping[str, ArcSet] | None = None,
           trace: list[Domains] | None = None,
           blocks: list[tuple[ArcSet, Domains]] | None = None) -> Domains | None:
    """Tighten the domains of a graph with cycles (method notes §6-§7).

    For each cut variable x (fixing it breaks the cycles), its domain is
    scanned at ``samples`` points per turn.  Between neighbouring points that
    both close, the arc is kept (a gap narrower than one step that propagation
    cannot exclude would be kept too: the enclosure never loses a value).  A
    run of points that do not close is removed only when propagation proves it
    empty; otherwise it is bisected, boundaries down to ``precision``.  The
    other variables' domains are then the union of the propagations over
    blocks of x's domain no wider than ``block``.  None when x has no value.
    ``own_limits``: the joints' own limits (see ``propagate``), when ``domains``
    is a propagation of these equations.  ``trace``: with a single cut, the
    exact domains at every value of it found to close are appended to it
    (``reach`` builds configurations from them; where fixing the cut leaves the
    equations rigid, most hold the cut's value only, as the configurations come in
    closed form, ``_cut_values_closing``); ``blocks``: the blocks of the
    union and their propagated domains (``excluded`` revisits them).
    """
    result: Domains | None = dict(domains)
    cuts = cut_variables(equations)
    for x in cuts:
        single = len(cuts) == 1
        steps = rigid_cut.plan(equations, x) if single else None
        result = scan(equations, result, x, precision, samples, single, own_limits, trace,
                      steps)
        if result is None:
            return None
        result = union_over_blocks(equations, result, x, precision, block, own_limits,
                                   blocks if single else None, steps)
        if result is None:
            return None
    return result


def scan(equations: Sequence[Equation], domains: Domains, x: str, precision: float = 1e-9,
         samples: int = 180, exact: bool = True, own=None, trace: list[Domains] | None = None,
         steps=None) -> Domains | None:
    """``refine``'s scan of the cut x (``exact``: the only cut): the domains with x's
    cut to the arcs kept, or None when none is.  ``steps``: x leaves the equations
    rigid (``rigid_cut.plan``)."""
    kept: list[tuple[float, float]] = []
    for lo, hi in domains[x].arcs:
        kept += _refine_arc(equations, domains, x, lo, hi, precision, TAU / samples, exact, own,
                            trace, steps)
    return {**domains, x: ArcSet(kept, tol=PROOF_MARGIN)} if kept else None


def _refine_arc(equations, domains: Domains, x: str, lo: float, hi: float, precision: float,
                step: float, exact: bool, own=None, trace: list[Domains] | None = None,
                steps=None) -> list[tuple[float, float]]:
    """``refine``'s scan of one arc of x: the grid's points decided, then each step
    between them settled; both in two halves at once (``forked.halves``).  Where x
    leaves the equations rigid (``steps``) the grid's points are decided by the
    configurations there (all at once, ``_cut_values_closing``); the steps between
    them are still settled by propagation (its proofs narrow x onto an isolated value
    at once, where closed forms on intervals would need many thin blocks)."""
    if hi - lo <= precision:
        return [(lo, hi)]
    count = max(1, int(-(-(hi - lo) // step)))
    grid = [lo + (hi - lo) * i / count for i in range(count + 1)]
    if steps is not None:
        decided = [(d is not None, [d] if d is not None else []) for d in
                   _cut_values_closing(equations, domains, x, grid, precision, own, steps)]
    else:
        decided = halves(lambda part: _each_traced(part, lambda g, local: _decides(
            equations, domains, x, g, precision, exact, own, local)), grid)
    ok = [closes for closes, _ in decided]
    # steps between two closing points are kept whole; only the others cost work
    todo = [i for i in range(count) if not (ok[i] and ok[i + 1])]
    settled = dict(zip(todo, halves(lambda part: _each_traced(part, lambda i, local: _settle(
        equations, domains, x, grid[i], grid[i + 1], ok[i], ok[i + 1], precision, exact, own,
        local)), todo)))
    kept: list[tuple[float, float]] = []
    for i in range(count):
        kept += settled[i][0] if i in settled else [(grid[i], grid[i + 1])]
    if trace is not None:  # in the order one process would have traced them
        for _, local in decided + [settled[i] for i in todo]:
            trace += local
    return kept


def _each_traced(items, decide) -> list[tuple[object, list[Domains]]]:
    """``decide(item, trace)`` of each item, each with the trace it appended to."""
    out = []
    for item in items:
        local: list[Domains] = []
        out.append((decide(item, local), local))
    return out


def _settle(equations, domains, x, a, b, ok_a, ok_b, precision, exact,
            own=None, trace: list[Domains] | None = None) -> list[tuple[float, float]]:
    """What to keep of [a, b]: whole when both ends close; else what propagation
    cannot exclude, bisected until its pieces are narrower than the precision
    (but not TINY: propagation widens domains thinner than that).

    A piece is excluded only when it is empty even widened by PROOF_MARGIN on
    both sides: the end points of propagated sets are only known to rounding,
    so a piece narrower than that would be lost next to a solution."""
    if ok_a and ok_b:
        return [(a, b)]
    if b - a <= precision:
        return [(a, b)]
    piece = {**domains, x: domains[x] & ArcSet.closed(a - PROOF_MARGIN, b + PROOF_MARGIN)}
    narrowed = propagate(equations, piece, precision, max_rounds=PROOF_ROUNDS,
                         only=shared_variables(equations), own_limits=own)
    if narrowed is None:
        return []
    kept: list[tuple[float, float]] = []
    for lo, hi in (narrowed[x] & ArcSet.closed(a, b)).arcs:
        if hi - lo <= max(precision, TINY):
            kept.append((lo, hi))
            continue
        mid = 0.5 * (lo + hi)
        # an end propagation did not move is one already decided
        ok_lo, ok_mid, ok_hi = (known if v == end else _decides(
            equations, domains, x, v, precision, exact, own, trace)
            for v, end, known in ((lo, a, ok_a), (mid, None, None), (hi, b, ok_b)))
        kept += _settle(equations, domains, x, lo, mid, ok_lo, ok_mid, precision, exact, own,
                        trace)
        kept += _settle(equations, domains, x, mid, hi, ok_mid, ok_hi, precision, exact, own,
                        trace)
    return kept


#: rounds of propagation spent trying to exclude a piece before it is split
PROOF_ROUNDS = 3
#: how far a piece is widened before propagation may exclude it (10 x ATOL)
PROOF_MARGIN = 1e-8


def union_over_blocks(equations, domains: Domains, x: str, precision: float,
                      block: float, own=None,
                      blocks: list[tuple[ArcSet, Domains]] | None = None,
                      steps=None) -> Domains | None:
    """Each variable's domain: the union, over blocks of x's arcs no wider than
    ``block`` (widened by PROOF_MARGIN, as in ``_settle``), of the propagation
    with x in the block (``_propagate_blocks``; the two halves of the blocks at
    once, ``forked.halves``).  ``steps``: x leaves the equations rigid
    (``rigid_cut.plan``): the pieces but those about an isolated value are given by
    ``cut_rows.propagate_pieces`` instead."""
    pieces = []
    for lo, hi in domains[x].arcs:
        count = max(1, int(-(-(hi - lo) // block)))
        pieces += [ArcSet.closed(lo + (hi - lo) * k / count - PROOF_MARGIN,
                                 lo + (hi - lo) * (k + 1) / count + PROOF_MARGIN)
                   for k in range(count)]
    # rigid once x is fixed: closed forms on intervals over thinner blocks; but pieces
    # about an isolated value, which propagation narrows at once onto it
    wide = [steps is not None and piece.measure() > RIGID_THINNEST for piece in pieces]
    narrowed_blocks: list[Mapping[str, ArcSet] | None] = [None] * len(pieces)
    union: dict[str, list[tuple[float, float]]] = {q: [] for q in domains}
    if any(wide):
        rows = cut_rows.propagate_pieces(
            steps, x, domains, [p for p, w in zip(pieces, wide) if w], RIGID_BLOCKS,
            _with_own_limits(equations, domains, own), TINY)
        for j, k in enumerate(k for k, w in enumerate(wide) if w):
            narrowed_blocks[k] = rows.at(j)
        if rows.held.any():  # every wide piece's rows merged at once
            for q, s in rows.union().items():
                union[q] += s.arcs
    thin = [k for k, w in enumerate(wide) if not w]
    if thin:
        found = halves(lambda part: _propagate_blocks(equations, domains, x, part, precision,
                                                      own), [pieces[k] for k in thin])
        for k, narrowed in zip(thin, found):
            narrowed_blocks[k] = narrowed
            for q, s in (narrowed or {}).items():
                union[q] += s.arcs
    if all(narrowed is None for narrowed in narrowed_blocks):
        return None
    if blocks is not None:
        blocks += [(piece, narrowed) for piece, narrowed in zip(pieces, narrowed_blocks)
                   if narrowed is not None]
    return {q: ArcSet(arcs) & domains[q] for q, arcs in union.items()}


#: blocks of the cut per piece of the union where fixing it leaves the equations rigid
#: (``rigid_cut``): a row is then a box about its curve as wide as the block
RIGID_BLOCKS = 16
#: pieces of the union no wider than this (about an isolated value of the cut) are
#: propagated: blocks of them would be thinner than TINY, where rows are widened
RIGID_THINNEST = RIGID_BLOCKS * TINY


def _propagate_blocks(equations, domains: Domains, x: str, pieces: Sequence[ArcSet],
                      precision: float, own=None) -> list[Domains | None]:
    """The propagation with x in each piece, in order (None where it is empty).
    What earlier pieces reached of a private joint is not decided again (``known``
    of ``propagate``): the union of the results is the same, reached sooner."""
    private = _private_variables(equations) if own is not None else set()
    reached: dict[str, list[tuple[float, float]]] = {q: [] for q in private}
    out: list[Domains | None] = []
    for piece in pieces:
        known = {q: ArcSet(arcs) for q, arcs in reached.items() if arcs}
        narrowed = propagate(equations, {**domains, x: piece}, precision, own_limits=own,
                             known=known)
        out.append(narrowed)
        for q in private if narrowed is not None else ():
            reached[q] += narrowed[q].arcs
    return out


#: propagations ``excluded`` may spend on one piece
EXCLUSION_BUDGET = 48


def excluded(equations, domains: Domains, x: str, q: str, piece: ArcSet,
             blocks: Sequence[tuple[ArcSet, Domains]], precision: float,
             budget: int = EXCLUSION_BUDGET) -> bool:
    """Whether propagation proves that no configuration has q in ``piece``.

    Every block of the cut x (``refine``'s ``blocks``) whose propagated domain of
    q meets the piece is propagated again with q limited to the piece (widened
    by PROOF_MARGIN); what stays of x is halved, and so on, until every part is
    empty.  False once ``budget`` propagations are spent: nothing is proved.
    ``blocks`` must be those of the union over x's whole domain (a single cut):
    blocks it left out were proved empty there."""
    if not blocks:
        return False
    limited = piece.widened(PROOF_MARGIN)
    todo = [blk & domains[x] for blk, narrowed in blocks if not (narrowed[q] & limited).is_empty()]
    while todo:
        part = todo.pop()
        if part.is_empty():
            continue
        if budget <= 0:
            return False
        budget -= 1
        narrowed = propagate(equations, {**domains, x: part, q: domains[q] & limited}, precision,
                             max_rounds=PROOF_ROUNDS)
        if narrowed is None:
            continue
        for lo, hi in narrowed[x]:
            if hi - lo <= max(precision, TINY):
                return False  # down to a point of x that propagation cannot exclude
            mid = 0.5 * (lo + hi)
            todo += [ArcSet.closed(lo - PROOF_MARGIN, mid + PROOF_MARGIN),
                     ArcSet.closed(mid - PROOF_MARGIN, hi + PROOF_MARGIN)]
    return True
