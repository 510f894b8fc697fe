"""Planar geometry of a polygon equation (method notes §8b: the planar limit).

A planar loop (every revolute axis parallel, along x) is the cyclic product

    Rx(v1) Tz(a1) Rx(v2) Tz(a2) ... Rx(vn) Tz(an) = I

of turns by the exterior angles ``v_k`` in the y-z plane and steps of length
``a_k >= 0``: a planar polygon.  Everything the spherical code needs has an
exact planar analogue, given here with the same names:

- closure (the largest side <= the sum of the others),
- the diagonal across a vertex, ``psi(v)^2 = A^2 + B^2 + 2 A B cos v``,
- the Rx-Tz-Rx split of a rigid stretch of the loop (planar eq. 20).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np

#: relative slack of the closure inequalities and of flat-configuration snapping
RELATIVE_ATOL = 1e-12


def closure_range(sides: Iterable[float]) -> tuple[float, float]:
    """Range ``[j1, j2]`` of the distance spanned by a chain of sides with free turns:
    ``j1 = max(0, a_M - sum of the others)``, ``j2 = sum``.  No sides: [0, 0]."""
    sides = list(sides)
    if not sides:
        return 0.0, 0.0
    total = math.fsum(sides)
    biggest = max(sides)
    return max(0.0, biggest - (total - biggest)), total


def _snap(x: float, scale: float) -> float:
    """``x``, or exactly 0 when it is 0 up to the rounding of sums of size ``scale``
    (this keeps flat configurations exact)."""
    return 0.0 if abs(x) <= RELATIVE_ATOL * scale else x


def half_angle_bound(a: float, b: float, j: float) -> tuple[float, float]:
    """``(m, p)`` with ``tan^2(v/2) = m/p`` at the exterior angle v where the diagonal
    of the sides (a, b) equals j.

    From ``cos v = (j^2 - a^2 - b^2) / (2ab)``:
    ``1 - cos v = (a+b-j)(a+b+j) / (2ab)``, ``1 + cos v = (j-a+b)(j+a-b) / (2ab)``,
    so ``m = (a+b-j)(a+b+j)`` and ``p = (j-a+b)(j+a-b)`` (products, not ``acos``,
    keep flat configurations exact).
    """
    scale = a + b + j
    m = _snap(a + b - j, scale) * (a + b + j)
    p = _snap(j - a + b, scale) * _snap(j + a - b, scale)
    return m, p


def polygon_closes(sides: Sequence[float]) -> bool:
    """Whether sides ``>= 0`` close into a planar polygon: largest <= sum of the others."""
    if not sides:
        return True
    total = math.fsum(sides)
    return 2 * max(sides) <= total + RELATIVE_ATOL * total


def compose(steps: Iterable[tuple[str, float]]) -> tuple[float, float, float]:
    """The rigid planar motion ``(phi, ty, tz)`` of a product of ``Rx``/``Tz``/``Ty``
    factors, given as ``(axis, value)`` with axis "x", "z" or "y".

    ``Rx(t)`` turns the y-z plane by t (so ``Rx(t) e_z = (-sin t, cos t)``); a step
    ``Tz(a)`` moves by ``a`` along the current z direction, ``Ty(h)`` by ``h`` along y.
    """
    phi = ty = tz = 0.0
    for axis, value in steps:
        if axis == "x":
            phi += value
        elif axis == "z":
            ty -= value * math.sin(phi)
            tz += value * math.cos(phi)
        else:
            ty += value * math.cos(phi)
            tz += value * math.sin(phi)
    return phi, ty, tz


def split_rigid(steps: Sequence[tuple[str, float]]) -> tuple[float, float, float]:
    """``(u, d, w)`` with ``prod(steps) = Rx(u) Tz(d) Rx(w)`` and ``d >= 0`` (planar eq. 20:
    ``d`` is the length of the translation, ``u`` its direction ``atan2(-ty, tz)``)."""
    phi, ty, tz = compose(steps)
    d = math.hypot(ty, tz)
    scale = sum(abs(v) for axis, v in steps if axis != "x")
    if d <= RELATIVE_ATOL * max(scale, 1.0):
        return 0.0, 0.0, phi
    u = math.atan2(-ty, tz)
    return u, d, phi - u


def rigid_is_identity(steps: Sequence[tuple[str, float]]) -> bool:
    """Whether a product of constant planar factors is the identity (to 1e-9)."""
    phi, ty, tz = compose(steps)
    scale = max(1.0, sum(abs(v) for axis, v in steps if axis != "x"))
    turn = abs(math.remainder(phi, 2 * math.pi))
    return turn < 1e-9 and math.hypot(ty, tz) < 1e-9 * scale


def motion_matrix(phi: float, ty: float, tz: float) -> np.ndarray:
    """The 3x3 homogeneous matrix of a planar motion, acting on (y, z, 1)."""
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[c, -s, ty], [s, c, tz], [0.0, 0.0, 1.0]])


# ---------------------------------------------------------------------------
# slides: sides of variable length (prismatic joints with ``slide: length``)
#
# In normal form a stretch of the loop holding one slider is
# ``Rx(u) Ty(h) Tz(l) Rx(w)``: a step of free length l (the slider) beside a
# fixed perpendicular offset h.  Its end lies on a line at distance |h| from
# its start, so as a chord it spans every distance >= |h| in every direction.


def chain_reach(lengths: Sequence[float], offsets: Sequence[float]) -> tuple[float, float]:
    """Distances ``[j1, j2]`` spanned by a chain of fixed sides and slides (offsets h)
    with free turns: no slide, ``closure_range``; one, ``[max(0, |h| - sum), inf)``;
    two or more, ``[0, inf)``."""
    if len(offsets) >= 2:
        return 0.0, math.inf
    if len(offsets) == 1:
        return max(0.0, abs(offsets[0]) - math.fsum(lengths)), math.inf
    return closure_range(lengths)


def _sine_band(lo: float, hi: float, tol: float) -> list[tuple[float, float]]:
    """Arcs of angles v with ``sin v`` in ``[lo, hi]`` (as (lo, hi) pieces, maybe empty);
    a bound within ``tol`` of -1 or 1 is that value (a flat configuration)."""
    lo = -1.0 if abs(lo + 1.0) <= tol else (1.0 if abs(lo - 1.0) <= tol else lo)
    hi = -1.0 if abs(hi + 1.0) <= tol else (1.0 if abs(hi - 1.0) <= tol else hi)
    if lo > 1.0 or hi < -1.0 or lo > hi:
        return []
    if lo <= -1.0 and hi >= 1.0:
        return [(0.0, 2 * math.pi)]

    def arcsin(x: float) -> float:  # well conditioned at x = +-1
        return math.atan2(x, math.sqrt(max(0.0, (1.0 - x) * (1.0 + x))))

    if lo <= -1.0:  # one arc through -pi/2
        return [(math.pi - arcsin(hi), 2 * math.pi + arcsin(hi))]
    if hi >= 1.0:  # one arc through pi/2
        return [(arcsin(lo), math.pi - arcsin(lo))]
    return [(arcsin(lo), arcsin(hi)), (math.pi - arcsin(hi), math.pi - arcsin(lo))]


def vertex_beside_slide(offset: float, length: float, j2: float,
                        slide_before: bool) -> list[tuple[float, float]]:
    """Exterior angles v at a vertex between a slide (perpendicular offset h) and a
    fixed side of the given length, the rest of the polygon spanning at most j2.

    Minimising over the free slide length, the chord from the far end of the
    fixed side to the slide's other end is ``|h - B sin v|`` (slide before the
    vertex) or ``|h + A sin v|`` (slide after): it must be ``<= j2``.
    """
    if math.isinf(j2):
        return [(0.0, 2 * math.pi)]
    sign = -1.0 if slide_before else 1.0  # sin v in [(-h - j2)/(sign*L), (-h + j2)/(sign*L)]
    ends = sorted(((-offset - j2) / (sign * length), (-offset + j2) / (sign * length)))
    tol = RELATIVE_ATOL * (abs(offset) + j2 + length) / length
    return _sine_band(ends[0], ends[1], tol)


def slide_lengths(offset: float, j1: float, j2: float) -> list[tuple[float, float]]:
    """Lengths l of a slide whose chord ``sqrt(h^2 + l^2)`` lies in ``[j1, j2]``."""
    h = abs(offset)
    scale = h + j2 if math.isfinite(j2) else h + j1 + 1.0
    if j2 < h - RELATIVE_ATOL * scale:
        return []
    hi = math.inf if math.isinf(j2) else math.sqrt(max(0.0, _snap(j2 - h, scale) * (j2 + h)))
    lo = math.sqrt(max(0.0, _snap(j1 - h, scale) * (j1 + h))) if j1 > h else 0.0
    if lo == 0.0:
        return [(-hi, hi)]
    return [(-hi, -lo), (lo, hi)]
