"""The cuts of a loop of four to seven revolute joints: one joint fixed, the rest solved.

Fixing joint j of ``Rx(t_1) B_1 ... Rx(t_n) B_n = I`` (``general_loop.loop_form``) at a
value leaves the other n - 1 joints to close a known pose.  For a 7R that is a 6R
(``ik6r``).  For fewer joints it is the same 6R padded with 7 - n *virtual* joints,
each ``C Rx(v) C^-1`` for a fixed generic rigid step C (``_virtual_steps``), so that
v = 0 gives back the true loop: the padded 6R is rigid, and its solutions with every
v within VIRTUAL of 0, polished on the true cut, are exactly the cut's.
"""

from __future__ import annotations

import math

import numpy as np

from ..geometry import ik6r
from ..geometry.arcs import TAU

#: a padded cut's solution is the true loop's when every virtual angle is within this
VIRTUAL = 1e-6


def cut_values(b: np.ndarray, joints, j: int, values) -> list[np.ndarray]:
    """Per value v of joint j (file units), the closing configurations of the loop
    with q_j = v: arrays (k, n) of every joint's value in [0, 2 pi)."""
    values = np.atleast_1d(np.asarray(values, dtype=float))
    return cut_many(b, joints, np.full(len(values), j), values)


def _virtual_steps(count: int, scale: float) -> np.ndarray:
    """The generic rigid steps C_1..C_count of the virtual joints (fixed: seeded),
    translations of the loop's scale."""
    rng = np.random.default_rng(20261220)
    out = np.tile(np.eye(4), (count, 1, 1))
    for c in out:
        quaternion = rng.standard_normal(4)
        w, x, y, z = quaternion / np.linalg.norm(quaternion)
        c[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]
        c[:3, 3] = scale * rng.uniform(-0.5, 0.5, 3)
    return out


def _poses(b: np.ndarray, joints, js: np.ndarray, values: np.ndarray):
    """The 6R problems of the cuts of joint js[i] at values[i] (``cut_many``): their
    motions (P, 6, 4, 4), the cuts' own (P, n - 1, 4, 4), the cuts' joints (P, n - 1)
    and the loop's length scale."""
    n = len(joints)
    orders = (js[:, None] + 1 + np.arange(n - 1)[None]) % n
    signs = np.array([s for _, s, _ in joints], dtype=float)
    consts = np.array([c for _, _, c in joints])
    theta = signs[js] * values + consts[js]
    scale = 2.0 * float(np.max(np.abs(b[:, :3, 3])))  # bounds every pose's translations
    reduced = b[orders].copy()
    reduced[:, -1] = b[orders[:, -1]] @ ik6r.rx(theta) @ b[js]
    return padded(reduced, scale), reduced, orders, scale


def padded(reduced: np.ndarray, scale: float) -> np.ndarray:
    """The 6R problems (P, 6, 4, 4) of cuts with m free joints (``reduced``: their
    motions, (P, m, 4, 4)): for m < 6 padded as ``(... B_m C_1) Rx(v_1) (C_1^-1 C_2) ...
    Rx(v_p) C_p^-1`` with ``_virtual_steps`` of ``scale``; for m = 6 the cuts themselves."""
    free = reduced.shape[1]
    pad = 6 - free
    bs = np.zeros((len(reduced), 6, 4, 4))
    bs[:, :free] = reduced
    if pad:
        steps = _virtual_steps(pad, scale if scale > 0.0 else 1.0)
        bs[:, free - 1] = reduced[:, -1] @ steps[0]
        for i in range(pad):
            bs[:, free + i] = ik6r.inverse(steps[i]) @ (steps[i + 1] if i + 1 < pad else np.eye(4))
    return bs


def cut_many(b: np.ndarray, joints, js, values) -> list[np.ndarray]:
    """``cut_values`` of joint js[i] at values[i] for every i, in one batch of 6R
    solves.  Fixing joint j leaves ``Rx(t_j+1) B_j+1 ... Rx(t_j+n-1) (B_j+n-1 Rx(t_j)
    B_j) = I``: n - 1 joints; for n < 7 the 6R is padded as ``(... B_j C_1) Rx(v_1)
    (C_1^-1 C_2) ... Rx(v_p) C_p^-1`` and its solutions with every |v| <= VIRTUAL,
    polished on the true loop, are the cut's."""
    n = len(joints)
    js, values = np.asarray(js, dtype=int), np.asarray(values, dtype=float)
    if not len(values):
        return []
    bs, reduced, orders, scale = _poses(b, joints, js, values)
    signs = np.array([s for _, s, _ in joints], dtype=float)
    consts = np.array([c for _, _, c in joints])
    found = ik6r.solve_poses(bs, scale=scale if scale > 0.0 else None)
    angles = [sol.angles for sol in found]
    if n < 7:  # the padded solutions with every virtual angle 0, on the true cut
        angles = [a[np.all(np.abs(np.remainder(a[:, n - 1:] + math.pi, TAU) - math.pi)
                           <= VIRTUAL, axis=1), :n - 1] for a in angles]
        angles = _polish_cut(reduced, angles, scale)
    out = []
    for p, t in enumerate(angles):
        q = np.zeros((len(t), n))
        q[:, js[p]] = values[p] % TAU
        order = orders[p]
        q[:, order] = np.remainder(signs[order] * (t - consts[order]), TAU)
        out.append(q)
    return out


def _polish_cut(reduced: np.ndarray, angles: list[np.ndarray], scale: float, steps: int = 3
                ) -> list[np.ndarray]:
    """Gauss-Newton on each cut's own closure (``reduced[p]``: its n - 1 motions) from
    its padded solutions ``angles[p]`` (k, n - 1), all at once; kept where they close to
    ``ik6r.CLOSES`` of the scale."""
    counts = [len(a) for a in angles]
    if not sum(counts):
        return angles
    t = np.concatenate(angles)
    bs = np.repeat(reduced, counts, axis=0)
    if scale > 0.0:
        bs[..., :3, 3] /= scale
    for _ in range(steps):
        error, jac = ik6r.closure_twists(bs, t)
        t = t - np.einsum("nij,nj->ni", np.linalg.pinv(jac), error)
    error, _ = ik6r.closure_twists(bs, t)
    closes = np.max(np.abs(error), axis=1) <= ik6r.CLOSES
    bounds = np.cumsum([0, *counts])
    return [np.remainder(t[lo:hi][closes[lo:hi]], TAU) for lo, hi in zip(bounds, bounds[1:])]


def deformed(b, joints) -> bool:
    """Whether the loop's cuts are solved through deformed loops (``ik6r``: every pair
    of neighbouring axes meets, as in a molecular ring)."""
    bs, _, _, scale = _poses(b, joints, np.array([0]), np.array([1.0]))
    return ik6r.solve_poses(bs, scale=scale if scale > 0.0 else None)[0].deformed
