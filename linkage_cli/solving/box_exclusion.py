"""A proof that an equation has no solution in a box of its variables (a Lipschitz bound).

Spherical: the product ``M(v) = prod_k Rx(v_k) Rz(a_k)`` moves by at most the sum of its
angles' changes, ``||M(v) - M(v0)||_2 <= sum_k |v_k - v0_k|`` (telescoping: every other
factor is orthogonal, and ``||Rx(a) - Rx(b)||_2 = 2 |sin((a - b) / 2)| <= |a - b|``).  So
with v0 the middle of the box and r_k its half-widths, no configuration in the box closes
when ``||M(v0) - I||_2 > sum_k r_k`` (by more than EXCLUDED, for rounding).

Planar: the loop closes when its turns sum to a multiple of 2*pi and its links end where
they began.  The turns' sum is an interval over the box, exactly; the end point moves by
at most ``sum_k r_k`` times the sum of the link lengths (each turn swings what follows
about its pivot, no farther from it than all the links together).

A box that cannot be excluded whole is split at the middle of its widest variable,
breadth first, up to MOST_BOXES boxes; every box excluded proves the equation empty
within the limits.  This pays where limits hold each joint to a few degrees far from
any closing configuration: the strata would take 2^n steps to say so.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from ..geometry.arcs import TAU, ArcSet
from ..geometry.equation import Equation

#: how far beyond the bound the centre's distance from closing must lie (rounding)
EXCLUDED = 1e-9
#: boxes tried at most before giving up (each split halves one variable's interval)
MOST_BOXES = 4096


def excluded(eq: Equation, limits: Mapping[str, ArcSet]) -> bool:
    """Whether the Lipschitz bound proves that ``eq`` has no solution within ``limits``
    (module docstring); False where it cannot (slides, compound vertices, a variable at
    two vertices, or a box it could not exclude within MOST_BOXES)."""
    if eq.has_slides or any(len(v.terms) != 1 for v in eq.vertices) or len(
            set(eq.variables)) != eq.n or eq.n == 0:
        return False
    names = [v.terms[0][0] for v in eq.vertices]
    hulls = [_hull(limits[q]) for q in names]
    boxes = [(np.array([h[0] for h in hulls]), np.array([h[1] for h in hulls]))]
    tried = 0
    while boxes:
        if tried + len(boxes) > MOST_BOXES:
            return False
        tried += len(boxes)
        low = np.array([b[0] for b in boxes])
        high = np.array([b[1] for b in boxes])
        kept = ~(_planar_excludes(eq, low, high) if eq.planar else _excludes(eq, low, high))
        boxes = []
        for a, b in zip(low[kept], high[kept]):
            k = int(np.argmax(b - a))
            mid = 0.5 * (a[k] + b[k])
            left_hi, right_lo = b.copy(), a.copy()
            left_hi[k], right_lo[k] = mid, mid
            boxes += [(a, left_hi), (right_lo, b)]
    return True


def _hull(arcs: ArcSet) -> tuple[float, float]:
    """An interval of angles holding every arc (the circle where they spread over it)."""
    if arcs.is_full() or arcs.is_empty():
        return 0.0, TAU
    pieces = arcs.arcs
    if len(pieces) == 1:
        return pieces[0]
    gaps = [(pieces[(i + 1) % len(pieces)][0] - pieces[i][1]) % TAU for i in range(len(pieces))]
    widest = int(np.argmax(gaps))  # the hull runs from after the widest gap round to it
    start = pieces[(widest + 1) % len(pieces)][0]
    return start, start + (TAU - gaps[widest])


def _angles(eq: Equation, low: np.ndarray, high: np.ndarray):
    """Each box's vertex angles at its middle, and their half-widths: (rows, n) each."""
    signs = np.array([v.terms[0][1] for v in eq.vertices], dtype=float)
    consts = np.array([v.const for v in eq.vertices])
    return consts + signs * 0.5 * (low + high), 0.5 * (high - low)


def _excludes(eq: Equation, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """Per spherical box, whether ``||M(v0) - I||_2`` exceeds the sum of half-widths."""
    middle, radius = _angles(eq, low, high)
    rows = len(middle)
    m = np.broadcast_to(np.eye(3), (rows, 3, 3)).copy()
    for k, side in enumerate(eq.sides):
        c, s = np.cos(middle[:, k]), np.sin(middle[:, k])
        ca, sa = math.cos(side), math.sin(side)
        factor = np.zeros((rows, 3, 3))
        factor[:, 0, 0], factor[:, 0, 1] = ca, -sa
        factor[:, 1, 0], factor[:, 1, 1], factor[:, 1, 2] = c * sa, c * ca, -s
        factor[:, 2, 0], factor[:, 2, 1], factor[:, 2, 2] = s * sa, s * ca, c
        m = m @ factor
    distance = np.linalg.norm(m - np.eye(3), ord=2, axis=(1, 2))
    return distance > radius.sum(axis=1) + EXCLUDED


def _planar_excludes(eq: Equation, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """Per planar box, whether the turns' sum misses every multiple of 2*pi, or the end
    point at the middle lies farther from the start than it can move."""
    middle, radius = _angles(eq, low, high)
    turn_lo = middle.sum(axis=1) - radius.sum(axis=1)
    turn_hi = middle.sum(axis=1) + radius.sum(axis=1)
    no_turn = np.floor(turn_hi / TAU + 1e-12) < np.ceil(turn_lo / TAU - 1e-12)
    phi = np.cumsum(middle, axis=1)
    sides = np.array(eq.sides)
    end = np.stack([(-np.sin(phi) * sides).sum(axis=1), (np.cos(phi) * sides).sum(axis=1)])
    reach = radius.sum(axis=1) * sides.sum()
    far = np.hypot(end[0], end[1]) > reach + EXCLUDED * (1.0 + sides.sum())
    return no_turn | far
