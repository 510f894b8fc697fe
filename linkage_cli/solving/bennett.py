"""Bennett's linkage, the loop of four revolute joints that moves: its sets in closed form.

Written ``Rx(t_1) B_1 ... Rx(t_4) B_4 = I`` (``general_loop.loop_form``, t_k = s_k q_k +
c_k), a loop of four revolute joints is a Bennett linkage when every B_k is ``Tz(a_k)
Rz(alpha_k)`` (no offset), opposite links are equal (a_1 = a_3, a_2 = a_4, alpha_1 =
alpha_3, alpha_2 = alpha_4) and |a_1 sin alpha_2| = |a_2 sin alpha_1|, every a_k and
sin alpha_k nonzero (Bennett 1903).  It then moves along one closed curve on which each
angle is a Moebius function of the first's half angle: with h(t) = (cos t/2, sin t/2),

    h(t_k) is parallel to M_k h(t_1)    (M_k a real 2 x 2 matrix),

so ``F_k: t_1 -> t_k`` is a homeomorphism of the circle, increasing when det M_k > 0.
(For the usual signs ``tan(t_1/2) tan(t_2/2) = sin((alpha_2 + alpha_1)/2) /
sin((alpha_2 - alpha_1)/2)``, t_3 = -t_1 and t_4 = -t_2.)  Each M_k is fitted to the
configurations of the cut at FIT values of t_1 (``loop_cuts.cut_values``, one each),
and the relations are kept only when the configurations they give at CHECKS other
values close the loop's 4x4 product.  Then, exactly (L_k: joint k's limits, in t):

    feasible t_1 = L_1 & F_2^-1(L_2) & F_3^-1(L_3) & F_4^-1(L_4),
    t_k's set    = F_k(feasible t_1),

each arc's ends mapped in closed form.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from ..geometry import ik6r
from ..geometry.arcs import TAU, ArcSet
from ..mechanism.closure import residuals
from ..mechanism.model import Loop, Mechanism
from . import general_loop

#: values of t_1 at which the cut fixes the relations, and at which they are checked
FIT = np.linspace(0.37, 0.37 + TAU, 5, endpoint=False)
CHECKS = np.linspace(1.1, 1.1 + TAU, 7, endpoint=False)
#: equal lengths and twists, and Bennett's condition, to this (relative)
SAME = 1e-12
#: a relation holds when its configurations close to this (relative residual)
CLOSES = 1e-11


def _shape(b: np.ndarray) -> tuple[float, float] | None:
    """(a, alpha) when B = Tz(a) Rz(alpha), else None."""
    alpha = math.atan2(b[1, 0], b[0, 0])
    c, s = math.cos(alpha), math.sin(alpha)
    want = np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, b[2, 3]], [0, 0, 0, 1]])
    scale = max(1.0, abs(b[2, 3]))
    return (float(b[2, 3]), alpha) if np.max(np.abs(b - want)) <= SAME * scale else None


def is_bennett(loop: Loop) -> bool:
    """Whether the loop has Bennett's geometry (module docstring)."""
    b, joints = general_loop.loop_form(loop)
    if len(joints) != 4:
        return False
    shapes = [_shape(m) for m in b]
    if any(s is None for s in shapes):
        return False
    (a1, t1), (a2, t2), (a3, t3), (a4, t4) = shapes
    scale = max(abs(a1), abs(a2))
    same = (abs(a1 - a3) <= SAME * scale and abs(a2 - a4) <= SAME * scale
            and abs(math.remainder(t1 - t3, TAU)) <= SAME and abs(math.remainder(t2 - t4, TAU)) <= SAME)
    moving = all(abs(x) > SAME * scale for x in (a1, a2)) and all(
        abs(math.sin(t)) > SAME for t in (t1, t2))
    return same and moving and abs(abs(a1 * math.sin(t2)) - abs(a2 * math.sin(t1))) <= SAME * scale


def _half(t: np.ndarray) -> np.ndarray:
    return np.stack([np.cos(t / 2), np.sin(t / 2)], axis=-1)


def _apply(m: np.ndarray, t) -> np.ndarray:
    """F(t) = 2 atan2 of M h(t), in [0, 2 pi)."""
    v = _half(np.asarray(t, dtype=float)) @ m.T
    return np.remainder(2.0 * np.arctan2(v[..., 1], v[..., 0]), TAU)


def relations(loop: Loop) -> list[np.ndarray] | None:
    """M_1 = I, M_2, M_3, M_4 of a Bennett linkage (module docstring), or None when the
    loop is not one or the fitted relations do not close it."""
    from . import loop_cuts

    if not is_bennett(loop):
        return None
    b, joints = general_loop.loop_form(loop)
    signs = np.array([s for _, s, _ in joints], dtype=float)
    consts = np.array([c for _, _, c in joints])
    # the cut fixes q_1 (file units): t_1 = s_1 q_1 + c_1
    found = loop_cuts.cut_values(b, joints, 0, signs[0] * (FIT - consts[0]))
    if any(len(q) != 1 for q in found):
        return None
    t = np.array([signs * q[0] + consts for q in found])  # (FIT, 4) in t
    out = [np.eye(2)]
    for k in (1, 2, 3):
        h1, hk = _half(t[:, 0]), _half(t[:, k])
        rows = np.stack([h1[:, 0] * hk[:, 1], h1[:, 1] * hk[:, 1],
                         -h1[:, 0] * hk[:, 0], -h1[:, 1] * hk[:, 0]], axis=1)
        m = np.linalg.svd(rows)[2][-1].reshape(2, 2)
        out.append(m / math.sqrt(abs(np.linalg.det(m))))
    tk = np.stack([_apply(m, CHECKS) for m in out], axis=1)
    error, _ = ik6r.closure_twists(np.broadcast_to(b, (len(CHECKS), *b.shape)), tk)
    error[:, 3:] /= max(float(np.max(np.abs(b[:, :3, 3]))), 1e-300)  # lengths in the largest
    return out if float(np.max(np.abs(error))) <= CLOSES else None


def _image(s: ArcSet, m: np.ndarray) -> ArcSet:
    """The image of s under F (M), arc by arc: ends mapped, orientation kept or reversed."""
    if s.is_full() or s.is_empty():
        return s
    increasing = np.linalg.det(m) > 0
    arcs = []
    for lo, hi in s:
        a, c = (float(v) for v in _apply(m, [lo, hi]))
        if not increasing:
            a, c = c, a
        arcs.append((a, a + (c - a) % TAU if hi - lo > 0.0 else a))
    return ArcSet(arcs)


def sets(mechanism: Mechanism, loop: Loop, ms: list[np.ndarray], fix: Mapping[str, float]
         ) -> dict[str, ArcSet]:
    """Each joint's exact set (file units) under its limits and the fixed values."""
    _, joints = general_loop.loop_form(loop)
    in_t = []
    for name, sign, const in joints:
        joint = mechanism.joint(name)
        limits = joint.limits & ArcSet.point(fix[name]) if name in fix else joint.limits
        in_t.append(limits.affine(sign, const))  # t = s q + c
    feasible = in_t[0]
    for m, lim in zip(ms[1:], in_t[1:]):
        feasible = feasible & _image(lim, np.linalg.inv(m))
    return {name: _image(feasible, m).affine(sign, -sign * const)  # q = s (t - c)
            for m, (name, sign, const) in zip(ms, joints)}


def configuration(loop: Loop, ms: list[np.ndarray], t1: float) -> dict[str, float]:
    """The configuration at t_1 (file units)."""
    _, joints = general_loop.loop_form(loop)
    return {name: float(sign * (_apply(m, t1) - const)) % TAU
            for m, (name, sign, const) in zip(ms, joints)}


def witness(mechanism: Mechanism, loop: Loop, ms: list[np.ndarray], first: ArcSet
            ) -> dict[str, float] | None:
    """A verified configuration at the middle of the first joint's longest arc."""
    if first.is_empty():
        return None
    name, sign, const = general_loop.loop_form(loop)[1][0]
    q1 = first.midpoint_of_largest()
    values = configuration(loop, ms, sign * q1 + const)
    return values if residuals(mechanism, values)[1] <= CLOSES else None
