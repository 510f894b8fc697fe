"""Elementary transforms of the paper's loop equations and the Rx-Rz-Rx decomposition.

Naming: ``rx(t)`` is the 3x3 rotation by ``t`` about x, ``rz(a)`` about z;
``rx4``, ``rz4``, ``tx4``, ``tz4`` are the 4x4 homogeneous versions (``tx4(d)``
translates by ``d`` along x, ``tz4(a)`` along z).  Products are read left to
right in the order the factors are written in an equation.
"""

from __future__ import annotations

import math

import numpy as np


def rx(t: float) -> np.ndarray:
    """Rotation about x: ``[[1,0,0],[0,c,-s],[0,s,c]]`` with ``c = cos t``, ``s = sin t``."""
    c, s = math.cos(t), math.sin(t)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rz(a: float) -> np.ndarray:
    """Rotation about z: ``[[c,-s,0],[s,c,0],[0,0,1]]`` with ``c = cos a``, ``s = sin a``."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rx4(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[1.0, 0.0, 0.0, 0.0], [0.0, c, -s, 0.0], [0.0, s, c, 0.0],
                     [0.0, 0.0, 0.0, 1.0]])


def rz4(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0, 0.0], [s, c, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0],
                     [0.0, 0.0, 0.0, 1.0]])


def tx4(d: float) -> np.ndarray:
    return np.array([[1.0, 0.0, 0.0, d], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0],
                     [0.0, 0.0, 0.0, 1.0]])


def tz4(a: float) -> np.ndarray:
    return np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, a],
                     [0.0, 0.0, 0.0, 1.0]])


def transforms(kind: str, x: np.ndarray) -> np.ndarray:
    """The 4x4 transforms ``rx4``, ``rz4``, ``tx4`` or ``tz4`` (``kind`` "Rx", "Rz", "Tx"
    or "Tz") at each value of the array x, shape (len(x), 4, 4)."""
    m = np.zeros((len(x), 4, 4))
    m[:, [0, 1, 2, 3], [0, 1, 2, 3]] = 1.0
    if kind in ("Rx", "Rz"):
        c, s = np.cos(x), np.sin(x)
        i, j = (1, 2) if kind == "Rx" else (0, 1)
        m[:, i, i], m[:, i, j], m[:, j, i], m[:, j, j] = c, -s, s, c
    else:
        m[:, 0 if kind == "Tx" else 2, 3] = x
    return m


def decompose_xzx(m: np.ndarray) -> tuple[float, float, float]:
    """Angles ``(u, p, w)`` with ``m = rx(u) @ rz(p) @ rx(w)`` and ``p`` in ``[0, pi]``.

    From the first column and row of ``rx(u) rz(p) rx(w)``:
    ``cos p = m00``, ``u = atan2(m20, m10)``, ``w = atan2(m02, -m01)`` when
    ``sin p != 0``.  When ``sin p = 0`` the split between u and w is free; then
    ``u = 0`` and ``w`` carries the whole x rotation (``rz(pi) rx(t) = rx(-t) rz(pi)``).
    """
    p = math.acos(max(-1.0, min(1.0, float(m[0, 0]))))
    sin_p = math.hypot(m[1, 0], m[2, 0])
    if sin_p > 1e-12:
        p = math.atan2(sin_p, float(m[0, 0]))
        u = math.atan2(float(m[2, 0]), float(m[1, 0]))
        w = math.atan2(float(m[0, 2]), -float(m[0, 1]))
        return u, p, w
    # m = rx(w) (p = 0) or rz(pi) rx(w) (p = pi): read w from the lower-right block
    if m[0, 0] > 0:
        return 0.0, 0.0, math.atan2(float(m[2, 1]), float(m[1, 1]))
    # rz(pi) rx(w) = [[-1,0,0],[0,-cos w, sin w],[0, sin w, cos w]]
    return 0.0, math.pi, math.atan2(float(m[2, 1]), float(m[2, 2]))


def rotation_residual(m: np.ndarray) -> float:
    """Largest absolute entry of ``m - I``."""
    return float(np.max(np.abs(m - np.eye(m.shape[0]))))
