"""Exact projections of one rotation equation under joint limits (method notes §4).

Limits are arc sets on the equation's variables.  The angle of a vertex
``v = sum(s*q) + c`` is limited to the Minkowski sum of ``s*L_q``, shifted by c.

The key property (paper §6, Fig. 5): no local extremum of a variable over the
solution set lies inside the range given by its solution set.  Hence every
end point of the projection onto a vertex, with every limit respected, is an
end point of that vertex's solution set in an equation obtained by pinning
some subset of the *binding* limited vertices at end points of their limits
(a *stratum*).  ``project_vertex`` collects those candidates and tests one
point in each gap between consecutive candidates (and each candidate) with
the exact decision procedure ``feasible``.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping

from .arcs import ATOL, TAU, ArcSet, wrap_angle
from .equation import Equation, closes, vertex_set

Limits = Mapping[str, ArcSet]


def vertex_limit(eq: Equation, k: int, limits: Limits) -> ArcSet:
    """Limit of the angle of vertex k: ``c + sum(s * L_q)`` (Minkowski sum)."""
    vertex = eq.vertices[k]
    total = ArcSet.point(vertex.const)
    for name, sign in vertex.terms:
        lim = limits.get(name)
        if lim is None or lim.is_full():
            return ArcSet.full()
        total = total.minkowski_sum(lim.affine(sign, 0.0))
    return total


def _boxes(eq: Equation, limits: Limits) -> list[tuple[ArcSet, ArcSet]] | None:
    """``(S_k, L_k)`` of every vertex, or None when some ``S_k & L_k`` is empty."""
    if not closes(eq):
        return None
    boxes = []
    for k in range(eq.n):
        s = vertex_set(eq, k)
        lim = vertex_limit(eq, k, limits)
        if (s & lim).is_empty():
            return None
        boxes.append((s, lim))
    return boxes


def _binding(boxes: list[tuple[ArcSet, ArcSet]]) -> list[int]:
    """Vertices whose limit actually cuts their solution set."""
    return [k for k, (s, lim) in enumerate(boxes) if not lim.is_full() and (s & lim) != s]


def feasible(eq: Equation, limits: Limits) -> bool:
    """Whether the equation has a solution with every variable within its limits.

    Exact decision (see module docstring).  With a binding vertex i, a
    solution exists iff the projection onto i meets L_i; that closed set, if
    non-empty, contains one of its boundary points, which is either an end
    point of L_i or an end point of S_i in some stratum.  Each such point is
    pinned and decided recursively (pinned equations have fewer variables).
    """
    if eq.n == 0:
        return eq.rigid_closes
    boxes = _boxes(eq, limits)
    if boxes is None:
        return False
    binding = _binding(boxes)
    if not binding:
        return True
    for k, (s, lim) in enumerate(boxes):
        both = s & lim
        if both.is_finite_points():
            return any(feasible(eq.pin_vertex(k, lo), limits) for lo, _ in both)
    i = min(binding, key=lambda k: len(boxes[k][1].endpoints()))
    s_i, lim_i = boxes[i]
    for e in lim_i.endpoints():
        if s_i.contains(e) and feasible(eq.pin_vertex(i, e), limits):
            return True
    key = eq.vertices[i].variables[0]
    others = [eq.vertices[k].variables[0] for k in binding if k != i]
    for stratum in _strata(eq, limits, others):
        ki = _vertex_index(stratum, key)
        if ki is None:
            continue
        for c in vertex_set(stratum, ki).endpoints():
            if vertex_limit(stratum, ki, limits).contains(c) and feasible(
                stratum.pin_vertex(ki, c), limits
            ):
                return True
    return False


def _vertex_index(eq: Equation, variable: str) -> int | None:
    try:
        return eq.vertex_of(variable)
    except KeyError:
        return None


def _strata(eq: Equation, limits: Limits, keys: list[str]) -> Iterator[Equation]:
    """``eq`` and every equation obtained by pinning a subset of the vertices named
    by ``keys`` at end points of their limits, skipping those with no solution
    inside the limits (their refinements have none either)."""
    yield eq
    for idx, key in enumerate(keys):
        k = _vertex_index(eq, key)
        if k is None:
            continue
        s = vertex_set(eq, k)
        for e in vertex_limit(eq, k, limits).endpoints():
            if not s.contains(e):
                continue
            pinned = eq.pin_vertex(k, e)
            if pinned.n == 0:
                if pinned.rigid_closes:
                    yield pinned
                continue
            if _boxes(pinned, limits) is not None:
                yield from _strata(pinned, limits, keys[idx + 1 :])


def _candidates(eq: Equation, limits: Limits, k: int) -> list[float]:
    """Candidate end points (angles of vertex k in ``eq``) of its projection."""
    vertex = eq.vertices[k]
    key = vertex.variables[0]
    boxes = _boxes(eq, limits)
    assert boxes is not None
    out = list(boxes[k][1].endpoints()) + list(boxes[k][0].endpoints())
    others = [eq.vertices[i].variables[0] for i in _binding(boxes) if i != k]
    own = set(vertex.variables)
    for stratum in _strata(eq, limits, others):
        kt = _vertex_index(stratum, key)
        if kt is None:
            continue
        merged = stratum.vertices[kt]
        shift = merged.const - vertex.const
        extra = [(q, s) for q, s in merged.terms if q not in own]
        ends = vertex_set(stratum, kt).endpoints()
        if not extra:
            out.extend(e - shift for e in ends)
            continue
        rest = ArcSet.point(0.0)
        for q, s in extra:
            lim = limits.get(q, ArcSet.full())
            rest = rest.minkowski_sum(lim.affine(s, 0.0))
        out.extend(e - shift - r for e in ends for r in rest.endpoints())
    return _dedupe(out)


def _dedupe(angles: list[float]) -> list[float]:
    ordered = sorted(wrap_angle(a) for a in angles)
    out: list[float] = []
    for a in ordered:
        if not out or a - out[-1] > 4 * ATOL:
            out.append(a)
    if len(out) > 1 and out[0] + TAU - out[-1] <= 4 * ATOL:
        out.pop()
    return out


def project_vertex(eq: Equation, limits: Limits, k: int) -> ArcSet:
    """Exact set of angles of vertex k over all solutions within the limits."""
    boxes = _boxes(eq, limits)
    if boxes is None:
        return ArcSet.empty()
    s_k, lim_k = boxes[k]
    box = s_k & lim_k
    if not _binding(boxes) or _binding(boxes) == [k]:
        return box
    cands = _candidates(eq, limits, k)
    if not cands:
        return box if feasible(eq.pin_vertex(k, 0.0), limits) and box.contains(0.0) else (
            ArcSet.empty()
        )

    def ok(t: float) -> bool:
        return box.contains(t) and feasible(eq.pin_vertex(k, t), limits)

    pieces: list[tuple[float, float]] = []
    m = len(cands)
    for idx, c in enumerate(cands):
        nxt = cands[(idx + 1) % m] + (TAU if idx + 1 == m else 0.0)
        if ok(c):
            pieces.append((c, c))
        if nxt - c > 4 * ATOL and ok(0.5 * (c + nxt)):
            pieces.append((c, nxt))
    return ArcSet(pieces)


def project(eq: Equation, limits: Limits, variable: str) -> ArcSet:
    """Exact set of values of ``variable`` over all solutions within the limits."""
    k = eq.vertex_of(variable)
    vertex = eq.vertices[k]
    angles = project_vertex(eq, limits, k)
    own = limits.get(variable, ArcSet.full())
    (sign,) = [s for q, s in vertex.terms if q == variable]
    rest = ArcSet.point(0.0)
    for q, s in vertex.terms:
        if q != variable:
            rest = rest.minkowski_sum(limits.get(q, ArcSet.full()).affine(s, 0.0))
    # v = sign*q + rest + c  =>  q = sign*(v - c - rest)
    values = angles.shift(-vertex.const).minkowski_sum(rest.negate()).affine(sign, 0.0)
    return values & own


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
    """One solution within the limits (§3's constructive procedure), or None.

    Vertices are fixed one at a time at the middle of the longest arc of
    their current projection; every value chosen this way extends to a
    solution, so the procedure never backtracks.
    """
    values: dict[str, float] = {}
    current = eq
    while current.n > 0:
        allowed = project_vertex(current, limits, 0)
        if allowed.is_empty():
            return None
        angle = allowed.midpoint_of_largest()
        vertex = current.vertices[0]
        values.update(split_compound(vertex.terms, angle - vertex.const, limits))
        current = current.pin_vertex(0, angle)
    return values if current.rigid_closes else None


def solve_all(eq: Equation, limits: Limits) -> dict[str, ArcSet]:
    """Projection onto every variable of the equation."""
    return {q: project(eq, limits, q) for q in eq.variables}

