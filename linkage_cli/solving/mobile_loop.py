"""A loop of four to seven revolute joints with one degree of freedom: every joint's set
under limits.

The loop is a general 7R, or an overconstrained loop that moves although it has
fewer joints (Bennett's 4R, Goldberg's 5R, Bricard's 6R).  Fixing joint j at a value
leaves the other n - 1 joints to close a known pose: for a 7R a 6R problem
(``ik6r``); for fewer joints the same 6R problem padded with 7 - n *virtual* joints,
each ``C Rx(v) C^-1`` for a fixed generic rigid step C, so that v = 0 is the true
loop: its solutions with every v = 0 are exactly the cut's (``loop_cuts``).  So "does
the loop close with q_j = v inside every limit?" is decided by one eigenvalue
problem.  The ends of q_j's set (its values over closing configurations inside
every limit) are among three kinds of candidate:

- the ends of q_j's own limits;
- *limit hits*: closing configurations with another joint k at an end of its
  limits (one cut solve per end, shared by all joints), inside every limit;
- *folds* of q_j: where q_j is extremal along the curve of configurations, so that
  two solutions of the cut at j merge.  A sweep of q_j over SWEEP values finds
  where the number of solutions changes; each such step is bisected (all of them
  at once) and the fold refined by Newton on the closure and ``t_j = 0``, t the
  curve's tangent (``fold_function``).

Between consecutive candidates q_j's set is all in or all out: a cut solve at the
middle (and at the quarters: two folds inside one sweep step would show there as
disagreeing tests, and the step is then swept finer) decides.  A candidate whose
neighbouring gaps are both out but whose configuration is inside every limit is
an isolated value.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping

import numpy as np

from ..geometry import ik6r
from ..geometry.arcs import ATOL, TAU, ArcSet
from . import loop_cuts

#: values of a joint in its sweep (over the full circle; an arc of limits gets its
#: share, at least 24)
SWEEP = 360
#: values of a joint in a finer sweep (``_finer``)
FINER = 48
#: finer sweeps round values a joint's set misses, at most (``sets_of``): past them
#: the joint's cuts disagree with the others' too often to be trusted
MAX_NARROW = 12
#: a sweep step where the count of solutions changes is bisected down to this width
#: (radians) before Newton refines the fold in it (``_folds``): the two solutions that
#: merge there are still about sqrt of it apart, a good start on either side
NEWTON_BRACKET = 1e-6
#: and, for a fold Newton does not refine, on down to this; much narrower, the two
#: solutions that merge at the fold are one to SAME
FOLD_BRACKET = 1e-9


def inside(q: np.ndarray, limits: list[ArcSet]) -> np.ndarray:
    """Which configurations (rows of q) are inside every limit (within ATOL, as
    ``ArcSet.contains``)."""
    ok = np.ones(len(q), dtype=bool)
    for k, lim in enumerate(limits):
        if lim.is_full():
            continue
        hit = np.zeros(len(q), dtype=bool)
        for lo, hi in lim:
            d = np.remainder(q[:, k] - lo, TAU)
            hit |= (d <= hi - lo + ATOL) | (d >= TAU - ATOL)
        ok &= hit
    return ok


def _in_set(values: np.ndarray, s: ArcSet) -> np.ndarray:
    """Which values lie in the arc set (within ATOL)."""
    return inside(values[:, None], [s])


def _sweep_points(domain: ArcSet) -> list[float]:
    if domain.is_full():
        return list(np.linspace(0.0, TAU, SWEEP, endpoint=False))
    out: list[float] = []
    for lo, hi in domain:
        count = max(24, int(SWEEP * (hi - lo) / TAU))
        out += list(np.linspace(lo, hi, count))
    return out


def _closure_jacobian(b, joints, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(error (6), Jacobian (6, n)) of the loop's closure at joint values q
    (``ik6r.closure_twists`` at t_k = s_k q_k + c_k, column k times s_k)."""
    signs = np.array([s for _, s, _ in joints], dtype=float)
    consts = np.array([c for _, _, c in joints])
    error, jac = ik6r.closure_twists(b[None], (signs * q + consts)[None])
    return error[0], jac[0] * signs


def fold_rows(jac: np.ndarray) -> tuple[int, ...]:
    """The n - 1 rows of the 6 x n closure Jacobian (rank n - 1 along the motion) that
    are best conditioned (largest least singular value; all six for a 7R)."""
    n = jac.shape[1]
    return max(itertools.combinations(range(6), n - 1),
               key=lambda rows: np.linalg.svd(jac[list(rows)], compute_uv=False)[-1])


def fold_function(jac: np.ndarray, j: int, rows: tuple[int, ...]) -> float:
    """``det J_R,-j``: J's rows R without column j.  Along the motion the tangent t
    spans J's null space, and by Cramer's rule on J_R (rank n - 1) t_j is this minor up
    to a common factor: it vanishes exactly at the folds of q_j (for a 7R, ``det J_-j``)."""
    return float(np.linalg.det(np.delete(jac[list(rows)], j, axis=1)))


def _fold_distance(b, joints, j: int, q: np.ndarray) -> float:
    """How far q is from a fold of joint j: its closure error plus |fold_function|."""
    error, jac = _closure_jacobian(b, joints, q)
    return float(np.max(np.abs(error)) + abs(fold_function(jac, j, fold_rows(jac))))


def refine_fold(b, joints, j: int, q: np.ndarray, steps: int = 8) -> np.ndarray | None:
    """Gauss-Newton from q on the closure and ``fold_function = 0`` (7 equations in n
    unknowns, rank n on the motion; the minor's gradient by central differences, its
    rows chosen at q); the fold configuration, or None when it does not converge."""
    q = np.array(q, dtype=float)
    rows = fold_rows(_closure_jacobian(b, joints, q)[1])

    def residual(x):
        error, jac = _closure_jacobian(b, joints, x)
        return np.append(error, fold_function(jac, j, rows))

    for _ in range(steps):
        f = residual(q)
        if np.max(np.abs(f)) < 1e-14:
            break
        h = 1e-7
        grad = np.array([(residual(q + h * e) - residual(q - h * e)) / (2 * h)
                         for e in np.eye(len(q))]).T
        q = q - np.linalg.lstsq(grad, f, rcond=None)[0]
    f = residual(q)
    return np.remainder(q, TAU) if np.max(np.abs(f[:6])) < 1e-11 else None


def _folds(b, joints, sweeps, unrefined: set[int] | None = None, near: float = 1e-7
           ) -> dict[int, list[np.ndarray]]:
    """Per joint j, configurations at its folds: the steps of its sweep ``sweeps[j] =
    (values, configurations, circular)`` where the count changes, all bisected together
    (every joint's at once) to NEWTON_BRACKET, then refined by ``refine_fold``
    (``_refined``; the fold may lie ``near`` beyond its bracket: through deformed
    loops, whose solutions near a fold can be lost, up to ``ik6r.DEFORM``).  A fold
    that does not refine so is bisected on to FOLD_BRACKET (narrower, two merging
    solutions become one) and tried again; one that still does not keeps its start at
    the bracket's value (its joint added to ``unrefined``: that end is then known to
    the bracket's width only where the solves near it are exact)."""
    brackets = []  # [joint, lo, hi, count at lo, count at hi, configurations on the side with more]
    for j, (grid, found, circular) in sweeps.items():
        steps = [(grid[i], grid[i + 1], found[i], found[i + 1]) for i in range(len(grid) - 1)]
        if circular:
            steps.append((grid[-1], grid[0] + TAU, found[-1], found[0]))
        brackets += [[j, lo, hi, len(a), len(c), a if len(a) > len(c) else c]
                     for lo, hi, a, c in steps if len(a) != len(c)]
    _bisect(b, joints, brackets, NEWTON_BRACKET)
    folds = _refined(b, joints, brackets, None, near)
    late = [k for k, fold in enumerate(folds) if fold is None]
    if late:
        narrow = [brackets[k] for k in late]
        _bisect(b, joints, narrow, FOLD_BRACKET)
        for k, fold in zip(late, _refined(b, joints, narrow, set() if unrefined is None
                                          else unrefined, near)):
            folds[k] = fold
    out: dict[int, list[np.ndarray]] = {j: [] for j in sweeps}
    for br, found in zip(brackets, folds):
        out[br[0]] += found
    return out


def _bisect(b, joints, brackets: list[list], width: float) -> None:
    """Halve every bracket (all at once, one batch of cuts a round) until each is at
    most ``width`` wide, keeping the count change inside it."""
    while True:
        open_ = [k for k, br in enumerate(brackets) if br[2] - br[1] > width]
        if not open_:
            return
        middles = [0.5 * (brackets[k][1] + brackets[k][2]) for k in open_]
        at = loop_cuts.cut_many(b, joints, [brackets[k][0] for k in open_], middles)
        for k, mid, sols in zip(open_, middles, at):
            br = brackets[k]
            if len(sols) == br[3]:
                br[1] = mid
            else:
                br[2], br[4] = mid, len(sols)


def _refined(b, joints, brackets: list[list], unrefined: set[int] | None, near: float
             ) -> list[list[np.ndarray] | None]:
    """Each bracket's folds by ``refine_fold``: one from the middle of every pair of
    close solutions on the side with more (several folds can share a step: the two
    copies of a configuration of a ball joint, whose angles cover it twice), else from
    whichever solution there is nearest a fold (``_fold_distance``).  A fold in the
    bracket or ``near`` beyond it is the bracket's.  One further off is still a fold
    (verified), kept beside: through deformed loops the count can change well before
    the fold, where the solutions near it are lost.  Where no fold is the bracket's:
    None, or with ``unrefined`` given, the start at the bracket's value too (its joint
    added to ``unrefined``)."""
    sides = [br[2] if br[4] > br[3] else br[1] for br in brackets]
    out: list[list[np.ndarray] | None] = []
    for br, sols in zip(brackets, loop_cuts.cut_many(b, joints, [br[0] for br in brackets], sides)):
        j, lo, hi, far = br[0], br[1], br[2], br[5]
        value = (0.5 * (lo + hi)) % TAU
        start = None
        own: list[np.ndarray] = []
        beside: list[np.ndarray] = []
        if len(sols):
            pairs = [np.remainder(a + 0.5 * (np.remainder(c - a + math.pi, TAU) - math.pi), TAU)
                     for i, a in enumerate(sols) for c in sols[i + 1:]
                     if np.max(np.abs(np.remainder(a - c + math.pi, TAU) - math.pi)) < 1e-2]
            start = min(list(sols) + pairs, key=lambda q: _fold_distance(b, joints, j, q))
            for begin in pairs or [start]:
                fold = refine_fold(b, joints, j, begin)
                if fold is None or any(_same(fold, f) for f in own + beside):
                    continue
                inside = abs(math.remainder(fold[j] - value, TAU)) <= 0.5 * (hi - lo) + near
                (own if inside else beside).append(fold)
        if own:
            out.append(own + beside)
        elif unrefined is None:
            out.append(None)
        else:
            fold = (far[0] if start is None else start).copy()  # none at the side: the grid's
            fold[j] = value
            unrefined.add(j)
            out.append(beside + [fold])
    return out


def _same(a: np.ndarray, c: np.ndarray) -> bool:
    """Two configurations within 1e-7 in every joint."""
    return bool(np.max(np.abs(np.remainder(a - c + math.pi, TAU) - math.pi)) < 1e-7)


def _gaps(points: list[float], domain: ArcSet) -> list[tuple[float, float]]:
    """The stretches between neighbouring candidates inside the domain."""
    if domain.is_full():
        closed = points + [points[0] + TAU]
        return [(a, c) for a, c in zip(closed, closed[1:]) if c - a > 1e-12]
    out = []
    for lo, hi in domain:
        inner = sorted({p for p in points if ArcSet.closed(lo, hi).contains(p, 1e-12)}
                       | {lo % TAU, hi % TAU}, key=lambda p: (p - lo) % TAU)
        lifted = [lo + (p - lo) % TAU for p in inner]
        lifted = sorted(set(lifted) | {hi})
        out += [(a, c) for a, c in zip(lifted, lifted[1:]) if c - a > 1e-12]
    return out


def _decide(b, joints, limits, gaps: dict[int, list[tuple[float, float]]]):
    """Per joint, the gaps found in (tested at their middles and quarters, all joints'
    in one batch), the gaps whose tests disagree, and the configurations found."""
    pairs = [(j, lo + f * (hi - lo)) for j, gs in gaps.items() for lo, hi in gs
             for f in (0.25, 0.5, 0.75)]
    at = iter(loop_cuts.cut_many(b, joints, [j for j, _ in pairs], [v for _, v in pairs]))
    found: dict[int, list] = {j: [] for j in gaps}
    mixed: dict[int, list] = {j: [] for j in gaps}
    feasible = []
    for j, gs in gaps.items():
        for gap in gs:
            verdicts = []
            for _ in range(3):
                sols = next(at)
                verdicts.append(sols[inside(sols, limits)])
            feasible += [c for v in verdicts for c in v]
            if all(len(v) for v in verdicts):
                found[j].append((gap, verdicts[1][0]))
            elif any(len(v) for v in verdicts):  # two folds hidden in one sweep step
                mixed[j].append(gap)
    return found, mixed, feasible


def _finer(b, joints, j, limits, lo, hi, near: float) -> tuple[ArcSet, list[np.ndarray]]:
    """q_j's set inside [lo, hi], swept at FINER values of its own: for a gap whose
    tests disagree, or round a feasible value the set misses (a piece of the curve
    narrower than a sweep step)."""
    sub = ArcSet.closed(lo, hi)
    local = [lim if k != j else sub & lim for k, lim in enumerate(limits)]
    grid = list(np.linspace(lo, hi, FINER))
    folds = _folds(b, joints, {j: (grid, loop_cuts.cut_values(b, joints, j, grid), False)}, near=near)[j]
    points = sorted({lo, hi} | {float(lo + (q[j] - lo) % TAU) for q in folds
                                if inside(q[None], local)[0]})
    middles = [0.5 * (a + c) for a, c in zip(points, points[1:])]
    arcs, configs = [], []
    for (a, c), sols in zip(zip(points, points[1:]), loop_cuts.cut_values(b, joints, j, middles)):
        ok = sols[inside(sols, local)]
        if len(ok):
            arcs.append((a, c))
            configs.append(ok[0])
    return ArcSet(arcs), configs


#: a verified value this close beyond an end of a set moves that end out to it
#: (``_reach_out``): the precision of an end found by exact cut solves; through
#: deformed loops, ``ik6r.DEFORM`` (solutions that close near a fold can be lost)
NEAR = 1e-6


def _reach_out(s: ArcSet, values: np.ndarray, near: float) -> ArcSet:
    """s with each end that a value lies beyond by at most ``near`` moved out to it,
    until none does (a chain of values so spaced extends the end along it)."""
    values = [float(v) for v in values]
    while True:
        extra = []
        for v in values:
            for lo, hi in s:
                if 0.0 < (lo - v) % TAU <= near:
                    extra.append((v, lo))
                elif 0.0 < (v - hi) % TAU <= near:
                    extra.append((hi, hi + (v - hi) % TAU))
        if not extra:
            return s
        s = s.union(ArcSet(extra))
        values = [v for v in values if not s.contains(v)]


def limit_hits(b, joints, limits: list[ArcSet]) -> list[np.ndarray]:
    """Closing configurations with some joint at an end of its limits, inside every
    limit."""
    pairs = [(k, e) for k, lim in enumerate(limits) for e in lim.endpoints()]
    out = []
    for sols in loop_cuts.cut_many(b, joints, [k for k, _ in pairs], [e for _, e in pairs]):
        out += list(sols[inside(sols, limits)])
    return out


#: why a mobile loop's sets are tested, not proved (``sets_of``)
SWEPT = (f"a sweep of each joint ({SWEEP} values per turn), which would miss a piece of the "
         "motion narrower than one step of every sweep")
#: and why, besides, a loop solved through deformed loops is (``deformed``)
DEFORMED = ("solves of slightly deformed loops (neighbouring axes all meet), which would miss "
            "a configuration lost in the deformation")


def sets_of(b, joints, limits: Mapping[str, ArcSet]
            ) -> tuple[dict[str, ArcSet], list, str]:
    """Every joint's set under every limit, verified configurations in them, and what
    the sets come from (the module docstring; every joint's sweeps, bisections and tests
    in shared batches).  Then every feasible configuration met on the way is
    checked against every set: a value a set misses (a piece of the curve narrower than
    a sweep step of that joint, seen by another joint's sweep) is swept finer round it.
    The sets are tested, not proved complete, and what they come from (``SWEPT``, with
    ``DEFORMED`` where the loop had to be deformed and the joints whose folds could not
    be refined, located to FOLD_BRACKET) is returned with them."""
    names = [name for name, _, _ in joints]
    arcsets = [limits[q] for q in names]
    bent = loop_cuts.deformed(b, joints)
    near = ik6r.DEFORM if bent else 1e-7
    hits = limit_hits(b, joints, arcsets)
    grids = {j: _sweep_points(arcsets[j]) for j in range(len(names))}
    pairs = [(j, v) for j, grid in grids.items() for v in grid]
    at = iter(loop_cuts.cut_many(b, joints, [j for j, _ in pairs], [v for _, v in pairs]))
    sweeps = {j: (grid, [next(at) for _ in grid], arcsets[j].is_full())
              for j, grid in grids.items()}
    met = [c for _, found, _ in sweeps.values() for sols in found
           for c in sols[inside(sols, arcsets)]] + hits
    unrefined: set[int] = set()
    folds = _folds(b, joints, sweeps, unrefined, near)
    gaps, whole = {}, {}
    for j in grids:
        domain = arcsets[j]
        candidates = list(domain.endpoints()) + [float(q[j]) for q in hits]
        candidates += [float(q[j]) for q in folds[j] if inside(q[None], arcsets)[0]]
        points = sorted({round(c % TAU, 13) for c in candidates if domain.contains(c)})
        if points:
            gaps[j] = _gaps(points, domain)
        else:  # a full circle with no candidate: one test decides it all
            whole[j] = True
            gaps[j] = [(1.0, 1.0 + TAU)]
    found, mixed, feasible = _decide(b, joints, arcsets, gaps)
    met = np.array(met + feasible).reshape(-1, len(names))
    reach = ik6r.DEFORM if bent else NEAR
    sets, configurations, disagreed = {}, [], []
    for j, name in enumerate(names):
        if whole.get(j):
            arcs = [(0.0, TAU)] if found[j] else []
        else:
            arcs = [gap for gap, _ in found[j]]
        configurations += [c for _, c in found[j]]
        result = ArcSet(arcs)
        for lo, hi in mixed[j]:
            sub, configs = _finer(b, joints, j, arcsets, lo, hi, near)
            result, configurations = result.union(sub), configurations + configs
        step = TAU / SWEEP
        fold_met = [c for c in folds[j] if inside(c[None], arcsets)[0]]
        everything = np.concatenate([met, np.array(fold_met).reshape(-1, len(names))])
        missed = everything[~_in_set(everything[:, j], result)]
        result = _reach_out(result, missed[:, j], reach)
        missed = missed[~_in_set(missed[:, j], result)]
        for _ in range(MAX_NARROW):  # feasible, yet outside the set: a narrow piece
            if not len(missed):
                break
            v = float(missed[0, j])
            sub, configs = _finer(b, joints, j, arcsets, v - step, v + step, near)
            result = result.union(sub if not sub.is_empty() else ArcSet.point(v))
            configurations += configs or [missed[0]]
            missed = missed[~_in_set(missed[:, j], result)]
        if len(missed):  # the cuts at j disagree with the others': their values, as found
            result = result.union(ArcSet.points(missed[:, j]))
            disagreed.append(name)
        sets[name] = result
    reasons = [SWEPT] + ([DEFORMED] if bent else [])
    if disagreed:
        reasons.append(f"sweeps of {', '.join(disagreed)} that disagree with configurations "
                       f"the others found (past {MAX_NARROW} pieces swept finer, the rest are "
                       "points): degenerate cuts, whose sets may miss pieces")
    if unrefined:
        reasons.append("folds of " + ", ".join(names[j] for j in sorted(unrefined))
                       + f" located to {FOLD_BRACKET:g} rad")
    return sets, configurations, "; and ".join(reasons)
