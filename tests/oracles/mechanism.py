"""Numerical oracle for whole mechanisms: least squares over every joint of
every loop, from random starts, with the joint limits as penalties.

Independent of the solver: the loop products are formed here from the
parsed factors with the oracles' own matrices (``matrices``, checked against
scipy's rotations), and nothing of the exact method is used.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import least_squares, minimize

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


def _wrap_angle(x: float) -> float:
    return (x + math.pi) % TAU - math.pi


def extremum(mechanism, start: dict[str, float], q: str, sign: float) -> tuple[float, float]:
    """The oracle: SLSQP on ``sign * q`` (measured from its start) subject to closure,
    limited joints kept in their (unwrapped) limits, from the start shaken by 1e-3, or
    1e-5 when that does not close; its value of q and residual."""
    for shake in (1e-3, 1e-5):
        found, closes = _slsqp(mechanism, start, q, sign, shake)
        if closes < 1e-8:
            break
    return found, closes


def _slsqp(mechanism, start, q: str, sign: float, shake: float) -> tuple[float, float]:
    names = [j.name for j in mechanism.joints]
    bounds, x0 = [], []
    for j in mechanism.joints:  # the start, in its piece of the limits (lifted)
        v = start[j.name]
        if j.limits.is_full():
            bounds.append((None, None))
        else:
            pieces = list(j.limits)
            if j.revolute:
                lifted = [(lo, lo + (v - lo) % TAU) for lo, _ in pieces]
                k = min(range(len(pieces)), key=lambda i: max(0.0, lifted[i][1] - pieces[i][1]))
                v = lifted[k][1]
            else:
                k = min(range(len(pieces)), key=lambda i: _interval_violation([pieces[i]], v))
            bounds.append((None if math.isinf(pieces[k][0]) else pieces[k][0],
                           None if math.isinf(pieces[k][1]) else pieces[k][1]))
        x0.append(v)
    rng = np.random.default_rng(3)
    x0 = np.array(x0) + rng.uniform(-shake, shake, len(x0))
    x0 = np.array([np.clip(v, lo if lo is not None else -np.inf, hi if hi is not None else np.inf)
                   for v, (lo, hi) in zip(x0, bounds)])
    k = names.index(q)

    def closure(x):  # independent entries: below R's diagonal (near I), and t
        values = dict(zip(names, x))
        out = []
        for loop in mechanism.loops:
            m = loop_product(loop, values)
            out += [m[1, 0], m[2, 0], m[2, 1]]
            if any(f.kind[0] == "T" and (f.joint or f.const) for f in loop.factors):
                out += list(m[:3, 3])
        return np.array(out)

    result = minimize(lambda x: sign * _wrap_angle(x[k] - start[q]), x0, method="SLSQP",
                      bounds=bounds, constraints=[{"type": "eq", "fun": closure}],
                      options={"ftol": 1e-15, "maxiter": 500})
    values = dict(zip(names, result.x))
    return float(result.x[k]), closure_residual(mechanism, values)
