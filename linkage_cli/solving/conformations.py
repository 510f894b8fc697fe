"""Isolated configurations inside a family (a rigid conformation beside a flexible one).

For a loop of rotation equations cut at x, Succ(p) is the set of values x
reaches round the cycle from x = p (``mappings``).  When fixing x leaves no
freedom, Succ(p) is a few values: branches of a multi-valued curve.  A family
of configurations (cyclohexane's boats) is a branch lying on the diagonal,
Succ(p) = p over an interval; an isolated configuration (a chair) is another
branch crossing the diagonal at one point p*, hidden inside the family's
interval of x and inside every joint's set.  This module finds the crossings:
each branch's offset ``Succ(p) - p`` is followed between scan points, a
change of sign is bisected down to p*, and the configuration at p* is built
and kept when the loop-closure Jacobian has full rank there (mobility 0).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from itertools import product

import numpy as np

from ..geometry.arcs import ATOL, TAU, ArcSet
from ..geometry.equation import Equation
from ..mechanism.model import Mechanism
from . import cycles, graph, rigid_cut
from .forked import halves
from .polish import polish

#: offsets of Succ closer than this to 0 are the diagonal itself (the family): the
#: closed forms at points (``rigid_cut.points``) put cyclohexane's family up to 4e-11 off it
#: near a chair, and a crossing found to 1e-9 is polished exactly anyway
ON_DIAGONAL = 1e-9
#: a branch is followed from one scan point to the next when its offset moves less
FOLLOW = 0.5
#: bisection ends when the bracket of p* is this narrow
BRACKET = 1e-10
#: at p*, a shared variable whose arcs are all narrower than this takes each in turn
NARROW = 1e-5


def _offsets(split: list[Equation], copy: str, domains: Mapping[str, ArcSet], x: str,
             points: Sequence[float], precision: float,
             steps: list[rigid_cut.Step] | None = None) -> list[list[float] | None]:
    """``Succ(p) - p`` (wrapped to [-pi, pi]) as isolated values, for each p of
    ``points``; None where Succ(p) is not a finite set (fixing x leaves freedom: no
    crossing analysis).  With ``steps`` (``rigid_cut.plan`` of the cut graph) Succ(p)
    is the copy's values in the configurations at p (``rigid_cut.points``: the same
    closed forms, every point at once, without propagation); where a pinning is
    degenerate, and without ``steps``, propagation gives it."""
    succs = (rigid_cut.points(steps, x, points, {**domains, copy: domains[x]}).each(copy)
             if steps is not None else [None] * len(points))
    out = []
    for p, succ_values in zip(points, succs):
        if succ_values is not None:
            out.append(_distinct_offsets(succ_values, p))
            continue
        doms = {**domains, x: ArcSet.point(p), copy: domains[x]}
        narrowed = graph.propagate(split, doms, precision,
                                   only=graph.shared_variables(split) | {copy})
        if narrowed is None:
            out.append([])
            continue
        succ = narrowed[copy]
        if not succ.is_finite_points():
            out.append(None)
            continue
        out.append([math.remainder(lo - p, TAU) for lo, _ in succ])
    return out


def _distinct_offsets(values: np.ndarray, p: float) -> list[float]:
    """The offsets ``v - p`` of the values, wrapped to [-pi, pi), ascending, those within
    ATOL of the one before dropped (the values as a set of angles, as
    ``ArcSet.points`` takes them)."""
    offsets = np.sort(np.remainder(values - p + math.pi, TAU) - math.pi)
    keep = np.ones(len(offsets), dtype=bool)
    keep[1:] = np.diff(offsets) > ATOL
    return offsets[keep].tolist()


def _nearest(values: Sequence[float], target: float) -> float | None:
    off = [v for v in values if abs(v) > ON_DIAGONAL]
    return min(off, key=lambda v: abs(v - target)) if off else None


def crossings(equations: Sequence[Equation], domains: Mapping[str, ArcSet], x: str,
              samples: int = 90, precision: float = 1e-9) -> list[float]:
    """Values p* where a branch of Succ off the diagonal crosses it, inside the arcs
    of x's domain wider than a scan step (isolated fixed points elsewhere are
    already the domain's isolated values).  The scan's points, then the brackets'
    bisections, run in two halves at once (``forked.halves``); where the cut graph is
    rigid, in one process, each a batch of closed forms (``_offsets``)."""
    split, copy = cycles.split_at(equations, x)
    step = TAU / samples
    steps = rigid_cut.plan(split, x)

    def offsets(points):
        return _offsets(split, copy, domains, x, points, precision, steps)

    in_parts = halves if steps is None else (lambda work, items, least=1: work(items))
    brackets: list[tuple[float, float, float, float]] = []
    for lo, hi in domains[x].arcs:
        if hi - lo < step:
            continue
        grid = [float(p) for p in np.linspace(lo, hi, max(2, int((hi - lo) / step) + 1))]
        first = offsets(grid[:1])
        if first[0] is None:
            return []  # fixing x leaves freedom: no crossing analysis
        scanned = first + in_parts(offsets, grid[1:])
        if any(current is None for current in scanned):
            return []
        for p0, p1, before, current in zip(grid, grid[1:], scanned, scanned[1:]):
            for d0 in before:
                if abs(d0) <= ON_DIAGONAL or abs(d0) > FOLLOW:
                    continue
                d1 = _nearest(current, d0)
                if d1 is not None and abs(d1 - d0) < FOLLOW and d1 * d0 < 0:
                    brackets.append((p0, p1, d0, d1))
    inner = _middle if steps is None else _about_secant
    found = in_parts(lambda part: _bisect(offsets, part, inner), brackets, least=2)
    return sorted(set(round(p, 9) for p in found))


def _middle(lo: float, hi: float, d_lo: float, d_hi: float) -> list[float]:
    """Bisection's one point inside a bracket (each costs a propagation)."""
    return [0.5 * (lo + hi)]


#: where the offsets come in closed form (``rigid_cut.points``: a batch costs about as
#: much as one point), a bracket of width w is cut at its quarters and at the secant's
#: root r and r +- w * 10**-k for these k: the bracket shrinks four times at least, and
#: to about the secant's error (quadratic) where the branch is smooth
SECANT_STEPS = range(1, 7)


def _about_secant(lo: float, hi: float, d_lo: float, d_hi: float) -> list[float]:
    """The points inside a bracket where the offsets come in closed form: its quarters,
    the secant's root and points about it (SECANT_STEPS), ascending."""
    width = hi - lo
    root = lo + width * d_lo / (d_lo - d_hi)
    near = [root + sign * width * 10.0 ** -k for k in SECANT_STEPS for sign in (-1.0, 1.0)]
    quarters = [lo + width * i / 4 for i in (1, 2, 3)]
    return sorted({p for p in [root, *near, *quarters] if lo < p < hi})


def _bisect(offsets, brackets: Sequence[tuple[float, float, float, float]],
            inner_points) -> list[float]:
    """Narrow each bracket ``(lo, hi, d_lo, d_hi)`` of a crossing, following the branch
    whose offsets are d_lo < 0 < d_hi (or the reverse) at its ends: each step takes the
    offsets at the points ``inner_points(lo, hi, d_lo, d_hi)`` inside every bracket still
    open (one call of ``offsets(points)`` for all) and keeps the part between two
    neighbouring points where the branch changes sign; at each point the branch's offset
    is the one nearest the line through the bracket's, and it is lost when that one
    lies more than the bracket's span of offsets beyond the offsets at its ends (a
    branch that curves may pass either end's offset).  A bracket ends when it is
    BRACKET wide or the branch is lost."""
    open_ = [list(b) for b in brackets]
    found: list[float | None] = [None] * len(open_)
    while True:
        active = [k for k, b in enumerate(open_) if found[k] is None and b[1] - b[0] > BRACKET]
        for k, b in enumerate(open_):
            if found[k] is None and k not in active:
                found[k] = 0.5 * (b[0] + b[1]) % TAU
        if not active:
            return [p for p in found if p is not None]
        inner = {k: inner_points(*open_[k]) for k in active}
        values = offsets([p for k in active for p in inner[k]])
        start = 0
        for k in active:
            lo, hi, d_lo, d_hi = open_[k]
            part = values[start:start + len(inner[k])]
            start += len(inner[k])
            for p, got in zip(inner[k], part):
                d = _nearest(got or [], d_lo + (d_hi - d_lo) * (p - lo) / (hi - lo))
                if d is None or abs(d - 0.5 * (d_lo + d_hi)) > 1.5 * abs(d_hi - d_lo) + 1e-12:
                    found[k] = p % TAU
                    break
                if d * d_lo > 0:
                    lo, d_lo = p, d
                else:
                    hi, d_hi = p, d
                    break
            open_[k] = [lo, hi, d_lo, d_hi]


def isolated_configurations(mechanism: Mechanism, equations: Sequence[Equation],
                            domains: Mapping[str, ArcSet], x: str,
                            precision: float = 1e-9) -> list[dict[str, float]]:
    """Verified configurations at the crossings whose loop-closure Jacobian has full
    rank (isolated: nothing moves them), one per distinct configuration."""
    from ..mechanism.closure import closure_rank, residual

    joints = [j.name for j in mechanism.joints]
    split, copy = cycles.split_at(equations, x)
    steps = rigid_cut.plan(split, x)
    out: list[dict[str, float]] = []
    for p in crossings(equations, domains, x, precision=precision):
        if steps is not None:
            found = _polished_at(equations, steps, copy, domains, x, p, precision)
        else:
            found = _witnesses_at(equations, domains, x, p, precision)
        for config in found:
            values = {q: config[q] for q in joints}
            if residual(mechanism, values) >= 1e-9 or closure_rank(mechanism, values) < len(joints):
                continue
            if not any(max(abs(math.remainder(values[q] - o[q], TAU)) for q in joints) < 1e-6
                       for o in out):
                out.append(values)
    return out


#: how far from x = p the copy may be in the configurations polished at a crossing
CROSSING_ROOM = 1e-6


def _polished_at(equations, steps, copy: str, domains: Mapping[str, ArcSet], x: str,
                 p: float, precision: float) -> list[dict[str, float]]:
    """The configurations of the cut graph at x = p (``rigid_cut.points``) whose
    copy of x is within CROSSING_ROOM of p, polished onto the real equations (Gauss-Newton)
    within the domains widened by ``cycles.PROOF_MARGIN``: the family's and the crossing
    branch's (only the latter is isolated).  Where a pinning at p is degenerate, the
    witnesses of ``_witnesses_at``."""
    room = {q: d.widened(cycles.PROOF_MARGIN) for q, d in domains.items()}
    found = rigid_cut.points(steps, x, [p], {**domains, copy: domains[x]}).at(0)
    if found is None:
        return _witnesses_at(equations, domains, x, p, precision)
    out: list[dict[str, float]] = []
    tried: list[dict[str, float]] = []
    for config in found:
        if abs(math.remainder(config.pop(copy) - p, TAU)) > CROSSING_ROOM or any(
                _same(config, other) for other in tried):
            continue  # off the diagonal, or a configuration met already (a flat triangle's)
        tried.append(config)
        polished = polish(list(equations), config, {}, room)
        if polished is not None and all(room[q].contains(v) for q, v in polished.items()):
            out.append(polished)
    return out


def _same(one: Mapping[str, float], other: Mapping[str, float], tol: float = 1e-9) -> bool:
    """Whether two configurations agree in every variable to ``tol`` (on the circle)."""
    return all(abs(math.remainder(v - other[q], TAU)) <= tol for q, v in one.items())


def _witnesses_at(equations, domains: Mapping[str, ArcSet], x: str, p: float,
                  precision: float) -> list[dict[str, float]]:
    """Whole-mechanism witnesses with x within 1e-7 of p, one per choice of the shared
    variables' values where propagation leaves them narrower than NARROW."""
    shared = sorted(graph.shared_variables(equations) - {x})
    near = {**domains, x: ArcSet.closed(p - 1e-7, p + 1e-7)}
    narrowed = graph.propagate(equations, near, precision)
    if narrowed is None:
        return []
    choices = [[0.5 * (lo + hi) for lo, hi in narrowed[q]]
               if all(hi - lo < NARROW for lo, hi in narrowed[q]) else [None]
               for q in shared]
    out = []
    for combo in product(*choices):
        pins = {q: ArcSet.closed(v - 1e-7, v + 1e-7) for q, v in zip(shared, combo)
                if v is not None}
        doms = graph.propagate(equations, {**narrowed, **pins}, precision)
        config = cycles.mechanism_witness(equations, doms, precision) if doms else None
        if config is not None:
            out.append(config)
    return out
