"""Graphs of rotation equations sharing variables (method notes §5-§7).

Every variable keeps a domain (a union of arcs).  Each equation narrows the
domains of its variables to its exact projection given the others' domains
(§4), until nothing changes: this is the paper's double pass on chains (§5)
and its ``I <- I & Succ(I)``, ``I <- I & Pred(I)`` iteration on loops of
equations (§6) at once.  Nothing feasible is ever removed, so the domains
are an outer enclosure.

- When the equations share variables without a cycle (a chain, a tree), the
  fixed point is exact: every value of every domain extends to a solution.
- With a cycle, a domain can stay wider than the truth (stable intervals,
  paper Figs. 10-12).  ``refine`` fixes a cut variable (which leaves no
  cycle, so a value is decided exactly), scans its domain, and removes a
  piece only when propagation proves it empty (widened by PROOF_MARGIN);
  undecided pieces are bisected down to the precision.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from ..geometry.arcs import ATOL, ArcSet
from ..geometry.equation import Equation
from .feasibility import feasible
from .limits import rigid_feasible
from .propagation import project, solve_some
from .witness import preferred_witness

Domains = dict[str, ArcSet]


def shared_variables(equations: Sequence[Equation]) -> set[str]:
    seen: set[str] = set()
    shared: set[str] = set()
    for eq in equations:
        for q in set(eq.variables):
            (shared if q in seen else seen).add(q)
    return shared


def _private_variables(equations: Sequence[Equation]) -> set[str]:
    return {q for eq in equations for q in eq.variables} - shared_variables(equations)


def is_acyclic(equations: Sequence[Equation]) -> bool:
    """Whether the graph of equations and shared variables has no cycle (a forest)."""
    shared = shared_variables(equations)
    nodes = len(equations) + len(shared)
    edges = sum(1 for eq in equations for q in set(eq.variables) if q in shared)
    parent = list(range(nodes))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    index = {q: len(equations) + i for i, q in enumerate(sorted(shared))}
    components = nodes
    for e, eq in enumerate(equations):
        for q in set(eq.variables) & shared:
            a, b = find(e), find(index[q])
            if a != b:
                parent[a] = b
                components -= 1
    return edges == nodes - components


def _changed(old: ArcSet, new: ArcSet, precision: float) -> bool:
    if new == old:
        return False
    return len(new) != len(old) or old.measure() - new.measure() > precision


def propagate(equations: Sequence[Equation], domains: Mapping[str, ArcSet],
              precision: float = 1e-9, max_rounds: int = 200,
              only: set[str] | None = None,
              own_limits: Mapping[str, ArcSet] | None = None,
              known: Mapping[str, ArcSet] | None = None,
              merged: dict[str, int] | None = None) -> Domains | None:
    """Narrow every domain (or those in ``only``) to a fixed point of the
    per-equation exact projections.

    ``own_limits`` (the joints' own limits) may be given when the domains of
    variables in one equation only are implied by the others' (they are the
    result of propagating the same equations with wider domains): such a
    domain is a projection of its equation, so as a limit it cuts nothing that
    the other limits do not, and the projection uses the joint's own limit
    instead (the same sets, far fewer binding limits).

    ``known``: per private variable, a set the caller unites its domain with
    anyway (``union_over_blocks``); gaps of its projection inside it are not
    decided (``propagation.project_slot``), so such a domain is exact only
    outside ``known``.  Private domains feed nothing back, so the others are exact.

    In a graph with a cycle a domain split into more than MAX_ARCS arcs is
    coarsened, and kept only if that still shrinks it by COARSE_PROGRESS
    (``_coarsened``: around isolated solutions the arcs multiply every round).

    ``merged``: given, a graph without a cycle may coarsen too, and records it there.  A
    chain's sets can fragment for real (a chain of N four-bars: 2^N arcs, thinner than
    any precision after a few loops), so a domain is merged across its gaps narrower
    than ``precision`` and then across its smallest ones down to CHAIN_MAX_ARCS arcs;
    ``merged[q]`` is how many gaps the last such merge of q's domain bridged.  The
    domains are then outer enclosures, not exact: nothing feasible is lost, but a
    bridged gap is unreachable.  Without ``merged`` a chain's domains stay exact
    (callers that decide a pinned cut rely on that).

    Returns None when some domain becomes empty (no solution within the domains).
    """
    current = dict(domains)
    private = set() if own_limits is None else _private_variables(equations)
    cyclic = not is_acyclic(equations)  # enclosures only: domains may be coarsened
    queue = list(range(len(equations)))
    rounds = 0
    while queue and rounds < max_rounds * len(equations):
        rounds += 1
        e = queue.pop(0)
        eq = equations[e]
        targets = eq.variables if only is None else [q for q in eq.variables if q in only]
        given = {q: own_limits[q] if q in private else current[q] for q in eq.variables}
        sets = _narrow(eq, given, targets, known)
        if sets is None:
            return None
        for q, new in sets.items():
            new = new & current[q]
            if new.is_empty():
                return None
            if cyclic and len(new) > MAX_ARCS:
                new = _coarsened(new, MAX_ARCS)
                if new.measure() > (1 - COARSE_PROGRESS) * current[q].measure():
                    continue  # fragmenting for too little: left to splitting (``refine``)
            elif not cyclic and merged is not None and _fragmented(new, precision):
                pieces = len(new)
                new = _coarsened(new, CHAIN_MAX_ARCS, precision)
                merged[q] = pieces - len(new)
            if _changed(current[q], new, precision):
                for other, eq2 in enumerate(equations):
                    if other != e and q in eq2.variables and other not in queue:
                        queue.append(other)
            current[q] = new
    return current


def private_projections(equations: Sequence[Equation], domains: Mapping[str, ArcSet]
                        ) -> Domains | None:
    """Each private variable's (one equation's only) exact projection under the
    domains, cut by its own domain; None where one is empty.  Private domains feed
    nothing back: a propagation ``only`` of the shared variables, then these, narrows
    every domain as the whole propagation does (or more: each private projection is
    taken under the final shared domains)."""
    private = _private_variables(equations)
    out: Domains = {}
    for eq in equations:
        targets = [q for q in eq.variables if q in private]
        if not targets:
            continue
        sets = _narrow(eq, {q: domains[q] for q in eq.variables}, targets)
        if sets is None:
            return None
        for q in targets:
            out[q] = sets[q] & domains[q]
            if out[q].is_empty():
                return None
    return out


#: in a graph with a cycle, the first propagation stops once a round narrows no
#: domain by more than this: around a cycle the fixed point is approached only
#: linearly (each round about halves the excess: the Stephenson six-bar took 22
#: rounds to 1e-9), and ``refine`` decides the cut exactly and bounds the rest anyway
CYCLE_PROGRESS = 1e-3
#: in a graph with a cycle, a domain is kept to at most this many arcs (``_coarsened``)
MAX_ARCS = 16
#: how much a coarsened domain must shrink for propagation to go on with it
COARSE_PROGRESS = 0.1
#: in a graph without a cycle, with ``propagate(merged=...)``: at most this many arcs per
#: domain.  A chain of four-bars' sets double per loop; at 32 arcs a chain of 50 costs
#: about 1 s (2 s at 64 arcs, ``benchmarks/bench_growth.py``), and the answer is still
#: a list of ranges a user can read
CHAIN_MAX_ARCS = 32


def _fragmented(domain, gap: float) -> bool:
    """More than CHAIN_MAX_ARCS arcs, or two closer than ``gap``."""
    if len(domain) > CHAIN_MAX_ARCS:
        return True
    pieces = list(domain)
    return any(b[0] - a[1] < gap for a, b in zip(pieces, pieces[1:]))


def _coarsened(domain, most: int, gap: float = 0.0):
    """The domain with its arcs merged across its gaps narrower than ``gap`` and
    across its smallest others, down to ``most`` arcs.

    Around isolated solutions of a rigid cycle (a joint of a six-bar fixed) each
    round of propagation can split every arc into several; the work per round
    then grows geometrically while the measure shrinks only linearly.  A coarser
    domain is a superset, so nothing is lost: ``refine`` separates the rest.
    A chain's sets are coarsened only where its caller asks (``propagate(merged=...)``),
    and are then enclosures."""
    pieces = list(domain)
    width = [pieces[i + 1][0] - pieces[i][1] for i in range(len(pieces) - 1)]
    order = sorted(range(len(pieces) - 1), key=width.__getitem__)
    narrow = sum(1 for w in width if w < gap)
    bridged = set(order[: max(len(pieces) - most, narrow)])
    merged = [list(pieces[0])]
    for i in range(1, len(pieces)):
        if i - 1 in bridged:
            merged[-1][1] = pieces[i][1]
        else:
            merged.append(list(pieces[i]))
    return type(domain)(tuple(p) for p in merged)


def _narrow(eq: Equation, domains: Mapping[str, ArcSet], targets,
            known: Mapping[str, ArcSet] | None = None) -> Domains | None:
    """``_narrow_exact``, made robust to rounding.

    Near isolated solutions and flat configurations the closed forms are only
    accurate to about sqrt(eps), and a domain contracted onto a solution must
    not be lost to that.  So arcs narrower than TINY (not isolated values) are
    first widened by TINY: within limits that thin, the exact projection would
    decide by rounding which branches survive.  And when no solution (or an
    empty projection) is found while some domain is a value or narrower than
    TINY, it is asked again with those domains widened by TINY."""
    domains = {q: _thickened(domains[q]) for q in eq.variables}
    sets = _narrow_exact(eq, domains, targets, known)
    if sets is not None and not any(v.is_empty() for v in sets.values()):
        return sets
    tiny = [q for q in eq.variables if domains[q].measure() < TINY]
    if not tiny:
        return sets
    widened = {**domains, **{q: domains[q].widened(TINY) for q in tiny}}
    sets = _narrow_exact(eq, widened, targets, known)
    if sets is None or any(v.is_empty() for v in sets.values()):
        return None
    return sets


#: see ``_narrow``
TINY = 1e-7
#: arcs of a domain all narrower than this are isolated values known to rounding
#: (``_narrow`` widens thinner ones by TINY on both sides)
ISOLATED = 4 * TINY


def _isolated(domain) -> bool:
    return all(hi - lo < ISOLATED for lo, hi in domain)


def _thickened(domain):
    """The domain with every piece narrower than TINY, but not a single value, widened by
    TINY (an arc set, or an interval set of slider lengths)."""
    if not any(ATOL < hi - lo < TINY for lo, hi in domain):
        return domain
    return type(domain)((lo - TINY, hi + TINY) if ATOL < hi - lo < TINY else (lo, hi)
                        for lo, hi in domain)


def _narrow_exact(eq: Equation, domains: Mapping[str, ArcSet], targets,
                  known: Mapping[str, ArcSet] | None = None) -> Domains | None:
    """The projections of ``eq`` onto ``targets`` given the domains, or None when
    it has no solution in them.

    A variable whose domain is a few isolated values is pinned at each in turn
    and the projections of the pinned equations (a rigid vertex: fewer
    variables, often closed form) are united: the same set, much cheaper than
    placing candidates for a limit of isolated points.
    """
    discrete = next((q for q in eq.variables
                     if domains[q].is_finite_points() and len(domains[q]) <= MAX_BRANCHES), None)
    if discrete is None:
        limits = {q: domains[q] for q in eq.variables if not domains[q].is_full()}
        if not targets:
            return {} if feasible(eq, limits) else None
        if len(limits) == 1 and list(limits) == list(targets):
            # only the target is limited: its unlimited solution set (closed form) cut by it
            (q,) = targets
            sets = {q: project(eq, {}, q) & limits[q]}
            return None if sets[q].is_empty() else sets
        return solve_some(eq, limits, targets, known)
    rest = [q for q in targets if q != discrete]
    found: dict[str, list[tuple[float, float]]] = {q: [] for q in rest}
    values = []
    for value, _ in domains[discrete]:
        pinned = eq.pin({discrete: value})
        if pinned.n == 0:
            sets = {} if rigid_feasible(pinned, domains) else None
        else:
            sets = _narrow_exact(pinned, domains, [q for q in rest if q in pinned.variables],
                                 known)
        if sets is None or any(v.is_empty() for v in sets.values()):
            continue  # no solution with this value (an empty projection says so too)
        values.append(value)
        for q in rest:
            # a variable that pinning made rigid keeps its (one-value) domain
            found[q] += list(sets[q] if q in sets else domains[q])
    if not values:
        return None
    out = {q: type(domains[q])(pieces) for q, pieces in found.items()}
    if discrete in targets:
        out[discrete] = type(domains[discrete])((v, v) for v in values)
    return out


#: a domain of at most this many isolated values is branched on value by value
MAX_BRANCHES = 16


def tree_witness(equations: Sequence[Equation], domains: Mapping[str, ArcSet],
                 limits: Mapping[str, ArcSet]) -> dict[str, float] | None:
    """One configuration of an acyclic graph of equations whose shared domains are
    the exact fixed point of ``propagate`` (every value extends to a solution), or None.

    The equations are visited breadth-first from each component's first one; each
    is closed on its own (§3) with the shared variables already given pinned, the
    others in their domains and the private ones in ``limits``, by the construction
    ``witness.preferred_witness`` takes (uncrossed, away from folds and limits).  In a tree the
    equation holding a pinned value v shares nothing else with what is already
    fixed, and v is in its domain, so some solution of the equation extends v; the
    values it gives the next shared variables are in their (exact) domains, so the
    walk continues without backtracking: one closed-form construction per equation,
    however many arcs the domains have (a chain of N four-bars: 2^N).  None only
    when rounding defeats a construction (a value on a thin arc's edge)."""
    shared = shared_variables(equations)
    holders: dict[str, list[int]] = {}
    for e, eq in enumerate(equations):
        for q in set(eq.variables) & shared:
            holders.setdefault(q, []).append(e)
    values: dict[str, float] = {}
    seen: set[int] = set()
    for root in range(len(equations)):
        if root in seen:
            continue
        seen.add(root)
        queue = [root]
        while queue:
            e = queue.pop(0)
            eq = equations[e]
            given = {q: ArcSet.point(values[q]) if q in values else
                     domains[q] if q in shared else limits[q] for q in eq.variables}
            found = preferred_witness(eq, given)
            if found is None:
                return None
            values.update({q: v for q, v in found.items() if q not in values})
            for q in set(eq.variables) & shared:
                for nxt in holders[q]:
                    if nxt not in seen:
                        seen.add(nxt)
                        queue.append(nxt)
    return values
