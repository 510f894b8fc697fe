"""Random solutions of one spherical equation within its limits: proofs by example.

Two sources: closed-form samples (below) and Gauss-Newton descents
(``descend_within``), which end within every limit far more often when all
joints are limited.

A verified solution within every limit proves that the equation is feasible
and that each of its values lies in the projection onto its vertex.  The
exact decision procedure (``feasibility.feasible``) is needed only where
such evidence is missing: where no solution exists, or in thin regions.

Sampling (vectorised): the angles of all vertices but three are drawn
uniformly within their boxes ``S_k & L_k``; the product ``M`` of their
factors leaves the last three to close

    Rx(x) Rz(p) Rx(y) Rz(q) Rx(z) = T,   T = M^T Rz(-r)

(p, q, r the last three sides).  The x-x entry gives
``cos y = (cos p cos q - T00) / (sin p sin q)`` (two mirror values ``+-y``);
the first column and row then give ``x = arg(T10 + i T20) - arg(w1 + i w2)`` and
``z = arg(m01 + i m02) - arg(T01 + i T02)``, where ``w`` and ``m`` are the first
column and row of ``Rz(p) Rx(y) Rz(q)``.  Every sample is kept only if the
whole product is the identity to 1e-9 and every vertex angle lies within its
limit.  The draw is seeded: the same equation gives the same samples.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..geometry.arcs import ATOL, TAU, ArcSet
from ..geometry.rotations import rz

#: residual of the loop product above which a sample is discarded
SAMPLE_RESIDUAL = 1e-9


def draw(arcs: ArcSet, u: np.ndarray) -> np.ndarray:
    """Angles of ``arcs`` at the uniform fractions ``u`` in [0, 1) of its measure."""
    pieces = arcs.arcs
    lengths = np.array([hi - lo for lo, hi in pieces])
    total = float(lengths.sum())
    if total <= 0.0:
        starts = np.array([lo for lo, _ in pieces])
        return starts[(u * len(pieces)).astype(int) % len(pieces)]
    cumulative = np.concatenate([[0.0], np.cumsum(lengths)])
    at = u * total
    k = np.clip(np.searchsorted(cumulative, at, side="right") - 1, 0, len(pieces) - 1)
    return np.array([lo for lo, _ in pieces])[k] + (at - cumulative[k])


def contains_many(arcs: ArcSet, values: np.ndarray, tol: float = ATOL) -> np.ndarray:
    """``arcs.contains`` for an array of angles."""
    if arcs.is_full():
        return np.ones(values.shape, dtype=bool)
    t = np.mod(values, TAU)
    inside = np.zeros(values.shape, dtype=bool)
    for lo, hi in arcs.arcs:
        inside |= (np.mod(t - lo + tol, TAU) <= hi - lo + 2 * tol)
    return inside


def _rx(t: np.ndarray) -> np.ndarray:
    """``rotations.rx`` for an array of angles: shape ``t.shape + (3, 3)``."""
    c, s = np.cos(t), np.sin(t)
    m = np.zeros(t.shape + (3, 3))
    m[..., 0, 0] = 1.0
    m[..., 1, 1], m[..., 1, 2], m[..., 2, 1], m[..., 2, 2] = c, -s, s, c
    return m


def _close_last_three(prefix: np.ndarray, p: float, q: float, r: float):
    """Both mirror solutions (x, y, z) of ``prefix Rx(x)Rz(p)Rx(y)Rz(q)Rx(z)Rz(r) = I``,
    stacked (2N each); rows with no solution are NaN."""
    t = np.swapaxes(prefix, -1, -2) @ rz(-r)
    sp, cp, sq, cq = math.sin(p), math.cos(p), math.sin(q), math.cos(q)
    cos_y = (cp * cq - t[:, 0, 0]) / (sp * sq)
    cos_y = np.where(np.abs(cos_y) <= 1.0 + 1e-12, np.clip(cos_y, -1.0, 1.0), np.nan)
    y = np.arccos(cos_y)
    y = np.concatenate([y, -y])
    t = np.concatenate([t, t])
    cy, sy = np.cos(y), np.sin(y)
    w1, w2 = sp * cq + cp * sq * cy, sq * sy
    m01, m02 = -cp * sq - sp * cy * cq, sp * sy
    x = np.arctan2(t[:, 2, 0], t[:, 1, 0]) - np.arctan2(w2, w1)
    z = np.arctan2(m02, m01) - np.arctan2(t[:, 0, 2], t[:, 0, 1])
    return x, y, z


def sample_solutions(sides: Sequence[float], boxes: Sequence[ArcSet],
                     limits: Sequence[ArcSet], count: int = 192, seed: int = 0) -> np.ndarray:
    """Verified solutions ``(m, n)`` of ``Rx(v1) Rz(a1) ... Rx(vn) Rz(an) = I`` with every
    ``v_k`` in ``limits[k]``: the free angles drawn in ``boxes``, for the three
    choices of three consecutive closing vertices with the widest boxes."""
    n = len(sides)
    found = []
    rng = np.random.default_rng(seed)
    # close the loop at the three consecutive vertices with the widest boxes: the
    # narrow ones are drawn within their boxes, the wide ones rarely miss theirs
    width = [boxes[k].measure() for k in range(n)]
    shifts = sorted(range(n), key=lambda sh: -sum(width[(sh + n - j) % n] for j in (1, 2, 3)))
    for shift in shifts[:3]:
        order = [(k + shift) % n for k in range(n)]
        p, q, r = (sides[k] for k in order[-3:])
        if math.sin(p) * math.sin(q) < 1e-6:
            continue
        free = [draw(boxes[k], rng.random(count)) for k in order[:-3]]
        prefix = np.broadcast_to(np.eye(3), (count, 3, 3))
        for k, v in zip(order[:-3], free):
            prefix = prefix @ _rx(v) @ rz(sides[k])
        x, y, z = _close_last_three(prefix, p, q, r)
        angles = np.empty((2 * count, n))
        for k, v in zip(order[:-3], free):
            angles[:, k] = np.concatenate([v, v])
        angles[:, order[-3]], angles[:, order[-2]], angles[:, order[-1]] = x, y, z
        found.append(angles[_verified(angles, sides, limits)])
    return np.concatenate(found) if found else np.empty((0, n))


def _verified(angles: np.ndarray, sides: Sequence[float], limits: Sequence[ArcSet],
              residual: float = SAMPLE_RESIDUAL) -> np.ndarray:
    ok = ~np.isnan(angles).any(axis=1)
    angles = np.where(np.isnan(angles), 0.0, angles)
    product = np.broadcast_to(np.eye(3), (len(angles), 3, 3))
    for k, a in enumerate(sides):
        product = product @ _rx(angles[:, k]) @ rz(a)
    ok &= np.abs(product - np.eye(3)).max(axis=(1, 2)) < residual
    for k, lim in enumerate(limits):
        ok &= contains_many(lim, angles[:, k])
    return ok


#: Gauss-Newton steps of a descent, and how many descents run side by side
DESCENT_STEPS = 10
DESCENT_STARTS = 12
#: residual of the loop product below which a descent has converged and is kept.
#: Far below SAMPLE_RESIDUAL: a descent can end at a near miss, not a solution
#: (beside a gap narrower than about 2 sqrt(residual)), which a sample closed in
#: closed form cannot; this is the exact closure test's own tolerance
#: (``equation.CLOSURE_ATOL``).
CONVERGED = 1e-12


def descend(sides: Sequence[float], boxes: Sequence[ArcSet], limits: Sequence[ArcSet],
            count: int = DESCENT_STARTS, steps: int = DESCENT_STEPS, seed: int = 0,
            enough: int | None = None) -> np.ndarray:
    """Verified solutions found by Gauss-Newton (``descend_within``) from ``count``
    random starts, each within one arc of every box; stopped early once
    ``enough`` have converged."""
    rng = np.random.default_rng(seed)
    lo, hi = start_pieces(boxes, count, rng)
    return descend_within(sides, lo, hi, limits, rng, steps, enough)


def descend_within(sides: Sequence[float], lo: np.ndarray, hi: np.ndarray,
                   limits: Sequence[ArcSet], rng, steps: int = DESCENT_STEPS,
                   enough: int | None = None) -> np.ndarray:
    """Verified solutions by damped Gauss-Newton, row r keeping angle k in
    ``[lo[r, k], hi[r, k]]`` (``-inf, inf``: free; ``lo = hi``: pinned).

    The product M of ``Rx(v_k) Rz(a_k)`` has ``dM M^T = sum [u_k]x dv_k``, u_k the
    first column of the product before ``Rx(v_k)``; with w the rotation vector
    of M, the step is ``dv = D J^T (J D J^T + mu I)^-1 (-w)``, the columns of J
    the u_k and D weighting each angle by its room to the ends of its arc (an
    angle at an end barely moves, a pinned one not at all), then clipped into
    the arc.  Starts are uniform in the arcs.  The descents stop early once
    ``enough`` of them have converged.  Rows are kept only if ``_verified``
    with closure to CONVERGED (not 1e-9) and every limit.
    """
    count, n = lo.shape
    free = np.isinf(lo)
    base = np.where(free, 0.0, lo)
    v = base + rng.random((count, n)) * np.where(free, TAU, hi - base)
    ca, sa = np.cos(sides), np.sin(sides)
    for _ in range(steps):
        product, axes = _product_and_axes(v, ca, sa)
        w = _rotation_vector(product)
        if enough is not None and np.count_nonzero(np.abs(w).max(axis=1) < CONVERGED) >= enough:
            break
        weight = np.where(free, 1.0, np.clip(np.minimum(v - lo, hi - v), 0.0, 1.0))
        weight = np.where(hi - lo > 2e-3, np.maximum(weight, 1e-3), weight)
        jd = axes * weight[:, None, :]
        normal = jd @ np.swapaxes(axes, 1, 2) + 1e-9 * np.eye(3)
        step = np.linalg.solve(normal, -w[:, :, None])[:, :, 0]
        v = np.clip(v + np.einsum("bij,bi->bj", jd, step), lo, hi)
    return v[_verified(v, sides, limits, CONVERGED)]


def start_pieces(boxes: Sequence[ArcSet], count: int, rng) -> tuple[np.ndarray, np.ndarray]:
    """For each of ``count`` starts, one arc ``[lo, hi]`` of every box, drawn by measure
    (``-inf, inf`` for a full circle)."""
    lo = np.full((count, len(boxes)), -np.inf)
    hi = np.full((count, len(boxes)), np.inf)
    for k, box in enumerate(boxes):
        if box.is_full():
            continue
        pieces = box.arcs
        if len(pieces) == 1:
            lo[:, k], hi[:, k] = pieces[0]
            continue
        lengths = np.array([b - a for a, b in pieces]) + 1e-12
        pick = rng.choice(len(pieces), size=count, p=lengths / lengths.sum())
        lo[:, k] = np.array([a for a, _ in pieces])[pick]
        hi[:, k] = np.array([b for _, b in pieces])[pick]
    return lo, hi


def _product_and_axes(v: np.ndarray, ca: np.ndarray, sa: np.ndarray):
    """The product M of ``Rx(v_k) Rz(a_k)`` for angles ``v`` (N, n) and sides with
    cosines ``ca``, sines ``sa`` (shape (N, 3, 3)), and the axes u_k (N, 3, n): the
    first column of the product before ``Rx(v_k)``.

    Kept as three columns (X, Y, Z): ``Rx(v)`` keeps X and turns Y, Z by v
    (``Y' = cY + sZ``, ``Z' = cZ - sY``), then ``Rz(a)`` turns X, Y' by a
    (``X'' = ca X + sa Y'``, ``Y'' = ca Y' - sa X``): a few array operations per
    vertex instead of a stack of 3x3 products.
    """
    count, n = v.shape
    c, s = np.cos(v), np.sin(v)
    x = np.zeros((count, 3))
    y = np.zeros((count, 3))
    z = np.zeros((count, 3))
    x[:, 0] = y[:, 1] = z[:, 2] = 1.0
    axes = []
    for k in range(n):
        axes.append(x)
        ck, sk = c[:, k, None], s[:, k, None]
        y, z = ck * y + sk * z, ck * z - sk * y
        x, y = ca[k] * x + sa[k] * y, ca[k] * y - sa[k] * x
    return np.stack([x, y, z], axis=2), np.stack(axes, axis=2)


def _rotation_vector(m: np.ndarray) -> np.ndarray:
    """Axis times angle of rotations ``m`` (N, 3, 3): ``theta / (2 sin theta) * vee(M - M^T)``."""
    vee = np.stack([m[:, 2, 1] - m[:, 1, 2], m[:, 0, 2] - m[:, 2, 0], m[:, 1, 0] - m[:, 0, 1]], 1)
    cos = np.clip((np.trace(m, axis1=1, axis2=2) - 1.0) * 0.5, -1.0, 1.0)
    theta = np.arccos(cos)
    sin = np.sin(theta)
    scale = np.where(sin > 1e-8, theta / np.maximum(2.0 * sin, 1e-300), 0.5)
    return vee * scale[:, None]
