"""Exact sets over a rigid cut: every variable's set as the image of closed-form branches.

Where fixing the cut x leaves every equation rigid (``rigid_cut.plan``), each
configuration with x at a given value is one of B branches, a choice of mirror
copy per triangle: q_b(x) in closed form (``rigid_cut.step_configurations``).
Branch b lives where every triangle closes (its margin, the least half-angle
product, >= 0), every variable lies in its limits, and, when the last equation is
a two-gon, its gap s1 - s2 is 0: at isolated roots, or along a run where it stays
below FAMILY (a flexible family, as cyclohexane's boat).  Each variable's set is
the union over branches and their runs [x0, x1] of the image of q_b, a continuous
function there: an arc from its least to its greatest lifted value, whose ends are
values at run ends or at interior extrema (folds of q).

1. Sample each arc of the cut's enclosure at cells no wider than CELL, every branch
   at once (numpy); where a variable turns by more than MAX_TURN between samples,
   sample finer.
2. Runs of samples where the branch lives (a limit within ATOL counts as met, as in
   ``ArcSet.contains``); each change located to adjacent doubles (``_bisect``), each
   local minimum of the margin inside a run searched (``_minimum``) for a dip below
   0, which splits the run.
3. Each interior extremum of a lifted variable refined by successive parabolic
   interpolation (``_minimum``).
4. Run ends that meet (``_bridges``: a fold, or a family passing onto the mirror
   branch at a flat triangle) joined by the short arcs between their values.
5. The candidate sets are then *certified* (``_certify``): the mean-value boxes of
   ``slopes.boxes`` (every branch on intervals of x with its derivative, rounded
   outwards: a sound outer bound of every configuration over a cell) must lie
   within CERTIFIED of the candidates; cells whose boxes stick out are split until
   they fit, or the cells get narrower than THINNEST, which gives up (None: the
   caller keeps its enclosure).  So every reported end is reached by a
   configuration built in closed form (verified by the caller) and bounded on its
   other side by the boxes.

What is not proved by intervals: that a branch stays alive between two samples
where it lives (the margin is searched for dips at its local minima, not bounded),
and, along a two-gon family, that its gap stays 0 between samples.

The module holds one algorithm, steps 1-5, whose parts only make sense together
(the runs, their ends, the bridges between them and the certification of what they
give); that is why it runs a little over 500 lines.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..geometry.arcs import ATOL, TAU, ArcSet
from . import cut_rows, rigid_cut, slopes

#: the widest cell of the sampling grid (radians of the cut)
CELL = TAU / 4096
#: a variable turning more than this between neighbouring samples asks a finer grid
MAX_TURN = 0.5
#: at most this many refinements of the grid (each 4x finer)
REFINEMENTS = 2
#: a two-gon's gap below this at consecutive samples: a flexible family (cyclohexane's
#: closed forms put its boat family up to 4e-11 off zero)
FAMILY = 1e-9
#: the rows must lie within this of the candidate sets (radians)
CERTIFIED = 1e-9
#: cells split below this width give up certification
THINNEST = 1e-13
#: parts a cell is split into while certifying, at least; more while few cells are
#: split, up to CELLS cells a round (a round's cost is mostly numpy's per-call overhead)
SPLIT = 8
CELLS = 256
MAX_SPLIT = 512
#: at most this many cells at once while certifying (each a box per branch and variable)
MAX_ROWS = 400_000
#: at most this many steps of false position or bisection (bisection reaches adjacent
#: doubles from a cell of CELL in about 45)
SEARCH_STEPS = 60


@dataclass(frozen=True)
class BranchSets:
    """Exact sets: per variable its set, and per arc the configurations reaching its
    two ends (lowest, highest)."""

    sets: dict[str, ArcSet]
    ends: dict[str, list[tuple[dict[str, float], dict[str, float]]]]


def limit_margin(v: np.ndarray, limit: ArcSet) -> np.ndarray:
    """Signed distance of angles into a set: > 0 inside, < 0 outside (radians)."""
    if limit.is_full():
        return np.full(v.shape, np.inf)
    best = np.full(v.shape, -np.inf)
    for lo, hi in limit.arcs:
        width = hi - lo
        d = np.remainder(v - lo, TAU)
        inside = np.minimum(d, width - d)
        outside = -np.minimum(d - width, TAU - d)
        best = np.maximum(best, np.where(d <= width, inside, outside))
    return best


class _Branches:
    """The closed forms of a plan, with the limits: evaluation of one branch per point."""

    def __init__(self, steps, cut: str, limits: Mapping[str, ArcSet]):
        self.steps, self.cut, self.limits = steps, cut, limits
        self.two_gon = any(s.equation.n - len(s.inputs) == 2 for s in steps)

    def at(self, xs) -> tuple[rigid_cut.BranchValues, np.ndarray]:
        """All branches at xs, and their margin with the limits' (B, n)."""
        e = rigid_cut.branch_values(self.steps, self.cut, xs)
        margin = e.margin.copy()
        for q, v in e.values.items():
            if q != self.cut:  # within ATOL of a limit is within it (``ArcSet.contains``)
                margin = np.minimum(margin, limit_margin(v, self.limits[q]) + ATOL)
        return e, margin

    def alive(self, margin: np.ndarray, gap: np.ndarray | None) -> np.ndarray:
        """Where branches live: the margin >= 0 and a two-gon's gap within FAMILY."""
        alive = margin >= 0.0
        return alive if gap is None else alive & (np.abs(gap) <= FAMILY)

    def picked(self, branch: np.ndarray, xs: np.ndarray) -> tuple[dict[str, np.ndarray], np.ndarray,
                                                                 np.ndarray | None]:
        """Branch ``branch[k]`` at ``xs[k]``: values, margin, gap (each of length k)."""
        e, margin = self.at(xs)
        k = np.arange(len(xs))
        return ({q: v[branch, k] for q, v in e.values.items()}, margin[branch, k],
                e.gap[branch, k] if e.gap is not None else None)


def _bisect(branches: _Branches, branch, a, b, alive_at_a, gap_sign=None):
    """For each k, the bracket [a_k, b_k] narrowed to adjacent doubles about where
    branch k stops living (``alive_at_a``: whether it lives at a), or with ``gap_sign``
    where its two-gon's gap changes sign (``gap_sign``: its sign at a).  A sign change of
    a continuous function (the margin, without a two-gon; the gap) by false position
    (``_false_position``); a family's end (the margin and the gap together) by
    bisection.  Returns the ends (a, b)."""
    a, b = np.array(a, dtype=float), np.array(b, dtype=float)
    if gap_sign is not None:
        return _false_position(lambda x: branches.picked(branch, x)[2], a, b)
    if not branches.two_gon:
        return _false_position(lambda x: branches.picked(branch, x)[1], a, b)
    for _ in range(SEARCH_STEPS):
        mid = 0.5 * (a + b)
        _, margin, gap = branches.picked(branch, mid)
        same = branches.alive(margin, gap) == alive_at_a
        a, b = np.where(same, mid, a), np.where(same, b, mid)
    return a, b


def _false_position(g, a: np.ndarray, b: np.ndarray):
    """Brackets [a, b] of a change of g's sign (g >= 0 on one side, < 0 on the other)
    narrowed to adjacent doubles by the Illinois method (false position, halving the
    value kept at the end that stays): superlinear where g is smooth; where it has a
    kink at the root (a margin, the least of several, switching from one to another
    there) about linear, 30 evaluations for 8 brackets of the six-bar, as bisection.
    Returned in the order given: the end on a's side of the sign first."""
    a_side = g(a) >= 0.0
    u, gu, v, gv = a.copy(), g(a), b.copy(), g(b)  # v: the newest point, u: the other end
    for _ in range(SEARCH_STEPS):
        if np.all(np.abs(v - u) <= 2.0 * np.spacing(np.maximum(np.abs(u), np.abs(v)))):
            break
        with np.errstate(divide="ignore", invalid="ignore"):
            x = (gu * v - gv * u) / (gu - gv)
        inside = np.isfinite(x) & ((x - u) * (x - v) < 0.0)
        x = np.where(inside, x, 0.5 * (u + v))
        gx = g(x)
        flips = (gx >= 0.0) != (gv >= 0.0)  # the sign changes between v and x
        u, gu = np.where(flips, v, u), np.where(flips, gv, 0.5 * gu)
        v, gv = x, gx
    on_a = (gv >= 0.0) == a_side
    return np.where(on_a, v, u), np.where(on_a, u, v)


def _minimum(f, a, m, b):
    """For each k, where f (vectorised, of xs) is least in [a_k, b_k], from m_k where it
    is no greater than at either end: successive parabolic interpolation through the
    three best points, a golden-section step where the parabola's vertex falls outside
    or too near (an extremum's value is second order in x: a few steps give it to
    rounding); returns (x, f(x))."""
    x1, x2, x3 = (np.array(v, dtype=float) for v in (a, m, b))
    f1, f2, f3 = f(x1), f(x2), f(x3)
    golden = 0.5 * (3.0 - math.sqrt(5.0))
    for _ in range(PARABOLIC_STEPS):
        d1, d3 = x2 - x1, x2 - x3
        p, q = d1 * d1 * (f2 - f3) - d3 * d3 * (f2 - f1), d1 * (f2 - f3) - d3 * (f2 - f1)
        with np.errstate(divide="ignore", invalid="ignore"):
            u = x2 - 0.5 * p / q
        far = np.where(x3 - x2 > x2 - x1, x3, x1)
        bad = ~np.isfinite(u) | (u <= x1) | (u >= x3) | (np.abs(u - x2) < 1e-3 * np.abs(far - x2))
        u = np.where(bad, x2 + golden * (far - x2), u)
        fu = f(u)
        better = fu < f2
        left = u < x2
        x1, f1 = (np.where(better & ~left, x2, np.where(~better & left, u, x1)),
                  np.where(better & ~left, f2, np.where(~better & left, fu, f1)))
        x3, f3 = (np.where(better & left, x2, np.where(~better & ~left, u, x3)),
                  np.where(better & left, f2, np.where(~better & ~left, fu, f3)))
        x2, f2 = np.where(better, u, x2), np.where(better, fu, f2)
    return x2, f2


#: steps of ``_minimum``
PARABOLIC_STEPS = 12


@dataclass
class _Piece:
    """The points whose values make up the images: per point its run, branch, cut
    value and whether it is a located end of its run."""

    run: list[int]
    branch: list[int]
    xs: list[float]
    end: list[bool]


def exact_sets(steps: Sequence[rigid_cut.Step], cut: str, enclosure: Mapping[str, ArcSet],
               limits: Mapping[str, ArcSet]) -> BranchSets | None:
    """Every variable's exact set over the cut (the module docstring), from the sound
    enclosure of the cut's set (``enclosure[cut]``); None when it cannot be certified
    (a degenerate pinning at a sample, more than one two-gon, rows that do not fit)."""
    if sum(s.equation.n - len(s.inputs) == 2 for s in steps) > 1:
        return None
    branches = _Branches(steps, cut, limits)
    arcs = list(enclosure[cut].arcs)
    if not arcs:
        return BranchSets({q: ArcSet.empty() for q in enclosure}, {})
    cell = CELL
    for _ in range(REFINEMENTS + 1):
        xs, arc_of = grid(arcs, cell)
        e, margin = branches.at(xs)
        if e.bad.any():
            return None
        both = (margin[:, 1:] >= 0.0) & (margin[:, :-1] >= 0.0) & (arc_of[1:] == arc_of[:-1])
        turns = max((float(np.max(np.abs(_wrap(np.diff(v, axis=1)))[both], initial=0.0))
                     for q, v in e.values.items() if q != cut), default=0.0)
        if turns <= MAX_TURN:
            break
        cell /= 4
    else:
        return None
    points = _points_of_runs(branches, xs, arc_of, e, margin)
    if points is None:
        return None
    sets, ends = _images(branches, points, cell)
    certified = _certify(steps, cut, arcs, cell, sets, limits)
    if not certified:
        return None
    return BranchSets({q: s & limits[q] for q, s in sets.items()}, ends)


def grid(arcs, cell: float) -> tuple[np.ndarray, np.ndarray]:
    """Samples of each arc, both ends included, cells at most ``cell`` wide; and the
    index of each sample's arc."""
    xs, arc_of = [], []
    for k, (lo, hi) in enumerate(arcs):
        count = max(2, int(math.ceil((hi - lo) / cell)) + 1)
        xs.append(np.linspace(lo, hi, count))
        arc_of.append(np.full(count, k))
    return np.concatenate(xs), np.concatenate(arc_of)


def _points_of_runs(branches: _Branches, xs, arc_of, e: rigid_cut.BranchValues, margin) -> _Piece | None:
    """The points whose values make up the images: for every branch, its samples where
    it lives, the located ends of its runs, the
    extrema of each variable inside a run; each tagged with its run."""
    alive = margin >= 0.0
    if e.gap is not None:
        alive = _alive_on_two_gon(alive, e.gap)
    nb, n = alive.shape
    same_arc = arc_of[1:] == arc_of[:-1]
    runs: list[list[tuple[int, float, bool]]] = []  # per run: (branch, x, is an end)
    spans: list[tuple[int, int, int]] = []  # per run: its branch, first and last sample
    # changes between neighbouring samples of one arc: run ends to locate
    change = (alive[:, 1:] != alive[:, :-1]) & same_arc[None, :]
    cb, ci = np.nonzero(change)
    if len(cb):
        a, b = _bisect(branches, cb, xs[ci], xs[ci + 1], alive[cb, ci])
        lives_a = alive[cb, ci]
        inner = np.where(lives_a, a, b)  # the last point where it lives
        outer = np.where(lives_a, b, a)
    located = {(int(k), int(i)): (float(inner[j]), float(outer[j]))
               for j, (k, i) in enumerate(zip(cb.tolist(), ci.tolist()))} if len(cb) else {}
    for k in range(nb):
        i = 0
        while i < n:
            if not alive[k, i]:
                i += 1
                continue
            j = i
            while j + 1 < n and alive[k, j + 1] and arc_of[j + 1] == arc_of[i]:
                j += 1
            run = [(k, float(x), False) for x in xs[i:j + 1]]
            run += [(k, located[edge][0], True) for edge in ((k, i - 1), (k, j))
                    if edge in located]
            runs.append(run)
            spans.append((k, i, j))
            i = j + 1
    runs = _split_at_dips(branches, runs, spans, xs, margin)
    roots = _two_gon_roots(branches, xs, arc_of, e, alive, margin) if e.gap is not None else []
    runs += [[(k, x, True)] for k, x in roots]
    return _with_extrema(branches, runs, xs, e)


def _alive_on_two_gon(alive: np.ndarray, gap: np.ndarray) -> np.ndarray:
    """Where a branch with a two-gon lives on a run: its gap below FAMILY at the sample
    and at a neighbour (a family; a lone small gap is a root, found apart)."""
    small = np.abs(gap) <= FAMILY
    paired = np.zeros_like(small)
    paired[:, 1:] |= small[:, 1:] & small[:, :-1]
    paired[:, :-1] |= small[:, :-1] & small[:, 1:]
    return alive & paired


def _two_gon_roots(branches: _Branches, xs, arc_of, e: rigid_cut.BranchValues, alive, margin):
    """The isolated roots of the two-gon's gap where the rest of the branch lives: a
    sign change between neighbouring samples of one arc, by bisection."""
    living = margin >= 0.0
    sign = np.sign(e.gap)
    same_arc = arc_of[1:] == arc_of[:-1]
    cross = ((sign[:, 1:] != sign[:, :-1]) & living[:, 1:] & living[:, :-1] & same_arc[None, :]
             & ~alive[:, 1:] & ~alive[:, :-1])
    cb, ci = np.nonzero(cross)
    if not len(cb):
        return []
    a, b = _bisect(branches, cb, xs[ci], xs[ci + 1], None, gap_sign=sign[cb, ci])
    _, m, gap = branches.picked(cb, a)
    _, m2, gap2 = branches.picked(cb, b)
    x = np.where(np.abs(gap) <= np.abs(gap2), a, b)
    return [(int(k), float(v)) for k, v, ok in zip(cb, x, (m >= 0) & (m2 >= 0)) if ok]


#: a local minimum of the margin inside a run below this is searched for a dip below 0
DIP = 0.05


def _split_at_dips(branches: _Branches, runs, spans, xs: np.ndarray, margin: np.ndarray):
    """Each run split where its margin, searched (``_minimum``, all runs at once) about
    each sampled local minimum below DIP, falls below 0 (a gap between two samples)."""
    lows = []  # (run, sample index)
    for r, (k, i, j) in enumerate(spans):
        m = margin[k, i:j + 1]
        inner = np.flatnonzero((m[1:-1] <= m[:-2]) & (m[1:-1] <= m[2:]) & (m[1:-1] < DIP)) + 1
        lows += [(r, i + int(t)) for t in inner]
    if not lows:
        return runs
    index = np.array([t for _, t in lows])
    branch = np.array([spans[r][0] for r, _ in lows])
    at, depth = _minimum(lambda x: branches.picked(branch, x)[1],
                         xs[index - 1], xs[index], xs[index + 1])
    cuts: dict[int, list[float]] = {}
    for (r, _), x, d in zip(lows, at.tolist(), depth.tolist()):
        if d < 0.0:
            cuts.setdefault(r, []).append(x)
    out = []
    for r, run in enumerate(runs):
        out += _split_run(branches, run[0][0], run, cuts[r]) if r in cuts else [run]
    return out


def _split_run(branches: _Branches, k: int, run, cuts: list[float]):
    """A run cut at points where its branch does not live: the pieces, each ended by
    bisection between its last sample and the cut."""
    points = sorted(run, key=lambda p: p[1])
    bounds = [-math.inf, *sorted(cuts), math.inf]
    pieces = []
    for lo, hi in zip(bounds, bounds[1:]):
        inside = [p for p in points if lo < p[1] < hi and not p[2]]
        if not inside:
            continue
        extra = []
        for edge, alive_x in ((lo, inside[0][1]), (hi, inside[-1][1])):
            if math.isinf(edge):
                continue
            a, b = _bisect(branches, np.array([k]), [alive_x], [edge], np.array([True]))
            extra.append((k, float(a[0]), True))
        pieces.append(inside + extra)
    return pieces


def _with_extrema(branches: _Branches, runs, grid: np.ndarray, e: rigid_cut.BranchValues) -> _Piece:
    """The runs' points with, per variable, each local extremum of its lifted values
    between samples refined (``_minimum``); the samples' values are the grid's (``e`` at
    ``grid``, ascending: a run's samples are grid points)."""
    piece = _Piece([], [], [], [])
    for r, run in enumerate(runs):
        for k, x, end in run:
            piece.run.append(r)
            piece.branch.append(k)
            piece.xs.append(x)
            piece.end.append(end)
    brackets: list[tuple[int, int, str, float, float, float, float, float]] = []
    for r, run in enumerate(runs):
        samples = sorted(x for _, x, end in run if not end)
        if len(samples) < 3:
            continue
        k = run[0][0]
        xs = np.array(samples)
        index = np.searchsorted(grid, xs)
        for q, v in e.values.items():
            if q == branches.cut:
                continue
            lifted = np.unwrap(v[k, index])
            d = np.diff(lifted)
            for i in (np.flatnonzero(d[:-1] * d[1:] <= 0.0) + 1).tolist():
                for sign in (1.0, -1.0):  # a minimum of q, a maximum (-q least)
                    if sign * d[i - 1] <= 0.0 <= sign * d[i]:
                        brackets.append((r, k, q, xs[i - 1], xs[i + 1], lifted[i], sign, xs[i]))
    if brackets:
        branch = np.array([b[1] for b in brackets])
        names = [b[2] for b in brackets]
        centre = np.array([b[5] for b in brackets])
        sign = np.array([b[6] for b in brackets])
        rows = np.arange(len(brackets))

        def lifted(x):
            values = branches.picked(branch, x)[0]
            v = np.array([values[q][i] for i, q in zip(rows, names)])
            return sign * (centre + _wrap(v - centre))

        found, _ = _minimum(lifted, [b[3] for b in brackets], [b[7] for b in brackets],
                            [b[4] for b in brackets])
        _, margin, gap = branches.picked(branch, found)
        lives = branches.alive(margin, gap).tolist()  # else the run's end is the extreme
        for (r, k, *_), x, ok in zip(brackets, found.tolist(), lives):
            if not ok:
                continue
            piece.run.append(r)
            piece.branch.append(k)
            piece.xs.append(x)
            piece.end.append(False)
    return piece


def _wrap(v):
    """Angles wrapped to [-pi, pi)."""
    return np.remainder(v + math.pi, TAU) - math.pi


def _images(branches: _Branches, piece: _Piece, cell: float):
    """Each variable's set, the union of its images over runs and of the bridges
    between run ends that meet (``_bridges``), and per arc the configurations at its two
    ends."""
    xs = np.array(piece.xs, dtype=float)
    branch, run = np.array(piece.branch, dtype=int), np.array(piece.run, dtype=int)
    values, margin, gap = branches.picked(branch, xs)
    order = np.lexsort((xs, run))
    order = order[branches.alive(margin, gap)[order]]  # every point a configuration
    names = list(values)
    if not len(order):  # no configuration: every set empty (``_certify`` proves it, or not)
        return {q: ArcSet.empty() for q in names}, {q: [] for q in names}
    arcs: dict[str, list[tuple[float, float]]] = {q: [] for q in names}
    extremes: dict[str, list[tuple[float, int, float, int]]] = {q: [] for q in names}
    bounds = np.flatnonzero(np.diff(run[order])) + 1
    for group in np.split(order, bounds):
        for q in names:
            lifted = np.unwrap(values[q][group]) if q != branches.cut else values[q][group]
            lo_at, hi_at = int(np.argmin(lifted)), int(np.argmax(lifted))
            lo, hi = float(lifted[lo_at]), float(lifted[hi_at])
            if hi - lo >= TAU - ATOL:
                arcs[q].append((0.0, TAU))
                continue
            shift = math.floor(lo / TAU) * TAU
            arcs[q].append((lo - shift, hi - shift))
            extremes[q].append((lo - shift, int(group[lo_at]), hi - shift, int(group[hi_at])))
    for q, bridge in _bridges(values, np.array(piece.end), run, xs, cell):
        arcs[q].append(bridge)
    sets = {q: ArcSet(arcs[q]) for q in names}
    ends = {q: _arc_ends(sets[q], extremes[q], values) for q in names}
    return sets, ends


#: run ends within a cell of each other whose every variable is this close are one
#: curve passing from one branch to another: at a fold of the cut (the ends differ by
#: about sqrt(eps)), or where a two-gon family crosses a flat triangle (there the
#: closed forms lose half their digits: cyclohexane's boat family leaves FAMILY about
#: 1e-6 from the crossing); the short arcs between their values join the images
JOIN = 1e-5


def _bridges(values, end: np.ndarray, run: np.ndarray, xs: np.ndarray, cell: float):
    """(variable, arc) of the short arcs between the values of run ends that meet."""
    ends = np.flatnonzero(end)
    out = []
    for i, a in enumerate(ends.tolist()):
        for b in ends[i + 1:].tolist():
            if run[a] == run[b] or abs(xs[a] - xs[b]) > cell:
                continue
            d = {q: float(_wrap(v[b] - v[a])) for q, v in values.items()}
            if max(abs(x) for x in d.values()) <= JOIN:
                out += [(q, (float(values[q][a]) + min(0.0, x), float(values[q][a]) + max(0.0, x)))
                        for q, x in d.items()]
    return out


def _arc_ends(s: ArcSet, extremes, values):
    """Per arc of s, the configurations of the runs' extremes nearest its two ends (of
    the full circle: nearest 0 and 2*pi)."""
    out = []
    if s.is_empty() or not extremes:
        return out
    table = np.array([(e[0], e[1], e[2], e[3]) for e in extremes], dtype=float)
    nearest = []
    for ends, slot in ((np.array([lo for lo, _ in s.arcs]), 0),
                       (np.array([hi for _, hi in s.arcs]), 2)):
        gaps = np.abs(_wrap(table[None, :, slot] - ends[:, None]))
        nearest.append(table[np.argmin(gaps, axis=1), slot + 1].astype(int))
    for low, high in zip(*nearest):
        out.append(tuple({q: float(v[index]) for q, v in values.items()} for index in (low, high)))
    return out


def _certify(steps, cut: str, arcs, cell: float, sets: Mapping[str, ArcSet],
             limits: Mapping[str, ArcSet]) -> bool:
    """Whether the live boxes (``slopes.boxes``) over cells covering the cut's enclosure
    (the sampling grid's) lie within CERTIFIED of the sets, splitting the cells whose
    boxes stick out until they fit, or give up below THINNEST (or past MAX_ROWS cells)."""
    xs, arc_of = grid(arcs, cell)
    same = arc_of[1:] == arc_of[:-1]
    lo, hi = xs[:-1][same], xs[1:][same]
    widened = {q: s.widened(CERTIFIED) if not s.is_empty() else s for q, s in sets.items()}
    while len(lo):
        if len(lo) > MAX_ROWS:
            return False
        values, alive = slopes.boxes(steps, cut, lo, hi, limits)
        out = np.zeros(len(alive), dtype=bool)
        for q, (a, b) in values.items():
            out |= alive & ~_inside(a, b, widened[q])
        split = cut_rows.distinct(np.flatnonzero(out) % len(lo)) if out.any() else np.array(
            [], dtype=int)
        if not len(split):
            return True
        if np.any(hi[split] - lo[split] < THINNEST):
            return False
        lo, hi = cut_rows.blocks(lo[split], hi[split],
                                  min(MAX_SPLIT, max(SPLIT, CELLS // len(split))))
    return True


def _inside(lo: np.ndarray, hi: np.ndarray, s: ArcSet) -> np.ndarray:
    """Which circular intervals [lo, hi] lie inside one arc of s.  Only two arcs can
    hold one: the arc starting at or before lo (s's arcs are sorted by their starts; the
    last may wrap through 0, and holds what lies before the first's start) and the next
    (lo a rounding below its start), found by one search for all intervals: a ring of N
    four-bars has 2^N arcs per set and as many boxes per cell."""
    if s.is_full():
        return np.ones(len(lo), dtype=bool)
    if s.is_empty():
        return np.zeros(len(lo), dtype=bool)
    arcs = np.array(s.arcs)
    width = hi - lo
    before = np.searchsorted(arcs[:, 0], np.remainder(lo, TAU), side="right") - 1
    inside = np.zeros(len(lo), dtype=bool)
    for k in (before % len(arcs), (before + 1) % len(arcs)):
        a, b = arcs[k, 0], arcs[k, 1]
        d = np.remainder(lo - a, TAU)
        inside |= (d + width <= b - a) | ((d >= TAU - 1e-15) & (width <= b - a))
    return inside
