"""A rigid cut with too many branches for exact sets: enclosures and one configuration.

Where fixing the cut leaves every equation rigid, each triangle closes two ways, so
the configurations over the cut form 2^T branches (T triangles; ``rigid_cut``).  The
exact sets (``branches``) follow every branch: a ring of N four-bars has 2^(N-1), and
as a rigid ring it closes in up to 2^N isolated configurations, each certified.  Its
cost grows with them (a ring of 8: 25 s; of 12: hours).  Past MOST_BRANCHES the sets
are instead the propagation's outer enclosures (the shared variables' fixed point and
the private variables' projections under it, each arc-set kept to a few arcs), and
the witness is one configuration found on a branch: where the last equation of the
order is a two-gon (rigid: isolated configurations), the first sign change of its gap
along the cut, bisected; else the middle of the cut's arcs (``rigid_cut.points``).
Every branch is searched at once while they are at most ALL_BRANCHES; past that (a
ring of 20 four-bars has half a million) PATHS branches drawn at random (seeded) are
followed one at a time, so that the memory stays bounded.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ..geometry.arcs import TAU, ArcSet
from . import rigid_cut
from .branches import grid
from .sampling import contains_many

#: past this many branches over the cut the exact sets are not sought: a ring of seven
#: four-bars has 64 (exact sets in 7 s, 160 MB), of eight 128 (25 s, 570 MB), and each
#: more loop costs about 4 times more
MOST_BRANCHES = 64
#: samples of the cut per turn where a two-gon's gap is searched for a sign change
SAMPLES = 720
#: cut values whose branches are computed at once (rows: branches times this)
CHUNK = 24
#: bisection steps on a sign change of the gap (a cell of 2*pi/720 to below 1e-15)
BISECTIONS = 56
#: up to this many branches the gap is searched on every branch at once (rows: branches
#: times CHUNK cut values)
ALL_BRANCHES = 4096
#: past ALL_BRANCHES, this many branches drawn at random are searched
PATHS = 64


def branch_count(steps: Sequence[rigid_cut.Step]) -> int:
    """How many branches the equations make over the cut: two per rigid triangle."""
    return 2 ** sum(1 for s in steps if s.equation.n - len(s.inputs) == 3)


def too_many(steps: Sequence[rigid_cut.Step]) -> bool:
    return branch_count(steps) > MOST_BRANCHES


def configuration(steps: Sequence[rigid_cut.Step], cut: str, domain: ArcSet,
                  limits: Mapping[str, ArcSet]) -> dict[str, float] | None:
    """One configuration over the cut's ``domain`` within the limits (module docstring),
    or None where none is found; the caller verifies it."""
    if domain.is_empty():
        return None
    xs, arc_of = grid(domain.arcs, TAU / SAMPLES)
    if not any(s.equation.n - len(s.inputs) == 2 for s in steps):
        found = rigid_cut.points(steps, cut, xs[::max(1, len(xs) // 64)], limits)
        configs = [c for i in range(len(found.degenerate)) for c in found.at(i) or []]
        return configs[0] if configs else None
    if branch_count(steps) <= ALL_BRANCHES:
        paths = [None]  # every branch at once
    else:
        rng = np.random.default_rng(0)
        paths = [tuple(int(b) for b in rng.integers(0, 2, len(steps))) for _ in range(PATHS)]
    for path in paths:
        for start in range(0, len(xs) - 1, CHUNK):
            part, arcs_of = xs[start:start + CHUNK + 1], arc_of[start:start + CHUNK + 1]
            at = _values(steps, cut, part, path)
            alive = (at.margin >= 0.0) & ~at.bad & _within_all(at.values, limits)
            sign = np.sign(at.gap)
            change = alive[:, :-1] & alive[:, 1:] & (sign[:, :-1] * sign[:, 1:] <= 0)
            change &= (arcs_of[1:] == arcs_of[:-1])[None, :]  # two samples of one arc
            for branch, k in np.argwhere(change)[:8].tolist():
                found = _bisected(steps, cut, branch, float(part[k]), float(part[k + 1]), path)
                if found is not None and all(lim.contains(found[q]) for q, lim in limits.items()
                                             if q in found):
                    return found
    return None


def _values(steps, cut: str, xs, path: tuple[int, ...] | None) -> rigid_cut.BranchValues:
    """Every branch at the cut values (``path`` None), or the one branch taking copy
    ``path[i]`` of step i's triangle (0: ``+|v|``, 1: ``-|v|``; ignored at a two-gon)."""
    if path is None:
        return rigid_cut.branch_values(steps, cut, xs)
    xs = np.asarray(xs, dtype=float)
    n = len(xs)
    values = {cut: xs}
    margin, bad, gap = np.full(n, np.inf), np.zeros(n, dtype=bool), None
    for step, copy in zip(steps, path):
        found, m, g, b = rigid_cut.step_configurations(step, values, n)
        pick = slice(0, n) if g is not None else slice(copy * n, (copy + 1) * n)
        values = {**values, **{q: v[pick] for q, v in found.items()}}
        margin = np.minimum(margin, m[pick])
        bad |= b
        if g is not None:
            gap = g
    return rigid_cut.BranchValues({q: v[None, :] for q, v in values.items()}, margin[None, :],
                                  gap[None, :] if gap is not None else None, bad[None, :])


def _within_all(values: Mapping[str, np.ndarray], limits: Mapping[str, ArcSet]) -> np.ndarray:
    """Per (branch, cut value), whether every variable lies within its limits."""
    shape = next(iter(values.values())).shape
    inside = np.ones(shape, dtype=bool)
    for q, v in values.items():
        if q in limits:
            inside &= contains_many(limits[q], v)
    return inside


def _bisected(steps, cut: str, branch: int, a: float, b: float,
              path: tuple[int, ...] | None) -> dict[str, float] | None:
    """The branch's configuration where its two-gon's gap changes sign between a and b,
    by bisection; None where the branch stops closing on the way."""
    ga = _gap(steps, cut, branch, a, path)
    for _ in range(BISECTIONS):
        mid = 0.5 * (a + b)
        g = _gap(steps, cut, branch, mid, path)
        if g is None or ga is None:
            return None
        if (g <= 0.0) == (ga <= 0.0):
            a, ga = mid, g
        else:
            b = mid
    at = _values(steps, cut, [0.5 * (a + b)], path)
    if at.margin[branch, 0] < 0.0 or at.bad[branch, 0]:
        return None
    return {q: float(v[branch, 0]) for q, v in at.values.items()}


def _gap(steps, cut: str, branch: int, x: float, path) -> float | None:
    at = _values(steps, cut, [x], path)
    if at.margin[branch, 0] < 0.0 or at.bad[branch, 0]:
        return None
    return float(at.gap[branch, 0])
