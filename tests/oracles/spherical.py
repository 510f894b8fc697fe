"""Independent numerical oracles for rotation equations.

Nothing here uses the solver's normal form or closed forms: equations are
raw factor lists, rotations are the oracles' own (``matrices``, checked
against scipy's), configurations are closed by an independent three-angle
solve or by least squares, and every configuration is checked by multiplying
the raw factors.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from .matrices import rotation as rot

TAU = 2 * math.pi
warnings.filterwarnings("ignore", message="Gimbal lock")


@dataclass(frozen=True)
class RawFactor:
    """``Rx(sign*var + const)`` when var is set, else ``R<axis>(const)``."""

    axis: str
    const: float
    var: str | None = None
    sign: int = 1

    def angle(self, values) -> float:
        return self.const + (self.sign * values[self.var] if self.var else 0.0)


def product(factors: list[RawFactor], values) -> np.ndarray:
    m = np.eye(3)
    for f in factors:
        m = m @ rot(f.axis, f.angle(values))
    return m


def residual(factors: list[RawFactor], values) -> float:
    return float(np.max(np.abs(product(factors, values) - np.eye(3))))


def variables(factors: list[RawFactor]) -> list[str]:
    return [f.var for f in factors if f.var]


def _close_three(m: np.ndarray, beta: float, gamma: float):
    """All (X, Y, Z) with ``Rx(X) Rz(beta) Rx(Y) Rz(gamma) Rx(Z) = m``."""
    sb, sg = math.sin(beta), math.sin(gamma)
    if abs(sb * sg) < 1e-9:
        return []
    cos_y = (math.cos(beta) * math.cos(gamma) - m[0, 0]) / (sb * sg)
    if abs(cos_y) > 1:
        return []
    out = []
    for y in (math.acos(cos_y), -math.acos(cos_y)):
        w = rot("z", beta) @ rot("x", y) @ rot("z", gamma)
        x = math.atan2(m[2, 0], m[1, 0]) - math.atan2(w[2, 0], w[1, 0])
        z = math.atan2(m[0, 2], -m[0, 1]) - math.atan2(w[0, 2], -w[0, 1])
        out.append((x, y, z))
    return out


def sample_configurations(factors, rng, count, limits=None, tries=None):
    """Random closing configurations: sample all variables but three (within
    their limits when given), close the three in closed form, keep those whose
    solved variables fall within limits and whose raw residual is < 1e-9."""
    limits = limits or {}
    names = variables(factors)
    found = []
    for _ in range(tries or count * 20):
        if len(found) >= count:
            break
        solved = sorted(rng.choice(len(names), size=3, replace=False))
        values = {}
        for q in names:
            lim = limits.get(q)
            values[q] = sample_in(lim, rng) if lim is not None else rng.uniform(0, TAU)
        pos = [i for i, f in enumerate(factors) if f.var]
        i, j, k = (pos[s] for s in solved)
        a = product(factors[:i], values)
        b = product(factors[i + 1 : j], values)
        c = product(factors[j + 1 : k], values)
        d = product(factors[k + 1 :], values)
        b1, beta, b2 = Rotation.from_matrix(b).as_euler("XZX")
        c1, gamma, c2 = Rotation.from_matrix(c).as_euler("XZX")
        m = a.T @ d.T
        for x_, y_, z_ in _close_three(m, beta, gamma):
            vals = dict(values)
            for pos_, angle in ((i, x_ - b1), (j, y_ - b2 - c1), (k, z_ - c2)):
                f = factors[pos_]
                vals[f.var] = (f.sign * (angle - f.const)) % TAU
            if residual(factors, vals) > 1e-9:
                continue
            if all(in_arcs(lim, vals[q]) for q, lim in limits.items()):
                found.append(vals)
    return found


def sample_in(arcs, rng) -> float:
    """A uniform sample of a union of arcs ``[(lo, hi), ...]``."""
    lengths = np.array([hi - lo for lo, hi in arcs])
    if lengths.sum() <= 0:
        lo, _ = arcs[rng.integers(len(arcs))]
        return lo % TAU
    k = rng.choice(len(arcs), p=lengths / lengths.sum())
    lo, hi = arcs[k]
    return rng.uniform(lo, hi) % TAU


def in_arcs(arcs, x: float, tol: float = 1e-9) -> bool:
    for lo, hi in arcs:
        if (x - lo) % TAU <= (hi - lo) + tol or (lo - x) % TAU <= tol:
            return True
    return False


def least_squares_feasible(factors, fixed, limits, rng, restarts=8) -> bool:
    """Whether a configuration with ``fixed`` values closes within limits, by
    least squares from random starts (limits as penalties on arc distance)."""
    free = [q for q in variables(factors) if q not in fixed]

    def arc_violation(q, x):
        lim = limits.get(q)
        if lim is None or in_arcs(lim, x, 0.0):
            return 0.0
        return min(min(abs((x - e + math.pi) % TAU - math.pi) for e in arc) for arc in lim)

    def fun(z):
        vals = dict(fixed)
        vals.update(zip(free, z))
        r = (product(factors, vals) - np.eye(3)).ravel()
        pen = [arc_violation(q, vals[q]) for q in free]
        return np.concatenate([r, pen])

    for _ in range(restarts):
        z0 = [sample_in(limits[q], rng) if q in limits else rng.uniform(0, TAU) for q in free]
        sol = least_squares(fun, z0, xtol=1e-14, ftol=1e-14, gtol=1e-14)
        if np.max(np.abs(sol.fun)) < 1e-7:
            return True
    return False
