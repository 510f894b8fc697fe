"""Every closing configuration of a loop of six revolute joints (6R inverse kinematics).

The loop is ``Rx(t1) B1 Rx(t2) B2 ... Rx(t6) B6 = I`` with constant rigid motions
B_k (4 x 4).  Its solutions are isolated (at most 16) and all come from one
eigenvalue problem (Raghavan and Roth 1993; Manocha and Canny 1994), with the
coefficients found by interpolation of 4 x 4 products instead of symbolic algebra:

1. ``A3 A4 A5 = A2^-1 A1^-1 A6^-1`` with ``A_k = Rx(t_k) B_k``.  The right side ends
   with ``Rx(-t6)``, which fixes e_x and the origin, so the direction l = (side) e_x
   and the point p = (side) 0 of both sides do not depend on t6.  The fourteen
   quantities ``l, p, p.p, p.l, p x l, (p.p) l - 2 (p.l) p`` are of degree at most 1
   in the cosine and sine of each of t3, t4, t5 (left) and of t1, t2 (right).
2. A degree-1 trigonometric polynomial is fixed by its values at 0, 2 pi/3, 4 pi/3:
   27 products give the left side's coefficients, 9 the right side's, written
   ``Q m + q0`` with m the 8 products of (1, c1, s1) and (1, c2, s2) but 1.
3. The left null space N of Q (14 x 8, from its SVD) eliminates t1, t2: six
   equations ``N (L(t3, t4, t5) - q0) = 0``.
4. Half-angle tangents ``x_k = tan((t_k - phi_k) / 2)``, with random shifts phi_k so
   that no solution sits at x = infinity, times ``(1 + x3^2)(1 + x4^2)(1 + x5^2)``:
   six polynomials of degree 2 in each x.  With their x4-multiples they are twelve
   equations linear in the monomials ``x4^i x5^j`` (i <= 3, j <= 2),
   ``M(x3) v = 0`` with ``M = M2 x3^2 + M1 x3 + M0`` (12 x 12).
5. The roots of det M(x3) are the eigenvalues of a 24 x 24 companion matrix (of the
   pencil after a Moebius change of x3 that makes its leading matrix the best
   conditioned of a few).  A nearly real root gives x4, x5 from its eigenvector's
   monomial ratios, t1, t2 from the least-squares solution of ``Q m = L - q0``, t6
   from the rotation left.
6. Every candidate is polished by Gauss-Newton on the whole 4 x 4 product and kept
   only when it closes to CLOSES (lengths in units of the largest); duplicates
   within SAME are merged.

Where every pair of neighbouring axes meets (molecular rings, spherical and
universal joints) the pencil is singular: ``det M`` vanishes for every x3 and its
eigenvalues say nothing.  Then the loop is *deformed*: each B_k moved by a random
translation of DEFORM of the length scale and turned by a random rotation of about
DEFORM radians (a translation alone leaves parallel neighbouring axes parallel, as
across the rod of a ball and a universal joint, and the cuts there lost every
solution), the deformed loop solved (roots accepted loosely), and every candidate
taken by Newton onto the true loop, which alone decides; DEFORMATIONS deformations
are joined.  A pair of true solutions closer than about
DEFORM to each other (near a fold) can be missed this way: ``Solutions.deformed``
says so.

``solve_poses`` solves many loops at once (a 7R loop cut at its joints, at many values
of them): every step above is done on arrays of poses.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: a configuration closes when every entry of (product - I) is below this, lengths
#: measured in the largest translation
CLOSES = 1e-10
#: configurations closer than this (radians, every joint) are one
SAME = 1e-7
#: the random translations of a deformation, in units of the largest translation,
#: and its random rotations, in radians
DEFORM = 1e-3
#: deformations joined for a singular pencil (each a whole solve)
DEFORMATIONS = 2
#: a candidate whose closure error is still above this after three Newton steps is
#: dropped from polishing (it will not close)
HOPELESS = 1e-2
#: two real roots x3 of one pose this close (relative) are a double root: the pose is
#: solved again from its second joint on, and from its third if that has one too
#: (``solve_poses``)
REPEATED = 1e-6
#: a pencil whose matrix at a random x3 has a singular value below this (relative to
#: its largest) is singular
SINGULAR = 1e-9

_ANGLES = np.array([0.0, 2.0 * math.pi / 3.0, 4.0 * math.pi / 3.0])
#: values of the basis (1, cos t, sin t) at _ANGLES: row i at angle i
_BASIS = np.stack([np.ones(3), np.cos(_ANGLES), np.sin(_ANGLES)], axis=1)
_FROM_VALUES = np.linalg.inv(_BASIS)  # coefficients from values at _ANGLES
#: a leading matrix worse conditioned than this has the other Moebius maps tried
POOR = 1e8
#: Moebius maps x = (a mu + b) / (c mu + d) tried for the best-conditioned leading matrix
_MOEBIUS = np.array([(1.0, 0.0, 0.0, 1.0), (0.0, 1.0, 1.0, 0.0), (1.0, 0.6, -0.6, 1.0),
                     (1.0, -1.3, 1.3, 1.0)])


@dataclass(frozen=True)
class Solutions:
    """The closing configurations (k x 6 joint values t1..t6 in [0, 2 pi)), their
    residuals, and whether a deformation was needed (then completeness is tested,
    not proved: the module docstring)."""

    angles: np.ndarray
    residuals: np.ndarray
    deformed: bool


def rx(t) -> np.ndarray:
    """4 x 4 rotations about x at each angle (shape (..., 4, 4))."""
    t = np.asarray(t, dtype=float)
    m = np.zeros(t.shape + (4, 4))
    c, s = np.cos(t), np.sin(t)
    m[..., 0, 0] = m[..., 3, 3] = 1.0
    m[..., 1, 1], m[..., 1, 2], m[..., 2, 1], m[..., 2, 2] = c, -s, s, c
    return m


def inverse(m: np.ndarray) -> np.ndarray:
    """Inverse of rigid motions (..., 4, 4): ``[R^T, -R^T t]``."""
    out = np.zeros_like(m)
    r = np.swapaxes(m[..., :3, :3], -1, -2)
    out[..., :3, :3] = r
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", r, m[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def _fourteen(m: np.ndarray) -> np.ndarray:
    """The 14 quantities of the direction ``l = m e_x`` and point ``p = m 0``."""
    lv, p = m[..., :3, 0], m[..., :3, 3]
    pp = np.sum(p * p, axis=-1, keepdims=True)
    pl = np.sum(p * lv, axis=-1, keepdims=True)
    return np.concatenate([lv, p, pp, pl, np.cross(p, lv), pp * lv - 2.0 * pl * p], axis=-1)


def _left(b: np.ndarray, t3, t4, t5) -> np.ndarray:
    """The fourteen quantities of ``A3 A4 A5`` (one loop's B_1..B_6, or (P, 6) of them
    with the angles broadcast against the poses)."""
    return _fourteen(rx(t3) @ b[..., 2, :, :] @ rx(t4) @ b[..., 3, :, :] @ rx(t5)
                     @ b[..., 4, :, :])


def _right(b: np.ndarray, t1, t2) -> np.ndarray:
    inv = inverse(b)
    return _fourteen(inv[..., 1, :, :] @ rx(-t2) @ inv[..., 0, :, :] @ rx(-t1)
                     @ inv[..., 5, :, :])


def _left_coefficients(bs: np.ndarray) -> np.ndarray:
    """C[p, a, b, c, q]: pose p's ``L = sum C f_a(t3) f_b(t4) f_c(t5)``, f = (1, cos, sin)."""
    g3, g4, g5 = (g[..., None] for g in np.meshgrid(_ANGLES, _ANGLES, _ANGLES, indexing="ij"))
    values = _left(bs[None, None, None], g3, g4, g5)  # (3, 3, 3, P, 14)
    return np.einsum("ai,bj,ck,ijkpq->pabcq", _FROM_VALUES, _FROM_VALUES, _FROM_VALUES, values,
                     optimize=True)


def _right_coefficients(bs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(Q (P, 14, 8), q0 (P, 14)) of each pose's right side ``Q m + q0``, m the products
    of (1, c1, s1) and (1, c2, s2) but 1: c2, s2, c1, c1c2, c1s2, s1, s1c2, s1s2."""
    g1, g2 = (g[..., None] for g in np.meshgrid(_ANGLES, _ANGLES, indexing="ij"))
    values = _right(bs[None, None], g1, g2)  # (3, 3, P, 14)
    flat = np.einsum("ai,bj,ijpq->pabq", _FROM_VALUES, _FROM_VALUES, values,
                     optimize=True).reshape(-1, 9, 14)
    return np.swapaxes(flat[:, 1:], 1, 2), flat[:, 0]


def coefficients(b: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(C, Q, q0) of one loop B_1..B_6: the left side and the right side ``Q m + q0``."""
    q, q0 = _right_coefficients(b[None])
    return _left_coefficients(b[None])[0], q[0], q0[0]


def _basis(t) -> np.ndarray:
    t = np.asarray(t, dtype=float)
    return np.stack([np.ones_like(t), np.cos(t), np.sin(t)], axis=-1)


def _half_angle(phi: float) -> np.ndarray:
    """Rows: (1, cos t, sin t) times (1 + x^2) with t = phi + 2 atan x, as polynomials
    in x (coefficients of 1, x, x^2)."""
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[1.0, 0.0, 1.0], [c, -2.0 * s, -c], [s, 2.0 * c, -s]])


def _pencils(left: np.ndarray, null: np.ndarray, q0: np.ndarray, shifts) -> np.ndarray:
    """The (P, 12, 12, 3) coefficients of each pose's M(x3) (last axis: powers of x3),
    rows balanced; ``null`` (P, r, 14): rows n with n Q = 0 (six, or twelve random
    combinations of the rows when there are more)."""
    eqs = np.einsum("per,pabcr->peabc", null, left, optimize=True)
    eqs[:, :, 0, 0, 0] -= np.einsum("per,pr->pe", null, q0)
    h3, h4, h5 = (_half_angle(phi) for phi in shifts)
    poly = np.einsum("peabc,ai,bj,ck->peijk", eqs, h3, h4, h5,
                     optimize=True)  # (pose, eq, x3, x4, x5)
    count = poly.shape[1]
    rows = np.zeros((len(poly), 2 * count, 4, 3, 3))  # (pose, row, x4 power, x5 power, x3)
    moved = np.transpose(poly, (0, 1, 3, 4, 2))
    rows[:, :count, 0:3] = moved
    rows[:, count:, 1:4] = moved  # the x4-multiples
    m = rows.reshape(len(poly), 2 * count, 12, 3)
    if 2 * count > 12:  # more null vectors than six: twelve random combinations
        mix = np.random.default_rng(7).standard_normal((12, 2 * count))
        m = np.einsum("rs,psmk->prmk", mix, m)
    return m / np.max(np.abs(m), axis=(2, 3), keepdims=True)


def _singular(m: np.ndarray, x: float = 0.7316) -> np.ndarray:
    """Per pose, whether det M vanishes identically (a singular value of M(x) at a
    generic x below SINGULAR of its largest)."""
    sv = np.linalg.svd(m[..., 0] + m[..., 1] * x + m[..., 2] * x * x, compute_uv=False)
    return sv[:, -1] < SINGULAR * sv[:, 0]


def _roots(m: np.ndarray, loose: bool):
    """Nearly real roots x3 of each pose's det M: (pose index, x3, monomial vector v)."""
    m0, m1, m2 = m[..., 0], m[..., 1], m[..., 2]
    conds = np.linalg.cond(np.stack([m2, m0]))  # x itself, or 1/x: _MOEBIUS[0], [1]
    best = np.argmin(conds, axis=0)
    poor = np.flatnonzero(np.min(conds, axis=0) > POOR)
    if len(poor):  # both ends ill-conditioned: the other maps too
        a, b, c, d = (_MOEBIUS[:, k][:, None, None, None] for k in range(4))
        more = np.linalg.cond(a * a * m2[poor] + a * c * m1[poor] + c * c * m0[poor])
        best[poor] = np.argmin(more, axis=0)
    a, b, c, d = (_MOEBIUS[best, k][:, None, None] for k in range(4))
    n2 = a * a * m2 + a * c * m1 + c * c * m0
    n1 = 2 * a * b * m2 + (a * d + b * c) * m1 + 2 * c * d * m0
    n0 = b * b * m2 + b * d * m1 + d * d * m0
    inv2 = np.linalg.inv(n2)
    companion = np.zeros((len(m), 24, 24))
    companion[:, :12, 12:] = np.eye(12)
    companion[:, 12:, :12] = -inv2 @ n0
    companion[:, 12:, 12:] = -inv2 @ n1
    mu, vectors = np.linalg.eig(companion)
    a, b, c, d = (_MOEBIUS[best, k][:, None] for k in range(4))
    with np.errstate(divide="ignore", invalid="ignore"):
        x = (a * mu + b) / (c * mu + d)
    room = 1e-2 if loose else 1e-5
    real = np.isfinite(x) & (np.abs(x.imag) <= room * (1.0 + np.abs(x) ** 2))
    pose, which = np.nonzero(real)
    return pose, x[pose, which].real, vectors[pose, :12, which]


def _repeated(pose: np.ndarray, x3: np.ndarray) -> np.ndarray:
    """The poses with two real roots x3 within REPEATED of each other: there the
    eigenvectors of the double root mix two solutions, and their ratios are neither."""
    order = np.lexsort((x3, pose))
    pose, x3 = pose[order], x3[order]
    close = (pose[1:] == pose[:-1]) & (np.abs(np.diff(x3)) <= REPEATED * (1.0 + np.abs(x3[1:])))
    return np.unique(pose[1:][close])


def _ratio(v: np.ndarray, lower, upper) -> np.ndarray:
    lo, hi = v[:, lower], v[:, upper]
    return (np.sum(np.conj(lo) * hi, axis=1) / np.maximum(np.sum(np.abs(lo) ** 2, axis=1),
                                                          1e-300)).real


_X4_LOW = [i * 3 + j for i in range(3) for j in range(3)]
_X4_HIGH = [(i + 1) * 3 + j for i in range(3) for j in range(3)]
_X5_LOW = [i * 3 + j for i in range(4) for j in range(2)]
_X5_HIGH = [i * 3 + j + 1 for i in range(4) for j in range(2)]


def _candidates(bs: np.ndarray, shifts, loose: bool):
    """(pose index, joint values t1..t6) from each nearly real root of each pose's loop
    (bs: (P, 6, 4, 4)), not polished; poses whose pencil is singular are left out, and
    their indices returned; and the poses with a repeated root (``_repeated``)."""
    left = _left_coefficients(bs)
    q, q0 = _right_coefficients(bs)
    u, sv, vt = np.linalg.svd(q)
    full = sv[:, 7] > 1e-10 * np.maximum(sv[:, 0], 1e-300)
    poses = np.flatnonzero(full)
    m = _pencils(left[poses], np.swapaxes(u[poses][:, :, 8:], 1, 2), q0[poses], shifts)
    for p in np.flatnonzero(~full):  # more null vectors: one pose at a time
        rank = int(np.sum(sv[p] > 1e-10 * max(sv[p, 0], 1e-300)))
        extra = _pencils(left[p:p + 1], u[p][None, :, rank:].transpose(0, 2, 1), q0[p][None],
                         shifts)
        m, poses = np.concatenate([m, extra]), np.append(poses, p)
    singular = _singular(m)
    m, poses, bad = m[~singular], poses[~singular], poses[singular]
    pose, x3, v = _roots(m, loose)
    pose = poses[pose]
    repeated = _repeated(pose, x3)
    x4, x5 = _ratio(v, _X4_LOW, _X4_HIGH), _ratio(v, _X5_LOW, _X5_HIGH)
    t3, t4, t5 = (phi + 2.0 * np.arctan(x) for phi, x in zip(shifts, (x3, x4, x5)))
    lhs = np.einsum("nabcq,na,nb,nc->nq", left[pose], _basis(t3), _basis(t4), _basis(t5),
                    optimize=True)
    lhs -= q0[pose]
    inverse_q = np.swapaxes(vt, 1, 2) @ (np.swapaxes(u[:, :, :8], 1, 2) / sv[:, :, None])
    mono = np.einsum("pij,pj->pi", inverse_q[pose], lhs)  # least squares: Q's pseudo-inverse
    t = np.stack([np.arctan2(mono[:, 5], mono[:, 2]), np.arctan2(mono[:, 1], mono[:, 0]),
                  t3, t4, t5, np.zeros(len(pose))], axis=1)
    rest = inverse(_chain(bs[pose], t, 5)) @ inverse(bs[pose, 5])  # Rx(t6)
    t[:, 5] = np.arctan2(rest[:, 2, 1], rest[:, 1, 1])
    return pose, t, bad, repeated


def _chain(bs: np.ndarray, t: np.ndarray, count: int) -> np.ndarray:
    """``Rx(t1) B1 ... Rx(t_count) B_count`` per configuration (bs (N, 6, 4, 4), t (N, 6))."""
    m = np.broadcast_to(np.eye(4), (len(t), 4, 4))
    for k in range(count):
        m = m @ rx(t[:, k]) @ bs[:, k]
    return m


def _errors(bs: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Largest entry of (product - I) per configuration."""
    return np.max(np.abs(_chain(bs, t, 6) - np.eye(4)), axis=(1, 2))


def closure_twists(bs: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The closure error and its Jacobian for loops ``Rx(t1) B1 ... Rx(tn) Bn = I``
    (bs (N, n, 4, 4), t (N, n)): the error of P = [R, p] is ``(w, p)`` with ``[w] =
    (R - R^T) / 2``; joint k turns about the axis u_k through o_k (its frame's x axis and
    origin), so its column is ``(u_k, u_k x (p - o_k))``.  Shapes (N, 6), (N, 6, n)."""
    m = np.broadcast_to(np.eye(4), (len(t), 4, 4))
    axes, origins = [], []
    for k in range(t.shape[1]):
        axes.append(m[:, :3, 0])
        origins.append(m[:, :3, 3])
        m = m @ rx(t[:, k]) @ bs[:, k]
    r, p = m[:, :3, :3], m[:, :3, 3]
    error = np.concatenate([0.5 * np.stack([r[:, 2, 1] - r[:, 1, 2], r[:, 0, 2] - r[:, 2, 0],
                                            r[:, 1, 0] - r[:, 0, 1]], axis=1), p], axis=1)
    u, o = np.stack(axes, axis=1), np.stack(origins, axis=1)  # (N, n, 3)
    jac = np.concatenate([u, np.cross(u, p[:, None] - o)], axis=2).transpose(0, 2, 1)
    return error, jac


def _polish(bs: np.ndarray, t: np.ndarray, steps: int) -> np.ndarray:
    """Gauss-Newton on the closure of every configuration t (N, 6) of its loop (bs,
    (N, 6, 4, 4); ``closure_twists``), damped least-squares steps (the loop may sit at a
    fold); a row stops when it closes, or after three steps when it is HOPELESS."""
    t = np.array(t, dtype=float)
    active = np.arange(len(t))  # rows still moving: not yet closed, not hopeless
    for step_number in range(steps):
        if not len(active):
            break
        error, jac = closure_twists(bs[active], t[active])
        size = np.max(np.abs(error), axis=1)
        moving = (size > 1e-15) & ((size < HOPELESS) | (step_number < 3))
        active, error, jac = active[moving], error[moving], jac[moving]
        normal = np.swapaxes(jac, 1, 2) @ jac + 1e-14 * np.eye(6)
        step = np.linalg.solve(normal, np.einsum("nji,nj->ni", jac, error)[..., None])[..., 0]
        t[active] = t[active] - step
    return np.remainder(t, 2.0 * math.pi)


def _distinct(t: np.ndarray) -> np.ndarray:
    """Which rows of t differ from every earlier row by more than SAME (a mask)."""
    if len(t) < 2:
        return np.ones(len(t), dtype=bool)
    d = np.max(np.abs(np.remainder(t[:, None] - t[None] + math.pi, 2.0 * math.pi) - math.pi),
               axis=2)
    return ~np.tril(d <= SAME, k=-1).any(axis=1)


def solve_poses(bs, seed: int = 1, scale: float | None = None) -> list[Solutions]:
    """Every configuration of ``Rx(t1) B1 ... Rx(t6) B6 = I`` for each pose's B1..B6
    (bs: (P, 6, 4, 4)) at once (module docstring).  Lengths are measured in ``scale``
    (default the largest translation of them all): a caller solving one loop in
    several batches passes the loop's own, so that a pose's answer does not depend on
    the batch it came in."""
    bs = np.array(bs, dtype=float)
    if scale is None:
        scale = float(np.max(np.abs(bs[..., :3, 3])))
    if scale > 0.0:
        bs[..., :3, 3] /= scale
    rng = np.random.default_rng(seed)
    shifts = rng.uniform(0.0, 2.0 * math.pi, 3)
    pose, t, bad, repeated = _candidates(bs, shifts, loose=False)
    t = _polish(bs[pose], t, 12)
    poses, found = [pose], [t]
    for turn in (1, 2):  # a double root: the loop from joint 1 + turn, while one remains
        if not len(repeated):
            break
        sub, t, _, again = _candidates(np.roll(bs[repeated], -turn, axis=1), shifts, loose=False)
        poses.append(repeated[sub])
        found.append(_polish(bs[repeated[sub]], np.roll(t, turn, axis=1), 12))
        repeated = repeated[again]
    for _ in range(DEFORMATIONS if len(bad) else 0):  # singular pencils: deformed, true Newton
        moved = (bs[bad] + _moves(rng, 6)) @ _turns(rng, 6)
        sub, t, _, _ = _candidates(moved, rng.uniform(0.0, 2.0 * math.pi, 3), loose=True)
        poses.append(bad[sub])
        found.append(_polish(bs[bad[sub]], t, 15))
    pose, t = np.concatenate(poses), np.concatenate(found)
    error = _errors(bs[pose], t)
    order = np.argsort(pose, kind="stable")
    pose, t, error = pose[order], t[order], error[order]
    bounds = np.searchsorted(pose, np.arange(len(bs) + 1))
    deformed = np.zeros(len(bs), dtype=bool)
    deformed[bad] = True
    out = []
    for p in range(len(bs)):
        closing = error[bounds[p]:bounds[p + 1]] <= CLOSES
        rows, residual = t[bounds[p]:bounds[p + 1]][closing], error[bounds[p]:bounds[p + 1]][closing]
        keep = _distinct(rows)
        out.append(Solutions(rows[keep], residual[keep], bool(deformed[p])))
    return out


def _turns(rng, count: int) -> np.ndarray:
    """Random rotations by about DEFORM radians (small angles: I + [w]x, orthonormalised)."""
    out = np.tile(np.eye(4), (count, 1, 1))
    for m in out:
        w = DEFORM * rng.standard_normal(3)
        k = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
        u, _, vt = np.linalg.svd(np.eye(3) + k)
        m[:3, :3] = u @ vt
    return out


def _moves(rng, count: int) -> np.ndarray:
    """Random translations of DEFORM, as additions to ``count`` 4 x 4 motions (the same
    for every pose)."""
    out = np.zeros((count, 4, 4))
    out[:, :3, 3] = DEFORM * rng.standard_normal((count, 3))
    return out


def solve(b, seed: int = 1) -> Solutions:
    """Every configuration of ``Rx(t1) B1 ... Rx(t6) B6 = I`` (module docstring)."""
    return solve_poses(np.asarray(b, dtype=float)[None], seed)[0]
