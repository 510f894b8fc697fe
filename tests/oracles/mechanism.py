"""Numerical oracle for whole mechanisms: least squares over every joint of
every loop, from random starts, with the joint limits as penalties.

Independent of the solver: the loop products are formed here from the
parsed factors with scipy's rotations, and nothing of the exact method is used.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

TAU = 2 * math.pi


def _rotation(kind: str, angle: float) -> np.ndarray:
    return Rotation.from_euler(kind[1].lower(), angle).as_matrix()


def loop_product(loop, values) -> np.ndarray:
    m = np.eye(3)
    for f in loop.factors:
        if f.kind in ("Rx", "Rz"):
            m = m @ _rotation(f.kind, f.const + (f.sign * values[f.joint] if f.joint else 0.0))
    return m


def closure_residual(mechanism, values) -> float:
    return max(float(np.max(np.abs(loop_product(loop, values) - np.eye(3))))
               for loop in mechanism.loops)


def _violation(arcs, x: float) -> float:
    """Distance from x to a union of arcs [(lo, hi)] (0 inside)."""
    best = math.inf
    for lo, hi in arcs:
        if (x - lo) % TAU <= hi - lo:
            return 0.0
        best = min(best, abs((x - lo + math.pi) % TAU - math.pi), abs((x - hi + math.pi) % TAU - math.pi))
    return best


def solutions(mechanism, rng, starts: int, fixed=None, tol: float = 1e-10):
    """Closing configurations found from ``starts`` random starts (within limits)."""
    fixed = dict(fixed or {})
    names = [j.name for j in mechanism.joints if j.name not in fixed]
    limits = {j.name: j.limits.arcs for j in mechanism.joints if not j.limits.is_full()}

    def fun(z):
        vals = {**fixed, **dict(zip(names, z))}
        r = [(loop_product(loop, vals) - np.eye(3)).ravel() for loop in mechanism.loops]
        pen = [_violation(limits[q], vals[q]) for q in names if q in limits]
        return np.concatenate(r + [np.array(pen)])

    found = []
    for _ in range(starts):
        z0 = rng.uniform(0, TAU, len(names))
        sol = least_squares(fun, z0, xtol=1e-15, ftol=1e-15, gtol=1e-15)
        if np.max(np.abs(sol.fun)) < tol:
            found.append({**fixed, **{q: float(v % TAU) for q, v in zip(names, sol.x)}})
    return found
