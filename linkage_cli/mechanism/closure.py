"""The closure of a mechanism's loops: their 4x4 products at joint values, how far from
the identity those are (the witness test), and the rank of their Jacobian (mobility)."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..geometry.rotations import rx4, rz4, transforms, tx4, tz4
from .model import Loop, Mechanism

_MATRIX = {"Rx": rx4, "Rz": rz4, "Tx": tx4, "Tz": tz4}


def factor_matrix(f, values: Mapping[str, float]) -> np.ndarray:
    """The 4x4 transform of one loop factor at the given joint values."""
    return _MATRIX[f.kind](f.const + (f.sign * values[f.joint] if f.joint else 0.0))


def loop_matrix(loop: Loop, values: Mapping[str, float]) -> np.ndarray:
    """The 4x4 product of a loop's factors at the given joint values."""
    m = _EYE4
    for f in loop.factors:
        m = m @ factor_matrix(f, values)
    return m


def loop_matrices(loop: Loop, values: Mapping[str, np.ndarray]) -> np.ndarray:
    """``loop_matrix`` at many configurations at once: each joint's values an array of
    length n, the products of shape (n, 4, 4)."""
    n = len(next(iter(values.values())))
    m = np.broadcast_to(np.eye(4), (n, 4, 4))
    for f in loop.factors:  # a constant factor is one 4x4 for all
        m = m @ (transforms(f.kind, f.const + f.sign * values[f.joint]) if f.joint
                 else factor_matrix(f, values))
    return m


def residual(mechanism: Mechanism, values: Mapping[str, float]) -> float:
    """Largest absolute entry of (loop product - I) over all loops (the contract's residual)."""
    return residuals(mechanism, values)[0]


def relative_residual(mechanism: Mechanism, values: Mapping[str, float]) -> float:
    """``residual`` with the translations measured in the mechanism's length scale:
    max over loops of |R - I| (entries) and |t| / ``length_scale``.  A witness counts
    when this is below WITNESS_RESIDUAL, whatever the units of the lengths."""
    return residuals(mechanism, values)[1]


def residuals(mechanism: Mechanism, values: Mapping[str, float]) -> tuple[float, float]:
    """(``residual``, ``relative_residual``) from one product per loop."""
    scale = mechanism.length_scale
    absolute = relative = 0.0
    for loop in mechanism.loops:
        m = np.abs(loop_matrix(loop, values) - _EYE4)
        rotation, translation = float(np.max(m[:3, :3])), float(np.max(m[:3, 3]))
        absolute = max(absolute, rotation, translation)
        relative = max(relative, rotation, translation / scale)
    return absolute, relative


_EYE4 = np.eye(4)
_EYE4.flags.writeable = False


#: a configuration is a witness when its ``relative_residual`` is below this
WITNESS_RESIDUAL = 1e-9


def closure_rank(mechanism: Mechanism, values: Mapping[str, float],
                 free: list[str] | None = None) -> int:
    """Rank of the loop-closure Jacobian (central differences of every loop's 4x4
    product) with respect to the ``free`` joints (default: all), made unit-free by the
    length scale L: translations are measured in L, and a slider moves by h*L, so the
    rank is the same whatever the units of the lengths."""
    free = free if free is not None else [j.name for j in mechanism.joints]
    h, n, scale = 1e-6, len(free), mechanism.length_scale
    steps = np.array([h if mechanism.joint(q).revolute else h * scale for q in free])
    shifted = {q: np.full(2 * n, float(v)) for q, v in values.items()}  # + step, then - step
    for k, q in enumerate(free):
        shifted[q][k] += steps[k]
        shifted[q][n + k] -= steps[k]
    unit = np.ones((3, 4))
    unit[:, 3] = 1.0 / scale
    columns = np.concatenate([((m[:n] - m[n:])[:, :3, :] * unit).reshape(n, 12) / (2 * h)
                              for m in (loop_matrices(loop, shifted) for loop in mechanism.loops)],
                             axis=1)
    return int(np.linalg.matrix_rank(columns.T, tol=1e-6))
