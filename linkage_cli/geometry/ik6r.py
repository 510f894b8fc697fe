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
translation of DEFORM of the length scale, the deformed loop solved (roots accepted
loosely), and every candidate taken by Newton onto the true loop, which alone
decides; three deformations are joined.  A pair of true solutions closer than about
DEFORM to each other (near a fold) can be missed this way: ``Solutions.deformed``
says so.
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
#: the random translations of a deformation, in units of the largest translation
DEFORM = 1e-3
#: a pencil whose matrix at a random x3 has a singular value below this (relative to
#: its largest) is singular
SINGULAR = 1e-9

_ANGLES = np.array([0.0, 2.0 * math.pi / 3.0, 4.0 * math.pi / 3.0])
#: values of the basis (1, cos t, sin t) at _ANGLES: row i at angle i
_BASIS = np.stack([np.ones(3), np.cos(_ANGLES), np.sin(_ANGLES)], axis=1)
_FROM_VALUES = np.linalg.inv(_BASIS)  # coefficients from values at _ANGLES


@dataclass(frozen=True)
class Solutions:
    """The closing configurations (k x 6 joint values t1..t6 in [0, 2 pi)), their
    residuals, and whether a deformation was needed (then completeness is tested,
    not proved: the module docstring)."""

    angles: np.ndarray
    residuals: np.ndarray
    deformed: bool


def rx(t: np.ndarray) -> np.ndarray:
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
    return _fourteen(rx(t3) @ b[2] @ rx(t4) @ b[3] @ rx(t5) @ b[4])


def _right(b: np.ndarray, t1, t2) -> np.ndarray:
    inv = inverse(b)
    return _fourteen(inv[1] @ rx(-t2) @ inv[0] @ rx(-t1) @ inv[5])


def coefficients(b: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(C, Q, q0): the left side ``L = sum C[a, b, c] f_a(t3) f_b(t4) f_c(t5)`` with
    f = (1, cos, sin), and the right side ``Q m + q0``."""
    g3, g4, g5 = np.meshgrid(_ANGLES, _ANGLES, _ANGLES, indexing="ij")
    left = np.einsum("ai,bj,ck,ijkq->abcq", _FROM_VALUES, _FROM_VALUES, _FROM_VALUES,
                     _left(b, g3, g4, g5))
    g1, g2 = np.meshgrid(_ANGLES, _ANGLES, indexing="ij")
    right = np.einsum("ai,bj,ijq->abq", _FROM_VALUES, _FROM_VALUES, _right(b, g1, g2))
    flat = right.reshape(9, 14)
    return left, flat[1:].T, flat[0]


def _basis(t: np.ndarray) -> np.ndarray:
    return np.stack([np.ones_like(t), np.cos(t), np.sin(t)], axis=-1)


def _half_angle(phi: float) -> np.ndarray:
    """Rows: (1, cos t, sin t) times (1 + x^2) with t = phi + 2 atan x, as polynomials
    in x (coefficients of 1, x, x^2)."""
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[1.0, 0.0, 1.0], [c, -2.0 * s, -c], [s, 2.0 * c, -s]])


def _pencil(left: np.ndarray, q: np.ndarray, q0: np.ndarray, shifts) -> np.ndarray:
    """The 12 x 12 x 3 coefficients of M(x3) (last axis: powers of x3)."""
    u, sv, _ = np.linalg.svd(q)
    rank = int(np.sum(sv > 1e-10 * max(sv[0], 1e-300)))
    null = u[:, rank:].T  # rows n with n Q = 0
    eqs = left.copy()
    eqs[0, 0, 0] -= q0
    e = np.einsum("eq,abcq->eabc", null, eqs)
    h3, h4, h5 = (_half_angle(phi) for phi in shifts)
    poly = np.einsum("eabc,ai,bj,ck->eijk", e, h3, h4, h5)  # (eq, x3 power, x4, x5)
    rows = []
    for times_x4 in (0, 1):
        for eq in poly:
            row = np.zeros((4, 3, 3))  # (x4 power, x5 power, x3 power)
            row[times_x4:times_x4 + 3] = np.transpose(eq, (1, 2, 0))
            rows.append(row.reshape(12, 3))
    m = np.array(rows)  # (2 * equations, 12 monomials, 3)
    if len(m) > 12:  # more null vectors than six: twelve random combinations
        m = np.einsum("rs,smp->rmp", np.random.default_rng(7).standard_normal((12, len(m))), m)
    return m / np.max(np.abs(m), axis=(1, 2), keepdims=True)


def is_singular(m: np.ndarray, x: float = 0.7316) -> bool:
    """Whether det M vanishes identically (a singular value of M(x) at a generic x
    below SINGULAR of its largest)."""
    sv = np.linalg.svd(m[:, :, 0] + m[:, :, 1] * x + m[:, :, 2] * x * x, compute_uv=False)
    return bool(sv[-1] < SINGULAR * sv[0])


def _roots(m: np.ndarray, loose: bool) -> list[tuple[complex, np.ndarray]]:
    """Nearly real roots x3 of det M with their monomial vectors v (12)."""
    m0, m1, m2 = m[:, :, 0], m[:, :, 1], m[:, :, 2]
    best = None
    for a, b, c, d in ((1.0, 0.0, 0.0, 1.0), (0.0, 1.0, 1.0, 0.0), (1.0, 0.6, -0.6, 1.0),
                       (1.0, -1.3, 1.3, 1.0)):  # x = (a mu + b) / (c mu + d)
        n2 = a * a * m2 + a * c * m1 + c * c * m0
        n1 = 2 * a * b * m2 + (a * d + b * c) * m1 + 2 * c * d * m0
        n0 = b * b * m2 + b * d * m1 + d * d * m0
        cond = np.linalg.cond(n2)
        if best is None or cond < best[0]:
            best = (cond, (a, b, c, d), n0, n1, n2)
    _, (a, b, c, d), n0, n1, n2 = best
    inv2 = np.linalg.inv(n2)
    companion = np.block([[np.zeros((12, 12)), np.eye(12)], [-inv2 @ n0, -inv2 @ n1]])
    values, vectors = np.linalg.eig(companion)
    out = []
    for mu, z in zip(values, vectors.T):
        x = (a * mu + b) / (c * mu + d) if abs(c * mu + d) > 1e-300 else np.inf
        if not np.isfinite(x):
            continue
        room = 1e-2 if loose else 1e-5
        if abs(x.imag) <= room * (1.0 + abs(x) ** 2):
            out.append((x, z[:12]))
    return out


def _ratio(v: np.ndarray, lower, upper) -> complex:
    lo, hi = v[lower], v[upper]
    return complex(np.vdot(lo, hi) / max(np.vdot(lo, lo).real, 1e-300))


_X4_LOW = [i * 3 + j for i in range(3) for j in range(3)]
_X4_HIGH = [(i + 1) * 3 + j for i in range(3) for j in range(3)]
_X5_LOW = [i * 3 + j for i in range(4) for j in range(2)]
_X5_HIGH = [i * 3 + j + 1 for i in range(4) for j in range(2)]


def _candidates(b: np.ndarray, shifts, loose: bool) -> list[np.ndarray]:
    """Joint values t1..t6 from each nearly real root (not yet polished)."""
    left, q, q0 = coefficients(b)
    m = _pencil(left, q, q0, shifts)
    out = []
    for x3, v in _roots(m, loose):
        x4 = _ratio(v, _X4_LOW, _X4_HIGH).real
        x5 = _ratio(v, _X5_LOW, _X5_HIGH).real
        t3, t4, t5 = (phi + 2.0 * math.atan(x) for phi, x in zip(shifts, (x3.real, x4, x5)))
        lhs = np.einsum("abcq,a,b,c->q", left, _basis(np.array(t3)), _basis(np.array(t4)),
                        _basis(np.array(t5))) - q0
        mono = np.linalg.lstsq(q, lhs, rcond=None)[0]  # c2 s2 c1 c1c2 c1s2 s1 s1c2 s1s2
        t1, t2 = math.atan2(mono[5], mono[2]), math.atan2(mono[1], mono[0])
        t = np.array([t1, t2, t3, t4, t5, 0.0])
        rest = inverse(_chain(b, t, 5)) @ inverse(b[5])  # Rx(t6)
        t[5] = math.atan2(rest[2, 1], rest[1, 1])
        out.append(t)
    return out


def _chain(b: np.ndarray, t: np.ndarray, count: int) -> np.ndarray:
    """``Rx(t1) B1 ... Rx(t_count) B_count`` at one configuration."""
    m = np.eye(4)
    for k in range(count):
        m = m @ rx(t[k]) @ b[k]
    return m


def closure_error(b: np.ndarray, t: np.ndarray) -> float:
    """Largest entry of (product - I) at configuration t."""
    return float(np.max(np.abs(_chain(b, t, 6) - np.eye(4))))


def polish(b: np.ndarray, t: np.ndarray, steps: int = 8) -> np.ndarray:
    """Gauss-Newton on the loop's closure from t: the error of P = [R, p] is
    ``(w, p)`` with ``[w] = (R - R^T) / 2``; joint k turns about the axis u_k through
    o_k (its frame's x axis and origin), so ``dw = u_k dt_k`` and ``dp = u_k x (p - o_k)
    dt_k``; least-squares steps (the loop may sit at a fold)."""
    t = np.array(t, dtype=float)
    for _ in range(steps):
        m = np.eye(4)
        axes, origins = [], []
        for k in range(6):
            axes.append(m[:3, 0].copy())
            origins.append(m[:3, 3].copy())
            m = m @ rx(t[k]) @ b[k]
        r, p = m[:3, :3], m[:3, 3]
        error = np.concatenate([0.5 * np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0],
                                                r[1, 0] - r[0, 1]]), p])
        if np.max(np.abs(error)) < 1e-15:
            break
        u, o = np.array(axes), np.array(origins)
        jac = np.concatenate([u.T, np.cross(u, p - o).T])
        t = t - np.linalg.lstsq(jac, error, rcond=None)[0]
    return np.remainder(t, 2.0 * math.pi)


def _distinct(found: list[np.ndarray]) -> list[np.ndarray]:
    out: list[np.ndarray] = []
    for t in found:
        if all(np.max(np.abs(np.remainder(t - u + math.pi, 2.0 * math.pi) - math.pi)) > SAME
               for u in out):
            out.append(t)
    return out


def _scaled(b: np.ndarray) -> np.ndarray:
    """The B_k with translations in units of the largest (1 when all vanish)."""
    scale = float(np.max(np.abs(b[:, :3, 3])))
    out = b.copy()
    out[:, :3, 3] /= scale if scale > 0.0 else 1.0
    return out


def solve(b, seed: int = 1) -> Solutions:
    """Every configuration of ``Rx(t1) B1 ... Rx(t6) B6 = I`` (module docstring)."""
    b = _scaled(np.asarray(b, dtype=float))
    rng = np.random.default_rng(seed)
    shifts = rng.uniform(0.0, 2.0 * math.pi, 3)
    left, q, q0 = coefficients(b)
    deformed = is_singular(_pencil(left, q, q0, shifts))
    if not deformed:
        found = [polish(b, t) for t in _candidates(b, shifts, loose=False)]
    else:
        found = []
        for _ in range(3):
            moved = b.copy()
            moved[:, :3, 3] += DEFORM * rng.standard_normal((6, 3))
            for t in _candidates(moved, rng.uniform(0.0, 2.0 * math.pi, 3), loose=True):
                found.append(polish(b, t, steps=15))
    closing = [t for t in found if closure_error(b, t) <= CLOSES]
    kept = _distinct(closing)
    angles = np.array(kept).reshape(-1, 6)
    return Solutions(angles, np.array([closure_error(b, t) for t in kept]), deformed)
