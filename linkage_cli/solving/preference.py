"""Which of several closing configurations to show: uncrossed, away from folds and limits.

A witness proves that a mechanism assembles; any verified configuration does.
People read it as a picture, though, and a crossed polygon (a four-bar's coupler
over its ground, a five-bar's bow-tie) or a configuration at a fold or against a
stop looks like a defect.  Among candidates that all close, ``preferred`` takes
the one with the fewest crossings, then the most room (the first uncrossed one
with ROOMY room, without looking further), room being the nearer of:

- the fold room: at a configuration of an equation with vertices at angles v_k,
  the closure's Jacobian J has one column per vertex, the vertex's axis in the base
  frame (spherical), or the twist ``(p_y / L, -p_x / L, 1)`` of a turn about the
  vertex's point p (planar, L the mean side).  A joint is at a fold, an end of its
  projection, where J without that joint's column loses rank; the fold room is the
  least third singular value of J without one column (of J itself for a triangle);
- the limit room: the least distance from a value to an end of its limit (limits
  narrower than ``NARROW`` left out: a fixed joint is where it was asked to be).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence

import numpy as np

from ..geometry.arcs import ArcSet, IntervalSet
from ..geometry.equation import Equation
from ..geometry.rotations import rx, rz

#: limits narrower than this (fixed joints) do not count in the limit room
NARROW = 1e-6


def planar_points(eq: Equation, values: Mapping[str, float]) -> np.ndarray:
    """The vertices of a planar equation's polygon in its base frame, (n + 1) x 2: the
    walk ``Rx(v_k)`` then the side ``Tz(s_k)`` (a slide's ``Ty(offset) Tz(length)``)."""
    phi, p = 0.0, np.zeros(2)
    points = [p.copy()]
    for k, vertex in enumerate(eq.vertices):
        phi += vertex.angle(values)
        slide = eq.slide(k)
        steps = [(0.0, eq.sides[k])] if slide is None else [(slide.offset, slide.length(values))]
        for along_y, along_z in steps:
            p = p + along_y * np.array([math.cos(phi), math.sin(phi)]) + along_z * np.array(
                [-math.sin(phi), math.cos(phi)])
        points.append(p.copy())
    return np.array(points)


def _segments_cross(a, b, c, d) -> bool:
    """Whether segments ab and cd cross at a point inside both (touching ends do not)."""
    def side(p, q, r):
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])

    d1, d2, d3, d4 = side(c, d, a), side(c, d, b), side(a, b, c), side(a, b, d)
    return d1 * d2 < 0 and d3 * d4 < 0


def crossings(eq: Equation, values: Mapping[str, float]) -> int:
    """Pairs of sides of a planar equation's polygon that cross (0 when spherical)."""
    if not eq.planar or eq.n < 4:
        return 0
    pts = planar_points(eq, values)
    n = eq.n
    return sum(_segments_cross(pts[i], pts[i + 1], pts[j], pts[j + 1])
               for i in range(n) for j in range(i + 2, n) if not (i == 0 and j == n - 1))


def jacobian(eq: Equation, values: Mapping[str, float]) -> np.ndarray:
    """The closure's Jacobian with respect to the vertex angles, 3 x n (module doc)."""
    if eq.planar:
        pts = planar_points(eq, values)
        scale = max(float(np.mean(np.linalg.norm(np.diff(pts, axis=0), axis=1))), 1e-12)
        corners = pts[:-1] / scale
        return np.vstack([corners[:, 1], -corners[:, 0], np.ones(len(corners))])
    m, axes = np.eye(3), []
    for vertex, side in zip(eq.vertices, eq.sides):
        axes.append(m[:, 0].copy())
        m = m @ rx(vertex.angle(values)) @ rz(side)
    return np.array(axes).T


def fold_room(eq: Equation, values: Mapping[str, float]) -> float:
    """The least third singular value of the Jacobian without one column (module doc);
    all n such 3 x (n - 1) matrices in one batched SVD."""
    if eq.n < 3:
        return math.inf
    j = jacobian(eq, values)
    if eq.n == 3:
        return float(np.linalg.svd(j, compute_uv=False)[-1])
    keep = ~np.eye(eq.n, dtype=bool)
    without = np.stack([j[:, row] for row in keep])
    return float(np.linalg.svd(without, compute_uv=False)[:, 2].min())


def limit_room(values: Mapping[str, float], limits: Mapping[str, ArcSet | IntervalSet]) -> float:
    """The least distance from a value to an end of its limit (module doc)."""
    room = math.inf
    for q, v in values.items():
        lim = limits.get(q)
        if lim is None or lim.is_full() or lim.measure() < NARROW:
            continue
        ends = lim.endpoints()
        if ends:
            room = min(room, min(lim.distance(e, v) for e in ends))
    return room


def score(equations: Sequence[Equation], values: Mapping[str, float],
          limits: Mapping[str, ArcSet | IntervalSet]) -> tuple[int, float]:
    """(minus the crossings, the room): larger is better."""
    crossed = sum(crossings(eq, values) for eq in equations)
    room = min([limit_room(values, limits), *(fold_room(eq, values) for eq in equations)])
    return -crossed, room


#: a candidate uncrossed with this much room is taken without looking further (a
#: quarter of the best room random planar loops of 4 to 6 bars reach, 0.14 to 0.66)
ROOMY = 0.1


def preferred(candidates: Iterable[dict[str, float]], equations: Sequence[Equation],
              limits: Mapping[str, ArcSet | IntervalSet]) -> dict[str, float] | None:
    """The best candidate by ``score`` (the first of equals), taking the first that is
    uncrossed with ROOMY room without looking further; None when there is none."""
    best, best_score = None, None
    for candidate in candidates:
        this = score(equations, candidate, limits)
        if best_score is None or this > best_score:
            best, best_score = candidate, this
        if this[0] == 0 and this[1] >= ROOMY:
            break
    return best
