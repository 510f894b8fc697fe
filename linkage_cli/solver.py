"""Whole-mechanism solve: model -> rotation equations -> exact sets, witness, mobility."""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from .arcs import ArcSet, IntervalSet
from .equation import Equation, Factor, normalize
from .errors import UnsupportedMechanism
from .model import Joint, Loop, Mechanism
from .propagation import project, witness
from .rotations import rx4, rz4, tx4, tz4

_MATRIX = {"Rx": rx4, "Rz": rz4, "Tx": tx4, "Tz": tz4}


@dataclass(frozen=True)
class JointResult:
    joint: Joint
    feasible: ArcSet | IntervalSet
    exact: bool = True


@dataclass(frozen=True)
class Solution:
    mechanism: Mechanism
    assembles: bool
    mobility: int | None
    joints: tuple[JointResult, ...]
    witness: dict[str, float] | None
    residual: float | None
    precision: float
    seconds: float
    fixed: dict[str, float]
    #: when a --fix value is why it does not assemble: (joint, its unfixed feasible set),
    #: or ("", None) when only the combination of fixed values is impossible
    blocked_by: tuple[str, ArcSet | None] | None = None


def loop_matrix(loop: Loop, values: Mapping[str, float]) -> np.ndarray:
    """The 4x4 product of a loop's factors at the given joint values."""
    m = np.eye(4)
    for f in loop.factors:
        arg = f.const + (f.sign * values[f.joint] if f.joint else 0.0)
        m = m @ _MATRIX[f.kind](arg)
    return m


def residual(mechanism: Mechanism, values: Mapping[str, float]) -> float:
    """Largest absolute entry of (loop product - I) over all loops (the contract's residual)."""
    return max(float(np.max(np.abs(loop_matrix(loop, values) - np.eye(4))))
               for loop in mechanism.loops)


def rotation_equation(loop: Loop) -> Equation:
    """The normal-form rotation equation of a loop without translations."""
    if not loop.spherical:
        raise UnsupportedMechanism(
            f"loop '{loop.name}' has translations (offsets, lengths or prismatic joints): "
            "this version solves spherical loops only (no 'offset' or 'length', revolute joints)"
        )
    factors = [
        Factor(f.kind[1], ((f.joint, f.sign),) if f.joint else (), f.const)
        for f in loop.factors
        if f.kind in ("Rx", "Rz")
    ]
    return normalize(factors)


def _shared_joints(mechanism: Mechanism) -> set[str]:
    seen: set[str] = set()
    shared: set[str] = set()
    for loop in mechanism.loops:
        for q in loop.joints:
            (shared if q in seen else seen).add(q)
    return shared


def solve(mechanism: Mechanism, fix: Mapping[str, float] | None = None,
          precision: float = 1e-9) -> Solution:
    """Exact reachable set of every joint, one verified witness and the mobility.

    ``fix`` pins joints (radians); when the mechanism then cannot be
    assembled, ``blocked_by`` names the fixed joint that cannot take its value.
    """
    start = time.perf_counter()
    fix = dict(fix or {})
    shared = _shared_joints(mechanism)
    if shared:
        raise UnsupportedMechanism(
            f"joints {', '.join(sorted(shared))} are shared between loops: multiloop mechanisms "
            "are not solved by this version"
        )
    equations = [rotation_equation(loop) for loop in mechanism.loops]
    limits = {j.name: j.limits for j in mechanism.joints}
    for name, value in fix.items():
        limits[name] = limits[name] & ArcSet.point(value)
    sets: dict[str, ArcSet] = {}
    values: dict[str, float] = {}
    assembles = True
    for eq in equations:
        eq_limits = {q: limits[q] for q in eq.variables}
        for q in eq.variables:
            sets[q] = project(eq, eq_limits, q)
        found = witness(eq, eq_limits) if all(not sets[q].is_empty() for q in eq.variables) \
            else None
        if found is None:
            assembles = False
        else:
            values.update(found)
    blocked_by = None
    if not assembles:
        blocked_by = _why_fix_fails(mechanism, fix, equations) if fix else None
        sets = {q: ArcSet.empty() for q in sets}
    results = tuple(JointResult(j, sets[j.name]) for j in mechanism.joints)
    res = residual(mechanism, values) if assembles else None
    mobility = _mobility(mechanism, values, sets, fix) if assembles else None
    return Solution(mechanism, assembles, mobility, results, values if assembles else None, res,
                    precision, time.perf_counter() - start, fix, blocked_by)


def _why_fix_fails(mechanism: Mechanism, fix: Mapping[str, float],
                   equations) -> tuple[str, ArcSet | None]:
    limits = {j.name: j.limits for j in mechanism.joints}
    for name, value in fix.items():
        eq = next(e for e in equations if name in e.variables)
        free = project(eq, {q: limits[q] for q in eq.variables}, name)
        if not free.contains(value):
            return name, free
    return "", None


def _mobility(mechanism: Mechanism, values: Mapping[str, float], sets, fix) -> int:
    """Free joints minus the rank of the loop-closure Jacobian at the witness.

    A mechanism whose every free joint has isolated values has mobility 0.
    """
    free = [q for q in values if q not in fix]
    if not free or all(sets[q].is_finite_points() for q in free):
        return 0
    h = 1e-6
    columns = []
    for q in free:
        plus, minus = dict(values), dict(values)
        plus[q] += h
        minus[q] -= h
        columns.append(np.concatenate([
            (loop_matrix(loop, plus) - loop_matrix(loop, minus))[:3, :].ravel() / (2 * h)
            for loop in mechanism.loops
        ]))
    rank = int(np.linalg.matrix_rank(np.array(columns).T, tol=1e-6))
    return max(len(free) - rank, 0)

