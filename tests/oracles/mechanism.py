"""Numerical oracle for whole mechanisms: least squares over every joint of
every loop, from random starts, with the joint limits as penalties.

Independent of the solver: the loop products are formed here from the
parsed factors with the oracles' own matrices (``matrices``, checked against
scipy's rotations), and nothing of the exact method is used.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import least_squares

from .matrices import transform

TAU = 2 * math.pi


def loop_product(loop, values) -> np.ndarray:
    m = np.eye(4)
    for f in loop.factors:
        m = m @ transform(f.kind, f.const + (f.sign * values[f.joint] if f.joint else 0.0))
    return m


def closure_residual(mechanism, values) -> float:
    return max(float(np.max(np.abs(loop_product(loop, values) - np.eye(4))))
               for loop in mechanism.loops)


def _interval_violation(pieces, x: float) -> float:
    """Distance from x to a union of intervals (0 inside)."""
    return min(0.0 if lo <= x <= hi else min(abs(x - lo), abs(x - hi)) for lo, hi in pieces)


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
    joints = [j for j in mechanism.joints if j.name not in fixed]
    names = [j.name for j in joints]
    revolute = {j.name for j in mechanism.joints if j.revolute}
    limits = {j.name: list(j.limits) for j in mechanism.joints if not j.limits.is_full()}
    scale = 1.0 + sum(abs(f.const) for loop in mechanism.loops for f in loop.factors
                      if f.kind[0] == "T")

    def violation(q, x):
        return (_violation if q in revolute else _interval_violation)(limits[q], x)

    def fun(z):
        vals = {**fixed, **dict(zip(names, z))}
        r = [(loop_product(loop, vals) - np.eye(4))[:3].ravel() for loop in mechanism.loops]
        pen = [violation(q, vals[q]) for q in names if q in limits]
        return np.concatenate(r + [np.array(pen)])

    def start(j):
        if j.revolute:
            return rng.uniform(0, TAU)
        lo, hi = (list(j.limits)[0] if j.limited else (-scale, scale))
        return rng.uniform(max(lo, -scale), min(hi, scale))

    found = []
    for _ in range(starts):
        z0 = np.array([start(j) for j in joints])
        sol = least_squares(fun, z0, xtol=1e-15, ftol=1e-15, gtol=1e-15)
        if np.max(np.abs(sol.fun)) < tol:
            found.append({**fixed, **{q: float(v % TAU) if q in revolute else float(v)
                                      for q, v in zip(names, sol.x)}})
    return found
